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

import copy
import datetime as dt
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import schemathesis
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from schemathesis.specs.openapi.checks import positive_data_acceptance

from app.db import create_db_engine, upgrade
from app.main import create_app
from app.queue import JobQueue
from simcore.schemas.study_request import StudyRequest
from tests.service.conftest import make_settings, small_request
from tests.service.test_reproducers import strict_json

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
@pytest.mark.slow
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


# --- Bodies that reach the numerical code ----------------------------------------------------
#
# Bodies generated from the schema alone seldom pass validation far enough to reach the physics.
# These start from records and series that are accepted, and put extreme numbers in their numeric
# places (polars, packs, series cells): the largest and smallest doubles, zero, negatives, and
# what JSON cannot carry (NaN, Infinity, an overflowing 1e400). Whatever the answer, it is never a
# 5xx, it is strict JSON, and its status is one the OpenAPI document lists for the operation.

EXTREMES = ["1.7976931348623157e308", "-1.7976931348623157e308", "5e-324", "-5e-324", "0", "-0.0", "1e-300",
            "1e300", "1e400", "-1e400", "NaN", "Infinity", "-Infinity", "123456789012345678901234567890"]  # fmt: skip
#: Extreme values as a CSV cell holds them.
CSV_EXTREMES = ["1.7976931348623157e308", "-1e308", "5e-324", "0", "-0", "nan", "inf", "-inf", "1e400", "", "x"]

POLAR = [[0.2, 0.03], [0.6, 0.04], [1.0, 0.06], [1.2, 0.08]]
TREMBLAY = {"capacity_ah": 30.0, "e0_v": 24.5, "k_v_per_ah": 0.01, "a_v": 1.2, "b_per_ah": 2.0, "r_ohm": 0.02,
            "v_max_v": 25.2}  # fmt: skip


def _aircraft_bases() -> list[dict[str, Any]]:
    from simcore.records import aircraft as aircraft_records

    form = {**aircraft_records.builtin_form("atlantiksolar"), "name": "sweep"}
    polar = {**form, "drag": {"polar": POLAR}}
    cells = {**form, "battery": {"cell": "anr26650m1", "series": 7, "parallel": 10}}
    tremblay = {**polar, "battery": {"tremblay": TREMBLAY}}
    return [form, polar, cells, tremblay]


def _series_csv() -> str:
    from simcore.clouds.fit import Site
    from simcore.clouds.synthetic import simulated_series
    from simcore.mission_setup import cloud_params
    from simcore.schemas.mission_request import Clouds

    site = Site(52.2297, 21.0122, "Etc/GMT-1", 106.0)
    series = simulated_series(cloud_params(Clouds()), site, dt.date(2026, 6, 1), 3, seed=2)
    return series[["time", "dni_wm2", "dhi_wm2"]].to_csv(index=False, float_format="%.1f")


