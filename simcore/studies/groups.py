"""The study groups of docs/model.md §8 as shardable work: ``units`` → ``compute`` → ``merge``.

A group is a set of *cases* (a daily Monte Carlo batch of one request, or a clear-sky yearly
scan of one design); what each group varies is read from ``groups.toml``. To run a group across
workers, :func:`units` cuts its cases into work units — a range of run indices of one batch, or
some days of one scan — that are plain data (:meth:`WorkUnit.to_dict`), :func:`compute` runs one
unit anywhere, and :func:`merge` joins the units' results into the group's answer. Run ranges
are keyed by (seed, run index) and scan days are deterministic, so any split merges into the
same answer as one process (:func:`run_group`).

The answers hold what the study reported: survival-curve families (realistic, variable and
extreme atmosphere, high coverage), flight-time histograms in 1-min bins per cloud type, the
maximum clear-sky flight time across the year per solar coverage and battery (optimised and
solar-noon start), and box-plot statistics of the flight-time change against solar coverage
under battery and PV uncertainty.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import multiprocessing
import tomllib
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any, Literal

import numpy as np

from simcore import MODEL_VERSION
from simcore.montecarlo import RunSamples, concatenate, simulate_runs, summarize
from simcore.request import MissionRequest
from simcore.studies.start_times import dates_of_year
from simcore.studies.year_scan import scan_days, summarize_year

_SPEC_PATH = Path(__file__).with_name("groups.toml")

#: Group names, in the order of docs/model.md §8.
GROUP_NAMES = (
    "clear-sky-year",
    "realistic-atmosphere",
    "variable-atmosphere",
    "extreme-atmosphere",
    "cloud-type",
    "solar-area-battery",
    "battery-uncertainty",
    "pv-uncertainty",
    "high-coverage",
)
DESCRIPTIONS = {
    "clear-sky-year": "Clear-sky yearly scan of the default design: every day, starts every step from sunrise "
    "to sunset, α_σ bands",
    "realistic-atmosphere": "Daily Monte Carlo, (t₀, t₁) ∈ {(x, 1.0), (1.0, x)}, x ∈ {1.0, 1.5, 2.0} h",
    "variable-atmosphere": "Daily Monte Carlo, t₀ = t₁ ∈ {0.5, 1.0, 1.5, 3.0} h",
    "extreme-atmosphere": "Daily Monte Carlo, (t₀, t₁) ∈ {(x, 0.5), (0.5, x)}, x ∈ {0.5, 3.0, 5.0} h",
    "cloud-type": "Daily Monte Carlo per cloud-type preset, t₀ = 1.0 h, t₁ = 1.5 h",
    "solar-area-battery": "Solar coverage α_S × battery capacity Q: yearly clear-sky maximum and daily Monte Carlo",
    "battery-uncertainty": "Daily Monte Carlo, clear sky: Q, B, K, R_b × U(0.9, 1.1), per solar coverage",
    "pv-uncertainty": "Daily Monte Carlo, clear sky: η_c,ref × U(0.9, 1.1), per solar coverage",
    "high-coverage": "Clear-sky year and realistic atmosphere at α_S = 0.6 for both batteries",
}
#: Default sizes of the work units of :func:`units`.
SHARD_RUNS = 5000
SHARD_DAYS = 46


class UnknownGroup(ValueError):
    """A group name that is not one of :data:`GROUP_NAMES`."""


@cache
def spec() -> dict[str, Any]:
    """The group definitions of ``groups.toml``."""
    with _SPEC_PATH.open("rb") as fh:
        return tomllib.load(fh)


@dataclass(frozen=True)
class GroupOptions:
    """How a group is run: runs per daily case, start-time step and day step of the scans, base request.

    The base request supplies the site, aircraft, mission and seed; each group sets the day, the
    sky and what it varies.
    """

    runs: int = field(default_factory=lambda: int(spec()["daily"]["runs"]))
    step_min: int = field(default_factory=lambda: int(spec()["yearly"]["step_min"]))
    day_step: int = 1
    base: MissionRequest = field(default_factory=MissionRequest)

    def __post_init__(self) -> None:
        if not 1 <= self.runs <= 1_000_000:
            raise ValueError(f"runs must be in [1, 1000000], got {self.runs}")
        if not 1 <= self.step_min <= 24 * 60:
            raise ValueError(f"step_min must be in [1, 1440], got {self.step_min}")
        if not 1 <= self.day_step <= 366:
            raise ValueError(f"day_step must be in [1, 366], got {self.day_step}")

    def to_dict(self) -> dict[str, Any]:
        return {
            "runs": self.runs,
            "step_min": self.step_min,
            "day_step": self.day_step,
            "base": self.base.model_dump(mode="json"),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> GroupOptions:
        return cls(
            runs=int(data["runs"]),
            step_min=int(data["step_min"]),
            day_step=int(data["day_step"]),
            base=MissionRequest.model_validate(data["base"]),
        )


@dataclass(frozen=True)
class Case:
    """One case of a group: a daily Monte Carlo batch (``"runs"``) or a clear-sky yearly scan (``"year"``)."""

    key: str
    label: str
    params: dict[str, Any]
    kind: Literal["runs", "year"]
    request: MissionRequest
    sigma_shifts: tuple[float, ...] = (0.0,)
    noon: bool = False


@dataclass(frozen=True)
class WorkUnit:
    """A piece of a group that one worker computes: some runs of one batch, or some days of one scan."""

    group: str
    case: str
    kind: Literal["runs", "year"]
    request: dict[str, Any]
    first_run: int = 0
    stop_run: int = 0
    dates: tuple[str, ...] = ()
    step_min: int = 15
    sigma_shifts: tuple[float, ...] = ()
    noon: bool = False

    def to_dict(self) -> dict[str, Any]:
        data = dataclasses.asdict(self)
        data["dates"] = list(self.dates)
        data["sigma_shifts"] = list(self.sigma_shifts)
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> WorkUnit:
        return cls(**{**data, "dates": tuple(data["dates"]), "sigma_shifts": tuple(data["sigma_shifts"])})


def _check_group(name: str) -> None:
    if name not in GROUP_NAMES:
        raise UnknownGroup(f"unknown study group {name!r}; known: {', '.join(GROUP_NAMES)}")


def _daily(options: GroupOptions, **blocks: Any) -> MissionRequest:
    daily = spec()["daily"]
    return options.base.with_overrides(
        date=daily["date"], start_time_lst=daily["start_time_lst"], monte_carlo={"runs": options.runs}, **blocks
    )


def _clouds(options: GroupOptions, t0: float, t1: float, **clouds: Any) -> MissionRequest:
    return _daily(options, clouds={"enabled": True, "mean_cloudy_h": t0, "mean_clear_h": t1, **clouds})


def _atmosphere_cases(
    options: GroupOptions,
    pairs: Iterable[tuple[float, float]],
    prefix: str = "",
    design: dict[str, float] | None = None,
) -> list[Case]:
    cases = []
    seen = set()
    for t0, t1 in pairs:
        if (t0, t1) in seen:
            continue
        seen.add((t0, t1))
        request = _clouds(options, t0, t1)
        if design:
            request = request.with_overrides(design=design)
        cases.append(
            Case(
                key=f"{prefix}t0={t0:g},t1={t1:g}",
                label=f"t₀ = {t0:g} h, t₁ = {t1:g} h",
                params={"mean_cloudy_h": t0, "mean_clear_h": t1, **(design or {})},
                kind="runs",
                request=request,
            )
        )
    return cases


def _crossed(x_h: Sequence[float], other_h: float) -> list[tuple[float, float]]:
    return [(float(x), float(other_h)) for x in x_h] + [(float(other_h), float(x)) for x in x_h]


def _uncertainty_cases(options: GroupOptions, table: dict[str, Any], field_name: str) -> list[Case]:
    cases = []
    for coverage in table["solar_coverage"]:
        blocks = {
            "clouds": {"enabled": False},
            "irradiance": {"sigma_shift": float(table["sigma_shift"])},
            "design": {"solar_coverage": float(coverage)},
        }
        uncertain = _daily(options, **blocks, uncertainty={field_name: float(table["relative"])})
        nominal = _daily(options, **blocks).with_overrides(monte_carlo={"runs": 1})
        params = {"solar_coverage": float(coverage)}
        cases.append(Case(f"aS={coverage:g}", f"α_S = {coverage:g}", params, "runs", uncertain))
        cases.append(Case(f"nominal:aS={coverage:g}", f"α_S = {coverage:g}, nominal", params, "runs", nominal))
    return cases


def group_cases(name: str, options: GroupOptions | None = None) -> list[Case]:
    """The cases of group ``name`` (docs/model.md §8, values from ``groups.toml``)."""
    _check_group(name)
    options = options or GroupOptions()
    table = spec().get(name, {})
    shifts = tuple(float(a) for a in spec()["yearly"]["sigma_shifts"])
    if name == "clear-sky-year":
        return [Case("year", "default design", {}, "year", _daily(options), sigma_shifts=shifts)]
    if name in ("realistic-atmosphere", "extreme-atmosphere"):
        return _atmosphere_cases(options, _crossed(table["x_h"], table["other_h"]))
    if name == "variable-atmosphere":
        return _atmosphere_cases(options, [(float(x), float(x)) for x in table["equal_h"]])
    if name == "cloud-type":
        t0, t1 = float(table["mean_cloudy_h"]), float(table["mean_clear_h"])
        return [
            Case(preset, preset.replace("_", " "), {"preset": preset}, "runs", _clouds(options, t0, t1, preset=preset))
            for preset in table["presets"]
        ]
    if name == "solar-area-battery":
        cases = []
        for capacity in table["battery_capacity_ah"]:
            for coverage in table["solar_coverage"]:
                design = {"solar_coverage": float(coverage), "battery_capacity_ah": float(capacity)}
                tag = f"aS={coverage:g},Q={capacity:g}"
                label = f"α_S = {coverage:g}, Q = {capacity:g} Ah"
                request = _daily(options, design=design)
                cases.append(Case(f"year:{tag}", label, design, "year", request, noon=True))
                cases.append(Case(f"daily:{tag}", label, design, "runs", request))
        return cases
    if name == "battery-uncertainty":
        return _uncertainty_cases(options, table, "battery_rel")
    if name == "pv-uncertainty":
        return _uncertainty_cases(options, table, "pv_efficiency_rel")
    # high-coverage
    realistic = spec()["realistic-atmosphere"]
    cases = []
    for capacity in table["battery_capacity_ah"]:
        design = {"solar_coverage": float(table["solar_coverage"]), "battery_capacity_ah": float(capacity)}
        label = f"α_S = {design['solar_coverage']:g}, Q = {capacity:g} Ah"
        cases.append(
            Case(f"year:Q={capacity:g}", label, design, "year", _daily(options, design=design), sigma_shifts=shifts)
        )
        cases.extend(
            _atmosphere_cases(
                options, _crossed(realistic["x_h"], realistic["other_h"]), prefix=f"Q={capacity:g}:", design=design
            )
        )
    return cases


def _scan_dates(case: Case, options: GroupOptions) -> list[dt.date]:
    return dates_of_year(case.request.date.year, options.day_step)


def units(
    name: str,
    options: GroupOptions | None = None,
    shard_runs: int = SHARD_RUNS,
    shard_days: int = SHARD_DAYS,
) -> list[WorkUnit]:
    """The work units of group ``name``: each batch cut into ``shard_runs`` runs, each scan into ``shard_days`` days."""
    if shard_runs < 1 or shard_days < 1:
        raise ValueError("shard sizes must be >= 1")
    options = options or GroupOptions()
    out = []
    for case in group_cases(name, options):
        request = case.request.model_dump(mode="json")
        if case.kind == "runs":
            total = case.request.monte_carlo.runs
            for first in range(0, total, shard_runs):
                stop = min(first + shard_runs, total)
                out.append(WorkUnit(name, case.key, "runs", request, first_run=first, stop_run=stop))
        else:
            dates = [d.isoformat() for d in _scan_dates(case, options)]
            for first in range(0, len(dates), shard_days):
                out.append(
                    WorkUnit(
                        name,
                        case.key,
                        "year",
                        request,
                        dates=tuple(dates[first : first + shard_days]),
                        step_min=options.step_min,
                        sigma_shifts=case.sigma_shifts,
                        noon=case.noon,
                    )
                )
    return out


def compute(unit: WorkUnit) -> dict[str, Any]:
    """The result of one work unit, as plain JSON-serialisable data."""
    request = MissionRequest.model_validate(unit.request)
    head = {"group": unit.group, "case": unit.case, "kind": unit.kind}
    if unit.kind == "runs":
        samples = simulate_runs(request, unit.first_run, unit.stop_run)
        return {
            **head,
            "first_run": unit.first_run,
            "flight_time_min": samples.flight_time_min.tolist(),
            "censored": samples.censored.tolist(),
        }
    dates = [dt.date.fromisoformat(d) for d in unit.dates]
    return {**head, "records": scan_days(request, dates, unit.step_min, unit.sigma_shifts, noon=unit.noon)}


@dataclass(frozen=True)
class _Merged:
    """A case's merged answer, with the flight times of a batch kept for the groups that need them."""

    answer: dict[str, Any]
    flight_time_min: np.ndarray | None = None
    simulations: int = 0


