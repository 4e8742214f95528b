"""Studies of docs/model.md §8 as queue jobs: the submitted body, its work units, each unit's computation, the merge.

A study is cut into work units that workers claim like mission shards:

* ``group`` — the units of :func:`simcore.studies.groups.units` (run ranges of daily batches,
  day ranges of yearly scans), merged by :func:`simcore.studies.groups.merge`;
* ``year-scan`` — the scanned days in ranges of ``shard_days``, each computed by
  :func:`simcore.studies.year_scan.scan_days` and merged by ``summarize_year``;
* ``best-start`` — one unit, :func:`simcore.studies.best_start`.

Units and their results are plain JSON, so a unit computed by any worker merges into the same
answer as the whole study computed in one process.
"""

from __future__ import annotations

import datetime as dt
import hashlib
import json
from collections.abc import Callable, Sequence
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from app.models import JobKind
from simcore import MODEL_VERSION
from simcore.request import MissionRequest
from simcore.studies import groups
from simcore.studies.best_start import best_start
from simcore.studies.start_times import dates_of_year
from simcore.studies.year_scan import SIGMA_SHIFTS, scan_days, summarize_year

StudyKindName = Literal["best-start", "year-scan", "group"]
GroupName = Literal[groups.GROUP_NAMES]  # type: ignore[valid-type]

#: Range of an α_σ of the bands (as ``irradiance.sigma_shift`` and ``sortie study year-scan``).
SIGMA_SHIFT_MIN, SIGMA_SHIFT_MAX = -5.0, 5.0
#: Days of a yearly scan per work unit (one unit is a few seconds of one core).
SHARD_DAYS = groups.SHARD_DAYS


class StudyOptions(BaseModel):
    """How a study is run; what a kind does not use is ignored (and left out of its identity)."""

    model_config = ConfigDict(extra="forbid")

    step_min: int = Field(15, ge=1, le=24 * 60, description="start-time step of the scans, minutes")
    sigma_shifts: list[Annotated[float, Field(ge=SIGMA_SHIFT_MIN, le=SIGMA_SHIFT_MAX)]] = Field(
        default_factory=lambda: list(SIGMA_SHIFTS),
        min_length=1,
        max_length=15,
        description="α_σ of the confidence bands of a yearly scan (the median α_σ = 0 is always scanned)",
    )
    runs: int | None = Field(
        None, ge=1, le=1_000_000, description="Monte Carlo runs per daily case of a group (default: the study's)"
    )
    day_step: int = Field(1, ge=1, le=366, description="scan every day_step-th day of the year")


class StudyRequest(BaseModel):
    """The body of ``POST /api/v1/studies``."""

    model_config = ConfigDict(extra="forbid")

    kind: StudyKindName
    group: GroupName | None = Field(None, description="the study group of docs/model.md §8 (kind = group only)")
    request: MissionRequest = Field(default_factory=MissionRequest, description="the base mission")
    options: StudyOptions = Field(default_factory=StudyOptions)

    def group_options(self) -> groups.GroupOptions:
        runs = {} if self.options.runs is None else {"runs": self.options.runs}
        return groups.GroupOptions(
            step_min=self.options.step_min, day_step=self.options.day_step, base=self.request, **runs
        )

    def identity(self) -> dict[str, Any]:
        """What determines the study's answer, every default filled in."""
        data: dict[str, Any] = {"kind": self.kind, "model_version": MODEL_VERSION, "step_min": self.options.step_min}
        if self.kind == "group":
            data.update(group=self.group, options=self.group_options().to_dict())
        else:
            data["request"] = json.loads(self.request.canonical_json())
        if self.kind == "year-scan":
            data.update(day_step=self.options.day_step, sigma_shifts=sorted(set(self.options.sigma_shifts)))
        return data

    def request_hash(self) -> str:
        """``study:sha256:<hex>``: equal for study requests that compute the same answer."""
        canonical = json.dumps(self.identity(), sort_keys=True, separators=(",", ":"))
        return "study:sha256:" + hashlib.sha256(canonical.encode()).hexdigest()

    def label(self) -> str:
        return f"{self.kind} {self.group}" if self.kind == "group" else f"{self.kind} {self.request.date.isoformat()}"


def work_units(study: StudyRequest, shard_runs: int, shard_days: int = SHARD_DAYS) -> list[dict[str, Any]]:
    """The study's work units as JSON, in merge order."""
    if study.kind == JobKind.GROUP:
        assert study.group is not None
        return [u.to_dict() for u in groups.units(study.group, study.group_options(), shard_runs, shard_days)]
    if study.kind == JobKind.YEAR_SCAN:
        dates = [d.isoformat() for d in dates_of_year(study.request.date.year, study.options.day_step)]
        return [{"dates": dates[first : first + shard_days]} for first in range(0, len(dates), shard_days)]
    return [{"date": study.request.date.isoformat()}]


def compute_unit(
    study: StudyRequest,
    unit: dict[str, Any],
    should_stop: Callable[[], bool] | None = None,
) -> dict[str, Any]:
    """One work unit's result (JSON); ``should_stop()`` polled between chunks raises ``Cancelled``."""
    if study.kind == JobKind.GROUP:
        return groups.compute(groups.WorkUnit.from_dict(unit))
    if study.kind == JobKind.YEAR_SCAN:
        dates = [dt.date.fromisoformat(d) for d in unit["dates"]]
        records = scan_days(
            study.request, dates, study.options.step_min, study.options.sigma_shifts, should_stop=should_stop
        )
        return {"records": records}
    return best_start(study.request, study.options.step_min, should_stop=should_stop)


def merge_units(study: StudyRequest, results: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The study's answer from its units' results (in unit order)."""
    if study.kind == JobKind.GROUP:
        assert study.group is not None
        answer = groups.merge(study.group, results, study.group_options())
    elif study.kind == JobKind.YEAR_SCAN:
        records = [record for part in results for record in part["records"]]
        answer = summarize_year(records, study.options.sigma_shifts, study.options.step_min)
        answer["request_hash"] = study.request.request_hash()
    else:
        (answer,) = results
    return {"kind": study.kind, **answer}
