"""Holding a lease: heartbeats, giving a unit back, completing it (and merging the job), failures and expiry.

Every write for a unit names the lease token of its claim, so a worker whose lease was re-queued,
or whose job was cancelled, can no longer change anything. A stale lease is re-queued by
:meth:`Leases.reap_expired` as a failed attempt; attempts wait ``backoff_base_s · 2**(k-1)`` and
after ``max_attempts`` the job fails with the error stored. A unit's output is written in the
same transaction as its ``succeeded`` state, and the transaction that completes the last unit
also merges every unit (the kind's :meth:`~simcore.jobs.JobKind.merge`) into the stored result
and copies its summary onto the job row (what lists show without reading results). A kind whose
units done so far suffice (:meth:`~simcore.jobs.JobKind.sufficient`, an adaptive sample size) is
merged in the transaction that completes the unit that settles it, and its other units cancelled.
"""

from __future__ import annotations

import datetime as dt
import logging
import os
import socket
from typing import Any

from sqlalchemy import Connection, Row, delete, func, insert, select, update

from app.models import Status, job_results, jobs, unit_payloads, units, workers
from app.queue.base import NO_LEASE, Completion, QueueBase, UnitLease, cancel_live_units, finish_job, leased, lock_job
from app.queue.reads import read_outputs
from simcore.jobs import MergeContext, UnitOutput

log = logging.getLogger(__name__)


