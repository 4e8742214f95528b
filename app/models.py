"""Storage schema: missions, their shards, per-shard samples, results and worker heartbeats.

A mission is split into shards of consecutive Monte Carlo runs. Missions and shards share one
job state machine::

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


#: A mission has a success summary exactly when it succeeded, and then all of it.
SUCCESS_IFF_SUCCEEDED = "(status = 'succeeded') = (success_probability IS NOT NULL)"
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
    """One submitted request; its progress is the sum of its shards' ``runs_done``.

    The ``success_*`` columns repeat the merged result's ``success`` block, written in the
    transaction that stores the result, so listing missions never reads whole results.
    """

    __tablename__ = "missions"

    id: Mapped[str] = mapped_column(String(32), primary_key=True)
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
        CheckConstraint("runs_total >= 1", name="runs_total"),
        CheckConstraint("status IN ('queued', 'cancelled') OR started_at IS NOT NULL", name="started"),
        CheckConstraint(f"(status IN ({_TERMINAL})) = (finished_at IS NOT NULL)", name="finished"),
        CheckConstraint("status != 'failed' OR error IS NOT NULL", name="failure_explained"),
        CheckConstraint(SUCCESS_IFF_SUCCEEDED, name="success_iff_succeeded"),
        CheckConstraint(SUCCESS_COMPLETE, name="success_complete"),
        Index("ix_missions_created", "created_at", "id"),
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
    """Runs ``[run_start, run_stop)`` of a mission: the unit a worker claims under a lease."""

    __tablename__ = "shards"

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    mission_id: Mapped[str] = mapped_column(ForeignKey("missions.id", ondelete="CASCADE"))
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
    """The merged :class:`simcore.result.MissionResult` of a succeeded mission."""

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
