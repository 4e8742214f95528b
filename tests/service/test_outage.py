"""Workers outlive database outages: a locked SQLite file, and PostgreSQL refusing and cutting connections.

The worker waits the outage out with a capped backoff, logs it, and stores what it computed once
the database answers again; the missions finish with the result one uninterrupted run gives.
"""

from __future__ import annotations

import logging
import os
import signal
import sqlite3
import threading
import time
import uuid
from collections.abc import Iterator
from pathlib import Path
from urllib.parse import urlsplit, urlunsplit

import psycopg
import pytest
from fastapi.testclient import TestClient
from sqlalchemy import Engine, insert, select
from sqlalchemy.exc import IntegrityError

from app.db import create_db_engine, upgrade
from app.main import create_app
from app.models import Status, units, workers
from app.queue import JobQueue, utc_now
from app.settings import Settings
from simcore import montecarlo
from tests.service.conftest import (
    POSTGRES_URL,
    make_settings,
    require_postgres,
    small_request,
    start_sortie,
    stop_group,
    wait_for,
    without_timings,
)
from tests.service.test_aircraft_records import RECORD as HAWK
from tests.service.test_climates import MADRID
from worker.loop import Worker

#: Clouds make each run cost enough for a shard to take a noticeable time.
REQUEST = small_request(runs=12_000, clouds={"enabled": True})


def test_outage_backoff_doubles_up_to_its_cap(tmp_path: Path) -> None:
    settings = make_settings(f"sqlite:///{tmp_path / 'x.db'}", poll_interval_s=0.5, db_retry_max_s=3.0)
    worker = Worker(settings)
    assert [worker.outage_delay_s(k) for k in range(1, 7)] == [0.5, 1.0, 2.0, 3.0, 3.0, 3.0]
    worker.queue.engine.dispose()


def test_errors_that_are_not_outages_are_raised_at_once(
    engine: Engine, settings: Settings, caplog: pytest.LogCaptureFixture
) -> None:
    worker = Worker(settings)
    calls = []

    def register_twice() -> None:
        calls.append(1)
        with engine.begin() as conn:
            row = {"id": "w", "hostname": "h", "pid": 1, "started_at": utc_now(), "heartbeat_at": utc_now()}
            conn.execute(insert(workers).values(**row))

    register_twice()
    with pytest.raises(IntegrityError):
        worker.retrying("register", register_twice)
    assert len(calls) == 2 and "database unavailable" not in caplog.text
    worker.queue.engine.dispose()


class _Lock:
    """Holds the SQLite write lock from another connection, as a long writer would."""

    def __init__(self, path: Path) -> None:
        self._connection = sqlite3.connect(path, isolation_level=None)

    def __enter__(self) -> _Lock:
        self._connection.execute("BEGIN IMMEDIATE")
        return self

    def __exit__(self, *_: object) -> None:
        self._connection.execute("ROLLBACK")
        self._connection.close()


