"""Benchmark of the studies; prints one JSON object.

Figures: the full clear-sky yearly scan of the default design (365 days × 15-min starts × 7
σ-shifts) with the numba kernels already compiled, its simulations and energy steps per second;
the scan kernel's agreement with the Monte Carlo engine on sample instances; the best-start scan
of 15 June (clear sky, and with clouds); the launch window of 15 June (17 starts, clouds, two
worker processes, the server's default shard of 2,000 runs, at most ``--window-runs`` runs per
start until P(success) is known to ± ``--window-halfwidth``); one daily group at 10,000 runs; with ``--reproduce``,
every group at its default settings (what ``sortie reproduce`` runs), group by group.
Usage: ``python bench/studies.py [--best-start-runs 1000] [--window-runs 10000] [--window-halfwidth 0.03]
[--reproduce]``.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import sys
import time

from simcore.energy import ENERGY_STEP_S
from simcore.jobs import UnitLimits, run_job
from simcore.montecarlo import setup_for, simulate_runs
from simcore.request import MissionRequest, hours_to_hhmm
from simcore.studies.best_start import best_start
from simcore.studies.clear_sky_scan import fly_clear_sky
from simcore.studies.groups import GROUP_NAMES, run_group
from simcore.studies.request import StudyRequest
from simcore.studies.start_times import dates_of_year
from simcore.studies.year_scan import SIGMA_SHIFTS, scan_days, scan_request, summarize_year, year_scan

SAMPLES = [
    (dt.date(2026, 6, 15), 11.25, 0.0),
    (dt.date(2026, 6, 15), 4.0, 3.0),
    (dt.date(2026, 12, 21), 8.5, -3.0),
    (dt.date(2026, 3, 20), 15.75, 1.0),
    (dt.date(2026, 9, 1), 6.25, -1.0),
]


def _timed(fn, *args, **kwargs):
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t0


def _agreement(request: MissionRequest) -> float:
    setup = setup_for(request)
    worst = 0.0
    for date, start_h, shift in SAMPLES:
        fast = fly_clear_sky(setup, [date], [start_h], [shift]).flight_time_min[0, 0]
        case = request.with_overrides(
            date=date.isoformat(), start_time_lst=hours_to_hhmm(start_h), irradiance={"sigma_shift": shift}
        )
        engine = simulate_runs(case, 0, 1).flight_time_min[0]
        worst = max(worst, abs(fast - engine) / engine)
    return worst


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--best-start-runs", type=int, default=1000)
    parser.add_argument("--window-runs", type=int, default=10_000, help="most runs per start of the launch window")
    parser.add_argument("--window-halfwidth", type=float, default=0.03, help="target half-width of its intervals")
    parser.add_argument("--reproduce", action="store_true", help="also time every group at its default settings")
    args = parser.parse_args()

    request = MissionRequest()
    year_scan(request, step_min=240, day_step=90)  # compile or load the kernels, build the profile
    dates = dates_of_year(request.date.year)
    records, scan_s = _timed(scan_days, request, dates, 15, SIGMA_SHIFTS)
    scan = summarize_year(records, SIGMA_SHIFTS, 15)
    flown_min = sum(sum(t) for r in records for t in r["flight_time_min"].values())
    clear = request.with_overrides(date="2026-06-15", clouds={"enabled": False}, irradiance={"sigma_shift": 0.0})
    clear_answer, clear_s = _timed(best_start, clear)
    cloudy = request.with_overrides(date="2026-06-15", monte_carlo={"runs": args.best_start_runs})
    cloudy_answer, cloudy_s = _timed(best_start, cloudy)
    sample_size = {"runs": args.window_runs, "target_halfwidth": args.window_halfwidth}
    window = StudyRequest(kind="launch-window", request=cloudy.with_overrides(monte_carlo=sample_size))
    window_answer, window_s = _timed(run_job, "launch-window", window, UnitLimits(shard_runs=2000), processes=2)
    group, group_s = _timed(run_group, "cloud-type")

    out = {
        "machine": {
            "cpus": os.cpu_count(),
            "processor": platform.processor() or platform.machine(),
            "python": sys.version.split()[0],
        },
        "year_scan": {
            "days": len(scan["days"]),
            "instances": scan["instances"],
            "simulations": scan["simulations"],
            "seconds": round(scan_s, 2),
            "simulations_per_s": round(scan["simulations"] / scan_s),
            "energy_steps_per_s": round(flown_min * 60.0 / ENERGY_STEP_S / scan_s),
            "best": scan["best"],
        },
        "scan_vs_engine_rel_diff_max": _agreement(scan_request(request)),
        "best_start_clear_15_june": {
            "seconds": round(clear_s, 2),
            "starts": len(clear_answer["scan"]),
            "best_start_lst": clear_answer["best_start_lst"],
            "flight_time_min": clear_answer["flight_time_min"],
        },
        "best_start_clouds_15_june": {
            "seconds": round(cloudy_s, 2),
            "runs_per_start": args.best_start_runs,
            "starts": len(cloudy_answer["scan"]),
            "best_start_lst": cloudy_answer["best_start_lst"],
            "success_probability": cloudy_answer["success_probability"],
        },
        "launch_window_clouds_15_june": {
            "seconds": round(window_s, 2),
            "processes": 2,
            "starts": len(window_answer["starts"]),
            "runs_per_start": window_answer["best"]["runs"],
            "load_average_1m": round(os.getloadavg()[0], 2),
            "answer": window_answer["answer"],
        },
        "group_cloud_type_10k": {"seconds": round(group_s, 2), "simulations": group["simulations"]},
    }
    if args.reproduce:
        per_group = {}
        for name in GROUP_NAMES:
            answer, seconds = _timed(run_group, name)
            per_group[name] = {"seconds": round(seconds, 1), "simulations": answer["simulations"]}
        out["reproduce"] = {
            "groups": per_group,
            "seconds": round(sum(g["seconds"] for g in per_group.values()), 1),
            "simulations": sum(g["simulations"] for g in per_group.values()),
        }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
