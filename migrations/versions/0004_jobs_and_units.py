"""Jobs of any kind and their units: ``missions`` → ``jobs``, ``shards`` → ``units``, samples → unit payloads.

The queue no longer knows what a job computes: a unit holds its kind's JSON ``spec`` and its size
in runs, a finished unit its output's ``result`` JSON and an opaque payload, a succeeded job a
``summary`` JSON instead of a mission's four success columns, and ``kind`` is free text (a new job
kind needs no migration). Existing rows are copied over: a mission shard's run range becomes its
spec ``{"first_run", "stop_run"}`` and its samples an ``.npz`` payload, the success columns the
summary ``{"success": …}``. Study units of the earlier format cannot be computed by this
release: a queued or running study is failed with a message saying to submit it again; finished
studies keep their results.

Revision ID: 0004
Revises: 0003
Create Date: 2026-12-15
"""

from __future__ import annotations

import datetime as dt
import io
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
import sqlalchemy as sa
from alembic import op

revision: str = "0004"
down_revision: str | None = "0003"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

STATUSES = "'queued', 'running', 'succeeded', 'failed', 'cancelled'"
LIVE = "status IN ('queued', 'running')"
TERMINAL = "status IN ('succeeded', 'failed', 'cancelled')"
LEASE_IFF_RUNNING = (
    "(status = 'running') = (lease_token IS NOT NULL AND lease_owner IS NOT NULL AND lease_expires_at IS NOT NULL)"
)
#: Rows copied per round trip.
BATCH = 500
UPGRADED_STUDY = "the service was upgraded while this study was queued; submit it again"


def _timestamp(name: str, nullable: bool) -> sa.Column:
    return sa.Column(name, sa.DateTime(timezone=True), nullable=nullable)


def _timestamps(*names: str) -> list[sa.Column]:
    return [_timestamp(name, nullable=True) for name in names]


def _batches(connection: sa.Connection, table: sa.Table, key: str) -> Iterator[Sequence[sa.Row[Any]]]:
    """Every row of ``table`` in batches, ordered by its key column."""
    column = table.c[key]
    after: Any = None
    while True:
        query = sa.select(table).order_by(column).limit(BATCH)
        if after is not None:
            query = query.where(column > after)
        rows = connection.execute(query).all()
        if not rows:
            return
        yield rows
        after = getattr(rows[-1], key)


