"""Storage schema: jobs (missions and studies), their shards, per-shard samples, results and worker heartbeats.

A job's ``kind`` says what it computes: ``mission`` (a Monte Carlo batch, split into shards of
consecutive runs) or a study of docs/model.md §8 (``best-start``, ``year-scan``, ``group``, split
into work units: each shard holds one unit's description and, once done, its result JSON).
Every kind goes through the same claim, lease, retry and cancellation machinery. Jobs and
shards share one state machine::

    queued ──▶ running ──▶ succeeded
       │          │ ╲────▶ failed
       │          ▼
       └──────▶ cancelled        (a shard also goes running ──▶ queued on retry or release)

The database enforces what each state implies (CHECK constraints: a running shard holds a
lease, a finished job has ``finished_at``, a failed mission has its error), and a partial unique
index admits only one live (queued or running) mission per request hash. The transitions
themselves are guarded ``UPDATE … WHERE status = …`` statements in :mod:`app.queue`.
"""

from __future__ import annotations

import datetime as dt
import enum
from typing import Any, ClassVar

from sqlalchemy import (
    JSON,
    CheckConstraint,
    Dialect,
    Float,
    ForeignKey,
    Index,
    Integer,
    LargeBinary,
    MetaData,
    String,
    Text,
    UniqueConstraint,
    text,
)
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column
from sqlalchemy.types import DateTime, TypeDecorator


class Status(enum.StrEnum):
    QUEUED = "queued"
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"


LIVE = (Status.QUEUED, Status.RUNNING)
TERMINAL = (Status.SUCCEEDED, Status.FAILED, Status.CANCELLED)


def _sql_list(statuses: tuple[Status, ...]) -> str:
    return ", ".join(f"'{s.value}'" for s in statuses)


_ALL = _sql_list(tuple(Status))
_LIVE = _sql_list(LIVE)
_TERMINAL = _sql_list(TERMINAL)


class JobKind(enum.StrEnum):
    MISSION = "mission"
    BEST_START = "best-start"
    YEAR_SCAN = "year-scan"
    GROUP = "group"


STUDY_KINDS = (JobKind.BEST_START, JobKind.YEAR_SCAN, JobKind.GROUP)
_KINDS = ", ".join(f"'{k.value}'" for k in JobKind)


#: A mission has a success summary exactly when it succeeded, and then all of it; a study never has one.
SUCCESS_IFF_SUCCEEDED = "(kind = 'mission' AND status = 'succeeded') = (success_probability IS NOT NULL)"
#: A study's shard holds its work unit; a mission's shard is a plain run range.
UNIT_IFF_STUDY = "(kind = 'mission') = (unit IS NULL)"
SUCCESS_COMPLETE = " AND ".join(
    f"(success_probability IS NULL) = ({column} IS NULL)"
    for column in ("success_required_duration_min", "success_ci95_low", "success_ci95_high")
)


class UTCDateTime(TypeDecorator[dt.datetime]):
    """Timezone-aware UTC timestamps on both backends (SQLite stores naive UTC text)."""

    impl = DateTime(timezone=True)
    cache_ok = True

    def process_bind_param(self, value: dt.datetime | None, dialect: Dialect) -> dt.datetime | None:
        if value is None:
            return None
        if value.tzinfo is None:
            raise ValueError("timestamps must be timezone-aware")
        value = value.astimezone(dt.UTC)
        return value.replace(tzinfo=None) if dialect.name == "sqlite" else value

    def process_result_value(self, value: dt.datetime | None, dialect: Dialect) -> dt.datetime | None:
        if value is None:
            return None
        return value.replace(tzinfo=dt.UTC) if value.tzinfo is None else value.astimezone(dt.UTC)