def _merge_case(case: Case, parts: list[dict[str, Any]], options: GroupOptions) -> _Merged:
    if not parts:
        raise ValueError(f"case {case.key!r}: no results")
    if case.kind == "runs":
        samples = concatenate(
            [
                RunSamples(
                    start=int(p["first_run"]),
                    flight_time_min=np.asarray(p["flight_time_min"], dtype=float),
                    censored=np.asarray(p["censored"], dtype=bool),
                )
                for p in parts
            ]
        )
        if samples.start != 0 or len(samples) != case.request.monte_carlo.runs:
            raise ValueError(
                f"case {case.key!r}: the results cover runs [{samples.start}, {samples.start + len(samples)}) "
                f"of {case.request.monte_carlo.runs}"
            )
        answer = summarize(case.request, samples).model_dump(mode="json")
        return _Merged(answer, samples.flight_time_min, len(samples))
    records = [r for p in parts for r in p["records"]]
    expected = {d.isoformat() for d in _scan_dates(case, options)}
    got = [r["date"] for r in records]
    if set(got) != expected or len(got) != len(expected):
        raise ValueError(f"case {case.key!r}: the results do not cover the scan's days exactly once")
    answer = summarize_year(records, case.sigma_shifts, options.step_min)
    return _Merged(answer, None, answer["simulations"] + sum(1 for r in records if "noon" in r))


