"""Inverse design (docs/model.md §8): the least solar coverage or battery capacity that flies often enough.

For the base mission, the least value of one design parameter — ``design.solar_coverage`` α_S or
``design.battery_capacity_ah`` — for which P(still flying at ``required_duration_min``) reaches
``required_probability``. Every value flies the same runs of the same seed (common random
numbers), so P(success) against the parameter is a step curve free of sampling noise from value
to value, and it rises with either parameter.

The work is cut into one unit per grid value (in parallel: the curve of the answer) and one unit
that bisects the grid's span on its own, ``bisection_steps`` halvings: the answer — the smaller of
the bisection's upper end and the first grid value that reaches the probability — lies within
``(grid[-1] − grid[0]) / 2**bisection_steps`` above the least value (1/128 of α_S's 0 … 1 by
default). Both kinds of unit are pure functions of the request; the merge states the answer, or
null when even the grid's largest value falls short.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from simcore.jobs import MergeContext, Merged, Progress, ShouldStop, Unit, UnitLimits, UnitOutput
from simcore.mission import RequestError
from simcore.montecarlo import simulate_runs
from simcore.request import MissionRequest
from simcore.statistics import wilson_interval
from simcore.studies.kinds import StudyKind
from simcore.studies.request import StudyRequest

#: The grid of each parameter when the options give none.
DEFAULT_GRIDS: dict[str, tuple[float, ...]] = {
    "solar_coverage": tuple(round(0.1 * k, 1) for k in range(11)),
    "battery_capacity_ah": (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0),
}


def grid_of(study: StudyRequest) -> list[float]:
    """The candidate values of the study's parameter, increasing."""
    options = study.options
    return sorted(options.design_grid) if options.design_grid else list(DEFAULT_GRIDS[options.parameter])


def at_value(request: MissionRequest, parameter: str, value: float) -> MissionRequest:
    """The request with the design parameter set to ``value``."""
    return request.with_overrides(design={parameter: value})


def success_of(
    request: MissionRequest, parameter: str, value: float, should_stop: ShouldStop | None = None
) -> dict[str, Any]:
    """P(success) with its 95 % band at one value of the parameter (runs 0 … runs − 1 of the seed)."""
    case = at_value(request, parameter, value)
    runs = case.monte_carlo.runs
    ft = simulate_runs(case, 0, runs, should_stop=should_stop).flight_time_min
    successes = int(np.count_nonzero(ft >= case.required_duration_min))
    low, high = wilson_interval(np.array([successes]), runs)
    return {
        parameter: value,
        "probability": successes / runs,
        "ci95": [float(low[0]), float(high[0])],
        "median_flight_time_min": float(np.median(ft)),
        "runs": runs,
    }


class MinDesign(StudyKind):
    """``min-design``: the least value of a design parameter for which P(success) ≥ required_probability."""

    name = "min-design"
    options_used = ("parameter", "design_grid", "bisection_steps")

    def options(self, study: StudyRequest) -> dict[str, Any]:
        options = study.options
        return {
            "parameter": options.parameter,
            "design_grid": grid_of(study),
            "bisection_steps": options.bisection_steps,
        }

    def run_counts(self, study: StudyRequest) -> dict[tuple[str, ...], int]:
        return {("request", "monte_carlo", "runs"): study.request.monte_carlo.runs}

    def check(self, study: StudyRequest) -> None:
        super().check(study)
        if study.request.required_probability is None:
            raise RequestError(("request", "required_probability"), "Field required when kind is 'min-design'")
        grid = grid_of(study)
        if len(grid) < 2:
            raise RequestError(("options", "design_grid"), "needs at least two values")
        for value in grid:
            try:
                at_value(study.request, study.options.parameter, value)
            except ValueError as err:
                raise RequestError(("options", "design_grid"), f"{value:g} is not a valid value: {err}") from err

    def units(self, study: StudyRequest, limits: UnitLimits) -> list[Unit]:
        runs = study.request.monte_carlo.runs
        grid = [Unit({"value": value}, runs=runs) for value in grid_of(study)]
        return [*grid, Unit({"bisect": True}, runs=runs * study.options.bisection_steps)]

    def compute(
        self,
        study: StudyRequest,
        unit: Mapping[str, Any],
        progress: Progress | None = None,
        should_stop: ShouldStop | None = None,
    ) -> UnitOutput:
        parameter = study.options.parameter
        if "value" in unit:
            return UnitOutput(dict(unit), success_of(study.request, parameter, float(unit["value"]), should_stop))
        grid = grid_of(study)
        required = study.request.required_probability
        low, high = grid[0], grid[-1]
        steps = []
        for step in range(study.options.bisection_steps):
            middle = (low + high) / 2.0
            row = success_of(study.request, parameter, middle, should_stop)
            steps.append(row)
            if row["probability"] >= required:
                high = middle
            else:
                low = middle
            if progress is not None:
                progress((step + 1) * study.request.monte_carlo.runs)
        return UnitOutput(dict(unit), {"low": low, "high": high, "steps": steps})

    def merge(self, study: StudyRequest, outputs: Sequence[UnitOutput], context: MergeContext) -> Merged:
        parameter = study.options.parameter
        required = study.request.required_probability
        curve = [output.result for output in outputs if "value" in output.unit]
        (bisection,) = (output.result for output in outputs if "bisect" in output.unit)
        grid = grid_of(study)
        reaching = [row[parameter] for row in curve if row["probability"] >= required]
        # The bisection's upper end and the first grid value reaching the probability both lie at or
        # above the least value: the smaller is the answer (null when no grid value reaches it).
        least = min(bisection["high"], reaching[0]) if reaching else None
        result = {
            "kind": self.name,
            "parameter": parameter,
            parameter: least,
            "required_probability": required,
            "required_duration_min": study.request.required_duration_min,
            "resolution": (grid[-1] - grid[0]) / 2**study.options.bisection_steps,
            "curve": curve,
            "bisection": bisection["steps"],
            "answer": answer_sentence(parameter, least, required, study.request.required_duration_min, grid[-1]),
            "request_hash": study.request.request_hash(),
        }
        return Merged(result, summary={"parameter": parameter, parameter: least, "answer": result["answer"]})


def answer_sentence(parameter: str, least: float | None, required: float, duration_min: float, top: float) -> str:
    """The answer in words, e.g. ``"solar_coverage ≥ 0.42 flies 40 min with P ≥ 50.0 %"``."""
    if least is None:
        return f"Even {parameter} = {top:g} flies {duration_min:g} min with P < {100.0 * required:.1f} %"
    return f"{parameter} ≥ {least:.4g} flies {duration_min:g} min with P ≥ {100.0 * required:.1f} %"


KIND = MinDesign()