@pytest.mark.slow
def test_worker_waits_out_a_locked_database_at_start_and_while_storing(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    path = tmp_path / "sortie.db"
    settings = make_settings(
        f"sqlite:///{path}",
        shard_runs=6_000,
        lease_s=30.0,
        sqlite_busy_timeout_s=0.05,
        poll_interval_s=0.05,
        db_retry_max_s=0.2,
    )
    engine = create_db_engine(settings)
    upgrade(engine)
    queue = JobQueue(engine, settings)
    mission = queue.submit("mission", REQUEST).job
    caplog.set_level(logging.INFO, logger="worker.loop")
    stop = threading.Event()
    worker = Worker(settings, stop)
    thread = threading.Thread(target=worker.run)
    try:
        with _Lock(path):
            thread.start()
            wait_for(
                lambda: "database unavailable (start, attempt 2)" in caplog.text, 30, "the worker to retry its start"
            )
        wait_for(lambda: queue.get(mission.id).status is Status.RUNNING, 30, "the worker to take a unit")
        # Locked while the unit is computed: its output waits until the database takes writes again.
        with _Lock(path):
            wait_for(lambda: "database unavailable (store a unit" in caplog.text, 60, "the worker to try to store")
            time.sleep(0.5)  # a few more attempts
            assert thread.is_alive()
        wait_for(lambda: queue.get(mission.id).status is Status.SUCCEEDED, 60, "the mission to succeed")
    finally:
        stop.set()
        thread.join(30)
    assert not thread.is_alive()
    assert "database reachable again: store a unit done after" in caplog.text
    assert "database is locked" in caplog.text
    with engine.connect() as conn:
        assert set(conn.execute(select(units.c.attempts)).scalars()) == {1}  # nothing computed twice
    expected = without_timings(montecarlo.simulate(REQUEST).model_dump(mode="json"))
    assert without_timings(queue.result(mission.id)) == expected
    engine.dispose()


@pytest.fixture
def outage_database() -> Iterator[tuple[str, str]]:
    """A database of its own on the PostgreSQL server (its connections can be refused and cut): (name, URL)."""
    require_postgres()
    name = f"t_outage_{uuid.uuid4().hex[:12]}"
    with psycopg.connect(POSTGRES_URL, autocommit=True) as conn:
        conn.execute(f'CREATE DATABASE "{name}"')
    parts = urlsplit(POSTGRES_URL)
    yield name, urlunsplit(parts._replace(path=f"/{name}"))
    with psycopg.connect(POSTGRES_URL, autocommit=True) as conn:
        conn.execute(f'ALTER DATABASE "{name}" ALLOW_CONNECTIONS true')
        conn.execute(f'DROP DATABASE "{name}" WITH (FORCE)')


def _refuse_and_cut_connections(name: str) -> int:
    """New connections are refused and every open one is terminated; returns how many were."""
    with psycopg.connect(POSTGRES_URL, autocommit=True) as conn:
        conn.execute(f'ALTER DATABASE "{name}" ALLOW_CONNECTIONS false')
        cut = conn.execute(
            "SELECT count(pg_terminate_backend(pid)) FROM pg_stat_activity"
            " WHERE datname = %s AND pid <> pg_backend_pid()",
            (name,),
        ).fetchone()
    return cut[0]


@pytest.mark.postgres
@pytest.mark.slow
def test_worker_survives_postgres_refusing_and_cutting_connections_mid_mission(
    outage_database: tuple[str, str], tmp_path: Path
) -> None:
    name, url = outage_database
    settings = make_settings(url, shard_runs=2_000, lease_s=30.0, poll_interval_s=0.1, db_retry_max_s=0.5)
    engine: Engine = create_db_engine(settings)
    upgrade(engine)
    queue = JobQueue(engine, settings)
    mission = queue.submit("mission", REQUEST).job
    log_path = tmp_path / "worker.log"
    worker = start_sortie(["worker"], settings, log_path)
    try:
        wait_for(lambda: 0 < queue.get(mission.id).runs_done, 60, "the worker to make progress", interval_s=0.02)
        engine.dispose()  # this test's own connections go too
        assert _refuse_and_cut_connections(name) >= 1  # the worker's connection among them
        wait_for(lambda: log_path.read_text().count("database unavailable") >= 2, 60, "the worker to retry")
        time.sleep(1.0)
        assert worker.poll() is None  # still running through the outage
        with psycopg.connect(POSTGRES_URL, autocommit=True) as conn:
            conn.execute(f'ALTER DATABASE "{name}" ALLOW_CONNECTIONS true')
        wait_for(lambda: queue.get(mission.id).status is Status.SUCCEEDED, 120, "the mission to succeed")
        os.kill(worker.pid, signal.SIGTERM)
        assert worker.wait(30) == 0
    finally:
        stop_group(worker)
    text = log_path.read_text()
    assert "database reachable again" in text
    assert "Traceback" not in text
    expected = without_timings(montecarlo.simulate(REQUEST).model_dump(mode="json"))
    assert without_timings(queue.result(mission.id)) == expected
    engine.dispose()


@pytest.mark.postgres
def test_a_request_naming_a_stored_record_is_503_while_the_database_is_down(outage_database: tuple[str, str]) -> None:
    name, url = outage_database
    naming = {"design": {"aircraft": "hawk-2"}, "clouds": {"enabled": False}, "monte_carlo": {"runs": 2}}
    with TestClient(create_app(make_settings(url)), raise_server_exceptions=False) as client:
        assert client.post("/api/v1/aircraft", json=HAWK).status_code == 201
        assert client.post("/api/v1/climates", json=MADRID).status_code == 201
        _refuse_and_cut_connections(name)
        answers = [
            client.post("/api/v1/missions", json=naming),
            client.get("/api/v1/aircraft/hawk-2"),
            client.get("/api/v1/aircraft"),
            client.get("/api/v1/climates/madrid-linke"),
        ]
    # The documented 503, never "unknown aircraft" (422), "no such record" (404) or a list without it.
    assert [(a.status_code, a.headers.get("retry-after")) for a in answers] == [(503, "2")] * 4
