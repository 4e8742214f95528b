"""Fixtures of the service tests: a fresh database per test on both backends, settings, app, clock.

SQLite: a new file in the test's temporary directory. PostgreSQL: a new schema on the server at
``SORTIE_TEST_POSTGRES_URL`` (default ``postgresql://postgres@127.0.0.1:5432/test``), selected
through the connection's ``search_path`` so that every process given the URL (API, workers)
sees the same schema; names are random, so pytest-xdist workers never share one. Without the
server the PostgreSQL tests skip, except under ``CI=true`` where they fail.
"""

from __future__ import annotations

import datetime as dt
import os
import signal
import socket
import subprocess
import sys
import time
import uuid
from collections.abc import Callable, Iterator
from functools import cache
from pathlib import Path
from typing import Any
from urllib.parse import quote

import httpx
import psycopg
import pytest
from fastapi.testclient import TestClient
from sqlalchemy import Engine

from app.db import create_db_engine, upgrade
from app.main import create_app
from app.queue import JobQueue, UnitLease
from app.settings import Settings
from simcore.jobs import UnitOutput, registry
from simcore.request import MissionRequest

POSTGRES_URL = os.environ.get("SORTIE_TEST_POSTGRES_URL", "postgresql://postgres@127.0.0.1:5432/test")

REPO = Path(__file__).resolve().parents[2]

#: The ``sortie`` CLI as the service's processes run it.
SORTIE = [sys.executable, "-m", "sortie.cli"]

#: Settings that keep the tests quick: small shards, short leases, fast polling, no retry waits.
FAST: dict[str, Any] = {
    "shard_runs": 4,
    "lease_s": 2.0,
    "heartbeat_s": 0.2,
    "poll_interval_s": 0.05,
    "backoff_base_s": 0.0,
    "shutdown_grace_s": 0.0,
    "worker_stale_s": 5.0,
}


@cache
def _postgres_problem() -> str | None:
    try:
        psycopg.connect(POSTGRES_URL, connect_timeout=3).close()
    except psycopg.Error as err:
        return f"PostgreSQL at {POSTGRES_URL} is unreachable: {err}"
    return None


def require_postgres() -> None:
    problem = _postgres_problem()
    if problem is None:
        return
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(problem)
    pytest.skip(problem)


@pytest.fixture
def postgres_url() -> Iterator[str]:
    """The URL of a fresh, empty PostgreSQL schema (dropped afterwards)."""
    require_postgres()
    schema = f"t_{uuid.uuid4().hex[:16]}"
    with psycopg.connect(POSTGRES_URL, autocommit=True) as conn:
        conn.execute(f'CREATE SCHEMA "{schema}"')
    separator = "&" if "?" in POSTGRES_URL else "?"
    yield f"{POSTGRES_URL}{separator}options={quote(f'-csearch_path={schema}')}&application_name={schema}"
    with psycopg.connect(POSTGRES_URL, autocommit=True) as conn:
        # Connections of processes a test killed may linger; end them so the schema can go.
        conn.execute("SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE application_name = %s", (schema,))
        conn.execute(f'DROP SCHEMA "{schema}" CASCADE')


@pytest.fixture(params=["sqlite", pytest.param("postgres", marks=pytest.mark.postgres)])
def database_url(request: pytest.FixtureRequest, tmp_path: Path) -> str:
    """A fresh, empty database on each backend."""
    if request.param == "sqlite":
        return f"sqlite:///{tmp_path / 'sortie.db'}"
    return request.getfixturevalue("postgres_url")


def make_settings(database_url: str, **overrides: Any) -> Settings:
    return Settings(_env_file=None, database_url=database_url, **{**FAST, **overrides})


@pytest.fixture
def settings(database_url: str) -> Settings:
    return make_settings(database_url)


@pytest.fixture
def engine(settings: Settings) -> Iterator[Engine]:
    """The migrated database of ``settings``."""
    engine = create_db_engine(settings)
    upgrade(engine)
    yield engine
    engine.dispose()


class FakeClock:
    """A clock the test moves by hand, so lease expiry and backoff need no sleeping."""

    def __init__(self) -> None:
        self.now = dt.datetime(2026, 7, 15, 12, 0, tzinfo=dt.UTC)

    def __call__(self) -> dt.datetime:
        return self.now

    def advance(self, seconds: float) -> None:
        self.now += dt.timedelta(seconds=seconds)