class Base(DeclarativeBase):
    metadata = MetaData(
        naming_convention={
            "ix": "ix_%(table_name)s_%(column_0_N_name)s",
            "uq": "uq_%(table_name)s_%(column_0_N_name)s",
            "ck": "ck_%(table_name)s_%(constraint_name)s",
            "fk": "fk_%(table_name)s_%(column_0_name)s_%(referred_table_name)s",
            "pk": "pk_%(table_name)s",
        }
    )
    type_annotation_map: ClassVar[dict[Any, Any]] = {dt.datetime: UTCDateTime()}


class Mission(Base):
    """One submitted job; its progress is the sum of its shards' ``runs_done``.

    For a mission ``request`` is the MissionRequest and ``runs_total`` its runs; for a study
    ``request`` is the study body (kind, group, request, options) and ``runs_total`` its number
    of work units, each of which counts one when done. The ``success_*`` columns repeat a
    mission's merged ``success`` block, written in the transaction that stores the result, so
    listing missions never reads whole results.
    """

    __tablename__ = "missions"

    id: Mapped[str] = mapped_column(String(32), primary_key=True)
    kind: Mapped[str] = mapped_column(String(16), server_default=JobKind.MISSION.value)
    request_hash: Mapped[str] = mapped_column(String(80))
    model_version: Mapped[str] = mapped_column(String(80))
    request: Mapped[dict[str, Any]] = mapped_column(JSON)
    label: Mapped[str | None] = mapped_column(String(500))
    status: Mapped[str] = mapped_column(String(16), server_default=Status.QUEUED.value)
    runs_total: Mapped[int] = mapped_column(Integer)
    error: Mapped[str | None] = mapped_column(Text)
    created_at: Mapped[dt.datetime]
    started_at: Mapped[dt.datetime | None]
    finished_at: Mapped[dt.datetime | None]
    success_required_duration_min: Mapped[float | None] = mapped_column(Float)
    success_probability: Mapped[float | None] = mapped_column(Float)
    success_ci95_low: Mapped[float | None] = mapped_column(Float)
    success_ci95_high: Mapped[float | None] = mapped_column(Float)

    __table_args__ = (
        CheckConstraint(f"status IN ({_ALL})", name="status"),
        CheckConstraint(f"kind IN ({_KINDS})", name="kind"),
        CheckConstraint("runs_total >= 1", name="runs_total"),
        CheckConstraint("status IN ('queued', 'cancelled') OR started_at IS NOT NULL", name="started"),
        CheckConstraint(f"(status IN ({_TERMINAL})) = (finished_at IS NOT NULL)", name="finished"),
        CheckConstraint("status != 'failed' OR error IS NOT NULL", name="failure_explained"),
        CheckConstraint(SUCCESS_IFF_SUCCEEDED, name="success_iff_succeeded"),
        CheckConstraint(SUCCESS_COMPLETE, name="success_complete"),
        Index("ix_missions_created", "created_at", "id"),
        Index("ix_missions_kind_created", "kind", "created_at", "id"),
        Index("ix_missions_status_created", "status", "created_at", "id"),
        Index("ix_missions_request_hash", "request_hash", "status"),
        Index(
            "uq_missions_live_request_hash",
            "request_hash",
            unique=True,
            postgresql_where=text(f"status IN ({_LIVE})"),
            sqlite_where=text(f"status IN ({_LIVE})"),
        ),
    )