class Leases(QueueBase):
    """The worker side of the queue once a unit is claimed."""

    def heartbeat(self, lease: UnitLease, runs_done: int) -> bool:
        """Renew the lease and record progress; ``False`` means the lease is gone (stop working)."""
        now = self.clock()
        with self.write_transaction() as conn:
            renewed = conn.execute(
                leased(lease).values(
                    lease_expires_at=now + dt.timedelta(seconds=self.settings.lease_s),
                    heartbeat_at=now,
                    runs_done=max(0, min(runs_done, lease.runs)),
                )
            ).rowcount
        return renewed == 1

    def release(self, lease: UnitLease) -> bool:
        """Give a unit back unfinished (worker shutting down); the attempt is not counted."""
        now = self.clock()
        with self.write_transaction() as conn:
            released = conn.execute(
                leased(lease).values(
                    status=Status.QUEUED, attempts=units.c.attempts - 1, available_at=now, runs_done=0, **NO_LEASE
                )
            ).rowcount
        return released == 1

    def complete(self, lease: UnitLease, output: UnitOutput, compute_s: float) -> Completion:
        """Store a unit's output and mark it succeeded; the last unit also stores the merged result.

        A merge that fails (outputs that do not fit together) fails the job with the error stored.
        """
        if output.unit != lease.spec:
            raise ValueError(f"the output answers unit {output.unit}, not the lease's {lease.spec}")
        now = self.clock()
        with self.write_transaction() as conn:
            lock_job(conn, lease.job_id)
            done = conn.execute(
                leased(lease).values(
                    status=Status.SUCCEEDED,
                    runs_done=lease.runs,
                    result=output.result,
                    compute_s=compute_s,
                    finished_at=now,
                    **NO_LEASE,
                )
            ).rowcount
            if done != 1:
                return Completion.LOST
            if output.payload is not None:
                conn.execute(insert(unit_payloads).values(unit_id=lease.unit_id, payload=output.payload))
            unfinished = conn.execute(
                select(func.count()).where(units.c.job_id == lease.job_id, units.c.status != Status.SUCCEEDED)
            ).scalar_one()
            if unfinished and not self._settled(conn, lease):
                return Completion.UNIT_DONE
            if unfinished:
                cancel_live_units(conn, lease.job_id, now)
            return self._merge(conn, lease, now)

    def _settled(self, conn: Connection, lease: UnitLease) -> bool:
        """Whether the job's kind says its units done so far suffice (:meth:`~simcore.jobs.JobKind.sufficient`)."""
        kind = self.kinds[lease.kind]
        if not kind.stops_early(lease.request):
            return False
        results = conn.execute(
            select(units.c.result)
            .where(units.c.job_id == lease.job_id, units.c.status == Status.SUCCEEDED)
            .order_by(units.c.number)
        ).scalars()
        return kind.sufficient(lease.request, [result or {} for result in results])

    def _merge(self, conn: Connection, lease: UnitLease, now: dt.datetime) -> Completion:
        compute_s, started_at = conn.execute(
            select(
                select(func.sum(units.c.compute_s)).where(units.c.job_id == lease.job_id).scalar_subquery(),
                jobs.c.started_at,
            ).where(jobs.c.id == lease.job_id)
        ).one()
        context = MergeContext(compute_s=float(compute_s or 0.0), elapsed_s=(now - (started_at or now)).total_seconds())
        try:
            merged = self.kinds[lease.kind].merge(lease.request, read_outputs(conn, lease.job_id), context)
        except Exception as err:
            log.exception("merging the units of %s %s failed", lease.kind, lease.job_id, extra={"job": lease.job_id})
            finish_job(conn, lease.job_id, Status.FAILED, now, error=f"merging the units failed: {err}")
            return Completion.JOB_FAILED
        conn.execute(insert(job_results).values(job_id=lease.job_id, result=merged.result, created_at=now))
        finish_job(conn, lease.job_id, Status.SUCCEEDED, now, summary=merged.summary)
        return Completion.JOB_DONE

    def fail(self, lease: UnitLease, error: str) -> Completion:
        """Record a failed attempt: retry after a backoff, or fail the job after the last attempt."""
        ended = self._end_attempt(lease.job_id, lease.unit_id, lease.token, error, self.clock())
        return Completion.UNIT_DONE if ended else Completion.LOST

    def reap_expired(self) -> int:
        """Re-queue (or fail) units whose lease expired; returns how many were reaped."""
        now = self.clock()
        with self.engine.connect() as conn:
            expired = conn.execute(
                select(units.c.id, units.c.job_id, units.c.lease_token)
                .where(units.c.status == Status.RUNNING, units.c.lease_expires_at < now)
                .limit(100)
            ).all()
        error = "lease expired: the worker stopped heartbeating"
        return sum(
            self._end_attempt(job_id, unit_id, token, error, now, units.c.lease_expires_at < now)
            for unit_id, job_id, token in expired
        )

    def _end_attempt(self, job_id: str, unit_id: int, token: str, error: str, now: dt.datetime, *still: Any) -> bool:
        """End the attempt holding ``token`` if it still holds the unit (and ``still`` is true of it)."""
        with self.write_transaction() as conn:
            lock_job(conn, job_id)
            row = conn.execute(
                select(units.c.id, units.c.job_id, units.c.number, units.c.attempts).where(
                    units.c.id == unit_id, units.c.status == Status.RUNNING, units.c.lease_token == token, *still
                )
            ).first()
            if row is None:
                return False
            self._retry_or_fail(conn, row, error, now)
            return True

    def backoff_s(self, attempt: int) -> float:
        """Delay before attempt ``attempt + 1`` after attempt ``attempt`` failed."""
        return min(self.settings.backoff_max_s, self.settings.backoff_base_s * 2.0 ** (attempt - 1))

    def _retry_or_fail(self, conn: Connection, unit: Row[Any], error: str, now: dt.datetime) -> None:
        if unit.attempts < self.settings.max_attempts:
            conn.execute(
                update(units)
                .where(units.c.id == unit.id)
                .values(
                    status=Status.QUEUED,
                    available_at=now + dt.timedelta(seconds=self.backoff_s(unit.attempts)),
                    runs_done=0,
                    last_error=error,
                    **NO_LEASE,
                )
            )
            return
        conn.execute(
            update(units)
            .where(units.c.id == unit.id)
            .values(status=Status.FAILED, finished_at=now, last_error=error, **NO_LEASE)
        )
        message = f"unit {unit.number} failed after {unit.attempts} attempts: {error}"
        finish_job(conn, unit.job_id, Status.FAILED, now, error=message)
        cancel_live_units(conn, unit.job_id, now)

    # --- worker registry (readiness) ---------------------------------------------------------

    def worker_heartbeat(self, worker_id: str) -> None:
        now = self.clock()
        with self.write_transaction() as conn:
            seen = conn.execute(update(workers).where(workers.c.id == worker_id).values(heartbeat_at=now)).rowcount
            if not seen:
                # Rows of workers that died without saying goodbye are dropped after a day.
                conn.execute(delete(workers).where(workers.c.heartbeat_at < now - dt.timedelta(days=1)))
                conn.execute(
                    insert(workers).values(
                        id=worker_id, hostname=socket.gethostname(), pid=os.getpid(), started_at=now, heartbeat_at=now
                    )
                )

    def worker_stopped(self, worker_id: str) -> None:
        with self.write_transaction() as conn:
            conn.execute(delete(workers).where(workers.c.id == worker_id))
