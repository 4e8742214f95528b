"""The worker loop: claim a unit, compute it with its job kind, store its output, repeat.

The worker knows no kind in particular: a unit is computed by its kind's
:meth:`~simcore.jobs.JobKind.compute` (the registry of :mod:`simcore.jobs`) and its output
stored by the queue, which merges the job when the last unit is in. A worker claims only the
kinds it has.

While a unit is computed, a heartbeat thread renews its lease and publishes progress. The
computation polls :meth:`UnitRun.should_stop` between chunks; it answers yes when the lease was
lost (the job was cancelled, or the lease expired and the unit went to another worker) or when
the worker is stopping and its grace period is over, in which case the unit is released for
another worker rather than counted as a failed attempt.

Between claims, a worker also applies the retention setting (``SORTIE_RETENTION_DAYS``): jobs
finished longer ago are deleted, at most once an hour per worker.

A database outage (server restarting, connections cut, a lock wait timing out) does not end
the worker: every database step of the loop is retried after ``poll_interval_s · 2**(k-1)``
seconds, at most ``db_retry_max_s``, until it succeeds or the worker is asked to stop. A unit
computed during an outage is stored once the database answers again, unless its lease has
meanwhile passed to another worker (the write then changes nothing, as for any stale lease).
"""

from __future__ import annotations

import datetime as dt
import logging
import os
import socket
import threading
import time
import uuid
from collections.abc import Callable
from typing import TypeVar

from sqlalchemy.exc import DBAPIError, InterfaceError, OperationalError, SQLAlchemyError

from app.db import create_db_engine, upgrade
from app.logs import job_fields
from app.queue import Completion, JobQueue, UnitLease, utc_now
from app.settings import Settings
from simcore.jobs import Cancelled

log = logging.getLogger(__name__)

T = TypeVar("T")

#: Retention (``SORTIE_RETENTION_DAYS``) is applied by each worker at most this often [s].
RETENTION_EVERY_S = 3600.0


def new_worker_id() -> str:
    return f"{socket.gethostname()}:{os.getpid()}:{uuid.uuid4().hex[:8]}"


def is_transient(err: SQLAlchemyError) -> bool:
    """A database error worth waiting out: unreachable server, cut connection, lock timeout, deadlock."""
    return isinstance(err, OperationalError | InterfaceError) or (
        isinstance(err, DBAPIError) and err.connection_invalidated
    )


def describe(err: SQLAlchemyError) -> str:
    """The driver's message, first line only (without the statement and its parameters)."""
    cause = err.orig if isinstance(err, DBAPIError) and err.orig is not None else err
    lines = str(cause).strip().splitlines()
    return f"{type(cause).__name__}: {lines[0] if lines else ''}"


