"""The job queue: missions and studies, submission with dedupe, shard claims under leases, retries, cancellation.

One interface over two claim strategies:

* PostgreSQL — ``WITH picked AS (SELECT … FOR UPDATE SKIP LOCKED) UPDATE … FROM picked
  RETURNING …``: concurrent workers skip each other's rows instead of waiting on them.
* SQLite — ``UPDATE … WHERE id IN (SELECT … LIMIT n) RETURNING …`` inside ``BEGIN IMMEDIATE``:
  the database has one writer at a time, so the claim is atomic by construction.

A claim hands out a lease (owner, a fresh token, an expiry). The worker renews it with
:meth:`MissionQueue.heartbeat`; every later write for that shard names the token, so a worker
whose lease was re-queued, or whose mission was cancelled, can no longer change anything. A
stale lease is re-queued by :meth:`MissionQueue.reap_expired` as a failed attempt; attempts wait
``backoff_base_s · 2**(k-1)`` and after ``max_attempts`` the mission fails with the error stored.
A shard's samples are written in the same transaction as its ``succeeded`` state, and the
transaction that completes the last shard also merges every shard into the stored result and
copies its success summary onto the mission row (what lists show without reading results).

Studies (docs/model.md §8) are jobs of another ``kind`` in the same tables: their work units are
shards of one run each, claimed, renewed, retried and cancelled exactly like a mission's; a
unit's result JSON is written with its ``succeeded`` state, and the transaction completing the
last unit merges them (:func:`app.studies.merge_units`) into the stored result.

Lock order (PostgreSQL): every write locks the mission row first, then its shards; the claim,
the only statement that takes shard locks before the mission's, skips locked rows instead of
waiting on them, so no cycle of waits can form.
"""

from __future__ import annotations

import base64
import binascii
import datetime as dt
import enum
import os
import socket
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from sqlalchemy import (
    Connection,
    Engine,
    Row,
    Select,
    and_,
    bindparam,
    case,
    delete,
    func,
    insert,
    or_,
    select,
    text,
    true,
    update,
)
from sqlalchemy.exc import IntegrityError

from app.db import write_transaction
from app.models import LIVE, JobKind, Status, missions, results, samples, shards, workers
from app.settings import Settings
from app.studies import SHARD_DAYS, StudyRequest, compute_unit, merge_units, work_units
from simcore import MODEL_VERSION
from simcore.montecarlo import RunSamples, concatenate, summarize
from simcore.request import MissionRequest
from simcore.result import MissionResult, Success

Clock = Callable[[], dt.datetime]


def utc_now() -> dt.datetime:
    return dt.datetime.now(dt.UTC)


@dataclass(frozen=True)
class MissionView:
    """What the API shows of a job (a mission, or a study with ``runs_*`` counting work units)."""

    id: str
    kind: JobKind
    status: Status
    label: str | None
    request_hash: str
    runs_total: int
    runs_done: int
    shards_total: int
    created_at: dt.datetime
    started_at: dt.datetime | None
    finished_at: dt.datetime | None
    error: str | None
    request: dict[str, Any]  # the stored MissionRequest JSON (a study's body for a study)
    success: Success | None  # the merged result's success block, once the mission succeeded


@dataclass(frozen=True)
class Submission:
    mission: MissionView
    created: bool  # False: an identical live or finished mission answered the request


@dataclass(frozen=True)
class ShardLease:
    """A claimed shard: runs ``[run_start, run_stop)`` of ``request``, valid while ``token`` holds.

    A study's shard is work unit ``number`` (``unit``, of ``study``); ``request`` is then the
    study's base mission.
    """

    shard_id: int
    mission_id: str
    number: int
    run_start: int
    run_stop: int
    attempt: int
    token: str
    request: MissionRequest
    kind: JobKind = JobKind.MISSION
    unit: dict[str, Any] | None = None
    study: StudyRequest | None = None

    def compute_study_unit(self, should_stop: Callable[[], bool] | None = None) -> dict[str, Any]:
        """The result of this study shard's work unit."""
        if self.study is None or self.unit is None:
            raise ValueError("not a study shard")
        return compute_unit(self.study, self.unit, should_stop)

    @property
    def runs(self) -> int:
        return self.run_stop - self.run_start


