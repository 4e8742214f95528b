"""The clear-sky yearly scan (docs/model.md §8): every day × every start time from sunrise to sunset × α_σ.

``scan_days`` flies the instances of some days (a work unit of a sharded scan) and returns plain
per-day records; ``summarize_year`` turns the records of all days into the scan's answer
(INTERFACE.md ``sortie study year-scan``): per day the best start and its flight time with the
by-α_σ maxima (the maximum-flight-time curve and its bands), the share of instances reaching 30,
35, 40, … min, and the day × start matrix of the heat-map. ``year_scan`` does both for a request.

Every instance is deterministic (clear sky, bias ν₀ + α_σ σ, no draws; docs/model.md §4.1), so the
records of any split of the days merge into the same answer.
"""

from __future__ import annotations

import datetime as dt
import math
from collections.abc import Callable, Sequence

import numpy as np

from simcore import MODEL_VERSION
from simcore.mission import MissionSetup
from simcore.montecarlo import Cancelled, setup_for
from simcore.request import MissionRequest
from simcore.studies.clear_sky_scan import ProfileBlocks, fly_clear_sky, profile_blocks, sky_table
from simcore.studies.start_times import (
    dates_of_year,
    day_of_year,
    daylight_starts_min,
    hhmm,
    solar_noon_min,
    sunrise_sunset_min,
)

#: The σ-shifts α_σ of the study's confidence bands (docs/model.md §4.1, §8).
SIGMA_SHIFTS = (-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0)
#: The median model, whose flight times decide the best start and the shares (docs/model.md §4.1).
MEDIAN_SHIFT = 0.0
#: First threshold and spacing of the shares of instances reaching a flight time [min] (INTERFACE.md).
FRACTION_FROM_MIN = 30
FRACTION_STEP_MIN = 5
#: Days flown per kernel call: the granularity of progress reports and cancellation.
DAYS_PER_BATCH = 16


def scan_request(request: MissionRequest) -> MissionRequest:
    """The deterministic clear-sky version of a request that a yearly scan flies (docs/model.md §8)."""
    return request.with_overrides(
        clouds={"enabled": False},
        irradiance={"sigma_shift": None},
        uncertainty={"battery_rel": 0.0, "pv_efficiency_rel": 0.0},
        monte_carlo={"runs": 1},
    )


def shift_key(shift: float) -> str:
    """The JSON key of an α_σ: ``"-3"``, ``"0"``, ``"1.5"``."""
    return f"{float(shift) + 0.0:g}"


def _shifts_with_median(sigma_shifts: Sequence[float]) -> list[float]:
    shifts = sorted({float(a) + 0.0 for a in sigma_shifts} | {MEDIAN_SHIFT})
    return shifts