def _numeric_places(value: Any, path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    if isinstance(value, bool):
        return []
    if isinstance(value, int | float):
        return [path]
    if isinstance(value, dict):
        return [p for key, inner in value.items() for p in _numeric_places(inner, (*path, key))]
    if isinstance(value, list):
        return [p for i, inner in enumerate(value) for p in _numeric_places(inner, (*path, i))]
    return []


def _with_tokens(base: dict[str, Any], changes: list[tuple[tuple[Any, ...], str]]) -> str:
    """``base`` as JSON with the numbers at some places written as the raw tokens given."""
    body = copy.deepcopy(base)
    marks = {}
    for k, (path, token) in enumerate(changes):
        holder = body
        for part in path[:-1]:
            holder = holder[part]
        mark = f"@@{k}@@"
        holder[path[-1]] = mark
        marks[json.dumps(mark)] = token
    text = json.dumps(body)
    for mark, token in marks.items():
        text = text.replace(mark, token)
    return text


@st.composite
def _record_body(draw: st.DrawFn, bases: list[dict[str, Any]]) -> str:
    base = draw(st.sampled_from(bases))
    places = _numeric_places(base)  # the polar's rows too: check_polar bounds them before any fit
    picked = draw(st.lists(st.sampled_from(places), min_size=1, max_size=3, unique=True))
    return _with_tokens(base, [(place, draw(st.sampled_from(EXTREMES))) for place in picked])


@st.composite
def _fit_body(draw: st.DrawFn, csv: str) -> str:
    lines = csv.splitlines()
    for _ in range(draw(st.integers(1, 4))):
        row = draw(st.integers(1, len(lines) - 1))
        cells = lines[row].split(",")
        cells[draw(st.integers(1, len(cells) - 1))] = draw(st.sampled_from(CSV_EXTREMES))
        lines[row] = ",".join(cells)
    body = {"latitude_deg": 52.2297, "longitude_deg": 21.0122, "timezone": "Etc/GMT-1", "bootstrap": 10, "seed": 0}
    changes = []
    if draw(st.booleans()):
        name = draw(st.sampled_from(["latitude_deg", "longitude_deg", "elevation_m", "min_signal"]))
        body[name] = 0
        changes.append(((name,), draw(st.sampled_from(EXTREMES))))
    return _with_tokens({**body, "csv": "\n".join(lines) + "\n"}, changes)


def _documented(document: dict[str, Any], method: str, path: str) -> set[int]:
    return {int(code) for code in document["paths"][path][method.lower()]["responses"] if code.isdigit()}


def _answered(
    client: TestClient, document: dict[str, Any], method: str, path: str, content: str, name: str = "sweep"
) -> Any:
    response = client.request(method, path.replace("{name}", name), content=content, headers=JSON_BODY)
    assert response.status_code < 500, (path, content[:2000], response.text[:500])
    assert response.status_code in _documented(document, method, path) | {401, 413, 422}, response.status_code
    return response.status_code, strict_json(response.text)


def _named(content: str, count: list[int]) -> tuple[str, str]:
    """``content`` under a name of its own (a record a mission used stays until the mission goes)."""
    count[0] += 1
    name = f"sweep-{count[0]}"
    return content.replace('"name": "sweep"', f'"name": "{name}"', 1), name


JSON_BODY = {"Content-Type": "application/json", "Authorization": f"Bearer {API_KEY}"}


@pytest.fixture
def sweep_client(tmp_path: Path) -> Iterator[TestClient]:
    app_settings = make_settings(f"sqlite:///{tmp_path / 'sortie.db'}", api_keys=[API_KEY], max_concurrent_fits=4)
    engine = create_db_engine(app_settings)
    upgrade(engine)
    engine.dispose()
    with TestClient(create_app(app_settings), raise_server_exceptions=False) as client:
        yield client


@pytest.mark.slow
def test_extreme_numbers_in_aircraft_records_never_break_the_service(sweep_client: TestClient) -> None:
    document = sweep_client.get("/openapi.json").json()

    count = [0]

    @given(content=_record_body(_aircraft_bases()))
    @settings(max_examples=80, suppress_health_check=list(HealthCheck))
    def sweep(content: str) -> None:
        content, name = _named(content, count)
        status, _ = _answered(sweep_client, document, "POST", "/api/v1/aircraft", content)
        if status in (200, 201):  # stored: its curve is computed from it, a mission checked with it
            _answered(sweep_client, document, "GET", "/api/v1/aircraft/{name}/power-curve", "", name)
            mission = {"design": {"aircraft": name}, "monte_carlo": {"runs": 4}}
            _answered(sweep_client, document, "POST", "/api/v1/missions", json.dumps(mission))

    sweep()


@pytest.mark.slow
def test_extreme_numbers_in_climate_records_never_break_the_service(sweep_client: TestClient) -> None:
    document = sweep_client.get("/openapi.json").json()

    warsaw = {**sweep_client.get("/api/v1/climates/warsaw", headers=JSON_BODY).json(), "name": "sweep"}

    count = [0]

    @given(content=_record_body([warsaw]))
    @settings(max_examples=20, suppress_health_check=list(HealthCheck))
    def sweep(content: str) -> None:
        content, name = _named(content, count)
        status, _ = _answered(sweep_client, document, "POST", "/api/v1/climates", content)
        if status in (200, 201):  # stored: a mission at a site of this climate is checked against it
            mission = {"location": {"climate": name}, "monte_carlo": {"runs": 4}}
            _answered(sweep_client, document, "POST", "/api/v1/missions", json.dumps(mission))

    sweep()


@pytest.mark.slow
def test_extreme_numbers_in_a_cloud_fit_series_never_break_the_service(sweep_client: TestClient) -> None:
    document = sweep_client.get("/openapi.json").json()
    csv = _series_csv()

    @given(content=_fit_body(csv))
    @settings(max_examples=8, suppress_health_check=list(HealthCheck))
    def sweep(content: str) -> None:
        status, answer = _answered(sweep_client, document, "POST", "/api/v1/cloud-fits", content)
        if status == 200:  # a fit is numbers throughout
            assert all(isinstance(answer[name], float) for name in ("mean_cloudy_h", "mean_clear_h", "p_opaque"))

    sweep()