class Completion(enum.Enum):
    LOST = "lost"  # the lease was no longer ours: nothing was written
    SHARD_DONE = "shard_done"
    MISSION_DONE = "mission_done"  # this shard was the last; the result is stored
    MISSION_FAILED = "mission_failed"  # this shard was a study's last, and merging the units failed


class MissionNotFound(LookupError):
    pass


class InvalidCursor(ValueError):
    pass


def shard_bounds(runs: int, shard_runs: int) -> list[tuple[int, int]]:
    """Consecutive ``[start, stop)`` run ranges of at most ``shard_runs`` runs covering ``runs``."""
    return [(start, min(start + shard_runs, runs)) for start in range(0, runs, shard_runs)]


def encode_cursor(created_at: dt.datetime, mission_id: str) -> str:
    return base64.urlsafe_b64encode(f"{created_at.isoformat()}|{mission_id}".encode()).decode()


def decode_cursor(cursor: str) -> tuple[dt.datetime, str]:
    try:
        stamp, mission_id = base64.urlsafe_b64decode(cursor.encode()).decode().split("|")
        created_at = dt.datetime.fromisoformat(stamp)
    except (binascii.Error, UnicodeError, ValueError) as err:
        raise InvalidCursor("not a cursor returned by this API") from err
    if created_at.tzinfo is None:
        raise InvalidCursor("not a cursor returned by this API")
    return created_at, mission_id


_NO_LEASE: dict[str, Any] = {"lease_owner": None, "lease_token": None, "lease_expires_at": None}


