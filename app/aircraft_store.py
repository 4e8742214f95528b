"""Stored aircraft records (the ``aircraft_records`` table): named once, never changed.

The built-in records come from ``simcore/data/aircraft``; stored ones are performance records
posted by users. A name is taken once: posting it again with the same content is a no-op, with
other content a conflict. Requests that name a stored record carry its content from validation on
(:func:`simcore.records.set_stored_lookup`), so workers never read this table.
"""

from __future__ import annotations

import datetime as dt
from typing import Any

import sqlalchemy as sa
from sqlalchemy.engine import Engine
from sqlalchemy.exc import IntegrityError, SQLAlchemyError

from app.db import write_transaction
from app.models import AircraftRecordRow
from simcore import records
from simcore.aircraft.performance import PerformanceRecord

TABLE = AircraftRecordRow.__table__


class NameTaken(Exception):
    """The name is built in or stored with other content."""


class AircraftStore:
    """The records of one database."""

    def __init__(self, engine: Engine) -> None:
        self.engine = engine

    def content(self, name: str) -> dict[str, Any] | None:
        """The stored record's content, or None (also when the table cannot be read)."""
        try:
            with self.engine.connect() as conn:
                row = conn.execute(sa.select(TABLE.c.content).where(TABLE.c.name == name)).first()
        except SQLAlchemyError:
            return None
        return None if row is None else dict(row.content)

    def listing(self) -> list[dict[str, Any]]:
        """Name, kind, hash and description of every stored record, by name (none when the table cannot be read)."""
        try:
            with self.engine.connect() as conn:
                rows = conn.execute(sa.select(TABLE).order_by(TABLE.c.name)).all()
        except SQLAlchemyError:
            return []
        return [
            {"name": r.name, "kind": r.kind, "builtin": False, "description": r.content.get("description", ""),
             "content_hash": r.content_hash}
            for r in rows
        ]  # fmt: skip

    def add(self, record: PerformanceRecord) -> bool:
        """Store ``record``; True when new, False when the same content was already there.

        Raises
        ------
        NameTaken
            When the name is built in, or stored with other content.
        """
        if record.name in records.builtin_names():
            raise NameTaken(f"{record.name!r} is a built-in aircraft record")
        content = record.model_dump(mode="json")
        digest = record.content_hash()
        try:
            with write_transaction(self.engine) as conn:
                conn.execute(
                    sa.insert(TABLE).values(
                        name=record.name,
                        kind=records.PERFORMANCE,
                        content=content,
                        content_hash=digest,
                        created_at=dt.datetime.now(dt.UTC),
                    )
                )
        except IntegrityError:
            existing = self.content(record.name)
            if existing is not None and PerformanceRecord.model_validate(existing).content_hash() == digest:
                return False
            raise NameTaken(f"{record.name!r} is taken by another record; a new version needs a new name") from None
        return True
