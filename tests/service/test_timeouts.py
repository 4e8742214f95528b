"""A database that does not answer in time: the API answers 503 with Retry-After, fast, and /healthz at once.

PostgreSQL sessions carry a lock and a statement timeout; a real lock held by a second
connection (``LOCK TABLE jobs IN ACCESS EXCLUSIVE MODE``) makes status reads wait, and they must
give up within the lock timeout instead of filling the thread pool. Stored records are looked up
the same way, off the event loop (``LOCK TABLE records``), and a look-up that fails is a 503,
never "no such record".
"""

from __future__ import annotations

import sqlite3
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx
import psycopg
import pytest
from fastapi.testclient import TestClient
from sqlalchemy.exc import OperationalError, ProgrammingError

from app.db import create_db_engine, is_unavailable, upgrade
from app.main import create_app
from app.queue import JobQueue
from tests.service.conftest import free_port, make_settings, small_request, start_sortie, stop_group, wait_until_serving
from tests.service.test_aircraft_records import RECORD as HAWK


@pytest.mark.slow  # several seconds (processes, a server, a study): make test, not test-fast
@pytest.mark.postgres
def test_a_held_lock_answers_503_within_the_timeout_and_healthz_at_once(postgres_url: str, tmp_path: Path) -> None:
    settings = make_settings(postgres_url, workers=0, db_lock_timeout_s=0.5, db_statement_timeout_s=2.0)
    engine = create_db_engine(settings)
    upgrade(engine)
    mission_id = JobQueue(engine, settings).submit("mission", small_request()).job.id
    engine.dispose()
    port = free_port()
    base_url = f"http://127.0.0.1:{port}"
    server = start_sortie(["serve", "--port", str(port), "--workers", "0"], settings, tmp_path / "serve.log")
    status_path = f"/api/v1/missions/{mission_id}"

    def timed_get(path: str) -> tuple[int, str | None, float]:
        t0 = time.monotonic()
        response = httpx.get(f"{base_url}{path}", timeout=30.0)
        return response.status_code, response.headers.get("retry-after"), time.monotonic() - t0

    try:
        wait_until_serving(base_url, server)
        assert timed_get(status_path)[0] == 200
        with psycopg.connect(postgres_url) as locker:
            locker.execute("LOCK TABLE jobs IN ACCESS EXCLUSIVE MODE")
            alone = timed_get(status_path)
            with ThreadPoolExecutor(60) as pool:
                reads = [pool.submit(timed_get, status_path) for _ in range(60)]
                time.sleep(0.3)  # the reads hold every pooled connection and thread now
                with httpx.Client(base_url=base_url, timeout=30.0) as http:
                    health = []
                    for _ in range(5):
                        t0 = time.monotonic()
                        health.append((http.get("/healthz").status_code, time.monotonic() - t0))
                answers = [read.result() for read in reads]
            locker.rollback()
        assert timed_get(status_path)[0] == 200  # the lock is gone: reads answer again
    finally:
        stop_group(server)

    assert alone[:2] == (503, "2") and alone[2] < 2.0  # the lock timeout (0.5 s) and the round trip
    assert {(code, retry) for code, retry, _ in answers} == {(503, "2")}
    # Every read was answered while the lock was still held (without timeouts none would be); 60
    # reads pass through 15 pooled connections, 0.5 s each, on a machine that may be busy.
    assert max(elapsed for _, _, elapsed in answers) < 10.0
    # /healthz touches neither the database nor the thread pool: it answers at once (the 60 reader
    # threads of this test share the machine with it).
    assert {code for code, _ in health} == {200}
    assert max(elapsed for _, elapsed in health) < 1.0


def test_only_a_database_that_does_not_answer_is_unavailable() -> None:
    locked = OperationalError("SELECT 1", {}, sqlite3.OperationalError("database is locked"))
    missing = OperationalError("SELECT 1", {}, sqlite3.OperationalError("no such table: jobs"))
    lock_timeout = OperationalError("SELECT 1", {}, psycopg.errors.LockNotAvailable("canceling statement"))
    cancelled = OperationalError("SELECT 1", {}, psycopg.errors.QueryCanceled("statement timeout"))
    refused = OperationalError("SELECT 1", {}, psycopg.OperationalError("connection refused"))
    undefined = ProgrammingError("SELECT 1", {}, psycopg.errors.UndefinedTable("relation does not exist"))
    assert [is_unavailable(e) for e in (locked, lock_timeout, cancelled, refused)] == [True] * 4
    assert [is_unavailable(e) for e in (missing, undefined)] == [False, False]


