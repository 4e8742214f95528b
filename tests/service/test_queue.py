"""The queue contract, run against SQLite and PostgreSQL alike (with jobs of the mission kind).

Claims, leases and their expiry, retries with backoff, cancellation, dedupe, the database's
own guards (CHECK constraints, the partial unique index) and concurrent claimers. The clock is
moved by hand, so nothing here sleeps.
"""

from __future__ import annotations

import datetime as dt
import threading
import uuid
from collections import Counter
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from sqlalchemy import Engine, event, func, insert, select, update
from sqlalchemy.exc import IntegrityError

from app.models import Status, job_owners, job_results, jobs, unit_payloads, units
from app.queue import Completion, JobQueue, utc_now
from app.settings import Settings
from simcore import montecarlo
from simcore.jobs import UnitOutput
from simcore.jobs.mission import samples_of, shard_bounds
from tests.service.conftest import FakeClock, compute, small_request, without_timings


def shard_rows(engine: Engine, mission_id: str) -> list:
    with engine.connect() as conn:
        return conn.execute(select(units).where(units.c.job_id == mission_id).order_by(units.c.number)).all()


def test_shard_bounds_cover_every_run_once() -> None:
    assert shard_bounds(10, 4) == [(0, 4), (4, 8), (8, 10)]
    assert shard_bounds(8, 4) == [(0, 4), (4, 8)]
    assert shard_bounds(1, 2000) == [(0, 1)]


def test_submit_splits_into_shards_and_queues(queue: JobQueue, engine: Engine) -> None:
    submission = queue.submit("mission", small_request(runs=10))
    assert submission.created
    view = submission.job
    assert (view.status, view.runs_total, view.runs_done, view.units_total) == (Status.QUEUED, 10, 0, 3)
    rows = shard_rows(engine, view.id)
    assert [(r.spec["first_run"], r.spec["stop_run"], r.runs, r.status, r.attempts) for r in rows] == [
        (0, 4, 4, "queued", 0),
        (4, 8, 4, "queued", 0),
        (8, 10, 2, "queued", 0),
    ]


def test_claim_leases_oldest_first_and_marks_mission_running(queue: JobQueue, clock: FakeClock) -> None:
    first = queue.submit("mission", small_request(runs=8, seed=1)).job
    clock.advance(1)
    second = queue.submit("mission", small_request(runs=8, seed=2)).job

    leases = queue.claim("w1", limit=3)
    assert [(lease.job_id, lease.number) for lease in leases] == [(first.id, 0), (first.id, 1), (second.id, 0)]
    assert all(lease.attempt == 1 for lease in leases)
    assert leases[0].request == small_request(runs=8, seed=1)
    assert queue.get(first.id).status is Status.RUNNING
    assert queue.get(first.id).started_at == clock.now
    assert queue.claim("w2", limit=5)[0].number == 1  # the one shard left
    assert queue.claim("w2") == []


def test_claim_of_empty_queue_returns_nothing(queue: JobQueue) -> None:
    assert queue.claim("w1", limit=4) == []


def test_heartbeat_records_progress_and_keeps_the_lease(
    queue: JobQueue, clock: FakeClock, settings: Settings, engine: Engine
) -> None:
    mission = queue.submit("mission", small_request(runs=4)).job
    (lease,) = queue.claim("w1")
    clock.advance(settings.lease_s * 0.75)
    assert queue.heartbeat(lease, runs_done=3)
    assert queue.get(mission.id).runs_done == 3
    clock.advance(settings.lease_s * 0.75)  # 1.5 leases since the claim, 0.75 since the heartbeat
    assert queue.reap_expired() == 0
    assert shard_rows(engine, mission.id)[0].status == "running"


def test_stale_lease_is_requeued_as_a_failed_attempt(
    queue: JobQueue, clock: FakeClock, settings: Settings, engine: Engine
) -> None:
    mission = queue.submit("mission", small_request(runs=4)).job
    (lease,) = queue.claim("w1")
    queue.heartbeat(lease, runs_done=2)
    clock.advance(settings.lease_s + 0.001)
    assert queue.reap_expired() == 1
    (row,) = shard_rows(engine, mission.id)
    assert (row.status, row.attempts, row.runs_done, row.lease_token) == ("queued", 1, 0, None)
    assert "lease expired" in row.last_error
    assert not queue.heartbeat(lease, runs_done=3)  # the old holder learns it lost the shard

    (again,) = queue.claim("w2")
    assert (again.unit_id, again.attempt) == (lease.unit_id, 2)
    assert queue.complete(lease, compute(lease), compute_s=0.1) is Completion.LOST
    assert queue.complete(again, compute(again), compute_s=0.1) is Completion.JOB_DONE


