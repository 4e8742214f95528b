"""The mission result (INTERFACE.md ``MissionResult``): what a Monte Carlo batch answers."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from simcore.decision import Decision


class _Out(BaseModel):
    model_config = ConfigDict(extra="forbid")


class FlightTimeStats(_Out):
    """Flight-time quantiles [min]; censored runs count at the maximum duration."""

    min: float
    p05: float
    p25: float
    median: float
    mean: float
    p75: float
    p95: float
    max: float


class Success(_Out):
    required_duration_min: float
    probability: float = Field(description="P(flight time ≥ required duration)")
    ci95: tuple[float, float] = Field(description="Wilson score interval, 95 %")


class Survival(_Out):
    """S(t) = P(flight time ≥ t) on a 0.1-min grid with a pointwise 95 % Wilson band."""

    t_min: list[float]
    probability: list[float]
    ci95_low: list[float]
    ci95_high: list[float]
    band: str = "wilson"


class Histogram(_Out):
    """Flight-time distribution (probability per bin; censored runs in the last bin).

    Bins of 1 min up to 2 h, then 5 min up to 10 h, 10 min up to 24 h and 30 min beyond.
    """

    bin_edges_min: list[float]
    probability: list[float]


class SocFan(_Out):
    """State of charge of the runs still flying at each time [-] (p05, median, p95).

    One point a minute, fewer for long flights (``step_min``); quantiles read from histograms of
    ``resolution`` SOC per bin, so that any split of the batch gives the same fan.
    """

    t_min: list[float]
    p05: list[float]
    median: list[float]
    p95: list[float]
    step_min: float = 1.0
    resolution: float = Field(0.002, description="SOC bin width of the histograms the quantiles come from")


class MinSocEvent(_Out):
    median: float = Field(description="median over runs of each run's lowest SOC (SOC_min for runs that landed)")
    t_min: float = Field(description="median over runs of when that lowest SOC came [min]")


class MedianTime(_Out):
    median: float | None = Field(description="[min]; null when more than half of the runs never get there")


class BatteryEvents(_Out):
    min_soc: MinSocEvent
    first_full_charge_t_min: MedianTime = Field(description="first time SOC ≥ 0.99")


class MissionResult(_Out):
    runs: int
    censored: int = Field(description="runs still flying at mission.max_duration_h")
    flight_time_min: FlightTimeStats
    success: Success
    decision: Decision | None = Field(
        None, description="with required_probability: go, no-go or uncertain, from success.ci95"
    )
    decision_reason: str | None = Field(None, description="the decision in words")
    survival: Survival
    histogram: Histogram
    soc: SocFan | None = None
    events: BatteryEvents | None = None
    request: dict
    request_hash: str
    model_version: str
    start_time_lst: str | None = Field(None, description="the start in local standard time, HH:MM")
    start_time_local: str | None = Field(
        None, description="the start on the operator's clock (location.timezone; the LST without one), HH:MM"
    )
    start_date_local: str | None = Field(None, description="the start's date on the operator's clock")
    utc_offset: str | None = Field(None, description="offset of the operator's clock from UTC at the start, ±HH:MM")
    standard_meridian_deg: float | None = Field(None, description="the meridian of the LST used [deg]")
    engine: str = "fast"
    warnings: list[str] = []
    timings_s: dict[str, float] = {}
