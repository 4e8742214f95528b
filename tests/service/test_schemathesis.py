"""Property-based conformance of the API to its own OpenAPI document (schemathesis).

Generated requests must never produce a server error and must get responses with documented
status codes, content types and schemas; deliberately invalid ones must be refused, and a
request with made-up credentials must not be let through. Schema-valid requests may still be
refused with 422 (an unknown climate, a trajectory that cannot be flown, more runs than this
server accepts, a made-up cursor), which the schema cannot express, so "valid data is
accepted" is not among the checks.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import schemathesis
from hypothesis import HealthCheck, given, settings
from schemathesis.specs.openapi.checks import positive_data_acceptance

from app.db import create_db_engine, upgrade
from app.main import create_app
from app.queue import JobQueue
from tests.service.conftest import make_settings

POSITIVE, NEGATIVE = schemathesis.GenerationMode.POSITIVE, schemathesis.GenerationMode.NEGATIVE
API_KEY = "schemathesis-key"
CASES = [
    ("POST", "/api/v1/missions", POSITIVE),
    ("POST", "/api/v1/missions", NEGATIVE),
    ("GET", "/api/v1/missions", POSITIVE),
    ("GET", "/api/v1/missions", NEGATIVE),
    ("GET", "/api/v1/missions/{mission_id}", POSITIVE),
    ("GET", "/api/v1/missions/{mission_id}/result", POSITIVE),
    ("GET", "/api/v1/missions/{mission_id}/samples.csv", POSITIVE),
    ("DELETE", "/api/v1/missions/{mission_id}", POSITIVE),
    ("GET", "/healthz", POSITIVE),
    ("GET", "/readyz", POSITIVE),
]


@pytest.mark.parametrize(("method", "path", "mode"), CASES)
def test_operation_conforms_to_the_openapi_document(
    tmp_path: Path, method: str, path: str, mode: schemathesis.GenerationMode
) -> None:
    app_settings = make_settings(f"sqlite:///{tmp_path / 'sortie.db'}", api_keys=[API_KEY], worker_stale_s=3600)
    engine = create_db_engine(app_settings)
    upgrade(engine)
    JobQueue(engine, app_settings).worker_heartbeat("schemathesis")  # so /readyz can answer 200
    engine.dispose()
    operation = schemathesis.openapi.from_asgi("/openapi.json", create_app(app_settings))[path][method]

    @given(case=operation.as_strategy(generation_mode=mode))
    @settings(max_examples=25, suppress_health_check=list(HealthCheck))
    def conforms(case: schemathesis.Case) -> None:
        case.call_and_validate(
            headers={"Authorization": f"Bearer {API_KEY}"}, excluded_checks=[positive_data_acceptance]
        )

    conforms()