def test_failed_attempts_back_off_exponentially_then_fail_the_mission(
    make_queue: Callable[..., JobQueue], engine: Engine, clock: FakeClock
) -> None:
    queue = make_queue(max_attempts=3, backoff_base_s=10.0, backoff_max_s=25.0)
    mission = queue.submit("mission", small_request(runs=8)).job

    (lease,) = queue.claim("w1")
    queue.fail(lease, "RuntimeError: first")
    # Attempt 1 failed: the shard waits base * 2**0 = 10 s; the other shard is unaffected.
    assert [lease.number for lease in queue.claim("w1", limit=5)] == [1]
    clock.advance(9.9)
    assert queue.claim("w1") == []
    clock.advance(0.2)
    (lease,) = queue.claim("w1")
    assert lease.attempt == 2
    queue.fail(lease, "RuntimeError: second")
    clock.advance(19.9)  # attempt 2 waits base * 2**1 = 20 s
    assert queue.claim("w1") == []
    clock.advance(0.2)
    (lease,) = queue.claim("w1")
    assert lease.attempt == 3
    assert queue.backoff_s(3) == 25.0  # capped by backoff_max_s
    queue.fail(lease, "RuntimeError: third")

    view = queue.get(mission.id)
    assert view.status is Status.FAILED
    assert view.error == "unit 0 failed after 3 attempts: RuntimeError: third"
    assert view.finished_at == clock.now
    assert [r.status for r in shard_rows(engine, mission.id)] == ["failed", "cancelled"]
    clock.advance(1000)
    assert queue.claim("w1") == []


def test_lease_expiry_on_the_last_attempt_fails_the_mission(
    make_queue: Callable[..., JobQueue], clock: FakeClock
) -> None:
    queue = make_queue(max_attempts=1)
    mission = queue.submit("mission", small_request(runs=4)).job
    queue.claim("w1")
    clock.advance(queue.settings.lease_s + 1)
    assert queue.reap_expired() == 1
    view = queue.get(mission.id)
    assert view.status is Status.FAILED
    assert "lease expired" in view.error


def test_release_gives_the_shard_back_without_counting_an_attempt(queue: JobQueue, engine: Engine) -> None:
    mission = queue.submit("mission", small_request(runs=4)).job
    (lease,) = queue.claim("w1")
    assert queue.release(lease)
    (row,) = shard_rows(engine, mission.id)
    assert (row.status, row.attempts) == ("queued", 0)
    assert queue.claim("w2")[0].attempt == 1
    assert not queue.release(lease)  # a released lease is spent


def test_cancel_stops_queued_and_running_shards(queue: JobQueue, engine: Engine, clock: FakeClock) -> None:
    mission = queue.submit("mission", small_request(runs=8)).job
    (running,) = queue.claim("w1")
    clock.advance(1)
    view = queue.cancel(mission.id)
    assert (view.status, view.finished_at) == (Status.CANCELLED, clock.now)
    assert [r.status for r in shard_rows(engine, mission.id)] == ["cancelled", "cancelled"]
    assert queue.claim("w2") == []
    # The worker of the running shard finds out at its next heartbeat, and can write nothing.
    assert not queue.heartbeat(running, runs_done=1)
    assert queue.complete(running, compute(running), compute_s=0.1) is Completion.LOST
    with engine.connect() as conn:
        assert conn.execute(select(func.count()).select_from(unit_payloads)).scalar_one() == 0
    assert queue.cancel(mission.id).status is Status.CANCELLED  # idempotent


def test_cancel_leaves_finished_missions_alone(queue: JobQueue) -> None:
    mission = queue.submit("mission", small_request(runs=3)).job
    (lease,) = queue.claim("w1")
    queue.complete(lease, compute(lease), compute_s=0.1)
    assert queue.cancel(mission.id).status is Status.SUCCEEDED