class UnitRun:
    """The state one unit's computation shares with the heartbeat thread."""

    def __init__(self, lease: UnitLease, stopping: Callable[[], bool], grace_s: float) -> None:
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
        self.queue = JobQueue(create_db_engine(settings), settings)
        self._stop = stop if stop is not None else threading.Event()
        self._interrupted = interrupted
        self._current: UnitRun | None = None
        self._finished = threading.Event()
        self._next_purge = 0.0  # monotonic time of the next retention pass

    def stopping(self) -> bool:
        """Asked to stop: through the event (a supervisor) or ``interrupted`` (a signal, a dead parent)."""
        return self._stop.is_set() or self._interrupted()

    def run(self) -> None:
        """Work until asked to stop; the unit in hand is finished within the grace period or released."""
        if self.retrying("start", self._start) is None:
            return
        heartbeat = threading.Thread(target=self._heartbeat_loop, name="heartbeat", daemon=True)
        heartbeat.start()
        log.info("worker %s started (kinds: %s)", self.worker_id, ", ".join(self.queue.kinds), extra=self._fields)
        try:
            while not self.stopping():
                leases = self.retrying("claim", self._claim)
                if leases is None:
                    break
                if not leases:
                    self._stop.wait(self.settings.poll_interval_s)
                    continue
                for lease in leases:
                    self.process(lease)
        finally:
            self._finished.set()
            heartbeat.join()
            try:
                self.queue.worker_stopped(self.worker_id)
            except SQLAlchemyError as err:
                # Not waited for: a row left behind is dropped by the next registration after a day.
                log.warning("could not unregister worker %s: %s", self.worker_id, describe(err))
            self.queue.engine.dispose()
            log.info("worker %s stopped", self.worker_id, extra=self._fields)

    def _start(self) -> bool:
        if self.settings.migrate_on_start:
            upgrade(self.queue.engine)
        self.queue.worker_heartbeat(self.worker_id)
        return True

    @property
    def _fields(self) -> dict[str, str]:
        return {"worker": self.worker_id}

    def _claim(self) -> list[UnitLease]:
        self.queue.reap_expired()
        self._apply_retention()
        return self.queue.claim(self.worker_id, limit=1)

    def _apply_retention(self) -> None:
        """With ``retention_days`` set, delete the jobs finished longer ago, at most once per ``RETENTION_EVERY_S``."""
        days = self.settings.retention_days
        if days is None or time.monotonic() < self._next_purge:
            return
        removed = self.queue.purge(utc_now() - dt.timedelta(days=days))
        self._next_purge = time.monotonic() + RETENTION_EVERY_S
        if removed:
            log.info("deleted %d jobs finished more than %g days ago", len(removed), days, extra=self._fields)

    def outage_delay_s(self, failures: int) -> float:
        """Wait after the ``failures``-th consecutive failed attempt to reach the database."""
        return min(self.settings.db_retry_max_s, self.settings.poll_interval_s * 2.0 ** (failures - 1))

    def retrying(self, step: str, call: Callable[[], T]) -> T | None:
        """``call()``, waiting out database outages; ``None`` when asked to stop before it succeeded.

        Errors that are not transient (a constraint, a missing table) are raised at once.
        """
        failures = 0
        while True:
            try:
                result = call()
            except SQLAlchemyError as err:
                if not is_transient(err):
                    raise
                failures += 1
                delay_s = self.outage_delay_s(failures)
                log.warning(
                    "database unavailable (%s, attempt %d): %s; retrying in %.1f s",
                    step,
                    failures,
                    describe(err),
                    delay_s,
                )
                if self._wait(delay_s):
                    log.info("stopping during a database outage (%s not done)", step)
                    return None
                continue
            if failures:
                log.info("database reachable again: %s done after %d failed attempts", step, failures)
            return result

    def _wait(self, seconds: float) -> bool:
        """Sleep ``seconds`` unless asked to stop meanwhile (then ``True``)."""
        deadline = time.monotonic() + seconds
        while not self.stopping():
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return False
            # In short slices: a signal only sets a flag, it does not wake the event.
            self._stop.wait(min(remaining, 0.2))
        return True

    def process(self, lease: UnitLease) -> Completion | None:
        """Compute one leased unit and record the outcome (``None``: given back or lost)."""
        fields = {**job_fields(lease), **self._fields}
        run = UnitRun(lease, self.stopping, self.settings.shutdown_grace_s)
        self._current = run
        started = time.perf_counter()
        try:
            output = self.queue.kinds[lease.kind].compute(
                lease.request, lease.spec, progress=run.progress, should_stop=run.should_stop
            )
        except Cancelled:
            if run.lost:
                log.info(
                    "stopped unit %s of %s %s: its lease is gone", lease.number, lease.kind, lease.job_id, extra=fields
                )
            else:
                self._release(lease)
            return None
        except Exception as err:
            log.exception("unit %s of %s %s failed", lease.number, lease.kind, lease.job_id, extra=fields)
            error = f"{type(err).__name__}: {err}"
            return self.retrying("record a failed unit", lambda: self.queue.fail(lease, error))
        finally:
            self._current = None
        compute_s = time.perf_counter() - started
        outcome = self.retrying("store a unit", lambda: self.queue.complete(lease, output, compute_s))
        if outcome is Completion.JOB_DONE:
            log.info("%s %s succeeded", lease.kind, lease.job_id, extra=fields)
        elif outcome is Completion.JOB_FAILED:
            log.warning("%s %s failed: its units could not be merged", lease.kind, lease.job_id, extra=fields)
        return outcome

    def _release(self, lease: UnitLease) -> None:
        fields = {**job_fields(lease), **self._fields}
        try:
            self.queue.release(lease)
        except SQLAlchemyError as err:
            # Stopping: not waited for. The lease expires and the unit is re-queued as a failed attempt.
            log.warning("could not release unit %s of %s: %s", lease.number, lease.job_id, describe(err), extra=fields)
            return
        log.info("released unit %s of %s on shutdown", lease.number, lease.job_id, extra=fields)

    def _heartbeat_loop(self) -> None:
        failing = False
        while not self._finished.wait(self.settings.heartbeat_s):
            try:
                self.queue.worker_heartbeat(self.worker_id)
                run = self._current
                if run is not None and not self.queue.heartbeat(run.lease, run.runs_done):
                    run.lost = True
            except SQLAlchemyError as err:
                # The lease is simply not renewed this time; said once per outage, not every period.
                if not failing:
                    log.warning("heartbeat failed: %s", describe(err))
                failing = True
                continue
            except Exception:
                # Anything else must not end the thread either.
                log.exception("heartbeat failed")
                continue
            if failing:
                log.info("heartbeat renewed again")
            failing = False
