"""Reading the queue: a job's view (one statement), pages of jobs, results and unit outputs, liveness.

Reads take an ``owner``: ``None`` sees every job as it is (an administrator, or a server without
API keys); an owner sees only the jobs it submitted, each with the label it gave, and a job it
withdrew from as cancelled (at the time it withdrew), whatever the job's other owners do.
"""

from __future__ import annotations

import base64
import binascii
import datetime as dt
import re
from collections.abc import Sequence
from typing import Any

from sqlalchemy import Connection, Row, and_, bindparam, case, func, literal, or_, select, text, true

from app.models import Status, job_owners, job_results, jobs, unit_payloads, units, workers
from app.queue.base import JobView, QueueBase
from simcore.jobs import UnitOutput


class InvalidCursor(ValueError):
    pass


def encode_cursor(created_at: dt.datetime, job_id: str) -> str:
    return base64.urlsafe_b64encode(f"{created_at.isoformat()}|{job_id}".encode()).decode()


#: The ids the queue gives its jobs (``uuid4().hex``).
_JOB_ID = re.compile(r"[0-9a-f]{32}")


def decode_cursor(cursor: str) -> tuple[dt.datetime, str]:
    """The (created_at in UTC, job id) of a cursor; :class:`InvalidCursor` for anything this API did not write."""
    try:
        stamp, job_id = base64.urlsafe_b64decode(cursor.encode()).decode().split("|")
        created_at = dt.datetime.fromisoformat(stamp)
        # Exactly what encode_cursor writes: fromisoformat alone takes more (a NUL as separator).
        if created_at.tzinfo is None or created_at.isoformat() != stamp or _JOB_ID.fullmatch(job_id) is None:
            raise ValueError("not a stamp and a job id")
        # In UTC here, so that the comparison never moves a date past year 9999 (9999-12-31T23:59-14:00).
        return created_at.astimezone(dt.UTC), job_id
    except (binascii.Error, UnicodeError, ValueError, OverflowError) as err:
        raise InvalidCursor("not a cursor returned by this API") from err


_VIEW_COLUMNS = (
    jobs.c.id,
    jobs.c.kind,
    jobs.c.status,
    jobs.c.label,
    jobs.c.request_hash,
    jobs.c.runs_total,
    jobs.c.created_at,
    jobs.c.started_at,
    jobs.c.finished_at,
    jobs.c.error,
    jobs.c.request,
    jobs.c.summary,
)

# The job as one owner sees it: its own label, and cancelled from the moment it withdrew.
_mine = and_(job_owners.c.job_id == jobs.c.id, job_owners.c.owner == bindparam("owner"))
_waiting = job_owners.c.withdrawn_at.is_(None)
_owned_status = case((_waiting, jobs.c.status), else_=literal(Status.CANCELLED.value))
_OWNED_COLUMNS = (
    jobs.c.id,
    jobs.c.kind,
    _owned_status.label("status"),
    job_owners.c.label,
    jobs.c.request_hash,
    jobs.c.runs_total,
    jobs.c.created_at,
    jobs.c.started_at,
    case((_waiting, jobs.c.finished_at), else_=job_owners.c.withdrawn_at).label("finished_at"),
    case((_waiting, jobs.c.error)).label("error"),
    jobs.c.request,
    case((_waiting, jobs.c.summary)).label("summary"),
)

# Built once: on SQLite, building a select (and its cache key) costs more than running it.
_runs_done = func.coalesce(func.sum(units.c.runs_done), 0)
_units_done = func.coalesce(func.sum(case((units.c.status == Status.SUCCEEDED, 1), else_=0)), 0)
_progress = (  # one pass over one job's units; an aggregate without GROUP BY gives a row even for none
    select(_runs_done.label("runs_done"), func.count().label("units_total"), _units_done.label("units_done"))
    .where(units.c.job_id == bindparam("job_id"))
    .subquery("progress")
)
_PROGRESS = (_progress.c.runs_done, _progress.c.units_total, _progress.c.units_done)
_ONE_JOB = (
    select(*_VIEW_COLUMNS, *_PROGRESS).select_from(jobs.join(_progress, true())).where(jobs.c.id == bindparam("job_id"))
)
_ONE_OWNED_JOB = (
    select(*_OWNED_COLUMNS, *_PROGRESS)
    .select_from(jobs.join(job_owners, _mine).join(_progress, true()))
    .where(jobs.c.id == bindparam("job_id"))
)


def _per_job(aggregate: Any) -> Any:
    return select(aggregate).where(units.c.job_id == jobs.c.id).scalar_subquery()