@pytest.fixture
def clock() -> FakeClock:
    return FakeClock()


@pytest.fixture
def queue(engine: Engine, settings: Settings, clock: FakeClock) -> JobQueue:
    return JobQueue(engine, settings, clock=clock)


@pytest.fixture
def make_queue(database_url: str, engine: Engine, clock: FakeClock) -> Callable[..., JobQueue]:
    """A queue on the test's database with some settings changed (``clock=`` to replace the fake clock)."""

    def make(clock: Callable[[], dt.datetime] = clock, **overrides: Any) -> JobQueue:
        return JobQueue(engine, make_settings(database_url, **overrides), clock=clock)

    return make


@pytest.fixture
def client(settings: Settings) -> Iterator[TestClient]:
    with TestClient(create_app(settings), raise_server_exceptions=False) as test_client:
        yield test_client


def small_request(runs: int = 10, seed: int = 1, **fields: Any) -> MissionRequest:
    """The default case with few runs (clear sky unless clouds are asked for, to keep runs cheap)."""
    fields.setdefault("clouds", {"enabled": False})
    return MissionRequest().with_overrides(monte_carlo={"runs": runs, "seed": seed}, **fields)


def compute(lease: UnitLease) -> UnitOutput:
    """A leased unit's output, computed by its job kind in this process (as a worker computes it)."""
    return registry()[lease.kind].compute(lease.request, lease.spec)


def without_timings(result: dict[str, Any]) -> dict[str, Any]:
    return {key: value for key, value in result.items() if key != "timings_s"}


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def service_env(settings: Settings) -> dict[str, str]:
    """Environment that hands ``settings`` to a ``sortie`` subprocess."""
    env = dict(os.environ)
    for name, value in settings.model_dump().items():
        if value is None:  # unset (the default): the variable stays unset
            env.pop(f"SORTIE_{name.upper()}", None)
            continue
        env[f"SORTIE_{name.upper()}"] = ",".join(value) if isinstance(value, list) else str(value)
    return env


def start_sortie(args: list[str], settings: Settings, log_path: Path) -> subprocess.Popen[bytes]:
    """A ``sortie`` process in its own process group (so a test can kill it with all its children)."""
    log = log_path.open("ab")
    return subprocess.Popen(
        [*SORTIE, *args],
        cwd=REPO,
        env=service_env(settings),
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )


def wait_for(condition: Callable[[], Any], timeout_s: float, what: str, interval_s: float = 0.05) -> Any:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(interval_s)
    raise AssertionError(f"timed out after {timeout_s:g} s waiting for {what}")


def wait_until_serving(base_url: str, process: subprocess.Popen[bytes], timeout_s: float = 60.0) -> None:
    def up() -> bool:
        if process.poll() is not None:
            raise AssertionError(f"the server exited with {process.returncode}")
        try:
            return httpx.get(f"{base_url}/healthz", timeout=1.0).status_code == 200
        except httpx.HTTPError:
            return False

    wait_for(up, timeout_s, f"{base_url} to answer", interval_s=0.2)


def group_alive(process: subprocess.Popen[bytes]) -> bool:
    """Whether any process of ``process``'s group (it and the workers it spawned) still exists."""
    process.poll()  # reap the leader if it has exited, so it no longer counts
    try:
        os.killpg(process.pid, 0)
    except ProcessLookupError:
        return False
    return True


def stop_group(process: subprocess.Popen[bytes], timeout_s: float = 30.0) -> None:
    """SIGTERM the process group, give it ``timeout_s`` to exit, then SIGKILL whatever is left."""
    if not group_alive(process):
        return
    os.killpg(process.pid, signal.SIGTERM)
    deadline = time.monotonic() + timeout_s
    while group_alive(process) and time.monotonic() < deadline:
        time.sleep(0.1)
    if group_alive(process):
        os.killpg(process.pid, signal.SIGKILL)
    process.wait()


def drain(settings: Settings) -> int:
    """Compute every claimable unit in this process with the real worker code; returns how many."""
    from worker.loop import Worker

    worker = Worker(settings)
    done = 0
    while leases := worker.queue.claim(worker.worker_id, limit=4):
        for lease in leases:
            worker.process(lease)
            done += 1
    worker.queue.engine.dispose()
    return done
