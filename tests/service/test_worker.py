"""The worker loop in this process: cooperative cancellation of the shard it is computing."""

from __future__ import annotations

import logging
import threading

import pytest
from sqlalchemy import Engine, func, select

from app.models import Status, unit_payloads, units
from app.queue import JobQueue
from tests.service.conftest import make_settings, small_request, wait_for
from worker.loop import Worker


def test_cancelling_a_mission_stops_its_running_shard_between_chunks(
    database_url: str, engine: Engine, caplog: pytest.LogCaptureFixture
) -> None:
    # One shard of 50,000 runs takes seconds; the cancellation is seen within a heartbeat.
    settings = make_settings(database_url, shard_runs=50_000, heartbeat_s=0.1)
    queue = JobQueue(engine, settings)
    mission = queue.submit("mission", small_request(runs=50_000, clouds={"enabled": True})).job
    stop = threading.Event()
    worker = Worker(settings, stop)
    thread = threading.Thread(target=worker.run)
    caplog.set_level(logging.INFO, logger="worker.loop")
    thread.start()
    try:
        wait_for(lambda: queue.get(mission.id).status is Status.RUNNING, 30, "the worker to take the shard")
        queue.cancel(mission.id)
        wait_for(lambda: "its lease is gone" in caplog.text, 30, "the worker to stop the shard")
    finally:
        stop.set()
        thread.join(30)
    assert not thread.is_alive()
    with engine.connect() as conn:
        assert conn.execute(select(units.c.status)).scalars().all() == ["cancelled"]
        assert conn.execute(select(func.count()).select_from(unit_payloads)).scalar_one() == 0
    assert queue.get(mission.id).status is Status.CANCELLED
