"""Claiming units under a lease: one interface over two strategies.

* PostgreSQL — ``WITH picked AS (SELECT … FOR UPDATE SKIP LOCKED) UPDATE … FROM picked
  RETURNING …``: concurrent workers skip each other's rows instead of waiting on them.
* SQLite — ``UPDATE … WHERE id IN (SELECT … LIMIT n) RETURNING …`` inside ``BEGIN IMMEDIATE``:
  the database has one writer at a time, so the claim is atomic by construction.

A claim hands out a lease (owner, a fresh token, an expiry); :mod:`app.queue.leases` renews,
completes and ends it.
"""

from __future__ import annotations

import datetime as dt
import uuid
from collections.abc import Sequence
from typing import Any

from sqlalchemy import Connection, Row, Select, select, update

from app.models import Status, jobs, units
from app.queue.base import QueueBase, UnitLease


def _claimable(now: dt.datetime, limit: int, kinds: list[str]) -> Select[Any]:
    """The ids of the next ``limit`` queued units of ``kinds`` that are due, oldest first."""
    return (
        select(units.c.id)
        .where(units.c.status == Status.QUEUED, units.c.available_at <= now, units.c.kind.in_(kinds))
        .order_by(units.c.available_at, units.c.id)
        .limit(limit)
    )


_CLAIMED = (units.c.id, units.c.job_id, units.c.kind, units.c.number, units.c.spec, units.c.runs, units.c.attempts)


def _claim_postgresql(
    conn: Connection, now: dt.datetime, limit: int, values: dict[str, Any], kinds: list[str]
) -> Sequence[Row[Any]]:
    picked = _claimable(now, limit, kinds).with_for_update(skip_locked=True).cte("picked")
    return conn.execute(update(units).where(units.c.id == picked.c.id).values(**values).returning(*_CLAIMED)).all()


def _claim_sqlite(
    conn: Connection, now: dt.datetime, limit: int, values: dict[str, Any], kinds: list[str]
) -> Sequence[Row[Any]]:
    picked = _claimable(now, limit, kinds)
    return conn.execute(update(units).where(units.c.id.in_(picked)).values(**values).returning(*_CLAIMED)).all()


class Claims(QueueBase):
    """The worker side of the queue: taking units."""

    def claim(self, owner: str, limit: int = 1, kinds: Sequence[str] | None = None) -> list[UnitLease]:
        """Lease up to ``limit`` queued units whose backoff has passed, oldest first.

        ``kinds`` (default: every kind this queue knows) are the job kinds the caller computes: a
        worker of an older release leaves the kinds it does not know alone.
        """
        wanted = list(self.kinds if kinds is None else kinds)
        now = self.clock()
        token = uuid.uuid4().hex
        values = {
            "status": Status.RUNNING,
            "attempts": units.c.attempts + 1,
            "lease_owner": owner,
            "lease_token": token,
            "lease_expires_at": now + dt.timedelta(seconds=self.settings.lease_s),
            "heartbeat_at": now,
            "started_at": now,
            "runs_done": 0,
        }
        strategy = _claim_postgresql if self.engine.dialect.name == "postgresql" else _claim_sqlite
        with self.write_transaction() as conn:
            rows = strategy(conn, now, limit, values, wanted)
            if not rows:
                return []
            job_ids = sorted({row.job_id for row in rows})
            # SKIP LOCKED: a job row held by a concurrent cancel or failure is theirs to change.
            queued = (
                select(jobs.c.id)
                .where(jobs.c.id.in_(job_ids), jobs.c.status == Status.QUEUED)
                .with_for_update(skip_locked=True)
            )
            conn.execute(update(jobs).where(jobs.c.id.in_(queued)).values(status=Status.RUNNING, started_at=now))
            stored = conn.execute(select(jobs.c.id, jobs.c.kind, jobs.c.request).where(jobs.c.id.in_(job_ids))).all()
        requests = {job_id: self.kinds[kind].parse(data) for job_id, kind, data in stored}
        return [
            UnitLease(
                unit_id=row.id,
                job_id=row.job_id,
                kind=row.kind,
                number=row.number,
                spec=row.spec,
                runs=row.runs,
                attempt=row.attempts,
                token=token,
                request=requests[row.job_id],
            )
            for row in sorted(rows, key=lambda r: r.id)
        ]