def test_identical_requests_share_one_mission(queue: JobQueue) -> None:
    first = queue.submit("mission", small_request(runs=3, label="first"))
    again = queue.submit("mission", small_request(runs=3, label="same request, other label"))
    assert not again.created
    assert again.job.id == first.job.id
    assert queue.submit("mission", small_request(runs=3, seed=2)).job.id != first.job.id

    (lease,) = queue.claim("w1", limit=1)
    assert queue.submit("mission", small_request(runs=3)).job.id == first.job.id  # live (running)
    queue.complete(lease, compute(lease), compute_s=0.1)
    finished = queue.submit("mission", small_request(runs=3))
    assert (finished.job.id, finished.job.status, finished.created) == (
        first.job.id,
        Status.SUCCEEDED,
        False,
    )


def test_a_cancelled_request_can_be_submitted_again(queue: JobQueue) -> None:
    first = queue.submit("mission", small_request(runs=3)).job
    queue.cancel(first.id)
    second = queue.submit("mission", small_request(runs=3))
    assert second.created
    assert second.job.id != first.id


def test_partial_unique_index_admits_one_live_mission_per_hash(engine: Engine, queue: JobQueue) -> None:
    live = queue.submit("mission", small_request(runs=3)).job
    row = {
        "kind": "mission",
        "request_hash": live.request_hash,
        "model_version": "x",
        "request": {},
        "status": "queued",
        "runs_total": 3,
        "created_at": dt.datetime.now(dt.UTC),
    }
    with pytest.raises(IntegrityError), engine.begin() as conn:
        conn.execute(insert(jobs).values(id=uuid.uuid4().hex, **row))
    queue.cancel(live.id)
    with engine.begin() as conn:  # a finished mission no longer blocks the hash
        conn.execute(insert(jobs).values(id=uuid.uuid4().hex, **row))


_T = dt.datetime(2026, 1, 1, tzinfo=dt.UTC)


@pytest.mark.parametrize(
    ("table", "change"),
    [
        ("units", {"status": "running"}),  # running without a lease
        ("units", {"status": "bogus"}),
        ("units", {"status": "succeeded", "finished_at": _T, "result": {}}),  # runs missing
        ("units", {"status": "succeeded", "finished_at": _T, "runs_done": 4}),  # no output
        ("units", {"runs_done": 99}),
        ("jobs", {"status": "failed", "finished_at": _T}),  # no error
        ("jobs", {"status": "succeeded"}),  # finished without finished_at
        ("jobs", {"status": "succeeded", "started_at": _T, "finished_at": _T}),  # no summary
        ("jobs", {"summary": {"success": {"probability": 0.5}}}),  # queued with a summary
    ],
)
def test_check_constraints_reject_inconsistent_states(
    engine: Engine, queue: JobQueue, table: str, change: dict
) -> None:
    mission = queue.submit("mission", small_request(runs=4)).job
    target = {"units": units, "jobs": jobs}[table]
    key = target.c.job_id if table == "units" else target.c.id
    with pytest.raises(IntegrityError), engine.begin() as conn:
        conn.execute(update(target).where(key == mission.id).values(**change))