class MissionQueue:
    """Missions and their shards in one database; safe for many processes and threads."""

    def __init__(self, engine: Engine, settings: Settings, clock: Clock = utc_now) -> None:
        self.engine = engine
        self.settings = settings
        self.clock = clock
        self._claim_rows = _claim_postgresql if engine.dialect.name == "postgresql" else _claim_sqlite

    # --- submission and reading -------------------------------------------------------------

    def submit(self, request: MissionRequest) -> Submission:
        """Queue ``request``, or answer it with an identical finished or live mission."""
        request_hash = request.request_hash()
        try:
            mission_id, created = self._submit_once(request, request_hash)
        except IntegrityError:
            # A concurrent identical submission won the live-hash unique index; it has committed,
            # so looking again finds it.
            mission_id, created = self._submit_once(request, request_hash)
        view = self.get(mission_id)
        assert view is not None
        return Submission(view, created)

    def _submit_once(self, request: MissionRequest, request_hash: str) -> tuple[str, bool]:
        runs = request.monte_carlo.runs
        return self._enqueue(
            request_hash,
            {"kind": JobKind.MISSION, "request": request.model_dump(mode="json"), "label": request.label},
            [{"run_start": start, "run_stop": stop} for start, stop in shard_bounds(runs, self.settings.shard_runs)],
        )

    def submit_study(self, study: StudyRequest, shard_days: int = SHARD_DAYS) -> Submission:
        """Queue a study cut into work units, or answer it with an identical finished or live one."""
        request_hash = study.request_hash()
        units = work_units(study, self.settings.shard_runs, shard_days)
        job = {"kind": JobKind(study.kind), "request": study.model_dump(mode="json"), "label": study.label()}
        rows = [{"run_start": n, "run_stop": n + 1, "kind": job["kind"], "unit": u} for n, u in enumerate(units)]
        try:
            study_id, created = self._enqueue(request_hash, job, rows)
        except IntegrityError:
            study_id, created = self._enqueue(request_hash, job, rows)
        view = self.get(study_id)
        assert view is not None
        return Submission(view, created)

    def _enqueue(self, request_hash: str, job: dict[str, Any], parts: list[dict[str, Any]]) -> tuple[str, bool]:
        """Insert job ``job`` with one shard per ``parts`` row (run range, kind, unit) unless one answers it."""
        now = self.clock()
        with write_transaction(self.engine) as conn:
            existing = conn.execute(
                select(missions.c.id)
                .where(
                    missions.c.request_hash == request_hash,
                    or_(
                        missions.c.status.in_(LIVE),
                        and_(missions.c.status == Status.SUCCEEDED, missions.c.model_version == MODEL_VERSION),
                    ),
                )
                .order_by(case((missions.c.status == Status.SUCCEEDED, 0), else_=1), missions.c.created_at.desc())
                .limit(1)
            ).scalar()
            if existing is not None:
                return existing, False
            mission_id = uuid.uuid4().hex
            conn.execute(
                insert(missions).values(
                    id=mission_id,
                    request_hash=request_hash,
                    model_version=MODEL_VERSION,
                    status=Status.QUEUED,
                    runs_total=sum(part["run_stop"] - part["run_start"] for part in parts),
                    created_at=now,
                    **job,
                )
            )
            conn.execute(
                insert(shards),
                [
                    {
                        "kind": JobKind.MISSION,
                        "unit": None,
                        **part,
                        "mission_id": mission_id,
                        "number": number,
                        "status": Status.QUEUED,
                        "attempts": 0,
                        "available_at": now,
                        "runs_done": 0,
                    }
                    for number, part in enumerate(parts)
                ],
            )
            return mission_id, True

    @staticmethod
    def _view(row: Row[Any]) -> MissionView:
        values = row._asdict()
        values["status"] = Status(values["status"])
        values["kind"] = JobKind(values["kind"])
        values["runs_done"] = int(values["runs_done"])
        required, probability, low, high = (values.pop(column.name) for column in _SUCCESS_COLUMNS)
        values["success"] = (
            None
            if probability is None
            else Success(required_duration_min=required, probability=probability, ci95=(low, high))
        )
        return MissionView(**values)

    def get(self, mission_id: str) -> MissionView | None:
        with self.engine.connect() as conn:
            row = conn.execute(_ONE_MISSION, {"mission_id": mission_id}).first()
        return None if row is None else self._view(row)

    def list_missions(
        self,
        status: Status | None = None,
        limit: int = 50,
        cursor: str | None = None,
        kinds: Sequence[JobKind] = (JobKind.MISSION,),
    ) -> tuple[list[MissionView], str | None]:
        """Jobs of ``kinds`` newest first; the second value is the cursor of the next page (``None``: last page)."""
        query = (
            _MISSIONS.where(missions.c.kind.in_(list(kinds)))
            .order_by(missions.c.created_at.desc(), missions.c.id.desc())
            .limit(limit + 1)
        )
        if status is not None:
            query = query.where(missions.c.status == status)
        if cursor is not None:
            created_at, mission_id = decode_cursor(cursor)
            query = query.where(
                or_(
                    missions.c.created_at < created_at,
                    and_(missions.c.created_at == created_at, missions.c.id < mission_id),
                )
            )
        with self.engine.connect() as conn:
            rows = conn.execute(query).all()
        views = [self._view(row) for row in rows[:limit]]
        next_cursor = encode_cursor(views[-1].created_at, views[-1].id) if len(rows) > limit else None
        return views, next_cursor

    def has_missions(self) -> bool:
        """Whether any mission (not a study), in any state, is stored."""
        with self.engine.connect() as conn:
            query = select(missions.c.id).where(missions.c.kind == JobKind.MISSION).limit(1)
            return conn.execute(query).first() is not None

    def result(self, mission_id: str) -> dict[str, Any] | None:
        """The stored MissionResult (JSON) of a succeeded mission."""
        with self.engine.connect() as conn:
            return conn.execute(select(results.c.result).where(results.c.mission_id == mission_id)).scalar()

    def samples(self, mission_id: str) -> list[RunSamples]:
        """Per-shard samples of the mission's finished shards, ordered by first run."""
        with self.engine.connect() as conn:
            return _read_samples(conn, mission_id)

    # --- cancellation ------------------------------------------------------------------------

    def cancel(self, mission_id: str) -> MissionView:
        """Cancel a live mission and its unfinished shards; finished missions are left as they are."""
        now = self.clock()
        with write_transaction(self.engine) as conn:
            status = _lock_mission(conn, mission_id)
            if status is None:
                raise MissionNotFound(mission_id)
            if status in LIVE:
                conn.execute(
                    update(missions).where(missions.c.id == mission_id).values(status=Status.CANCELLED, finished_at=now)
                )
                _cancel_live_shards(conn, mission_id, now)
        view = self.get(mission_id)
        assert view is not None
        return view

    # --- the worker side ---------------------------------------------------------------------

    def claim(self, owner: str, limit: int = 1, kinds: Sequence[JobKind] = (JobKind.MISSION,)) -> list[ShardLease]:
        """Lease up to ``limit`` queued shards of jobs of ``kinds`` whose backoff has passed, oldest first."""
        now = self.clock()
        token = uuid.uuid4().hex
        values = {
            "status": Status.RUNNING,
            "attempts": shards.c.attempts + 1,
            "lease_owner": owner,
            "lease_token": token,
            "lease_expires_at": now + dt.timedelta(seconds=self.settings.lease_s),
            "heartbeat_at": now,
            "started_at": now,
            "runs_done": 0,
        }
        with write_transaction(self.engine) as conn:
            rows = self._claim_rows(conn, now, limit, values, list(kinds))
            if not rows:
                return []
            mission_ids = sorted({row.mission_id for row in rows})
            # SKIP LOCKED: a mission row held by a concurrent cancel or failure is theirs to change.
            queued = (
                select(missions.c.id)
                .where(missions.c.id.in_(mission_ids), missions.c.status == Status.QUEUED)
                .with_for_update(skip_locked=True)
            )
            conn.execute(
                update(missions).where(missions.c.id.in_(queued)).values(status=Status.RUNNING, started_at=now)
            )
            jobs = conn.execute(
                select(missions.c.id, missions.c.kind, missions.c.request).where(missions.c.id.in_(mission_ids))
            ).all()
        studies = {job_id: StudyRequest.model_validate(data) for job_id, kind, data in jobs if kind != JobKind.MISSION}
        parsed = {
            job_id: studies[job_id].request if job_id in studies else MissionRequest.model_validate(data)
            for job_id, _, data in jobs
        }
        return [
            ShardLease(
                shard_id=row.id,
                mission_id=row.mission_id,
                number=row.number,
                run_start=row.run_start,
                run_stop=row.run_stop,
                attempt=row.attempts,
                token=token,
                request=parsed[row.mission_id],
                kind=JobKind(row.kind),
                unit=row.unit,
                study=studies.get(row.mission_id),
            )
            for row in sorted(rows, key=lambda r: r.id)
        ]

    def heartbeat(self, lease: ShardLease, runs_done: int) -> bool:
        """Renew the lease and record progress; ``False`` means the lease is gone (stop working)."""
        now = self.clock()
        with write_transaction(self.engine) as conn:
            renewed = conn.execute(
                _leased(lease).values(
                    lease_expires_at=now + dt.timedelta(seconds=self.settings.lease_s),
                    heartbeat_at=now,
                    runs_done=max(0, min(runs_done, lease.runs)),
                )
            ).rowcount
        return renewed == 1

    def release(self, lease: ShardLease) -> bool:
        """Give a shard back unfinished (worker shutting down); the attempt is not counted."""
        now = self.clock()
        with write_transaction(self.engine) as conn:
            released = conn.execute(
                _leased(lease).values(
                    status=Status.QUEUED, attempts=shards.c.attempts - 1, available_at=now, runs_done=0, **_NO_LEASE
                )
            ).rowcount
        return released == 1

    def complete(self, lease: ShardLease, result: RunSamples, compute_s: float) -> Completion:
        """Store a shard's samples and mark it succeeded; the last shard also stores the merged result."""
        if lease.kind is not JobKind.MISSION:
            raise ValueError("a study's unit is stored with complete_unit")
        if result.start != lease.run_start or len(result.flight_time_min) != lease.runs:
            raise ValueError(f"samples cover runs from {result.start} ({len(result.flight_time_min)}), not the lease's")
        now = self.clock()
        with write_transaction(self.engine) as conn:
            _lock_mission(conn, lease.mission_id)
            done = conn.execute(
                _leased(lease).values(
                    status=Status.SUCCEEDED, runs_done=lease.runs, compute_s=compute_s, finished_at=now, **_NO_LEASE
                )
            ).rowcount
            if done != 1:
                return Completion.LOST
            conn.execute(
                insert(samples).values(
                    shard_id=lease.shard_id,
                    runs=lease.runs,
                    flight_time_min=np.ascontiguousarray(result.flight_time_min, dtype="<f8").tobytes(),
                    censored=np.ascontiguousarray(result.censored, dtype=np.bool_).tobytes(),
                )
            )
            unfinished = conn.execute(
                select(func.count()).where(shards.c.mission_id == lease.mission_id, shards.c.status != Status.SUCCEEDED)
            ).scalar_one()
            if unfinished:
                return Completion.SHARD_DONE
            merged = self._merge(conn, lease, now)
            conn.execute(
                insert(results).values(
                    mission_id=lease.mission_id, result=merged.model_dump(mode="json"), created_at=now
                )
            )
            success = merged.success
            _finish_mission(
                conn,
                lease.mission_id,
                Status.SUCCEEDED,
                now,
                success_required_duration_min=success.required_duration_min,
                success_probability=success.probability,
                success_ci95_low=success.ci95[0],
                success_ci95_high=success.ci95[1],
            )
            return Completion.MISSION_DONE

    def complete_unit(self, lease: ShardLease, result: dict[str, Any], compute_s: float) -> Completion:
        """Store a study unit's result and mark it succeeded; the last unit also stores the merged answer.

        A merge that fails (units that do not fit together) fails the study with the error stored.
        """
        if lease.study is None:
            raise ValueError("a mission's shard is stored with complete")
        now = self.clock()
        with write_transaction(self.engine) as conn:
            _lock_mission(conn, lease.mission_id)
            done = conn.execute(
                _leased(lease).values(
                    status=Status.SUCCEEDED,
                    runs_done=lease.runs,
                    result=result,
                    compute_s=compute_s,
                    finished_at=now,
                    **_NO_LEASE,
                )
            ).rowcount
            if done != 1:
                return Completion.LOST
            parts = conn.execute(
                select(shards.c.status, shards.c.result)
                .where(shards.c.mission_id == lease.mission_id)
                .order_by(shards.c.number)
            ).all()
            if any(status != Status.SUCCEEDED for status, _ in parts):
                return Completion.SHARD_DONE
            try:
                merged = merge_units(lease.study, [part for _, part in parts])
            except Exception as err:
                _finish_mission(conn, lease.mission_id, Status.FAILED, now, error=f"merging the units failed: {err}")
                return Completion.MISSION_FAILED
            conn.execute(insert(results).values(mission_id=lease.mission_id, result=merged, created_at=now))
            _finish_mission(conn, lease.mission_id, Status.SUCCEEDED, now)
            return Completion.MISSION_DONE

    def _merge(self, conn: Connection, lease: ShardLease, now: dt.datetime) -> MissionResult:
        parts = _read_samples(conn, lease.mission_id)
        compute_s, started_at = conn.execute(
            select(
                select(func.sum(shards.c.compute_s)).where(shards.c.mission_id == lease.mission_id).scalar_subquery(),
                missions.c.started_at,
            ).where(missions.c.id == lease.mission_id)
        ).one()
        elapsed_s = (now - (started_at or now)).total_seconds()
        timings = {"simulate": float(compute_s or 0.0), "elapsed": elapsed_s}
        return summarize(lease.request, concatenate(parts), timings_s=timings)

    def fail(self, lease: ShardLease, error: str) -> Completion:
        """Record a failed attempt: retry after a backoff, or fail the mission after the last attempt."""
        ended = self._end_attempt(lease.mission_id, lease.shard_id, lease.token, error, self.clock())
        return Completion.SHARD_DONE if ended else Completion.LOST

    def reap_expired(self) -> int:
        """Re-queue (or fail) shards whose lease expired; returns how many were reaped."""
        now = self.clock()
        with self.engine.connect() as conn:
            expired = conn.execute(
                select(shards.c.id, shards.c.mission_id, shards.c.lease_token)
                .where(shards.c.status == Status.RUNNING, shards.c.lease_expires_at < now)
                .limit(100)
            ).all()
        error = "lease expired: the worker stopped heartbeating"
        return sum(
            self._end_attempt(mission_id, shard_id, token, error, now, shards.c.lease_expires_at < now)
            for shard_id, mission_id, token in expired
        )

    def _end_attempt(
        self, mission_id: str, shard_id: int, token: str, error: str, now: dt.datetime, *still: Any
    ) -> bool:
        """End the attempt holding ``token`` if it still holds the shard (and ``still`` is true of it)."""
        with write_transaction(self.engine) as conn:
            _lock_mission(conn, mission_id)
            row = conn.execute(
                select(shards.c.id, shards.c.mission_id, shards.c.number, shards.c.attempts).where(
                    shards.c.id == shard_id, shards.c.status == Status.RUNNING, shards.c.lease_token == token, *still
                )
            ).first()
            if row is None:
                return False
            self._retry_or_fail(conn, row, error, now)
            return True

    def backoff_s(self, attempt: int) -> float:
        """Delay before attempt ``attempt + 1`` after attempt ``attempt`` failed."""
        return min(self.settings.backoff_max_s, self.settings.backoff_base_s * 2.0 ** (attempt - 1))

    def _retry_or_fail(self, conn: Connection, shard: Row[Any], error: str, now: dt.datetime) -> None:
        if shard.attempts < self.settings.max_attempts:
            conn.execute(
                update(shards)
                .where(shards.c.id == shard.id)
                .values(
                    status=Status.QUEUED,
                    available_at=now + dt.timedelta(seconds=self.backoff_s(shard.attempts)),
                    runs_done=0,
                    last_error=error,
                    **_NO_LEASE,
                )
            )
            return
        conn.execute(
            update(shards)
            .where(shards.c.id == shard.id)
            .values(status=Status.FAILED, finished_at=now, last_error=error, **_NO_LEASE)
        )
        message = f"shard {shard.number} failed after {shard.attempts} attempts: {error}"
        _finish_mission(conn, shard.mission_id, Status.FAILED, now, error=message)
        _cancel_live_shards(conn, shard.mission_id, now)

    # --- worker registry (readiness) ---------------------------------------------------------

    def worker_heartbeat(self, worker_id: str) -> None:
        now = self.clock()
        with write_transaction(self.engine) as conn:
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
        with write_transaction(self.engine) as conn:
            conn.execute(delete(workers).where(workers.c.id == worker_id))

    def last_worker_heartbeat(self) -> dt.datetime | None:
        with self.engine.connect() as conn:
            return conn.execute(select(func.max(workers.c.heartbeat_at))).scalar()

    def ping(self) -> None:
        with self.engine.connect() as conn:
            conn.execute(text("SELECT 1"))


