"""``sortie calibrate``: re-derive P_sub and η_c,ref η_c,a from the anchors of docs/model.md §9."""

from __future__ import annotations

import argparse
import json
import sys

from simcore.calibration import BATTERY_ONLY_MIN, BEST_CLEAR_SKY_MIN, calibrate, write_calibration
from sortie.commands.requests import EXIT_INVALID, InvalidRequest, load_request


def run(args: argparse.Namespace) -> int:
    try:
        base = load_request(args.request)
    except InvalidRequest as err:
        print(f"sortie calibrate: {err}", file=sys.stderr)
        return EXIT_INVALID
    result = calibrate(base)
    summary = {
        "aircraft": base.design.aircraft,
        "fidelity": base.mission.fidelity,
        "subsystem_power_w": result.subsystem_power_w,
        "pv_efficiency_product": result.pv_efficiency_product,
        "battery_only_min": result.battery_only_min,
        "battery_only_target_min": BATTERY_ONLY_MIN,
        "best_clear_sky_min": result.best_clear_sky_min,
        "best_clear_sky_target_min": BEST_CLEAR_SKY_MIN,
        "written": not args.dry_run,
    }
    if not args.dry_run:
        write_calibration(base.design.aircraft, result)
    print(json.dumps(summary, indent=2))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "calibrate",
        help="re-derive the calibrated P_sub and PV efficiency product",
        description="Solve the two calibration anchors of the model and write them to the aircraft data file.",
    )
    p.add_argument("request", nargs="?", help="base request JSON (aircraft, mission, fidelity); default: the defaults")
    p.add_argument("--dry-run", action="store_true", help="print the values without writing the data file")
    p.set_defaults(handler=run)
