"""``sortie battery``: Tremblay parameters from a cell's datasheet points, and the built-in cell library.

docs/model.md §5 ("Battery packs of aircraft records").
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from pydantic import ValidationError

from simcore.records.battery_pack import (
    DatasheetPoints,
    FitError,
    cell_library,
    cell_summary,
    find_cell,
    fit_residuals_mv,
    fit_tremblay,
)
from sortie.commands.requests import EXIT_INVALID, describe_validation_error


def fit(args: argparse.Namespace) -> int:
    text = sys.stdin.read() if args.points == "-" else Path(args.points).read_text()
    try:
        points = DatasheetPoints.model_validate_json(text)
        params = fit_tremblay(points)
    except ValidationError as err:
        print(f"sortie battery fit: {describe_validation_error(err)}", file=sys.stderr)
        return EXIT_INVALID
    except FitError as err:
        print(f"sortie battery fit: {err}", file=sys.stderr)
        return EXIT_INVALID
    full, exponential, nominal = fit_residuals_mv(points, params)
    # The residuals go to stderr so that stdout stays a battery block ready to paste.
    worst = max(map(abs, (full, exponential, nominal)))
    print(
        f"the fitted curve at {points.current_a:g} A passes the points within {worst:.3f} mV "
        f"(full {full:+.3f}, exponential {exponential:+.3f}, nominal {nominal:+.3f})",
        file=sys.stderr,
    )
    # The charger's gains as the engines take them (the study's loop gain for this resistance).
    gains = params.params()
    block = {**params.model_dump(), "kp_a_per_v": gains.kp_a_per_v, "ki_a_per_vs": gains.ki_a_per_vs}
    print(json.dumps({"tremblay": block}, indent=2))
    return 0


def cells(args: argparse.Namespace) -> int:
    if args.name is not None:
        name = find_cell(args.name)
        if name is None:
            known = ", ".join(sorted(cell_library()))
            print(f"sortie battery cells: unknown cell {args.name!r}; known: {known}", file=sys.stderr)
            return EXIT_INVALID
        summaries = [cell_summary(name)]
    else:
        summaries = [cell_summary(name) for name in sorted(cell_library())]
    if args.json:
        print(json.dumps(summaries if args.name is None else summaries[0], indent=2))
        return 0
    for s in summaries:
        t = s["tremblay"]
        pad = " " * 13
        print(
            f"{s['name']:<12} {s['description']}\n"
            f"{pad}{s['chemistry']}, {s['nominal_voltage_v']:g} V, {s['capacity_ah']:g} Ah, "
            f"charge {s['charge_voltage_v']:g} V, cut-off {s['cutoff_voltage_v']:g} V; "
            f"{s['usable_energy_wh']:.2f} Wh at 0.2 C\n"
            f"{pad}E0 {t['e0_v']:.4f} V, K {t['k_v_per_ah']:.5f} V/Ah, A {t['a_v']:.4f} V, "
            f"B {t['b_per_ah']:.4f} /Ah, R {t['r_ohm']:g} ohm\n"
            f"{pad}source: {s['source']}"
        )
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("battery", help="battery packs: fit Tremblay parameters to a datasheet, list library cells")
    commands = p.add_subparsers(dest="battery_command", required=True, metavar="COMMAND")
    f = commands.add_parser(
        "fit",
        help="Tremblay parameters from datasheet points",
        description=(
            "Read a JSON of full_voltage_v, exponential_voltage_v, exponential_capacity_ah, nominal_voltage_v, "
            "nominal_capacity_ah, capacity_ah, r_ohm, current_a (and optionally charge_voltage_v) and print "
            '{"tremblay": {...}}, ready for an aircraft record\'s battery block; the simulated discharge curve at '
            "current_a passes through the three points (their residuals are printed on stderr)."
        ),
    )
    f.add_argument("points", help="datasheet points JSON, or - for stdin")
    f.set_defaults(handler=fit)
    c = commands.add_parser(
        "cells",
        help="the built-in cell library",
        description=(
            'List the cells a record\'s battery block may name ({"cell": NAME, "series": S, "parallel": P}): '
            "their datasheet values, fitted Tremblay parameters, usable energy at 0.2 C and sources."
        ),
    )
    c.add_argument("name", nargs="?", help="one cell (any letter case)")
    c.add_argument("--json", action="store_true", help="print JSON")
    c.set_defaults(handler=cells)
