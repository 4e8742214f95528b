"""Studies as queue jobs: validation, dedupe, sharded computation equal to one process, cancellation, failure."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import Engine, func, select, update

from app.models import Status, units
from app.queue import Completion, JobQueue
from app.settings import Settings
from simcore.jobs import registry
from simcore.studies import StudyRequest, run_group, year_scan
from simcore.studies.groups import GroupOptions
from tests.service.conftest import compute, make_settings, small_request, start_sortie, stop_group, wait_for
from worker.loop import Worker

#: A yearly scan of 7 days (every 60th) at a 2-h step with three α_σ: a fraction of a second.
YEAR_SCAN = {"kind": "year-scan", "options": {"step_min": 120, "day_step": 60, "sigma_shifts": [-1.0, 0.0, 1.0]}}
#: The cloud-type group with 20 runs per cloud type: about a second in all.
CLOUD_GROUP = {"kind": "group", "group": "cloud-type", "options": {"runs": 20}}


def study(body: dict[str, Any]) -> StudyRequest:
    return StudyRequest.model_validate(body)


def submit_study(queue: JobQueue, body: dict[str, Any]) -> Any:
    """The view of a study submitted straight to the queue."""
    request = study(body)
    return queue.submit(request.kind, request).job


def drain_studies(settings: Settings) -> int:
    """Compute every claimable unit of any kind in this process with the real worker code."""
    worker = Worker(settings)
    done = 0
    while leases := worker.queue.claim(worker.worker_id, limit=2):
        for lease in leases:
            worker.process(lease)
            done += 1
    worker.queue.engine.dispose()
    return done


def without_kind(result: dict[str, Any]) -> dict[str, Any]:
    return {key: value for key, value in result.items() if key != "kind"}


# --- the API --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("body", "loc"),
    [
        ({"kind": "group", "group": "no-such-group"}, ["body", "group"]),
        ({"kind": "group"}, ["body", "group"]),
        ({"kind": "year-scan", "group": "cloud-type"}, ["body", "group"]),
        ({"kind": "monthly"}, ["body", "kind"]),
        ({"kind": "year-scan", "options": {"step_min": 0}}, ["body", "options", "step_min"]),
        ({"kind": "year-scan", "options": {"day_step": 400}}, ["body", "options", "day_step"]),
        ({"kind": "year-scan", "options": {"sigma_shifts": []}}, ["body", "options", "sigma_shifts"]),
        ({"kind": "year-scan", "options": {"steps": 3}}, ["body", "options", "steps"]),
        ({"kind": "year-scan", "options": {"sigma_shifts": [0.0, 6.0]}}, ["body", "options", "sigma_shifts", 1]),
        ({"kind": "group", "group": "cloud-type", "options": {"runs": 0}}, ["body", "options", "runs"]),
        ({"kind": "best-start", "request": {"monte_carlo": {"runs": -1}}}, ["body", "request", "monte_carlo", "runs"]),
        ({"kind": "launch-window", "options": {"span": "week"}}, ["body", "options", "span"]),
        (
            {
                "kind": "launch-window",
                "options": {"span": "day"},
                "request": {
                    "date": "2026-12-21",
                    "location": {"name": "north", "latitude_deg": 80.0, "longitude_deg": 15.0},
                },
            },
            ["body", "options", "span"],
        ),
    ],
)
def test_bad_study_requests_are_422_naming_the_field(client: TestClient, body: dict, loc: list[str]) -> None:
    response = client.post("/api/v1/studies", json=body)
    assert response.status_code == 422, response.text
    assert loc in [error["loc"] for error in response.json()["detail"]]


def test_runs_over_the_server_cap_are_refused(database_url: str) -> None:
    from app.main import create_app

    settings = make_settings(database_url, max_runs_per_request=100)
    with TestClient(create_app(settings)) as client:
        response = client.post("/api/v1/studies", json={**CLOUD_GROUP, "options": {"runs": 101}})
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "options", "runs"]


def test_submit_follow_dedupe_list_and_cancel(client: TestClient) -> None:
    response = client.post("/api/v1/studies", json=YEAR_SCAN)
    assert response.status_code == 202
    accepted = response.json()
    assert response.headers["Location"] == f"/api/v1/studies/{accepted['id']}" == accepted["links"]["self"]
    assert accepted["status"] == "queued"

    again = client.post("/api/v1/studies", json=YEAR_SCAN)
    assert again.status_code == 202 and again.json()["id"] == accepted["id"]
    # A different option is a different study.
    other = client.post("/api/v1/studies", json={**YEAR_SCAN, "options": {**YEAR_SCAN["options"], "step_min": 60}})
    assert other.json()["id"] != accepted["id"]

    state = client.get(accepted["links"]["self"]).json()
    assert state["kind"] == "year-scan" and state["group"] is None
    # 7 days of 4 to 8 two-hourly starts × 3 α_σ (12 to 24 flights a day), in units of at most 4
    # flights (the test server's shard) but at least one day: a unit per day.
    progress = state["progress"]
    assert (progress["units_done"], progress["runs_done"], progress["fraction"]) == (0, 0, 0.0)
    assert progress["units_total"] == 7 and 7 * 12 <= progress["runs_total"] <= 7 * 24
    assert state["request"]["options"]["step_min"] == 120
    assert client.get(accepted["links"]["result"]).status_code == 409

    listed = client.get("/api/v1/studies").json()["items"]
    assert {item["id"] for item in listed} == {accepted["id"], other.json()["id"]}
    # Studies are not missions, and missions are not studies.
    assert client.get("/api/v1/missions").json()["items"] == []
    assert client.get(f"/api/v1/missions/{accepted['id']}").status_code == 404
    mission = client.post("/api/v1/missions", json=small_request().model_dump(mode="json")).json()
    assert client.get(f"/api/v1/studies/{mission['id']}").status_code == 404
    assert client.delete(f"/api/v1/studies/{mission['id']}").status_code == 404

    assert client.get(accepted["links"]["figures"]).status_code == 409
    cancelled = client.delete(accepted["links"]["self"])
    assert cancelled.status_code == 200 and cancelled.json()["status"] == "cancelled"
    assert "cancelled" in client.get(accepted["links"]["result"]).json()["detail"]
    assert client.get("/api/v1/studies/nope").status_code == 404


def test_result_through_the_api_equals_one_process(client: TestClient, settings: Settings) -> None:
    accepted = client.post("/api/v1/studies", json=YEAR_SCAN).json()
    assert drain_studies(settings) == 7
    state = client.get(accepted["links"]["self"]).json()
    assert state["status"] == "succeeded" and state["progress"]["fraction"] == 1.0
    result = client.get(accepted["links"]["result"]).json()
    expected = year_scan(study(YEAR_SCAN).request, step_min=120, sigma_shifts=[-1.0, 0.0, 1.0], day_step=60)
    assert result["kind"] == "year-scan"
    assert without_kind(result) == expected
    figures = client.get(accepted["links"]["figures"]).json()["figures"]
    assert [f["id"] for f in figures] == ["year-heatmap", "year-max"]
    (heatmap,) = figures[0]["figure"]["data"]
    # The heat map is day × start: its columns are the days, its rows the start times.
    assert heatmap["x"] == expected["grid"]["day_of_year"]
    assert heatmap["z"] == [list(row) for row in zip(*expected["grid"]["flight_time_min"], strict=True)]
    page = client.get(state["links"]["page"])
    assert page.status_code == 200 and f'data-study-id="{accepted["id"]}"' in page.text
    # Identical and already computed: answered at once with the same study.
    again = client.post("/api/v1/studies", json=YEAR_SCAN)
    assert again.status_code == 200 and again.json()["id"] == accepted["id"]


# --- the queue ------------------------------------------------------------------------------


def test_sharded_year_scan_equals_one_process(make_queue: Any, database_url: str) -> None:
    # Units of at most 40 flights: some of the 7 days (12 to 24 flights each) share a unit.
    queue = make_queue(shard_runs=40)
    submitted = submit_study(queue, YEAR_SCAN)
    assert 2 <= submitted.units_total < 7
    assert drain_studies(make_settings(database_url, shard_runs=40)) == submitted.units_total
    done = queue.get(submitted.id)
    assert done is not None and done.status is Status.SUCCEEDED
    assert done.units_done == done.units_total and done.runs_done == done.runs_total
    expected = year_scan(study(YEAR_SCAN).request, step_min=120, sigma_shifts=[-1.0, 0.0, 1.0], day_step=60)
    assert without_kind(queue.result(submitted.id)) == expected


def test_best_start_is_one_unit_equal_to_one_process(queue: JobQueue, settings: Settings) -> None:
    from simcore.studies import best_start

    body = {"kind": "best-start", "request": small_request(runs=5).model_dump(mode="json"), "options": {"step_min": 90}}
    submitted = submit_study(queue, body)
    assert drain_studies(settings) == 1
    assert without_kind(queue.result(submitted.id)) == best_start(study(body).request, step_min=90)


def test_workers_of_an_older_release_leave_kinds_they_do_not_know_alone(make_queue: Any) -> None:
    queue = make_queue(shard_runs=1000)
    submit_study(queue, YEAR_SCAN)
    assert queue.claim("old-worker", limit=5, kinds=("mission",)) == []
    (lease,) = queue.claim("new-worker", limit=5)
    assert lease.kind == "year-scan" and len(lease.spec["dates"]) == 7


def test_a_cancelled_study_keeps_no_unit_result(make_queue: Any, engine: Engine) -> None:
    queue = make_queue(shard_runs=80)  # 7 days of 12 to 24 flights: four or five days a unit, two units
    submitted = submit_study(queue, YEAR_SCAN)
    first, second = queue.claim("w", limit=2)
    assert queue.complete(first, compute(first), compute_s=0.1) is Completion.UNIT_DONE
    view = queue.cancel(submitted.id)
    assert view.status is Status.CANCELLED and view.units_done == 1 and view.runs_done == first.runs
    # The worker holding the other unit finds its lease gone: nothing is written.
    assert not queue.heartbeat(second, 0)
    assert queue.complete(second, compute(second), compute_s=0.1) is Completion.LOST
    with engine.connect() as conn:
        rows = conn.execute(select(units.c.number, units.c.status, units.c.result).order_by(units.c.number)).all()
    assert [(n, s, r is None) for n, s, r in rows] == [(0, "succeeded", False), (1, "cancelled", True)]
    assert queue.result(submitted.id) is None


def test_a_failing_unit_is_retried_then_fails_the_study_with_its_error(
    make_queue: Any, engine: Engine, database_url: str, clock: Any
) -> None:
    queue = make_queue(max_attempts=2, backoff_base_s=1.0, shard_runs=80)
    submitted = submit_study(queue, YEAR_SCAN)
    # A unit naming a day that does not exist: its computation raises on every attempt.
    with engine.begin() as conn:
        conn.execute(update(units).where(units.c.number == 1).values(spec={"dates": ["2026-02-30"]}))
    settings = make_settings(database_url, max_attempts=2, backoff_base_s=1.0, shard_runs=80)
    worker = Worker(settings)
    worker.queue = queue
    for _ in range(2):
        for lease in queue.claim("w", limit=2):
            worker.process(lease)
        clock.advance(5.0)
    view = queue.get(submitted.id)
    assert view is not None and view.status is Status.FAILED
    assert view.error is not None
    assert "unit 1 failed after 2 attempts" in view.error and "day is out of range" in view.error
    with engine.connect() as conn:
        attempts = conn.execute(select(units.c.attempts).where(units.c.number == 1)).scalar_one()
        succeeded = conn.execute(select(func.count()).where(units.c.status == "succeeded")).scalar_one()
    assert attempts == 2 and succeeded == 1


@pytest.mark.slow
def test_group_across_two_worker_processes_equals_run_group(database_url: str, engine: Engine, tmp_path: Path) -> None:
    # 20 runs per cloud type in shards of 7: 3 units per case, claimed by whichever process is free.
    settings = make_settings(database_url, shard_runs=7, heartbeat_s=0.2, poll_interval_s=0.05)
    queue = JobQueue(engine, settings)
    submitted = submit_study(queue, CLOUD_GROUP)
    assert submitted.units_total == 12
    workers = [start_sortie(["worker"], settings, tmp_path / f"worker-{n}.log") for n in (1, 2)]
    try:
        wait_for(lambda: queue.get(submitted.id).status is Status.SUCCEEDED, 120, "the study to finish")
    finally:
        for process in workers:
            stop_group(process)
    with engine.connect() as conn:
        states = conn.execute(select(units.c.status, units.c.attempts)).all()
    assert states == [("succeeded", 1)] * submitted.units_total
    expected = run_group("cloud-type", GroupOptions(runs=20))
    assert without_kind(queue.result(submitted.id)) == expected


@pytest.mark.parametrize(
    ("method", "path", "mode"),
    [
        ("POST", "/api/v1/studies", "positive"),
        ("POST", "/api/v1/studies", "negative"),
        ("GET", "/api/v1/studies/{study_id}", "positive"),
        ("GET", "/api/v1/studies/{study_id}/figures", "positive"),
    ],
)
@pytest.mark.slow
def test_study_operations_conform_to_the_openapi_document(tmp_path: Path, method: str, path: str, mode: str) -> None:
    import schemathesis
    from hypothesis import HealthCheck, given
    from hypothesis import settings as hypothesis_settings
    from schemathesis.specs.openapi.checks import positive_data_acceptance

    from app.main import create_app

    # The first check of a launch window in a process loads the sun's and the flight's compiled code
    # (seconds on a loaded machine): paid here, so the sweep's 10 s read time-out times the route.
    registry()["launch-window"].check(StudyRequest(kind="launch-window"))
    app_settings = make_settings(f"sqlite:///{tmp_path / 'sortie.db'}", api_keys=["study-key"])
    operation = schemathesis.openapi.from_asgi("/openapi.json", create_app(app_settings))[path][method]

    @given(case=operation.as_strategy(generation_mode=schemathesis.GenerationMode(mode)))
    @hypothesis_settings(max_examples=25, suppress_health_check=list(HealthCheck))
    def conforms(case: schemathesis.Case) -> None:
        case.call_and_validate(
            headers={"Authorization": "Bearer study-key"}, excluded_checks=[positive_data_acceptance]
        )

    conforms()


def test_0003_keeps_missions_and_reverts_without_studies(engine: Engine, settings: Settings) -> None:
    from sqlalchemy import table

    from app.db import downgrade, upgrade
    from tests.service.conftest import drain

    queue = JobQueue(engine, settings)
    mission = queue.submit("mission", small_request(runs=6)).job.id
    drain(settings)
    before = queue.result(mission)
    mission_shards = submitted_shards = queue.get(mission).units_total
    submitted_shards += submit_study(queue, YEAR_SCAN).units_total
    downgrade(engine, "0002")
    with engine.connect() as conn:
        # Only the mission and its shards remain; the study and its units are gone.
        assert conn.execute(select(func.count()).select_from(table("shards"))).scalar_one() == mission_shards
    assert submitted_shards == mission_shards + 7
    upgrade(engine)
    view = queue.get(mission)
    assert view is not None and view.kind == "mission" and view.status is Status.SUCCEEDED
    assert queue.result(mission) == before
    assert queue.list_jobs(("year-scan",))[0] == []


def test_launch_window_over_shards_equals_one_process(make_queue: Any, database_url: str) -> None:
    from simcore.jobs import UnitLimits, run_job

    body = {
        "kind": "launch-window",
        "request": small_request(runs=10).model_dump(mode="json"),
        "options": {"from": "11:00", "to": "12:00", "step_min": 30},
    }
    queue = make_queue(shard_runs=4)
    submitted = submit_study(queue, body)
    # One unit per (start, run range): 3 starts × 3 shards of at most 4 runs.
    assert submitted.units_total == 9
    assert drain_studies(make_settings(database_url, shard_runs=4)) == 9
    done = queue.get(submitted.id)
    assert done is not None and done.status is Status.SUCCEEDED
    expected = run_job("launch-window", study(body), UnitLimits(shard_runs=1000))
    assert queue.result(submitted.id) == expected
    assert done.summary["best"] == expected["best"]


def test_min_design_through_the_api_equals_one_process(client: TestClient, settings: Settings) -> None:
    from simcore.jobs import UnitLimits, run_job

    request = small_request(runs=6, clouds={"enabled": True}, required_probability=0.5)
    body = {
        "kind": "min-design",
        "request": request.model_dump(mode="json"),
        "options": {"design_grid": [0.2, 0.4], "bisection_steps": 2},
    }
    refused = client.post("/api/v1/studies", json={**body, "request": small_request(runs=6).model_dump(mode="json")})
    assert refused.status_code == 422
    assert ["body", "request", "required_probability"] in [e["loc"] for e in refused.json()["detail"]]
    accepted = client.post("/api/v1/studies", json=body).json()
    assert drain_studies(settings) == 3  # two grid values and the bisection
    result = client.get(accepted["links"]["result"]).json()
    assert result == run_job("min-design", study(body), UnitLimits(shard_runs=1000))
    assert "solar_coverage" in result and len(result["curve"]) == 2
    state = client.get(accepted["links"]["self"]).json()
    assert state["answer"] == result["answer"]


def test_tied_starts_are_in_the_study_status_and_the_least_pack_in_wh(client: TestClient, settings: Settings) -> None:
    # Clear sky, 20 min: every start of the window flies it.
    request = small_request(runs=4, required_duration_min=20.0)
    body = {
        "kind": "launch-window",
        "request": request.model_dump(mode="json"),
        "options": {"from": "11:00", "to": "12:00", "step_min": 30},
    }
    accepted = client.post("/api/v1/studies", json=body).json()
    drain_studies(settings)
    state = client.get(accepted["links"]["self"]).json()
    result = client.get(accepted["links"]["result"]).json()
    assert state["tie"] == result["tie"] and state["tie"]["count"] == state["tie"]["of"] == 3
    assert state["tie"]["chosen_by"] in ("median_flight_time", "earliest_start")
    # The least pack for 30 min at 50 %, searched around the 3.195 Ah of the default case.
    pack = small_request(runs=6, required_duration_min=30.0, required_probability=0.5)
    body = {
        "kind": "min-design",
        "request": pack.model_dump(mode="json"),
        "options": {"parameter": "battery_capacity_ah", "bisection_steps": 2},
    }
    accepted = client.post("/api/v1/studies", json=body).json()
    drain_studies(settings)
    result = client.get(accepted["links"]["result"]).json()
    assert result["curve"][0]["battery_capacity_ah"] == pytest.approx(3.195 / 4, rel=1e-3)
    sizing = result["sizing"]
    assert sizing["current_ah"] == 3.195 and sizing["least_ah"] == pytest.approx(
        result["battery_capacity_ah"], abs=1e-4
    )
    assert f"({sizing['least_wh']:.0f} Wh)" in client.get(accepted["links"]["self"]).json()["answer"]