def test_a_locked_sqlite_database_answers_503_with_retry_after(tmp_path: Path) -> None:
    settings = make_settings(f"sqlite:///{tmp_path / 'sortie.db'}", sqlite_busy_timeout_s=0.2)
    with TestClient(create_app(settings), raise_server_exceptions=False) as client:
        holder = sqlite3.connect(tmp_path / "sortie.db", isolation_level=None)
        holder.execute("BEGIN EXCLUSIVE")  # even WAL readers wait for an exclusive lock
        try:
            response = client.post("/api/v1/missions", json={"monte_carlo": {"runs": 3}})
        finally:
            holder.execute("ROLLBACK")
            holder.close()
        assert (response.status_code, response.headers["retry-after"]) == (503, "2")
        assert client.post("/api/v1/missions", json={"monte_carlo": {"runs": 3}}).status_code == 202


NAMING_HAWK = {"design": {"aircraft": "hawk-2"}, "clouds": {"enabled": False}, "monte_carlo": {"runs": 2}}


@pytest.mark.slow  # several seconds (processes, a server, a study): make test, not test-fast
@pytest.mark.postgres
def test_a_locked_records_table_answers_503_and_healthz_at_once(postgres_url: str, tmp_path: Path) -> None:
    from app.models import ANONYMOUS
    from app.stores import AIRCRAFT, RecordStore
    from simcore.aircraft.performance import PerformanceRecord

    settings = make_settings(postgres_url, workers=0, db_lock_timeout_s=2.0, db_statement_timeout_s=5.0)
    engine = create_db_engine(settings)
    upgrade(engine)
    RecordStore(engine, settings).add(AIRCRAFT, PerformanceRecord.model_validate(HAWK), ANONYMOUS)
    engine.dispose()
    port = free_port()
    base_url = f"http://127.0.0.1:{port}"
    server = start_sortie(["serve", "--port", str(port), "--workers", "0"], settings, tmp_path / "serve.log")

    def timed(method: str, path: str, **kwargs: object) -> tuple[int, str | None, float]:
        t0 = time.monotonic()
        response = httpx.request(method, f"{base_url}{path}", timeout=30.0, **kwargs)  # type: ignore[arg-type]
        return response.status_code, response.headers.get("retry-after"), time.monotonic() - t0

    try:
        wait_until_serving(base_url, server)
        assert timed("POST", "/api/v1/missions", json=NAMING_HAWK)[0] == 202
        with psycopg.connect(postgres_url) as locker:
            locker.execute("LOCK TABLE records IN ACCESS EXCLUSIVE MODE")
            with ThreadPoolExecutor(4) as pool:
                waiting = [
                    pool.submit(timed, "POST", "/api/v1/missions", json={**NAMING_HAWK, "monte_carlo": {"runs": 3}}),
                    pool.submit(timed, "GET", "/api/v1/aircraft/hawk-2"),
                    pool.submit(timed, "GET", "/api/v1/aircraft"),
                ]
                time.sleep(0.2)  # the look-ups wait for the lock now
                with httpx.Client(base_url=base_url, timeout=30.0) as http:
                    health = []
                    while not all(future.done() for future in waiting):
                        t0 = time.monotonic()
                        health.append((http.get("/healthz").status_code, time.monotonic() - t0))
                        time.sleep(0.05)
                answers = [future.result() for future in waiting]
            locker.rollback()
        assert timed("GET", "/api/v1/aircraft/hawk-2")[0] == 200  # the lock is gone
    finally:
        stop_group(server)

    # A request naming a stored aircraft is the documented 503 while the table does not answer,
    # never a 422 "unknown aircraft"; the look-ups give up within the lock timeout.
    assert [(code, retry) for code, retry, _ in answers] == [(503, "2")] * 3
    assert max(elapsed for _, _, elapsed in answers) < 6.0
    # The look-ups ran off the event loop: /healthz answered at once all the while (it waited for
    # every look-up in validation before, 2 s each).
    assert len(health) >= 5 and {code for code, _ in health} == {200}
    assert max(elapsed for _, elapsed in health) < 1.0
