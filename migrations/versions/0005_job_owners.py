"""Owners of jobs: who waits for a job, under which label; units carry their job's first owner.

``job_owners`` records every client (an API key's id) that submitted a job; identical requests
share one job, so a job may have several. ``units.owner`` is the job's first owner, which the
claim's fair order counts. Every existing job gets one owner row, the anonymous owner (jobs were
not owned before), with the job's label and creation time; the units' owner column defaults to
the anonymous owner, so SQLite adds it without rebuilding the table.

Revision ID: 0005
Revises: 0004
Create Date: 2026-12-15
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0005"
down_revision: str | None = "0004"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

ANONYMOUS = "anonymous"

jobs = sa.table("jobs", sa.column("id"), sa.column("label"), sa.column("created_at"))
job_owners = sa.table(
    "job_owners", sa.column("job_id"), sa.column("owner"), sa.column("label"), sa.column("created_at")
)


def upgrade() -> None:
    op.create_table(
        "job_owners",
        sa.Column("job_id", sa.String(32), nullable=False),
        sa.Column("owner", sa.String(64), nullable=False),
        sa.Column("label", sa.String(500), nullable=True),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("withdrawn_at", sa.DateTime(timezone=True), nullable=True),
        sa.ForeignKeyConstraint(["job_id"], ["jobs.id"], name="fk_job_owners_job_id_jobs", ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("job_id", "owner", name="pk_job_owners"),
    )
    op.create_index("ix_job_owners_owner", "job_owners", ["owner", "job_id"])
    op.execute(
        job_owners.insert().from_select(
            ["job_id", "owner", "label", "created_at"],
            sa.select(jobs.c.id, sa.literal(ANONYMOUS), jobs.c.label, jobs.c.created_at),
        )
    )
    op.add_column("units", sa.Column("owner", sa.String(64), server_default=ANONYMOUS, nullable=False))


def downgrade() -> None:
    with op.batch_alter_table("units") as batch:
        batch.drop_column("owner")
    op.drop_index("ix_job_owners_owner", table_name="job_owners")
    op.drop_table("job_owners")
