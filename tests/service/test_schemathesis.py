"""Property-based conformance of the API to its own OpenAPI document (schemathesis).

Every operation of ``/openapi.json`` is swept with generated requests, valid ones (positive mode)
and deliberately invalid ones (negative mode), derandomized like every property-based test here
(``tests/conftest.py``). Generated requests must never produce a server error and must get
responses with documented status codes, content types and schemas; deliberately invalid ones
must be refused, and a request with made-up credentials must not be let through. Schema-valid
requests may still be refused with 422 (an unknown climate, a trajectory that cannot be flown,
more runs than this server accepts, a made-up cursor), which the schema cannot express, so
"valid data is accepted" is not among the checks.

The app runs in process (ASGI), so an exception that escapes it fails the case outright: that is
what would make uvicorn drop the client's keep-alive connection after answering 500
(``test_reproducers.py`` checks a real server's connection).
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
from simcore.studies.request import StudyRequest
from tests.service.conftest import make_settings, small_request

POSITIVE, NEGATIVE = schemathesis.GenerationMode.POSITIVE, schemathesis.GenerationMode.NEGATIVE
API_KEY = "schemathesis-key"
#: Examples per operation and mode: the whole sweep stays under a minute.
EXAMPLES = 25


def _can_be_invalid(operation: dict) -> bool:
    """Whether a request of the operation can be made invalid: a body, a query or header, credentials.

    An id in the path is any string (an unknown one is a 404, not an invalid request).
    """
    parameters = operation.get("parameters", [])
    return "requestBody" in operation or "security" in operation or any(p["in"] != "path" for p in parameters)


def _operations() -> list[tuple[str, str, bool]]:
    """(method, path, can be invalid) of every operation of the OpenAPI document."""
    # Building the document connects to no database.
    document = create_app(make_settings("sqlite:///never-opened.db")).openapi()
    return [
        (method.upper(), path, _can_be_invalid(operation))
        for path, methods in document["paths"].items()
        for method, operation in methods.items()
    ]


OPERATIONS = _operations()
CASES = [
    pytest.param(method, path, mode, id=f"{method} {path} {mode.value}")
    for method, path, can_be_invalid in OPERATIONS
    for mode in (POSITIVE, NEGATIVE)
    if mode is POSITIVE or can_be_invalid
]


def test_the_sweep_covers_every_operation() -> None:
    assert {(method, path) for method, path, _ in OPERATIONS} >= {
        ("POST", "/api/v1/missions"),
        ("GET", "/api/v1/missions/{mission_id}/samples.csv"),
        ("POST", "/api/v1/studies"),
        ("GET", "/api/v1/studies/{study_id}/figures"),
        ("GET", "/healthz"),
        ("GET", "/readyz"),
    }


@pytest.mark.parametrize(("method", "path", "mode"), CASES)
def test_operation_conforms_to_the_openapi_document(
    tmp_path: Path, method: str, path: str, mode: schemathesis.GenerationMode
) -> None:
    app_settings = make_settings(f"sqlite:///{tmp_path / 'sortie.db'}", api_keys=[API_KEY], worker_stale_s=3600)
    engine = create_db_engine(app_settings)
    upgrade(engine)
    queue = JobQueue(engine, app_settings)
    queue.worker_heartbeat("schemathesis")  # so /readyz can answer 200
    # Something to list and page through.
    queue.submit("mission", small_request(runs=5))
    queue.submit("year-scan", StudyRequest(kind="year-scan", options={"step_min": 240, "day_step": 120}))
    engine.dispose()
    operation = schemathesis.openapi.from_asgi("/openapi.json", create_app(app_settings))[path][method]

    @given(case=operation.as_strategy(generation_mode=mode))
    @settings(max_examples=EXAMPLES, suppress_health_check=list(HealthCheck))
    def conforms(case: schemathesis.Case) -> None:
        case.call_and_validate(
            headers={"Authorization": f"Bearer {API_KEY}"}, excluded_checks=[positive_data_acceptance]
        )

    conforms()