def _npz(**arrays: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    return buffer.getvalue()


# --- the schema at 0004 ----------------------------------------------------------------------


def _create_jobs_schema() -> None:
    op.create_table(
        "jobs",
        sa.Column("id", sa.String(32), nullable=False),
        sa.Column("kind", sa.String(32), nullable=False),
        sa.Column("request_hash", sa.String(80), nullable=False),
        sa.Column("model_version", sa.String(80), nullable=False),
        sa.Column("request", sa.JSON(), nullable=False),
        sa.Column("label", sa.String(500), nullable=True),
        sa.Column("status", sa.String(16), server_default="queued", nullable=False),
        sa.Column("runs_total", sa.Integer(), nullable=False),
        sa.Column("error", sa.Text(), nullable=True),
        _timestamp("created_at", nullable=False),
        *_timestamps("started_at", "finished_at"),
        sa.Column("summary", sa.JSON(none_as_null=True), nullable=True),
        sa.CheckConstraint(f"status IN ({STATUSES})", name=op.f("ck_jobs_status")),
        sa.CheckConstraint("runs_total >= 1", name=op.f("ck_jobs_runs_total")),
        sa.CheckConstraint("status IN ('queued', 'cancelled') OR started_at IS NOT NULL", name=op.f("ck_jobs_started")),
        sa.CheckConstraint(f"({TERMINAL}) = (finished_at IS NOT NULL)", name=op.f("ck_jobs_finished")),
        sa.CheckConstraint("status != 'failed' OR error IS NOT NULL", name=op.f("ck_jobs_failure_explained")),
        sa.CheckConstraint(
            "(status = 'succeeded') = (summary IS NOT NULL)", name=op.f("ck_jobs_summary_iff_succeeded")
        ),
        sa.PrimaryKeyConstraint("id", name="pk_jobs"),
    )
    op.create_index("ix_jobs_created", "jobs", ["created_at", "id"])
    op.create_index("ix_jobs_kind_created", "jobs", ["kind", "created_at", "id"])
    op.create_index("ix_jobs_status_created", "jobs", ["status", "created_at", "id"])
    op.create_index("ix_jobs_request_hash", "jobs", ["request_hash", "status"])
    op.create_index(
        "uq_jobs_live_request_hash",
        "jobs",
        ["request_hash"],
        unique=True,
        postgresql_where=sa.text(LIVE),
        sqlite_where=sa.text(LIVE),
    )
    op.create_table(
        "units",
        sa.Column("id", sa.Integer(), autoincrement=True, nullable=False),
        sa.Column("job_id", sa.String(32), nullable=False),
        sa.Column("kind", sa.String(32), nullable=False),
        sa.Column("number", sa.Integer(), nullable=False),
        sa.Column("spec", sa.JSON(), nullable=False),
        sa.Column("runs", sa.Integer(), nullable=False),
        sa.Column("status", sa.String(16), server_default="queued", nullable=False),
        sa.Column("attempts", sa.Integer(), server_default="0", nullable=False),
        _timestamp("available_at", nullable=False),
        sa.Column("lease_owner", sa.String(100), nullable=True),
        sa.Column("lease_token", sa.String(32), nullable=True),
        *_timestamps("lease_expires_at", "heartbeat_at"),
        sa.Column("runs_done", sa.Integer(), server_default="0", nullable=False),
        sa.Column("compute_s", sa.Float(), nullable=True),
        sa.Column("last_error", sa.Text(), nullable=True),
        *_timestamps("started_at", "finished_at"),
        sa.Column("result", sa.JSON(none_as_null=True), nullable=True),
        sa.CheckConstraint(f"status IN ({STATUSES})", name=op.f("ck_units_status")),
        sa.CheckConstraint("runs >= 1", name=op.f("ck_units_runs")),
        sa.CheckConstraint("runs_done >= 0 AND runs_done <= runs", name=op.f("ck_units_runs_done")),
        sa.CheckConstraint("attempts >= 0", name=op.f("ck_units_attempts")),
        sa.CheckConstraint(LEASE_IFF_RUNNING, name=op.f("ck_units_lease_iff_running")),
        sa.CheckConstraint(
            "status != 'succeeded' OR (runs_done = runs AND result IS NOT NULL)",
            name=op.f("ck_units_succeeded_complete"),
        ),
        sa.CheckConstraint(f"({TERMINAL}) = (finished_at IS NOT NULL)", name=op.f("ck_units_finished")),
        sa.ForeignKeyConstraint(["job_id"], ["jobs.id"], name="fk_units_job_id_jobs", ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("id", name="pk_units"),
        sa.UniqueConstraint("job_id", "number", name="uq_units_job_id_number"),
    )
    op.create_index("ix_units_status_available_at", "units", ["status", "available_at", "id"])
    op.create_table(
        "unit_payloads",
        sa.Column("unit_id", sa.Integer(), nullable=False),
        sa.Column("payload", sa.LargeBinary(), nullable=False),
        sa.ForeignKeyConstraint(["unit_id"], ["units.id"], name="fk_unit_payloads_unit_id_units", ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("unit_id", name="pk_unit_payloads"),
    )
    op.create_table(
        "job_results",
        sa.Column("job_id", sa.String(32), nullable=False),
        sa.Column("result", sa.JSON(), nullable=False),
        _timestamp("created_at", nullable=False),
        sa.ForeignKeyConstraint(["job_id"], ["jobs.id"], name="fk_job_results_job_id_jobs", ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("job_id", name="pk_job_results"),
    )


# --- the schema at 0003 ----------------------------------------------------------------------

SUCCESS_COLUMNS = ("success_required_duration_min", "success_probability", "success_ci95_low", "success_ci95_high")
KINDS_0003 = "kind IN ('mission', 'best-start', 'year-scan', 'group')"


def _create_missions_schema() -> None:
    success_complete = " AND ".join(
        f"(success_probability IS NULL) = ({column} IS NULL)"
        for column in SUCCESS_COLUMNS
        if column != "success_probability"
    )
    op.create_table(
        "missions",
        sa.Column("id", sa.String(32), nullable=False),
        sa.Column("request_hash", sa.String(80), nullable=False),
        sa.Column("model_version", sa.String(80), nullable=False),
        sa.Column("request", sa.JSON(), nullable=False),
        sa.Column("label", sa.String(500), nullable=True),
        sa.Column("status", sa.String(16), server_default="queued", nullable=False),
        sa.Column("runs_total", sa.Integer(), nullable=False),
        sa.Column("error", sa.Text(), nullable=True),
        _timestamp("created_at", nullable=False),
        *_timestamps("started_at", "finished_at"),
        *(sa.Column(name, sa.Float(), nullable=True) for name in SUCCESS_COLUMNS),
        sa.Column("kind", sa.String(16), server_default="mission", nullable=False),
        sa.CheckConstraint(f"status IN ({STATUSES})", name=op.f("ck_missions_status")),
        sa.CheckConstraint("runs_total >= 1", name=op.f("ck_missions_runs_total")),
        sa.CheckConstraint(
            "status IN ('queued', 'cancelled') OR started_at IS NOT NULL", name=op.f("ck_missions_started")
        ),
        sa.CheckConstraint(f"({TERMINAL}) = (finished_at IS NOT NULL)", name=op.f("ck_missions_finished")),
        sa.CheckConstraint("status != 'failed' OR error IS NOT NULL", name=op.f("ck_missions_failure_explained")),
        sa.CheckConstraint(
            "(kind = 'mission' AND status = 'succeeded') = (success_probability IS NOT NULL)",
            name=op.f("ck_missions_success_iff_succeeded"),
        ),
        sa.CheckConstraint(success_complete, name=op.f("ck_missions_success_complete")),
        sa.CheckConstraint(KINDS_0003, name=op.f("ck_missions_kind")),
        sa.PrimaryKeyConstraint("id", name="pk_missions"),
    )
    op.create_index("ix_missions_created", "missions", ["created_at", "id"])
    op.create_index("ix_missions_status_created", "missions", ["status", "created_at", "id"])
    op.create_index("ix_missions_request_hash", "missions", ["request_hash", "status"])
    op.create_index("ix_missions_kind_created", "missions", ["kind", "created_at", "id"])
    op.create_index(
        "uq_missions_live_request_hash",
        "missions",
        ["request_hash"],
        unique=True,
        postgresql_where=sa.text(LIVE),
        sqlite_where=sa.text(LIVE),
    )
    op.create_table(
        "shards",
        sa.Column("id", sa.Integer(), autoincrement=True, nullable=False),
        sa.Column("mission_id", sa.String(32), nullable=False),
        sa.Column("number", sa.Integer(), nullable=False),
        sa.Column("run_start", sa.Integer(), nullable=False),
        sa.Column("run_stop", sa.Integer(), nullable=False),
        sa.Column("status", sa.String(16), server_default="queued", nullable=False),
        sa.Column("attempts", sa.Integer(), server_default="0", nullable=False),
        _timestamp("available_at", nullable=False),
        sa.Column("lease_owner", sa.String(100), nullable=True),
        sa.Column("lease_token", sa.String(32), nullable=True),
        *_timestamps("lease_expires_at", "heartbeat_at"),
        sa.Column("runs_done", sa.Integer(), server_default="0", nullable=False),
        sa.Column("compute_s", sa.Float(), nullable=True),
        sa.Column("last_error", sa.Text(), nullable=True),
        *_timestamps("started_at", "finished_at"),
        sa.Column("kind", sa.String(16), server_default="mission", nullable=False),
        sa.Column("unit", sa.JSON(), nullable=True),
        sa.Column("result", sa.JSON(), nullable=True),
        sa.CheckConstraint(f"status IN ({STATUSES})", name=op.f("ck_shards_status")),
        sa.CheckConstraint("run_start >= 0 AND run_stop > run_start", name=op.f("ck_shards_run_range")),
        sa.CheckConstraint("runs_done >= 0 AND runs_done <= run_stop - run_start", name=op.f("ck_shards_runs_done")),
        sa.CheckConstraint("attempts >= 0", name=op.f("ck_shards_attempts")),
        sa.CheckConstraint(LEASE_IFF_RUNNING, name=op.f("ck_shards_lease_iff_running")),
        sa.CheckConstraint(
            "status != 'succeeded' OR runs_done = run_stop - run_start", name=op.f("ck_shards_succeeded_complete")
        ),
        sa.CheckConstraint(f"({TERMINAL}) = (finished_at IS NOT NULL)", name=op.f("ck_shards_finished")),
        sa.CheckConstraint(KINDS_0003, name=op.f("ck_shards_kind")),
        sa.CheckConstraint("(kind = 'mission') = (unit IS NULL)", name=op.f("ck_shards_unit_iff_study")),
        sa.CheckConstraint(
            "status != 'succeeded' OR kind = 'mission' OR result IS NOT NULL", name=op.f("ck_shards_unit_result")
        ),
        sa.ForeignKeyConstraint(
            ["mission_id"], ["missions.id"], name="fk_shards_mission_id_missions", ondelete="CASCADE"
        ),
        sa.PrimaryKeyConstraint("id", name="pk_shards"),
        sa.UniqueConstraint("mission_id", "number", name="uq_shards_mission_id_number"),
    )
    op.create_index("ix_shards_status_available_at", "shards", ["status", "available_at", "id"])
    op.create_table(
        "samples",
        sa.Column("shard_id", sa.Integer(), nullable=False),
        sa.Column("runs", sa.Integer(), nullable=False),
        sa.Column("flight_time_min", sa.LargeBinary(), nullable=False),
        sa.Column("censored", sa.LargeBinary(), nullable=False),
        sa.CheckConstraint("runs >= 1", name=op.f("ck_samples_runs")),
        sa.ForeignKeyConstraint(["shard_id"], ["shards.id"], name="fk_samples_shard_id_shards", ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("shard_id", name="pk_samples"),
    )
    op.create_table(
        "results",
        sa.Column("mission_id", sa.String(32), nullable=False),
        sa.Column("result", sa.JSON(), nullable=False),
        _timestamp("created_at", nullable=False),
        sa.ForeignKeyConstraint(
            ["mission_id"], ["missions.id"], name="fk_results_mission_id_missions", ondelete="CASCADE"
        ),
        sa.PrimaryKeyConstraint("mission_id", name="pk_results"),
    )


def _tables(connection: sa.Connection, *names: str) -> list[sa.Table]:
    """The tables as they are in the database; a ``None`` written to a JSON column is SQL NULL."""
    metadata = sa.MetaData()
    tables = [sa.Table(name, metadata, autoload_with=connection) for name in names]
    for table in tables:
        for column in table.columns:
            if isinstance(column.type, sa.JSON):
                column.type = sa.JSON(none_as_null=True)
    return tables


# --- the copies ------------------------------------------------------------------------------


def _job_row(mission: sa.Row[Any], now: dt.datetime, study_units: dict[str, int]) -> dict[str, Any]:
    row = {name: getattr(mission, name) for name in ("id", "kind", "request_hash", "model_version", "request")}
    row.update({name: getattr(mission, name) for name in ("label", "status", "runs_total", "error")})
    if mission.kind != "mission":
        row["runs_total"] = max(1, study_units.get(mission.id, 0))  # a study unit of the older format is one run
    row.update({name: getattr(mission, name) for name in ("created_at", "started_at", "finished_at")})
    live_study = mission.kind != "mission" and mission.status in ("queued", "running")
    if live_study:
        row.update(
            status="failed", error=UPGRADED_STUDY, started_at=mission.started_at or mission.created_at, finished_at=now
        )
    summary = None
    if mission.status == "succeeded":
        summary = {}
        if mission.success_probability is not None:
            summary["success"] = {
                "required_duration_min": mission.success_required_duration_min,
                "probability": mission.success_probability,
                "ci95": [mission.success_ci95_low, mission.success_ci95_high],
            }
    row["summary"] = summary
    return row


def _unit_row(shard: sa.Row[Any], failed_jobs: set[str], now: dt.datetime) -> dict[str, Any]:
    mission = shard.kind == "mission"
    row = {name: getattr(shard, name) for name in ("id", "kind", "number", "status", "attempts", "available_at")}
    row.update({name: getattr(shard, name) for name in ("lease_owner", "lease_token", "lease_expires_at")})
    row.update({name: getattr(shard, name) for name in ("heartbeat_at", "runs_done", "compute_s", "last_error")})
    row.update({name: getattr(shard, name) for name in ("started_at", "finished_at")})
    row["job_id"] = shard.mission_id
    if mission:
        row["spec"] = {"first_run": shard.run_start, "stop_run": shard.run_stop}
        row["runs"] = shard.run_stop - shard.run_start
        row["result"] = {"runs": shard.run_stop - shard.run_start} if shard.status == "succeeded" else None
    else:
        row["spec"] = shard.unit
        row["runs"] = 1
        row["result"] = shard.result
    if shard.mission_id in failed_jobs and shard.status in ("queued", "running"):
        row.update(status="cancelled", finished_at=now, lease_owner=None, lease_token=None, lease_expires_at=None)
    return row


def upgrade() -> None:
    connection = op.get_bind()
    _create_jobs_schema()
    missions, shards, samples, results = _tables(connection, "missions", "shards", "samples", "results")
    jobs, units, payloads, job_results = _tables(connection, "jobs", "units", "unit_payloads", "job_results")
    failed_jobs: set[str] = set()
    now = dt.datetime.now(dt.UTC)
    study_units = dict(
        connection.execute(
            sa.select(shards.c.mission_id, sa.func.count())
            .where(shards.c.kind != "mission")
            .group_by(shards.c.mission_id)
        ).all()
    )
    for rows in _batches(connection, missions, "id"):
        copied = [_job_row(row, now, study_units) for row in rows]
        failed_jobs.update(r["id"] for r in copied if r["error"] == UPGRADED_STUDY)
        connection.execute(sa.insert(jobs), copied)
    for rows in _batches(connection, shards, "id"):
        connection.execute(sa.insert(units), [_unit_row(row, failed_jobs, now) for row in rows])
    for rows in _batches(connection, samples, "shard_id"):
        connection.execute(
            sa.insert(payloads),
            [{"unit_id": s.shard_id, "payload": _samples_payload(connection, shards, s)} for s in rows],
        )
    for rows in _batches(connection, results, "mission_id"):
        connection.execute(
            sa.insert(job_results),
            [{"job_id": r.mission_id, "result": r.result, "created_at": r.created_at} for r in rows],
        )
    for table in ("results", "samples", "shards", "missions"):
        op.drop_table(table)


def _samples_payload(connection: sa.Connection, shards: sa.Table, sample: sa.Row[Any]) -> bytes:
    start = connection.execute(sa.select(shards.c.run_start).where(shards.c.id == sample.shard_id)).scalar_one()
    return _npz(
        start=np.int64(start),
        flight_time_min=np.frombuffer(sample.flight_time_min, dtype="<f8"),
        censored=np.frombuffer(sample.censored, dtype=np.bool_),
    )


def downgrade() -> None:
    connection = op.get_bind()
    _create_missions_schema()
    jobs, units, payloads, job_results = _tables(connection, "jobs", "units", "unit_payloads", "job_results")
    missions, shards, samples, results = _tables(connection, "missions", "shards", "samples", "results")
    # Kinds the older release does not know, and study units of the newer format, have no place there.
    known = ("mission", "best-start", "year-scan", "group")
    kept: set[str] = set()
    for rows in _batches(connection, jobs, "id"):
        copied = []
        for job in rows:
            if job.kind not in known:
                continue
            kept.add(job.id)
            success = (job.summary or {}).get("success") if job.kind == "mission" else None
            copied.append(
                {
                    **{name: getattr(job, name) for name in ("id", "kind", "request_hash", "model_version", "request")},
                    **{name: getattr(job, name) for name in ("label", "status", "runs_total", "error")},
                    **{name: getattr(job, name) for name in ("created_at", "started_at", "finished_at")},
                    "success_required_duration_min": None if success is None else success["required_duration_min"],
                    "success_probability": None if success is None else success["probability"],
                    "success_ci95_low": None if success is None else success["ci95"][0],
                    "success_ci95_high": None if success is None else success["ci95"][1],
                }
            )
        if copied:
            connection.execute(sa.insert(missions), copied)
    for rows in _batches(connection, units, "id"):
        copied = []
        for unit in rows:
            if unit.job_id not in kept:
                continue
            mission = unit.kind == "mission"
            first = int(unit.spec["first_run"]) if mission else unit.number
            stop = int(unit.spec["stop_run"]) if mission else unit.number + 1
            copied.append(
                {
                    **{name: getattr(unit, name) for name in ("id", "kind", "number", "status", "attempts")},
                    **{name: getattr(unit, name) for name in ("available_at", "lease_owner", "lease_token")},
                    **{name: getattr(unit, name) for name in ("lease_expires_at", "heartbeat_at", "compute_s")},
                    **{name: getattr(unit, name) for name in ("last_error", "started_at", "finished_at")},
                    "mission_id": unit.job_id,
                    "run_start": first,
                    "run_stop": stop,
                    "runs_done": unit.runs_done if mission else min(unit.runs_done, 1),
                    "unit": None if mission else unit.spec,
                    "result": None if mission else unit.result,
                }
            )
        if copied:
            connection.execute(sa.insert(shards), copied)
    mission_units = sa.select(units.c.id).where(units.c.kind == "mission", units.c.job_id.in_(sa.select(missions.c.id)))
    for rows in _batches(connection, payloads, "unit_id"):
        copied = []
        for row in rows:
            if connection.execute(mission_units.where(units.c.id == row.unit_id)).first() is None:
                continue
            with np.load(io.BytesIO(row.payload), allow_pickle=False) as archive:
                minutes = np.ascontiguousarray(archive["flight_time_min"], dtype="<f8")
                censored = np.ascontiguousarray(archive["censored"], dtype=np.bool_)
            copied.append(
                {
                    "shard_id": row.unit_id,
                    "runs": int(minutes.size),
                    "flight_time_min": minutes.tobytes(),
                    "censored": censored.tobytes(),
                }
            )
        if copied:
            connection.execute(sa.insert(samples), copied)
    for rows in _batches(connection, job_results, "job_id"):
        copied = [
            {"mission_id": r.job_id, "result": r.result, "created_at": r.created_at} for r in rows if r.job_id in kept
        ]
        if copied:
            connection.execute(sa.insert(results), copied)
    for table in ("job_results", "unit_payloads", "units", "jobs"):
        op.drop_table(table)