class Shard(Base):
    """The unit a worker claims under a lease: runs ``[run_start, run_stop)`` of a mission, or one study unit.

    A study's unit ``number`` has ``run_start = number``, ``run_stop = number + 1`` (it counts
    one run of progress when done); ``unit`` describes it and ``result`` holds its answer,
    written in the transaction that marks it succeeded.
    """

    __tablename__ = "shards"

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    mission_id: Mapped[str] = mapped_column(ForeignKey("missions.id", ondelete="CASCADE"))
    kind: Mapped[str] = mapped_column(String(16), server_default=JobKind.MISSION.value)
    unit: Mapped[dict[str, Any] | None] = mapped_column(JSON(none_as_null=True))
    result: Mapped[dict[str, Any] | None] = mapped_column(JSON(none_as_null=True))
    number: Mapped[int] = mapped_column(Integer)
    run_start: Mapped[int] = mapped_column(Integer)
    run_stop: Mapped[int] = mapped_column(Integer)
    status: Mapped[str] = mapped_column(String(16), server_default=Status.QUEUED.value)
    attempts: Mapped[int] = mapped_column(Integer, server_default="0")
    available_at: Mapped[dt.datetime]
    lease_owner: Mapped[str | None] = mapped_column(String(100))
    lease_token: Mapped[str | None] = mapped_column(String(32))
    lease_expires_at: Mapped[dt.datetime | None]
    heartbeat_at: Mapped[dt.datetime | None]
    runs_done: Mapped[int] = mapped_column(Integer, server_default="0")
    compute_s: Mapped[float | None] = mapped_column(Float)
    last_error: Mapped[str | None] = mapped_column(Text)
    started_at: Mapped[dt.datetime | None]
    finished_at: Mapped[dt.datetime | None]

    __table_args__ = (
        CheckConstraint(f"status IN ({_ALL})", name="status"),
        CheckConstraint(f"kind IN ({_KINDS})", name="kind"),
        CheckConstraint(UNIT_IFF_STUDY, name="unit_iff_study"),
        CheckConstraint("status != 'succeeded' OR kind = 'mission' OR result IS NOT NULL", name="unit_result"),
        CheckConstraint("run_start >= 0 AND run_stop > run_start", name="run_range"),
        CheckConstraint("runs_done >= 0 AND runs_done <= run_stop - run_start", name="runs_done"),
        CheckConstraint("attempts >= 0", name="attempts"),
        CheckConstraint(
            "(status = 'running') = (lease_token IS NOT NULL AND lease_owner IS NOT NULL "
            "AND lease_expires_at IS NOT NULL)",
            name="lease_iff_running",
        ),
        CheckConstraint("status != 'succeeded' OR runs_done = run_stop - run_start", name="succeeded_complete"),
        CheckConstraint(f"(status IN ({_TERMINAL})) = (finished_at IS NOT NULL)", name="finished"),
        UniqueConstraint("mission_id", "number"),
        Index("ix_shards_status_available_at", "status", "available_at", "id"),
    )


class Samples(Base):
    """Per-run outcome of one finished shard: little-endian float64 minutes and one byte per run."""

    __tablename__ = "samples"

    shard_id: Mapped[int] = mapped_column(ForeignKey("shards.id", ondelete="CASCADE"), primary_key=True)
    runs: Mapped[int] = mapped_column(Integer)
    flight_time_min: Mapped[bytes] = mapped_column(LargeBinary)
    censored: Mapped[bytes] = mapped_column(LargeBinary)

    __table_args__ = (CheckConstraint("runs >= 1", name="runs"),)


class Result(Base):
    """The merged answer of a succeeded job: a :class:`simcore.result.MissionResult`, or a study's result."""

    __tablename__ = "results"

    mission_id: Mapped[str] = mapped_column(ForeignKey("missions.id", ondelete="CASCADE"), primary_key=True)
    result: Mapped[dict[str, Any]] = mapped_column(JSON)
    created_at: Mapped[dt.datetime]


class Worker(Base):
    """A live worker process; ``heartbeat_at`` tells /readyz that someone is computing."""

    __tablename__ = "workers"

    id: Mapped[str] = mapped_column(String(100), primary_key=True)
    hostname: Mapped[str] = mapped_column(String(255))
    pid: Mapped[int] = mapped_column(Integer)
    started_at: Mapped[dt.datetime]
    heartbeat_at: Mapped[dt.datetime]

    __table_args__ = (Index("ix_workers_heartbeat_at", "heartbeat_at"),)


missions = Mission.__table__
shards = Shard.__table__
samples = Samples.__table__
results = Result.__table__
workers = Worker.__table__