def test_concurrent_identical_submissions_create_one_mission(queue: JobQueue) -> None:
    request = small_request(runs=5)
    ids: list[str] = []
    barrier = threading.Barrier(8)

    def submit() -> None:
        barrier.wait()
        ids.append(queue.submit("mission", request).job.id)

    threads = [threading.Thread(target=submit) for _ in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(ids) == 8
    assert len(set(ids)) == 1


def test_eight_concurrent_claimers_complete_every_shard_exactly_once(
    make_queue: Callable[..., JobQueue], engine: Engine
) -> None:
    queue = make_queue(shard_runs=1, clock=utc_now)
    requests = [small_request(runs=12, seed=seed) for seed in range(4)]
    # Real engine output, computed once per mission and sliced per unit (any split gives the same runs).
    whole = {}
    for request in requests:
        whole[queue.submit("mission", request).job.id] = montecarlo.simulate_runs(request, 0, 12)
    claimed: list[int] = []
    outcomes: Counter[Completion] = Counter()
    lock = threading.Lock()
    barrier = threading.Barrier(8)

    def work(worker: str) -> None:
        barrier.wait()
        while leases := queue.claim(worker, limit=2):
            for lease in leases:
                full = whole[lease.job_id]
                first, stop = lease.spec["first_run"], lease.spec["stop_run"]
                part = montecarlo.RunSamples(
                    start=first, flight_time_min=full.flight_time_min[first:stop], censored=full.censored[first:stop]
                )
                outcome = queue.complete(lease, UnitOutput(lease.spec, {"runs": 1}, part.to_bytes()), compute_s=0.0)
                with lock:
                    claimed.append(lease.unit_id)
                    outcomes[outcome] += 1

    threads = [threading.Thread(target=work, args=(f"w{i}",)) for i in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()

    assert len(claimed) == 48
    assert len(set(claimed)) == 48  # no shard handed out twice
    assert outcomes == {Completion.UNIT_DONE: 44, Completion.JOB_DONE: 4}
    with engine.connect() as conn:
        assert conn.execute(select(func.count()).select_from(unit_payloads)).scalar_one() == 48
        assert set(conn.execute(select(units.c.attempts)).scalars()) == {1}
    for mission_id, full in whole.items():
        assert queue.get(mission_id).status is Status.SUCCEEDED
        merged = montecarlo.concatenate(samples_of(queue.outputs(mission_id)))
        np.testing.assert_array_equal(merged.flight_time_min, full.flight_time_min)


def test_merged_result_is_identical_to_one_simulate_call(queue: JobQueue) -> None:
    request = small_request(runs=10, clouds={"enabled": True})
    mission = queue.submit("mission", request).job
    leases = queue.claim("w1", limit=10)
    # Complete the shards out of order: the merge orders them by run.
    outcomes = [queue.complete(lease, compute(lease), compute_s=0.5) for lease in reversed(leases)]
    assert outcomes == [Completion.UNIT_DONE, Completion.UNIT_DONE, Completion.JOB_DONE]
    stored = queue.result(mission.id)
    expected = montecarlo.simulate(request).model_dump(mode="json")
    assert without_timings(stored) == without_timings(expected)
    assert stored["timings_s"]["simulate"] == pytest.approx(1.5)
    view = queue.get(mission.id)
    assert (view.status, view.runs_done) == (Status.SUCCEEDED, 10)
    # The job row carries the result's success block, and the request as submitted.
    assert view.summary == {"success": stored["success"]}
    assert view.request == request.model_dump(mode="json") == stored["request"]


def test_complete_rejects_the_output_of_another_unit(queue: JobQueue) -> None:
    queue.submit("mission", small_request(runs=8))
    first, second = queue.claim("w1", limit=2)
    with pytest.raises(ValueError, match="not the lease"):
        queue.complete(first, compute(second), compute_s=0.1)


def test_status_and_list_are_one_statement_each(engine: Engine, queue: JobQueue) -> None:
    # Clients poll these: one SELECT for a job however many units it has, and one for a
    # page however many jobs it holds (no statement per job or per unit).
    ids = [queue.submit("mission", small_request(runs=40, seed=seed)).job.id for seed in range(3)]  # 10 shards each
    statements: list[str] = []

    def record(_conn: Any, _cursor: Any, statement: str, *_: Any) -> None:
        if statement.lstrip().upper().startswith("SELECT"):
            statements.append(statement)

    event.listen(engine, "before_cursor_execute", record)
    try:
        view = queue.get(ids[0])
        assert len(statements) == 1
        page, _ = queue.list_jobs(("mission",), limit=50)
        assert len(statements) == 2
    finally:
        event.remove(engine, "before_cursor_execute", record)
    assert (view.runs_done, view.units_total, view.runs_total) == (0, 10, 40)
    assert sorted(v.id for v in page) == sorted(ids)
    assert {v.units_total for v in page} == {10}


def test_a_small_client_is_claimed_next_behind_a_big_client(queue: JobQueue) -> None:
    # A big client queues 5 missions of 10 shards each first; a small client then queues one shard.
    big = {queue.submit("mission", small_request(runs=40, seed=seed), owner="big").job.id for seed in range(5)}
    small = queue.submit("mission", small_request(runs=3, seed=99), owner="small").job.id
    (first,) = queue.claim("w1")
    (second,) = queue.claim("w2")
    assert (first.job_id in big, second.job_id) == (True, small)
    # With one unit running each, the clients take turns; the small one has no more, so the big goes on.
    (third,) = queue.claim("w3")
    assert third.job_id in big
    # A claim of several units orders them by the running counts at its start (workers claim one).
    queue.submit("mission", small_request(runs=8, seed=98), owner="small")
    batch = queue.claim("w4", limit=3)
    assert sorted("big" if lease.job_id in big else "small" for lease in batch) == ["big", "small", "small"]


def test_fair_order_counts_running_units_per_owner_on_both_backends(queue: JobQueue, clock: FakeClock) -> None:
    for seed in range(3):
        queue.submit("mission", small_request(runs=16, seed=seed), owner="a")
    clock.advance(1)
    queue.submit("mission", small_request(runs=16, seed=10), owner="b")
    clock.advance(1)
    queue.submit("mission", small_request(runs=16, seed=20), owner="c")
    order = []
    with queue.engine.connect() as conn:
        owner_of = dict(conn.execute(select(units.c.job_id, units.c.owner)).all())
    for n in range(9):
        (lease,) = queue.claim(f"w{n}")
        order.append(owner_of[lease.job_id])
    # Round robin: each claim goes to a client with the fewest units running.
    assert order == ["a", "b", "c"] * 3


def test_a_shared_job_counts_for_its_first_owner(queue: JobQueue) -> None:
    shared = queue.submit("mission", small_request(runs=8, seed=1), owner="first").job.id
    assert queue.submit("mission", small_request(runs=8, seed=1), owner="second").job.id == shared
    with queue.engine.connect() as conn:
        assert set(conn.execute(select(units.c.owner).where(units.c.job_id == shared)).scalars()) == {"first"}
    queue.claim("w1")
    other = queue.submit("mission", small_request(runs=3, seed=2), owner="second").job.id
    (lease,) = queue.claim("w2")
    assert lease.job_id == other  # "second" has nothing running: its own job goes first


def test_purge_deletes_old_finished_jobs_with_everything_they_hold(queue: JobQueue, clock: FakeClock) -> None:
    old = queue.submit("mission", small_request(runs=6, seed=1), owner="a").job.id
    queue.submit("mission", small_request(runs=6, seed=1), owner="b")  # a second owner: deleted all the same
    for lease in queue.claim("w", limit=10):
        queue.complete(lease, compute(lease), 0.1)
    live = queue.submit("mission", small_request(runs=6, seed=2)).job.id
    cancelled = queue.submit("mission", small_request(runs=6, seed=3)).job.id
    queue.cancel(cancelled)
    clock.advance(40 * 86400)
    recent = queue.cancel(queue.submit("mission", small_request(runs=6, seed=4)).job.id).id

    removed = queue.purge(clock() - dt.timedelta(days=30))
    assert sorted(job.id for job in removed) == sorted([old, cancelled])
    assert {job.id for job in removed if job.status is Status.SUCCEEDED} == {old}
    assert queue.get(old) is None and queue.get(cancelled) is None
    assert queue.get(live).status is Status.QUEUED  # never a live job, however old
    assert queue.get(recent).status is Status.CANCELLED
    with queue.engine.connect() as conn:
        assert set(conn.execute(select(units.c.job_id)).scalars()) == {live, recent}
        assert conn.execute(select(func.count()).select_from(unit_payloads)).scalar_one() == 0
        assert conn.execute(select(func.count()).select_from(job_results)).scalar_one() == 0
        assert set(conn.execute(select(job_owners.c.job_id)).scalars()) == {live, recent}
    assert queue.purge(clock() - dt.timedelta(days=30)) == []


def test_workers_apply_the_retention_between_claims(database_url: str, engine: Engine, clock: FakeClock) -> None:
    from tests.service.conftest import make_settings
    from worker.loop import Worker

    settings = make_settings(database_url, retention_days=30)
    queue = JobQueue(engine, settings, clock=clock)  # the fake clock stands months before now
    old = queue.cancel(queue.submit("mission", small_request(runs=6)).job.id).id
    live = queue.submit("mission", small_request(runs=6, seed=2)).job.id
    worker = Worker(settings)
    try:
        worker._claim()
        assert queue.get(old) is None and queue.get(live) is not None
        again = queue.cancel(queue.submit("mission", small_request(runs=6, seed=3)).job.id).id
        worker._claim()  # within the hour: no second pass
        assert queue.get(again) is not None
    finally:
        worker.queue.engine.dispose()


def test_concurrent_submissions_of_one_client_keep_to_its_limit(make_queue: Callable[..., JobQueue]) -> None:
    from app.queue import QueueFull

    queue = make_queue(max_queued_runs_per_client=30)
    outcomes: list[str] = []
    start = threading.Barrier(8)

    def submit(seed: int) -> None:
        start.wait()
        try:
            queue.submit("mission", small_request(runs=10, seed=seed), owner="eager")
            outcomes.append("queued")
        except QueueFull as err:
            outcomes.append(err.setting)

    threads = [threading.Thread(target=submit, args=(seed,)) for seed in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert Counter(outcomes) == {"queued": 3, "SORTIE_MAX_QUEUED_RUNS_PER_CLIENT": 5}