def _claimable(now: dt.datetime, limit: int, kinds: list[JobKind]) -> Select[Any]:
    """The ids of the next ``limit`` queued shards of ``kinds`` that are due, oldest first."""
    return (
        select(shards.c.id)
        .where(shards.c.status == Status.QUEUED, shards.c.available_at <= now, shards.c.kind.in_(kinds))
        .order_by(shards.c.available_at, shards.c.id)
        .limit(limit)
    )


def _claim_postgresql(
    conn: Connection, now: dt.datetime, limit: int, values: dict[str, Any], kinds: list[JobKind]
) -> Sequence[Row[Any]]:
    picked = _claimable(now, limit, kinds).with_for_update(skip_locked=True).cte("picked")
    return conn.execute(update(shards).where(shards.c.id == picked.c.id).values(**values).returning(*_CLAIMED)).all()


def _claim_sqlite(
    conn: Connection, now: dt.datetime, limit: int, values: dict[str, Any], kinds: list[JobKind]
) -> Sequence[Row[Any]]:
    picked = _claimable(now, limit, kinds)
    return conn.execute(update(shards).where(shards.c.id.in_(picked)).values(**values).returning(*_CLAIMED)).all()


_SUCCESS_COLUMNS = (
    missions.c.success_required_duration_min,
    missions.c.success_probability,
    missions.c.success_ci95_low,
    missions.c.success_ci95_high,
)

