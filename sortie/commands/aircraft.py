"""``sortie aircraft list | show NAME | check FILE | add FILE``: the built-in and stored aircraft records."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from pydantic import ValidationError

from simcore import records
from simcore.aircraft.performance import PerformanceRecord, performance_aircraft
from sortie.commands.requests import EXIT_INVALID, describe_validation_error

#: Exit status when the record or the database is missing.
EXIT_NOT_FOUND = 1


def _store():
    """The configured database's record store (migrated to the head), or None when it cannot be opened."""
    from app.aircraft_store import AircraftStore
    from app.db import create_db_engine, upgrade
    from app.settings import SettingsError, load_settings

    try:
        settings = load_settings()
    except SettingsError as err:
        print(f"sortie aircraft: {err}", file=sys.stderr)
        return None
    engine = create_db_engine(settings)
    upgrade(engine)
    return AircraftStore(engine)


def _read(path: str) -> PerformanceRecord | None:
    text = sys.stdin.read() if path == "-" else Path(path).read_text()
    try:
        return records.parse_record_text(text, path)
    except ValidationError as err:
        print(f"sortie aircraft: {describe_validation_error(err).replace('request', 'record', 1)}", file=sys.stderr)
    except ValueError as err:
        print(f"sortie aircraft: {err}", file=sys.stderr)
    return None


def list_records(_args: argparse.Namespace) -> int:
    entries = records.builtin_listing()
    store = _store()
    if store is not None:
        entries += store.listing()
    for e in entries:
        where = "built-in" if e["builtin"] else "stored"
        print(f"{e['name']:<24} {e['kind']:<12} {where:<9} {e['description']}")
    return 0


def show(args: argparse.Namespace) -> int:
    if args.name in records.builtin_names():
        print(json.dumps(records.builtin_form(args.name), indent=2, default=str))
        return 0
    store = _store()
    content = None if store is None else store.content(args.name)
    if content is None:
        print(f"sortie aircraft show: no aircraft record {args.name!r}", file=sys.stderr)
        return EXIT_NOT_FOUND
    print(json.dumps(content, indent=2))
    return 0


def check(args: argparse.Namespace) -> int:
    record = _read(args.file)
    if record is None:
        return EXIT_INVALID
    ac = performance_aircraft(record)
    power, cl = ac.electric_power_w(record.cruise_airspeed_ms, 1.225, 9.80665)
    print(f"{record.name}: valid; level power at {record.cruise_airspeed_ms:g} m/s, sea level: "
          f"{power:.1f} W (C_L {cl:.3f}); content {record.content_hash()}")  # fmt: skip
    return 0


def add(args: argparse.Namespace) -> int:
    from app.aircraft_store import NameTaken

    record = _read(args.file)
    if record is None:
        return EXIT_INVALID
    store = _store()
    if store is None:
        return EXIT_NOT_FOUND
    try:
        created = store.add(record)
    except NameTaken as err:
        print(f"sortie aircraft add: {err}", file=sys.stderr)
        return EXIT_INVALID
    print(f"{record.name}: {'stored' if created else 'already stored, same content'} ({record.content_hash()})")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("aircraft", help="aircraft records: list, show, check and add")
    commands = p.add_subparsers(dest="aircraft_command", required=True, metavar="COMMAND")
    commands.add_parser("list", help="built-in and stored records").set_defaults(handler=list_records)
    s = commands.add_parser("show", help="a record in the form add takes (JSON)")
    s.add_argument("name")
    s.set_defaults(handler=show)
    c = commands.add_parser("check", help="validate a performance record (JSON or TOML) without storing it")
    c.add_argument("file", help="record file, or - for stdin")
    c.set_defaults(handler=check)
    a = commands.add_parser("add", help="store a performance record under its name (once)")
    a.add_argument("file", help="record file, or - for stdin")
    a.set_defaults(handler=add)
