"""The worker loop: claim a shard, compute it with the Monte Carlo engine, store it, repeat.

While a shard is computed, a heartbeat thread renews its lease and publishes progress. The
engine polls :meth:`ShardRun.should_stop` between chunks; it answers yes when the lease was
lost (the mission was cancelled, or the lease expired and the shard went to another worker) or
when the worker is stopping and its grace period is over, in which case the shard is released
for another worker rather than counted as a failed attempt.
"""

from __future__ import annotations

import logging
import os
import socket
import threading
import time
import uuid
from collections.abc import Callable

from app.db import create_db_engine, upgrade
from app.queue import Completion, MissionQueue, ShardLease
from app.settings import Settings
from simcore import montecarlo

log = logging.getLogger(__name__)


def new_worker_id() -> str:
    return f"{socket.gethostname()}:{os.getpid()}:{uuid.uuid4().hex[:8]}"


class ShardRun:
    """The state one shard's computation shares with the heartbeat thread."""

    def __init__(self, lease: ShardLease, stopping: Callable[[], bool], grace_s: float) -> None:
        self.lease = lease
        self.runs_done = 0
        self.lost = False
        self._stopping = stopping
        self._grace_s = grace_s
        self._stop_seen: float | None = None

    def progress(self, runs_done: int) -> None:
        self.runs_done = runs_done

    def should_stop(self) -> bool:
        if self.lost:
            return True
        if not self._stopping():
            return False
        if self._stop_seen is None:
            self._stop_seen = time.monotonic()
        return time.monotonic() - self._stop_seen > self._grace_s


class Worker:
    """One worker process's loop over the queue."""

    def __init__(
        self,
        settings: Settings,
        stop: threading.Event | None = None,
        *,
        interrupted: Callable[[], bool] = lambda: False,
        worker_id: str | None = None,
    ) -> None:
        self.settings = settings
        self.worker_id = worker_id or new_worker_id()
        self.queue = MissionQueue(create_db_engine(settings), settings)
        self._stop = stop if stop is not None else threading.Event()
        self._interrupted = interrupted
        self._current: ShardRun | None = None
        self._finished = threading.Event()

    def stopping(self) -> bool:
        """Asked to stop: through the event (a supervisor) or ``interrupted`` (a signal, a dead parent)."""
        return self._stop.is_set() or self._interrupted()

    def run(self) -> None:
        """Work until asked to stop; the shard in hand is finished within the grace period or released."""
        if self.settings.migrate_on_start:
            upgrade(self.queue.engine)
        self.queue.worker_heartbeat(self.worker_id)
        heartbeat = threading.Thread(target=self._heartbeat_loop, name="heartbeat", daemon=True)
        heartbeat.start()
        log.info("worker %s started", self.worker_id)
        try:
            while not self.stopping():
                self.queue.reap_expired()
                leases = self.queue.claim(self.worker_id, limit=1)
                if not leases:
                    self._stop.wait(self.settings.poll_interval_s)
                    continue
                for lease in leases:
                    self.process(lease)
        finally:
            self._finished.set()
            heartbeat.join()
            self.queue.worker_stopped(self.worker_id)
            self.queue.engine.dispose()
            log.info("worker %s stopped", self.worker_id)

    def process(self, lease: ShardLease) -> Completion | None:
        """Compute one leased shard and record the outcome (``None``: given back or lost)."""
        run = ShardRun(lease, self.stopping, self.settings.shutdown_grace_s)
        self._current = run
        started = time.perf_counter()
        try:
            samples = montecarlo.simulate_runs(
                lease.request, lease.run_start, lease.run_stop, progress=run.progress, should_stop=run.should_stop
            )
        except montecarlo.Cancelled:
            if run.lost:
                log.info("stopped shard %s of mission %s: its lease is gone", lease.number, lease.mission_id)
            else:
                self.queue.release(lease)
                log.info("released shard %s of mission %s on shutdown", lease.number, lease.mission_id)
            return None
        except Exception as err:
            log.exception("shard %s of mission %s failed", lease.number, lease.mission_id)
            return self.queue.fail(lease, f"{type(err).__name__}: {err}")
        finally:
            self._current = None
        outcome = self.queue.complete(lease, samples, compute_s=time.perf_counter() - started)
        if outcome is Completion.MISSION_DONE:
            log.info("mission %s succeeded", lease.mission_id)
        return outcome

    def _heartbeat_loop(self) -> None:
        while not self._finished.wait(self.settings.heartbeat_s):
            try:
                self.queue.worker_heartbeat(self.worker_id)
                run = self._current
                if run is not None and not self.queue.heartbeat(run.lease, run.runs_done):
                    run.lost = True
            except Exception:
                # A database hiccup must not end the thread: the lease is simply not renewed this time.
                log.exception("heartbeat failed")