_VIEW_COLUMNS = (
    missions.c.id,
    missions.c.kind,
    missions.c.status,
    missions.c.label,
    missions.c.request_hash,
    missions.c.runs_total,
    missions.c.created_at,
    missions.c.started_at,
    missions.c.finished_at,
    missions.c.error,
    missions.c.request,
    *_SUCCESS_COLUMNS,
)


# Built once: on SQLite, building a select (and its cache key) costs more than running it.
_runs_done = func.coalesce(func.sum(shards.c.runs_done), 0)
_progress = (  # one pass over one mission's shards; an aggregate without GROUP BY gives a row even for none
    select(_runs_done.label("runs_done"), func.count().label("shards_total"))
    .where(shards.c.mission_id == bindparam("mission_id"))
    .subquery("progress")
)
_ONE_MISSION = (
    select(*_VIEW_COLUMNS, _progress.c.runs_done, _progress.c.shards_total)
    .select_from(missions.join(_progress, true()))
    .where(missions.c.id == bindparam("mission_id"))
)
_MISSIONS = select(
    *_VIEW_COLUMNS,
    select(_runs_done).where(shards.c.mission_id == missions.c.id).scalar_subquery().label("runs_done"),
    select(func.count()).where(shards.c.mission_id == missions.c.id).scalar_subquery().label("shards_total"),
)