_PER_JOB = (
    _per_job(_runs_done).label("runs_done"),
    _per_job(func.count()).label("units_total"),
    _per_job(_units_done).label("units_done"),
)
_JOBS = select(*_VIEW_COLUMNS, *_PER_JOB)
_OWNED_JOBS = select(*_OWNED_COLUMNS, *_PER_JOB).select_from(jobs.join(job_owners, _mine))


def _view(row: Row[Any], owned: bool = False) -> JobView:
    values = row._asdict()
    values["status"] = Status(values["status"])
    for name in ("runs_done", "units_total", "units_done"):
        values[name] = int(values[name])
    if owned and "label" in values["request"]:  # the request as this owner gave it
        values["request"] = {**values["request"], "label": values["label"]}
    return JobView(**values)


class Reads(QueueBase):
    """The read side of the queue."""

    def get(self, job_id: str, owner: str | None = None) -> JobView | None:
        """The job as ``owner`` sees it (``None``: as it is); ``None`` when there is none, or not the owner's."""
        with self.engine.connect() as conn:
            return self._view_in(conn, job_id, owner)

    def _view_in(self, conn: Connection, job_id: str, owner: str | None) -> JobView | None:
        if owner is None:
            row = conn.execute(_ONE_JOB, {"job_id": job_id}).first()
        else:
            row = conn.execute(_ONE_OWNED_JOB, {"job_id": job_id, "owner": owner}).first()
        return None if row is None else _view(row, owned=owner is not None)

    def list_jobs(
        self,
        kinds: Sequence[str],
        status: Status | None = None,
        limit: int = 50,
        cursor: str | None = None,
        owner: str | None = None,
        label: str | None = None,
        request_hash: str | None = None,
    ) -> tuple[list[JobView], str | None]:
        """Jobs of ``kinds`` newest first (of ``owner``'s only, unless ``None``), and the next page's cursor.

        The cursor is ``None`` on the last page. ``label`` (the owner's label, where an owner is
        named) and ``request_hash``, when given, must match exactly.
        """
        base, status_of = (_JOBS, jobs.c.status) if owner is None else (_OWNED_JOBS, _owned_status)
        label_of = jobs.c.label if owner is None else job_owners.c.label
        query = (
            base.where(jobs.c.kind.in_(list(kinds)))
            .order_by(jobs.c.created_at.desc(), jobs.c.id.desc())
            .limit(limit + 1)
        )
        if status is not None:
            query = query.where(status_of == status)
        if label is not None:
            query = query.where(label_of == label)
        if request_hash is not None:
            query = query.where(jobs.c.request_hash == request_hash)
        if cursor is not None:
            created_at, job_id = decode_cursor(cursor)
            query = query.where(
                or_(jobs.c.created_at < created_at, and_(jobs.c.created_at == created_at, jobs.c.id < job_id))
            )
        with self.engine.connect() as conn:
            rows = conn.execute(query, {} if owner is None else {"owner": owner}).all()
        views = [_view(row, owned=owner is not None) for row in rows[:limit]]
        next_cursor = encode_cursor(views[-1].created_at, views[-1].id) if len(rows) > limit else None
        return views, next_cursor

    def has_jobs(self, kinds: Sequence[str]) -> bool:
        """Whether any job of ``kinds``, in any state, is stored."""
        with self.engine.connect() as conn:
            return conn.execute(select(jobs.c.id).where(jobs.c.kind.in_(list(kinds))).limit(1)).first() is not None

    def result(self, job_id: str) -> dict[str, Any] | None:
        """The stored result of a succeeded job."""
        with self.engine.connect() as conn:
            return conn.execute(select(job_results.c.result).where(job_results.c.job_id == job_id)).scalar()

    def outputs(self, job_id: str) -> list[UnitOutput]:
        """The outputs of the job's finished units, in unit order."""
        with self.engine.connect() as conn:
            return read_outputs(conn, job_id)

    def last_worker_heartbeat(self) -> dt.datetime | None:
        with self.engine.connect() as conn:
            return conn.execute(select(func.max(workers.c.heartbeat_at))).scalar()

    def ping(self) -> None:
        with self.engine.connect() as conn:
            conn.execute(text("SELECT 1"))


def read_outputs(conn: Any, job_id: str) -> list[UnitOutput]:
    """The outputs of a job's succeeded units, in unit order."""
    rows = conn.execute(
        select(units.c.spec, units.c.result, unit_payloads.c.payload)
        .select_from(units.outerjoin(unit_payloads, unit_payloads.c.unit_id == units.c.id))
        .where(units.c.job_id == job_id, units.c.status == Status.SUCCEEDED)
        .order_by(units.c.number)
    ).all()
    return [
        UnitOutput(spec, result or {}, None if payload is None else bytes(payload)) for spec, result, payload in rows
    ]
