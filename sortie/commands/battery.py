"""``sortie battery fit``: Tremblay parameters from a cell's datasheet points (Tremblay & Dessaint 2009)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from pydantic import ValidationError

from simcore.batteries import DatasheetPoints, fit_tremblay
from sortie.commands.requests import EXIT_INVALID, describe_validation_error


def fit(args: argparse.Namespace) -> int:
    text = sys.stdin.read() if args.points == "-" else Path(args.points).read_text()
    try:
        points = DatasheetPoints.model_validate_json(text)
    except ValidationError as err:
        print(f"sortie battery fit: {describe_validation_error(err)}", file=sys.stderr)
        return EXIT_INVALID
    params = fit_tremblay(points)
    print(json.dumps({"tremblay": params.model_dump()}, indent=2))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("battery", help="battery packs: fit Tremblay parameters to a datasheet")
    commands = p.add_subparsers(dest="battery_command", required=True, metavar="COMMAND")
    f = commands.add_parser(
        "fit",
        help="Tremblay parameters from datasheet points",
        description=(
            "Read a JSON of full_voltage_v, exponential_voltage_v, exponential_capacity_ah, nominal_voltage_v, "
            "nominal_capacity_ah, capacity_ah, r_ohm, current_a (and optionally charge_voltage_v) and print "
            '{"tremblay": {...}}, ready for an aircraft record\'s battery block.'
        ),
    )
    f.add_argument("points", help="datasheet points JSON, or - for stdin")
    f.set_defaults(handler=fit)