_CLAIMED = (
    shards.c.id,
    shards.c.mission_id,
    shards.c.number,
    shards.c.run_start,
    shards.c.run_stop,
    shards.c.attempts,
    shards.c.kind,
    shards.c.unit,
)


def _leased(lease: ShardLease) -> Any:
    """``UPDATE shards`` restricted to the shard while ``lease`` still holds it."""
    return update(shards).where(
        shards.c.id == lease.shard_id, shards.c.status == Status.RUNNING, shards.c.lease_token == lease.token
    )


def _lock_mission(conn: Connection, mission_id: str) -> Status | None:
    status = conn.execute(select(missions.c.status).where(missions.c.id == mission_id).with_for_update()).scalar()
    return None if status is None else Status(status)


def _finish_mission(
    conn: Connection, mission_id: str, status: Status, now: dt.datetime, error: str | None = None, **values: Any
) -> None:
    conn.execute(
        update(missions)
        .where(missions.c.id == mission_id, missions.c.status.in_(LIVE))
        .values(
            status=status,
            error=error,
            finished_at=now,
            started_at=func.coalesce(missions.c.started_at, missions.c.created_at),
            **values,
        )
    )


def _cancel_live_shards(conn: Connection, mission_id: str, now: dt.datetime) -> None:
    conn.execute(
        update(shards)
        .where(shards.c.mission_id == mission_id, shards.c.status.in_(LIVE))
        .values(status=Status.CANCELLED, finished_at=now, **_NO_LEASE)
    )


def _read_samples(conn: Connection, mission_id: str) -> list[RunSamples]:
    rows = conn.execute(
        select(shards.c.run_start, samples.c.flight_time_min, samples.c.censored)
        .join(samples, samples.c.shard_id == shards.c.id)
        .where(shards.c.mission_id == mission_id)
        .order_by(shards.c.run_start)
    ).all()
    return [
        RunSamples(
            start=start,
            flight_time_min=np.frombuffer(minutes, dtype="<f8").astype(np.float64),
            censored=np.frombuffer(censored, dtype=np.bool_).copy(),
        )
        for start, minutes, censored in rows
    ]