def merge(name: str, results: Iterable[dict[str, Any]], options: GroupOptions | None = None) -> dict[str, Any]:
    """The answer of group ``name`` from the results of all its work units (any split, any order)."""
    options = options or GroupOptions()
    cases = group_cases(name, options)
    parts: dict[str, list[dict[str, Any]]] = {case.key: [] for case in cases}
    for result in results:
        if result["group"] != name or result["case"] not in parts:
            raise ValueError(f"result for {result['group']}/{result['case']} does not belong to group {name!r}")
        parts[result["case"]].append(result)
    merged = {case.key: _merge_case(case, parts[case.key], options) for case in cases}
    return {
        "group": name,
        "description": DESCRIPTIONS[name],
        "options": options.to_dict(),
        "simulations": sum(m.simulations for m in merged.values()),
        "model_version": MODEL_VERSION,
        **_ASSEMBLE[name](cases, merged),
    }


def run_group(
    name: str,
    options: GroupOptions | None = None,
    processes: int = 1,
    progress: Callable[[int, int], None] | None = None,
    shard_runs: int = SHARD_RUNS,
    shard_days: int = SHARD_DAYS,
) -> dict[str, Any]:
    """Run every unit of group ``name`` (in ``processes`` worker processes when > 1) and merge them.

    ``progress(units_done, units_total)`` is called as units finish.
    """
    options = options or GroupOptions()
    work = units(name, options, shard_runs, shard_days)
    results = []
    if processes <= 1:
        for unit in work:
            results.append(compute(unit))
            if progress is not None:
                progress(len(results), len(work))
    else:
        # spawn: a fresh interpreter per worker, never a fork of a process running numba threads
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=processes, mp_context=context) as pool:
            for result in pool.map(compute, work):
                results.append(result)
                if progress is not None:
                    progress(len(results), len(work))
    return merge(name, results, options)