def scan_days(
    request: MissionRequest,
    dates: Sequence[dt.date],
    step_min: int = 15,
    sigma_shifts: Sequence[float] = SIGMA_SHIFTS,
    noon: bool = False,
    progress: Callable[[int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> list[dict]:
    """Per-day records of the clear-sky instances of ``dates`` (plain JSON-serialisable dicts).

    Each record holds the day, its sunrise and sunset, the start times (minutes after 00:00 LST
    on the ``step_min`` clock grid) and, per α_σ (the median α_σ = 0 always included), the
    flight time of every start; with ``noon`` also the flight at the solar-noon start (rounded
    to the minute, median model). ``progress(days_done)`` is called between batches of days;
    ``should_stop()`` is polled there and raises :class:`~simcore.montecarlo.Cancelled`.
    """
    setup = setup_for(scan_request(request))
    shifts = _shifts_with_median(sigma_shifts)
    records: list[dict] = []
    dates = sorted(dates)
    if not dates:
        return records
    blocks = profile_blocks(setup)
    for first in range(0, len(dates), DAYS_PER_BATCH):
        if should_stop is not None and should_stop():
            raise Cancelled
        batch = dates[first : first + DAYS_PER_BATCH]
        records.extend(_scan_batch(setup, blocks, batch, step_min, shifts, noon))
        if progress is not None:
            progress(len(records))
    return records


def _scan_batch(
    setup: MissionSetup, blocks: ProfileBlocks, dates: list[dt.date], step_min: int, shifts: list[float], noon: bool
) -> list[dict]:
    location = setup.request.location
    starts = [daylight_starts_min(d, location, step_min) for d in dates]
    inst_dates = [d for d, s in zip(dates, starts, strict=True) for _ in s]
    inst_min = [float(m) for s in starts for m in s]
    noon_min = [solar_noon_min(d, location) for d in dates] if noon else []
    sky = sky_table(setup, dates, setup.max_duration_s)
    flights = fly_clear_sky(setup, inst_dates, np.array(inst_min) / 60.0, shifts, sky, blocks)
    at_noon = (
        fly_clear_sky(setup, dates, np.array(noon_min, dtype=float) / 60.0, [MEDIAN_SHIFT], sky, blocks)
        if noon
        else None
    )
    records = []
    offset = 0
    for index, (date, day_starts) in enumerate(zip(dates, starts, strict=True)):
        rows = slice(offset, offset + day_starts.size)
        offset += day_starts.size
        rise, sets = sunrise_sunset_min(date, location)
        record = {
            "date": date.isoformat(),
            "day_of_year": day_of_year(date),
            "sunrise_min": rise,
            "sunset_min": sets,
            "start_min": day_starts.tolist(),
            "flight_time_min": {shift_key(a): flights.flight_time_min[rows, j].tolist() for j, a in enumerate(shifts)},
            "censored": int(np.count_nonzero(flights.censored[rows])),
        }
        if at_noon is not None:
            record["noon"] = {
                "start_min": noon_min[index],
                "flight_time_min": float(at_noon.flight_time_min[index, 0]),
                "censored": bool(at_noon.censored[index, 0]),
            }
        records.append(record)
    return records


def _best(starts: list[int], flights: list[float]) -> tuple[int | None, float | None]:
    if not flights:
        return None, None
    j = int(np.argmax(flights))  # the earliest of equal maxima
    return starts[j], flights[j]


def summarize_year(records: Sequence[dict], sigma_shifts: Sequence[float], step_min: int) -> dict:
    """The answer of a yearly scan from the per-day records of :func:`scan_days` (any order, any split)."""
    records = sorted(records, key=lambda r: r["date"])
    dates = [r["date"] for r in records]
    if len(set(dates)) != len(dates):
        raise ValueError("the records hold a day more than once")
    shifts = [shift_key(a) for a in sorted({float(a) + 0.0 for a in sigma_shifts})]
    median = shift_key(MEDIAN_SHIFT)
    days = []
    all_median: list[float] = []
    for r in records:
        best_start, best_time = _best(r["start_min"], r["flight_time_min"][median])
        by_shift = {a: (max(r["flight_time_min"][a]) if r["start_min"] else None) for a in shifts}
        day = {
            "day_of_year": r["day_of_year"],
            "date": r["date"][5:],
            "best_start_lst": None if best_start is None else hhmm(best_start),
            "max_flight_time_min": best_time,
            "by_sigma_shift": by_shift,
            "sunrise_lst": hhmm(r["sunrise_min"]),
            "sunset_lst": hhmm(r["sunset_min"]),
        }
        if "noon" in r:
            day["noon_start_lst"] = hhmm(r["noon"]["start_min"])
            day["noon_flight_time_min"] = r["noon"]["flight_time_min"]
        days.append(day)
        all_median.extend(r["flight_time_min"][median])

    flights = np.array(all_median)
    fraction_ge = {}
    if flights.size:
        top = int(math.floor(flights.max() / FRACTION_STEP_MIN) + 1) * FRACTION_STEP_MIN
        for threshold in range(FRACTION_FROM_MIN, max(top, FRACTION_FROM_MIN) + 1, FRACTION_STEP_MIN):
            fraction_ge[str(threshold)] = float(np.count_nonzero(flights >= threshold) / flights.size)

    grid_starts = sorted({m for r in records for m in r["start_min"]})
    column = {m: j for j, m in enumerate(grid_starts)}
    matrix: list[list[float | None]] = []
    for r in records:
        row: list[float | None] = [None] * len(grid_starts)
        for m, t in zip(r["start_min"], r["flight_time_min"][median], strict=True):
            row[column[m]] = t
        matrix.append(row)

    best_day = max(
        (d for d in days if d["max_flight_time_min"] is not None), key=lambda d: d["max_flight_time_min"], default=None
    )
    return {
        "year": int(records[0]["date"][:4]) if records else None,
        "step_min": step_min,
        "sigma_shifts": [float(a) for a in shifts],
        "instances": int(flights.size),
        "simulations": int(sum(len(r["start_min"]) * len(r["flight_time_min"]) for r in records)),
        "censored": int(sum(r["censored"] for r in records)),
        "best": None
        if best_day is None
        else {
            "date": best_day["date"],
            "day_of_year": best_day["day_of_year"],
            "start_lst": best_day["best_start_lst"],
            "flight_time_min": best_day["max_flight_time_min"],
        },
        "days": days,
        "fraction_ge": fraction_ge,
        "grid": {
            "sigma_shift": float(MEDIAN_SHIFT),
            "day_of_year": [r["day_of_year"] for r in records],
            "date": [r["date"][5:] for r in records],
            "start_lst": [hhmm(m) for m in grid_starts],
            "flight_time_min": matrix,
        },
        "model_version": MODEL_VERSION,
    }


def year_scan(
    request: MissionRequest,
    step_min: int = 15,
    sigma_shifts: Sequence[float] = SIGMA_SHIFTS,
    day_step: int = 1,
    dates: Sequence[dt.date] | None = None,
    progress: Callable[[int, int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> dict:
    """The clear-sky yearly scan of a request's design and site over the year of its date (docs/model.md §8).

    ``dates`` (default: every ``day_step``-th day of the year) narrows the scan;
    ``progress(days_done, days_total)`` reports between batches of days.
    """
    chosen = list(dates) if dates is not None else dates_of_year(request.date.year, day_step)
    total = len(chosen)
    records = scan_days(
        request,
        chosen,
        step_min,
        sigma_shifts,
        progress=None if progress is None else (lambda done: progress(done, total)),
        should_stop=should_stop,
    )
    out = summarize_year(records, sigma_shifts, step_min)
    out["request_hash"] = request.request_hash()
    return out
