"""``sortie climate list | show NAME | add FILE``: climate records, built-in and stored.

Stored records live in the configured database (``SORTIE_DATABASE_URL``), as for the service;
``add`` reads a record as JSON or TOML (by the file's suffix, JSON otherwise) and applies the
migrations first, so it works on a new database file.
"""

from __future__ import annotations

import argparse
import json
import sys
import tomllib
from pathlib import Path

from pydantic import ValidationError

from sortie.commands.requests import EXIT_INVALID, describe_validation_error


def _store():
    from app.climates import ClimateStore
    from app.db import create_db_engine, upgrade
    from app.settings import load_settings

    engine = create_db_engine(load_settings())
    upgrade(engine)
    return ClimateStore(engine)


def climate_list(_args: argparse.Namespace) -> int:
    store = _store()
    builtin, stored = store.names()
    for name in builtin:
        print(f"{name}  (built-in)  {store.get(name).description}")
    for name in stored:
        print(f"{name}  {store.get(name).description}")
    return 0


def climate_show(args: argparse.Namespace) -> int:
    from app.climates import UnknownClimate

    try:
        record = _store().get(args.name)
    except UnknownClimate:
        print(f"sortie climate show: no climate {args.name!r}", file=sys.stderr)
        return 1
    print(json.dumps(record.model_dump(mode="json"), indent=2, ensure_ascii=False))
    return 0


def climate_add(args: argparse.Namespace) -> int:
    from app.climates import ClimateConflict
    from simcore.climates import ClimateRecord

    path = Path(args.file)
    try:
        text = path.read_text()
        data = tomllib.loads(text) if path.suffix == ".toml" else json.loads(text)
    except OSError as err:
        print(f"sortie climate add: cannot read {args.file!r}: {err.strerror}", file=sys.stderr)
        return EXIT_INVALID
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as err:
        what = "TOML" if path.suffix == ".toml" else "JSON"
        print(f"sortie climate add: {args.file!r} is not valid {what}: {err}", file=sys.stderr)
        return EXIT_INVALID
    try:
        record = ClimateRecord.model_validate(data)
    except ValidationError as err:
        print(describe_validation_error(err).replace("invalid request", "invalid climate record"), file=sys.stderr)
        return EXIT_INVALID
    try:
        created = _store().add(record)
    except ClimateConflict as err:
        print(f"sortie climate add: {err}", file=sys.stderr)
        return 1
    print(f"{record.name}: {'stored' if created else 'already stored, unchanged'}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("climate", help="climate records: list, show, add")
    actions = parser.add_subparsers(dest="action", required=True, metavar="ACTION")
    actions.add_parser("list", help="built-in and stored records").set_defaults(handler=climate_list)
    show = actions.add_parser("show", help="a record, as JSON in the form add and the API take")
    show.add_argument("name")
    show.set_defaults(handler=climate_show)
    add = actions.add_parser("add", help="store a record (JSON or TOML); a name is taken once")
    add.add_argument("file")
    add.set_defaults(handler=climate_add)
