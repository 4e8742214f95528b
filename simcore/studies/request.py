"""The study request: one validated schema for ``POST /api/v1/studies`` and the ``sortie study`` commands.

A study is a job kind of the ``study`` family (:mod:`simcore.jobs`): ``kind`` names it,
``request`` is the base mission, ``options`` say how it is run. Each kind reads only the options
it uses (:attr:`simcore.studies.kinds.StudyKind.options_used`) and its identity — what dedupe
compares — holds those alone, every default filled in.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

from simcore.request import HHMM, Count, MissionRequest

#: The σ-shifts α_σ of the study's confidence bands (docs/model.md §4.1, §8).
SIGMA_SHIFTS = (-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0)
#: Range of one α_σ, as ``irradiance.sigma_shift`` takes it.
SIGMA_SHIFT_MIN, SIGMA_SHIFT_MAX = -5.0, 5.0
#: Default start-time step of the scans [min] (docs/model.md §8: every 15 min from sunrise to sunset).
STEP_MIN = 15

#: The design parameters an inverse design solves for.
DesignParameter = Literal["solar_coverage", "battery_capacity_ah"]

SigmaShift = Annotated[float, Field(ge=SIGMA_SHIFT_MIN, le=SIGMA_SHIFT_MAX)]


def _study_kinds() -> tuple[str, ...]:
    from simcore.jobs import registry

    return registry().of_family("study")


def _group_names() -> tuple[str, ...]:
    from simcore.studies.groups import GROUP_NAMES

    return GROUP_NAMES


class StudyOptions(BaseModel):
    """How a study is run; what a kind does not use is ignored (and left out of its identity)."""

    model_config = ConfigDict(
        extra="forbid", frozen=True, allow_inf_nan=False, populate_by_name=True, serialize_by_alias=True
    )

    step_min: Count = Field(STEP_MIN, ge=1, le=24 * 60, description="start-time step of the scans, minutes")
    sigma_shifts: list[SigmaShift] = Field(
        default_factory=lambda: list(SIGMA_SHIFTS),
        min_length=1,
        max_length=15,
        description="α_σ of the confidence bands of a yearly scan (the median α_σ = 0 is always scanned)",
    )
    runs: Count | None = Field(
        None, ge=1, le=1_000_000, description="Monte Carlo runs per daily case of a group (default: the study's)"
    )
    day_step: Count = Field(1, ge=1, le=366, description="scan every day_step-th day of the year")
    window_from: HHMM | None = Field(
        None,
        alias="from",
        description="first start of a launch window, in the request's clock; null = 2 h before its start",
    )
    window_to: HHMM | None = Field(
        None,
        alias="to",
        description="last start of a launch window, in the request's clock; null = 2 h after its start",
    )
    parameter: DesignParameter = Field(
        "solar_coverage", description="the design parameter an inverse design (min-design) solves for"
    )
    design_grid: list[float] | None = Field(
        None,
        min_length=2,
        max_length=50,
        description="candidate values of the parameter; null = 0 … 1 by 0.1 (coverage), 1 … 10 Ah (battery)",
    )
    bisection_steps: Count = Field(7, ge=0, le=20, description="halvings of the grid's span by the bisection")


class StudyRequest(BaseModel):
    """The body of ``POST /api/v1/studies``: a study of docs/model.md §8 on a base mission."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    kind: str = Field(
        description="the study kind",
        json_schema_extra=lambda schema: schema.update(enum=list(_study_kinds())),
    )
    group: str | None = Field(
        None,
        description="the study group of docs/model.md §8 (kind = group only)",
        json_schema_extra=lambda schema: schema.update(anyOf=[{"enum": list(_group_names())}, {"type": "null"}]),
    )
    request: MissionRequest = Field(default_factory=MissionRequest, description="the base mission")
    options: StudyOptions = Field(default_factory=StudyOptions)

    @field_validator("kind")
    @classmethod
    def _known_kind(cls, value: str) -> str:
        known = _study_kinds()
        if value not in known:
            raise ValueError(f"unknown study kind {value!r}; allowed: {', '.join(known)}")
        return value

    @field_validator("group")
    @classmethod
    def _known_group(cls, value: str | None) -> str | None:
        known = _group_names()
        if value is not None and value not in known:
            raise ValueError(f"unknown study group {value!r}; allowed: {', '.join(known)}")
        return value

    def request_hash(self) -> str:
        """``study:sha256:<hex>`` of the kind's identity of this study (:meth:`StudyKind.identity`)."""
        from simcore.jobs import registry

        return registry()[self.kind].request_hash(self)

    def label(self) -> str:
        """A human name: the kind, the group, the base mission's date."""
        what = f"{self.kind} {self.group}" if self.group is not None else self.kind
        return f"{what} {self.request.date.isoformat()}"
