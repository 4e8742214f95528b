"""Success summary on the mission row, filled in from the stored results of succeeded missions.

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-15
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0002"
down_revision: str | None = "0001"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

COLUMNS = ("success_required_duration_min", "success_probability", "success_ci95_low", "success_ci95_high")
SUCCESS_IFF_SUCCEEDED = "(status = 'succeeded') = (success_probability IS NOT NULL)"
SUCCESS_COMPLETE = " AND ".join(
    f"(success_probability IS NULL) = ({column} IS NULL)"
    for column in ("success_required_duration_min", "success_ci95_low", "success_ci95_high")
)

#: Results read per round trip while filling in the summaries.
BATCH = 500

missions = sa.table("missions", sa.column("id", sa.String), *(sa.column(name, sa.Float) for name in COLUMNS))
results = sa.table("results", sa.column("mission_id", sa.String), sa.column("result", sa.JSON))


def _fill_in_from_results() -> None:
    connection = op.get_bind()
    after = ""
    while True:
        rows = connection.execute(
            sa.select(results.c.mission_id, results.c.result)
            .where(results.c.mission_id > after)
            .order_by(results.c.mission_id)
            .limit(BATCH)
        ).all()
        if not rows:
            return
        for mission_id, result in rows:
            success = result["success"]
            low, high = success["ci95"]
            connection.execute(
                sa.update(missions)
                .where(missions.c.id == mission_id)
                .values(
                    success_required_duration_min=success["required_duration_min"],
                    success_probability=success["probability"],
                    success_ci95_low=low,
                    success_ci95_high=high,
                )
            )
        after = rows[-1].mission_id


def upgrade() -> None:
    for name in COLUMNS:
        op.add_column("missions", sa.Column(name, sa.Float(), nullable=True))
    _fill_in_from_results()
    # SQLite cannot add a constraint to a table: batch mode rebuilds it (app.db turns foreign keys off for that).
    with op.batch_alter_table("missions") as batch:
        batch.create_check_constraint(op.f("ck_missions_success_iff_succeeded"), SUCCESS_IFF_SUCCEEDED)
        batch.create_check_constraint(op.f("ck_missions_success_complete"), SUCCESS_COMPLETE)


def downgrade() -> None:
    with op.batch_alter_table("missions") as batch:
        batch.drop_constraint(op.f("ck_missions_success_complete"), type_="check")
        batch.drop_constraint(op.f("ck_missions_success_iff_succeeded"), type_="check")
        for name in COLUMNS:
            batch.drop_column(name)
