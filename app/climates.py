"""Stored climate records: named once, never changed; and inlining them into mission requests.

A record (:class:`simcore.climates.ClimateRecord`) is kept in the ``climates`` table under its
name. Adding the same content under the same name again changes nothing; other content under a
taken name (or a built-in one) is refused. A request that names a stored record gets the record
inlined before it is hashed and queued, so the request hash covers the record's content and the
workers compute from the request alone.
"""

from __future__ import annotations

import datetime as dt

from sqlalchemy import Engine, insert, select

from app.db import write_transaction
from app.models import climates
from simcore.climates import ClimateRecord, builtin_names, builtin_record
from simcore.request import MissionRequest


class ClimateConflict(Exception):
    """The name is taken by a record with other content."""


class UnknownClimate(KeyError):
    """No built-in or stored record of that name."""


def _utc_now() -> dt.datetime:
    return dt.datetime.now(dt.UTC)


class ClimateStore:
    """The built-in records and those of the ``climates`` table."""

    def __init__(self, engine: Engine) -> None:
        self.engine = engine

    def names(self) -> tuple[list[str], list[str]]:
        """(built-in names, stored names), each sorted."""
        with self.engine.connect() as connection:
            stored = connection.execute(select(climates.c.name).order_by(climates.c.name)).scalars().all()
        return builtin_names(), list(stored)

    def get(self, name: str) -> ClimateRecord:
        """The record ``name``, built-in or stored; :class:`UnknownClimate` if there is none."""
        if name in builtin_names():
            return builtin_record(name)
        with self.engine.connect() as connection:
            content = connection.execute(select(climates.c.content).where(climates.c.name == name)).scalar()
        if content is None:
            raise UnknownClimate(name)
        return ClimateRecord.model_validate(content)

    def add(self, record: ClimateRecord) -> bool:
        """Store ``record``; True if it is new, False if the very same record was there.

        Raises
        ------
        ClimateConflict
            When the name is built-in or taken by other content.
        """
        if record.name in builtin_names():
            if builtin_record(record.name).content_hash() == record.content_hash():
                return False
            raise ClimateConflict(f"climate {record.name!r} is a built-in record with other content")
        digest = record.content_hash()
        with write_transaction(self.engine) as connection:
            existing = connection.execute(
                select(climates.c.content_hash).where(climates.c.name == record.name)
            ).scalar()
            if existing is not None:
                if existing == digest:
                    return False
                raise ClimateConflict(
                    f"climate {record.name!r} already exists with other content; records never change: "
                    "store the new version under a new name"
                )
            connection.execute(
                insert(climates).values(
                    name=record.name,
                    content=record.model_dump(mode="json"),
                    content_hash=digest,
                    created_at=_utc_now(),
                )
            )
        return True


def with_stored_climate(request: MissionRequest, store: ClimateStore) -> MissionRequest:
    """``request`` with a stored ``location.climate`` name replaced by the record's content.

    Built-in names, inline records and null are left as they are.

    Raises
    ------
    UnknownClimate
        For a name that is neither built-in nor stored.
    """
    name = request.location.climate
    if not isinstance(name, str) or name in builtin_names():
        return request
    return request.with_overrides(location={"climate": store.get(name).model_dump(mode="json")})