# Assembly of each group's answer from its merged cases.


def _family(cases: Sequence[Case], merged: dict[str, _Merged]) -> dict[str, Any]:
    """A survival-curve family: one Monte Carlo result per case."""
    return {
        "cases": [
            {"key": c.key, "label": c.label, "params": c.params, "result": merged[c.key].answer}
            for c in cases
            if c.kind == "runs"
        ]
    }


def _clear_sky_year(cases: Sequence[Case], merged: dict[str, _Merged]) -> dict[str, Any]:
    return {"year_scan": merged[cases[0].key].answer}


def _year_maxima(scan: dict[str, Any]) -> dict[str, Any]:
    """The maximum clear-sky flight time across the year, at the optimised start and at solar noon."""
    days = scan["days"]
    noon = max((d for d in days if "noon_flight_time_min" in d), key=lambda d: d["noon_flight_time_min"], default=None)
    return {
        "optimised": scan["best"],
        "solar_noon": None
        if noon is None
        else {
            "date": noon["date"],
            "start_lst": noon["noon_start_lst"],
            "flight_time_min": noon["noon_flight_time_min"],
        },
        "day_of_year": [d["day_of_year"] for d in days],
        "max_flight_time_min": [d["max_flight_time_min"] for d in days],
        "best_start_lst": [d["best_start_lst"] for d in days],
        "noon_flight_time_min": [d.get("noon_flight_time_min") for d in days],
    }


