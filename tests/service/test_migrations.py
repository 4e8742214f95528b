"""The migrations build exactly the schema of ``app.models``, on both backends, and revert cleanly."""

from __future__ import annotations

from pathlib import Path

import pytest
from alembic.autogenerate import compare_metadata
from alembic.runtime.migration import MigrationContext
from sqlalchemy import Engine, func, insert, inspect, select, text

from app.db import create_db_engine, current_revision, downgrade, head_revision, upgrade
from app.models import Base, missions, results, samples, shards
from app.queue import MissionQueue
from app.settings import Settings
from tests.service.conftest import drain, make_settings, small_request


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


def _counts(engine: Engine) -> dict[str, int]:
    with engine.connect() as conn:
        return {name: conn.execute(select(func.count()).select_from(table)).scalar_one() for name, table in _DATA}


_DATA = (("missions", missions), ("shards", shards), ("samples", samples), ("results", results))
_SUMMARY = ("success_required_duration_min", "success_probability", "success_ci95_low", "success_ci95_high")


def test_0002_keeps_existing_data_fills_in_success_and_reverts(engine: Engine, settings: Settings) -> None:
    queue = MissionQueue(engine, settings)
    finished = queue.submit(small_request(runs=6, clouds={"enabled": True})).mission.id
    drain(settings)
    queued = queue.submit(small_request(runs=6, seed=2)).mission.id
    expected = queue.result(finished)["success"]
    before = _counts(engine)
    assert before == {"missions": 2, "shards": 4, "samples": 2, "results": 1}

    downgrade(engine, "0001")
    assert current_revision(engine) == "0001"
    inspector = inspect(engine)
    assert not set(_SUMMARY) & {c["name"] for c in inspector.get_columns("missions")}
    assert not {"ck_missions_success_iff_succeeded", "ck_missions_success_complete"} & {
        c["name"] for c in inspector.get_check_constraints("missions")
    }
    # Rebuilding the missions table (SQLite) must not cascade into its shards, samples and results.
    assert _counts(engine) == before

    upgrade(engine)
    assert _counts(engine) == before
    if engine.dialect.name == "sqlite":
        with engine.connect() as conn:  # the pooled connection the migration used has them on again
            assert conn.execute(text("PRAGMA foreign_keys")).scalar() == 1
    summary = queue.get(finished).success
    assert summary is not None and summary.model_dump(mode="json") == expected
    assert queue.get(queued).success is None
    assert queue.result(finished)["success"] == expected
    # The queue goes on working on the migrated rows: the queued mission finishes with its summary.
    drain(settings)
    assert queue.get(queued).success.model_dump(mode="json") == queue.result(queued)["success"]


def test_sqlite_migration_that_would_leave_dangling_rows_is_rolled_back(tmp_path: Path) -> None:
    settings = make_settings(f"sqlite:///{tmp_path / 'sortie.db'}")
    engine = create_db_engine(settings)
    upgrade(engine, "0001")
    with engine.connect() as conn:
        conn.connection.driver_connection.execute("PRAGMA foreign_keys=OFF")
        with conn.begin():
            conn.execute(insert(samples).values(shard_id=12345, runs=1, flight_time_min=b"\0" * 8, censored=b"\0"))
        conn.connection.driver_connection.execute("PRAGMA foreign_keys=ON")
    with pytest.raises(RuntimeError, match="foreign keys match nothing"):
        upgrade(engine)
    assert current_revision(engine) == "0001"
    assert "success_probability" not in {c["name"] for c in inspect(engine).get_columns("missions")}
    with engine.connect() as conn:
        assert conn.execute(text("PRAGMA foreign_keys")).scalar() == 1
    engine.dispose()
