"""Missions, shards, per-shard samples, results and worker heartbeats.

Revision ID: 0001
Revises:
Create Date: 2026-12-14
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0001"
down_revision: str | None = None
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

STATUSES = "'queued', 'running', 'succeeded', 'failed', 'cancelled'"
LIVE = "status IN ('queued', 'running')"
TERMINAL = "status IN ('succeeded', 'failed', 'cancelled')"


def _timestamp(name: str, nullable: bool) -> sa.Column:
    return sa.Column(name, sa.DateTime(timezone=True), nullable=nullable)


def upgrade() -> None:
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
        _timestamp("started_at", nullable=True),
        _timestamp("finished_at", nullable=True),
        sa.CheckConstraint(f"status IN ({STATUSES})", name=op.f("ck_missions_status")),
        sa.CheckConstraint("runs_total >= 1", name=op.f("ck_missions_runs_total")),
        sa.CheckConstraint(
            "status IN ('queued', 'cancelled') OR started_at IS NOT NULL", name=op.f("ck_missions_started")
        ),
        sa.CheckConstraint(f"({TERMINAL}) = (finished_at IS NOT NULL)", name=op.f("ck_missions_finished")),
        sa.CheckConstraint("status != 'failed' OR error IS NOT NULL", name=op.f("ck_missions_failure_explained")),
        sa.PrimaryKeyConstraint("id", name="pk_missions"),
    )
    op.create_index("ix_missions_created", "missions", ["created_at", "id"])
    op.create_index("ix_missions_status_created", "missions", ["status", "created_at", "id"])
    op.create_index("ix_missions_request_hash", "missions", ["request_hash", "status"])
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
        _timestamp("lease_expires_at", nullable=True),
        _timestamp("heartbeat_at", nullable=True),
        sa.Column("runs_done", sa.Integer(), server_default="0", nullable=False),
        sa.Column("compute_s", sa.Float(), nullable=True),
        sa.Column("last_error", sa.Text(), nullable=True),
        _timestamp("started_at", nullable=True),
        _timestamp("finished_at", nullable=True),
        sa.CheckConstraint(f"status IN ({STATUSES})", name=op.f("ck_shards_status")),
        sa.CheckConstraint("run_start >= 0 AND run_stop > run_start", name=op.f("ck_shards_run_range")),
        sa.CheckConstraint("runs_done >= 0 AND runs_done <= run_stop - run_start", name=op.f("ck_shards_runs_done")),
        sa.CheckConstraint("attempts >= 0", name=op.f("ck_shards_attempts")),
        sa.CheckConstraint(
            "(status = 'running') = (lease_token IS NOT NULL AND lease_owner IS NOT NULL "
            "AND lease_expires_at IS NOT NULL)",
            name=op.f("ck_shards_lease_iff_running"),
        ),
        sa.CheckConstraint(
            "status != 'succeeded' OR runs_done = run_stop - run_start", name=op.f("ck_shards_succeeded_complete")
        ),
        sa.CheckConstraint(f"({TERMINAL}) = (finished_at IS NOT NULL)", name=op.f("ck_shards_finished")),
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

    op.create_table(
        "workers",
        sa.Column("id", sa.String(100), nullable=False),
        sa.Column("hostname", sa.String(255), nullable=False),
        sa.Column("pid", sa.Integer(), nullable=False),
        _timestamp("started_at", nullable=False),
        _timestamp("heartbeat_at", nullable=False),
        sa.PrimaryKeyConstraint("id", name="pk_workers"),
    )
    op.create_index("ix_workers_heartbeat_at", "workers", ["heartbeat_at"])


def downgrade() -> None:
    for table in ("workers", "results", "samples", "shards", "missions"):
        op.drop_table(table)