def _noon_best(day: dict[str, Any]) -> dict[str, Any]:
    return {"date": day["date"], "start_lst": day["noon_start_lst"], "flight_time_min": day["noon_flight_time_min"]}


def _solar_area_battery(cases: Sequence[Case], merged: dict[str, _Merged]) -> dict[str, Any]:
    designs = []
    for case in cases:
        if case.kind != "year":
            continue
        tag = case.key.split(":", 1)[1]
        designs.append(
            {
                **case.params,
                "label": case.label,
                "year": _year_maxima(merged[case.key].answer),
                "daily": merged[f"daily:{tag}"].answer,
            }
        )
    return {"designs": designs}


def box_statistics(values: np.ndarray) -> dict[str, float]:
    """Tukey box-plot statistics: quartiles, whiskers at the furthest data within 1.5 IQR, mean, extremes."""
    v = np.sort(np.asarray(values, dtype=float))
    q1, median, q3 = np.quantile(v, [0.25, 0.5, 0.75])
    iqr = q3 - q1
    inside = v[(v >= q1 - 1.5 * iqr) & (v <= q3 + 1.5 * iqr)]
    return {
        "min": float(v[0]),
        "lower_whisker": float(inside[0]),
        "q1": float(q1),
        "median": float(median),
        "q3": float(q3),
        "upper_whisker": float(inside[-1]),
        "max": float(v[-1]),
        "mean": float(v.mean()),
        "outliers": int(v.size - inside.size),
    }


def _uncertainty(cases: Sequence[Case], merged: dict[str, _Merged]) -> dict[str, Any]:
    """Box-plot statistics of the flight-time change against the nominal flight, per solar coverage."""
    boxes = []
    for case in cases:
        if case.key.startswith("nominal:"):
            continue
        nominal = float(merged[f"nominal:{case.key}"].flight_time_min[0])
        flights = merged[case.key].flight_time_min
        boxes.append(
            {
                **case.params,
                "nominal_flight_time_min": nominal,
                "change_min": box_statistics(flights - nominal),
                "change_pct": box_statistics(100.0 * (flights / nominal - 1.0)),
                "flight_time_min": merged[case.key].answer["flight_time_min"],
                "runs": merged[case.key].answer["runs"],
            }
        )
    return {"boxes": boxes}


def _high_coverage(cases: Sequence[Case], merged: dict[str, _Merged]) -> dict[str, Any]:
    years = []
    families: dict[str, list[Case]] = {}
    for case in cases:
        if case.kind == "year":
            years.append({**case.params, "label": case.label, "year_scan": merged[case.key].answer})
        else:
            families.setdefault(case.key.split(":", 1)[0], []).append(case)
    realistic = [
        {
            **members[0].params,
            **{"label": f"Q = {members[0].params['battery_capacity_ah']:g} Ah"},
            **_family(members, merged),
        }
        for members in families.values()
    ]
    return {"years": years, "realistic": realistic}


_ASSEMBLE: dict[str, Callable[[Sequence[Case], dict[str, _Merged]], dict[str, Any]]] = {
    "clear-sky-year": _clear_sky_year,
    "realistic-atmosphere": _family,
    "variable-atmosphere": _family,
    "extreme-atmosphere": _family,
    "cloud-type": _family,
    "solar-area-battery": _solar_area_battery,
    "battery-uncertainty": _uncertainty,
    "pv-uncertainty": _uncertainty,
    "high-coverage": _high_coverage,
}
