"""The migrations build exactly the schema of ``app.models``, on both backends, and revert cleanly."""

from __future__ import annotations

from alembic.autogenerate import compare_metadata
from alembic.runtime.migration import MigrationContext
from sqlalchemy import Engine, inspect

from app.db import current_revision, downgrade, head_revision, upgrade
from app.models import Base


def test_upgraded_schema_equals_the_models(engine: Engine) -> None:
    assert current_revision(engine) == head_revision()
    with engine.connect() as conn:
        context = MigrationContext.configure(conn, opts={"compare_type": True, "compare_server_default": True})
        assert compare_metadata(context, Base.metadata) == []


def test_check_constraints_and_partial_index_match_the_models(engine: Engine) -> None:
    # Autogenerate compares neither CHECK constraints nor index predicates: compare them directly.
    inspector = inspect(engine)
    for table in Base.metadata.sorted_tables:
        declared = {c.name for c in table.constraints if c.__class__.__name__ == "CheckConstraint"}
        assert {c["name"] for c in inspector.get_check_constraints(table.name)} == declared, table.name
    (live,) = [ix for ix in inspector.get_indexes("missions") if ix["name"] == "uq_missions_live_request_hash"]
    assert live["unique"]
    where = live["dialect_options"].get(f"{engine.dialect.name}_where")
    assert "queued" in str(where) and "running" in str(where)


def test_upgrade_is_idempotent_and_downgrade_removes_everything(engine: Engine) -> None:
    upgrade(engine)
    assert current_revision(engine) == head_revision()
    downgrade(engine, "base")
    assert set(inspect(engine).get_table_names()) == {"alembic_version"}
    upgrade(engine)
    assert set(inspect(engine).get_table_names()) == {*Base.metadata.tables, "alembic_version"}
