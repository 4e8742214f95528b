"""Studies as jobs: a ``kind`` on missions and shards, a study shard's work unit and its result.

Revision ID: 0003
Revises: 0002
Create Date: 2026-12-15
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0003"
down_revision: str | None = "0002"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

KINDS = "kind IN ('mission', 'best-start', 'year-scan', 'group')"
SUCCESS_IFF_SUCCEEDED_0002 = "(status = 'succeeded') = (success_probability IS NOT NULL)"
SUCCESS_IFF_SUCCEEDED = "(kind = 'mission' AND status = 'succeeded') = (success_probability IS NOT NULL)"
UNIT_IFF_STUDY = "(kind = 'mission') = (unit IS NULL)"
UNIT_RESULT = "status != 'succeeded' OR kind = 'mission' OR result IS NOT NULL"


def upgrade() -> None:
    # Existing rows are missions: the server default fills the new column in.
    # SQLite cannot change a table's constraints: batch mode rebuilds it (app.db turns foreign keys off for that).
    with op.batch_alter_table("missions") as batch:
        batch.add_column(sa.Column("kind", sa.String(length=16), server_default="mission", nullable=False))
        batch.drop_constraint(op.f("ck_missions_success_iff_succeeded"), type_="check")
        batch.create_check_constraint(op.f("ck_missions_success_iff_succeeded"), SUCCESS_IFF_SUCCEEDED)
        batch.create_check_constraint(op.f("ck_missions_kind"), KINDS)
        batch.create_index("ix_missions_kind_created", ["kind", "created_at", "id"])
    with op.batch_alter_table("shards") as batch:
        batch.add_column(sa.Column("kind", sa.String(length=16), server_default="mission", nullable=False))
        batch.add_column(sa.Column("unit", sa.JSON(), nullable=True))
        batch.add_column(sa.Column("result", sa.JSON(), nullable=True))
        batch.create_check_constraint(op.f("ck_shards_kind"), KINDS)
        batch.create_check_constraint(op.f("ck_shards_unit_iff_study"), UNIT_IFF_STUDY)
        batch.create_check_constraint(op.f("ck_shards_unit_result"), UNIT_RESULT)


def downgrade() -> None:
    # Studies have no place in the older schema. Deleted row by row, child tables first: on
    # SQLite foreign keys (and so their cascades) are off during a migration.
    studies = "SELECT id FROM missions WHERE kind != 'mission'"
    op.execute(f"DELETE FROM results WHERE mission_id IN ({studies})")
    op.execute("DELETE FROM shards WHERE kind != 'mission'")
    op.execute("DELETE FROM missions WHERE kind != 'mission'")
    with op.batch_alter_table("shards") as batch:
        batch.drop_constraint(op.f("ck_shards_unit_result"), type_="check")
        batch.drop_constraint(op.f("ck_shards_unit_iff_study"), type_="check")
        batch.drop_constraint(op.f("ck_shards_kind"), type_="check")
        batch.drop_column("result")
        batch.drop_column("unit")
        batch.drop_column("kind")
    with op.batch_alter_table("missions") as batch:
        batch.drop_index("ix_missions_kind_created")
        batch.drop_constraint(op.f("ck_missions_kind"), type_="check")
        batch.drop_constraint(op.f("ck_missions_success_iff_succeeded"), type_="check")
        batch.create_check_constraint(op.f("ck_missions_success_iff_succeeded"), SUCCESS_IFF_SUCCEEDED_0002)
        batch.drop_column("kind")
