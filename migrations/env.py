"""Alembic environment: runs on the connection the service hands over, or on SORTIE_DATABASE_URL."""

from __future__ import annotations

from typing import Any

from alembic import context
from alembic.runtime.migration import MigrationContext
from sqlalchemy import Connection

from app.db import create_db_engine, sqlite_foreign_keys_off
from app.models import Base
from app.settings import load_settings


def _check_foreign_keys(ctx: MigrationContext, step: Any, **_: Any) -> None:
    """SQLite: foreign keys are off while migrations rebuild tables; prove nothing dangles before the step commits."""
    assert ctx.connection is not None
    dangling = ctx.connection.exec_driver_sql("PRAGMA foreign_key_check").all()
    if dangling:
        raise RuntimeError(f"migration {step} left rows whose foreign keys match nothing: {dangling[:5]}")


def _run(connection: Connection) -> None:
    sqlite = connection.dialect.name == "sqlite"
    context.configure(
        connection=connection,
        target_metadata=Base.metadata,
        render_as_batch=sqlite,
        compare_type=True,
        # Called inside each migration's transaction (SQLite runs one transaction per migration).
        on_version_apply=[_check_foreign_keys] if sqlite else [],
    )
    with context.begin_transaction():
        context.run_migrations()


def run_migrations_online() -> None:
    connection = context.config.attributes.get("connection")
    if connection is not None:
        _run(connection)
        return
    engine = create_db_engine(load_settings())
    with engine.connect() as own_connection, sqlite_foreign_keys_off(own_connection):
        _run(own_connection)
        own_connection.commit()
    engine.dispose()


if context.is_offline_mode():
    raise SystemExit("offline (--sql) migrations are not supported; run `sortie db upgrade`")
run_migrations_online()
