"""The mission request: one validated schema shared by the CLI, the API and the workers.

Field names and defaults follow ``INTERFACE.md`` (the public contract). Every field has a
default, so ``{}`` is the study's default case. Invalid input raises
``pydantic.ValidationError`` whose ``loc`` names the offending field and whose message states
the allowed range; nothing is computed before validation passes.
"""

from __future__ import annotations

import datetime as dt
import hashlib
import json
from typing import Annotated, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from simcore.cloud_forecast_request import CloudForecastBlock
from simcore.data import available

#: Cloud-type presets of docs/model.md §4.2: (k_min,DNI, k_max,DHI).
CLOUD_PRESETS: dict[str, tuple[float, float]] = {
    "near_clear": (0.8, 1.2),
    "light": (0.6, 1.4),
    "moderate": (0.2, 1.8),
    "heavy": (0.1, 2.2),
}

HHMM = Annotated[str, Field(pattern=r"^([01]\d|2[0-3]):[0-5]\d$", examples=["12:00"])]


def hhmm_to_hours(value: str) -> float:
    """``"HH:MM"`` → decimal hours."""
    hours, minutes = value.split(":")
    return int(hours) + int(minutes) / 60.0


def hours_to_hhmm(hours: float) -> str:
    """Decimal hours → ``"HH:MM"`` (rounded to the minute, wrapped to one day)."""
    total = int(round(hours * 60.0)) % (24 * 60)
    return f"{total // 60:02d}:{total % 60:02d}"


class _Block(BaseModel):
    """Base of every request block: unknown fields are errors, values are immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True)


def _field_error(message: str) -> PydanticCustomError:
    return PydanticCustomError("value_error", message)


class Location(_Block):
    name: str = Field("Warsaw", max_length=200)
    latitude_deg: float = Field(52.2297, ge=-89.0, le=89.0, description="geodetic latitude, north positive")
    longitude_deg: float = Field(21.0122, ge=-180.0, le=180.0, description="east positive")
    standard_meridian_deg: float = Field(
        15.0, ge=-180.0, le=180.0, description="meridian of the local standard time (no daylight saving)"
    )
    elevation_m: float = Field(106.0, ge=-430.0, le=6000.0, description="ground elevation above sea level")
    climate: str = Field("warsaw", description="built-in climate record (τ table, temperatures)")

    @field_validator("climate")
    @classmethod
    def _known_climate(cls, value: str) -> str:
        known = available("climates")
        if value not in known:
            raise _field_error(f"unknown climate {value!r}; allowed: {', '.join(known)}")
        return value


class Irradiance(_Block):
    model: Literal["ashrae"] = "ashrae"
    ashrae_edition: Literal["2009", "2013", "2017"] | None = Field(
        None, description="exponent set; null = the edition of the climate record's τ table"
    )
    tau_b: float | None = Field(None, gt=0.0, le=2.0, description="beam pseudo-optical depth; null = climate table")
    tau_d: float | None = Field(None, gt=0.0, le=5.0, description="diffuse pseudo-optical depth; null = climate table")
    bias_dni_wm2: float = Field(50.0, ge=-500.0, le=500.0)
    bias_dhi_wm2: float = Field(10.0, ge=-500.0, le=500.0)
    sigma_dni_wm2: float = Field(40.0, ge=0.0, le=500.0)
    sigma_dhi_wm2: float = Field(5.0, ge=0.0, le=500.0)
    sigma_shift: float | None = Field(
        None, ge=-5.0, le=5.0, description="null: random draw per run; a number: deterministic shift ν₀ + α_σ σ"
    )
    albedo: float = Field(0.24, ge=0.0, le=1.0)
    albedo_roughness: float = Field(0.4, ge=0.0, le=2.0, description="Briegleb d_r")

    @model_validator(mode="after")
    def _tau_pair(self) -> Irradiance:
        if (self.tau_b is None) != (self.tau_d is None):
            missing = "tau_d" if self.tau_d is None else "tau_b"
            raise _field_error(f"tau_b and tau_d go together: {missing} is missing")
        return self


class Clouds(_Block):
    enabled: bool = True
    preset: Literal["near_clear", "light", "moderate", "heavy"] = "moderate"
    mean_cloudy_h: float = Field(1.0, gt=0.0, le=240.0, description="t₀, mean cloudy duration")
    mean_clear_h: float = Field(1.5, gt=0.0, le=240.0, description="t₁, mean clear duration")
    min_dwell_min: float = Field(10.0, ge=0.0, le=600.0, description="t_min, no transition before it")
    k_dni_min: float | None = Field(None, ge=0.0, le=1.0, description="overrides the preset's k_min,DNI")
    k_dhi_max: float | None = Field(None, ge=1.0, le=5.0, description="overrides the preset's k_max,DHI")
    p_opaque: float = Field(0.5, ge=0.0, le=1.0, description="p_op, probability that a cloudy episode is fully opaque")
    ramp_min: float = Field(20.0, gt=0.0, le=600.0, description="t_ramp, smoothing of cloud edges")
    step_min: float = Field(10.0, ge=1.0, le=60.0, description="Δt of the cloud grid")
    forecast: CloudForecastBlock | None = Field(
        None, description="hourly cover (or an Open-Meteo response) in place of t₀, t₁ (docs/model.md §4.2.1)"
    )

    @model_validator(mode="after")
    def _durations(self) -> Clouds:
        # docs/model.md §4.2: t_i ≥ t_min + Δt so that the transition probability is ≤ 1.
        floor_h = (self.min_dwell_min + self.step_min) / 60.0
        for name in ("mean_cloudy_h", "mean_clear_h"):
            if getattr(self, name) < floor_h - 1e-12:
                raise _field_error(
                    f"{name} must be >= min_dwell_min + step_min = {floor_h:.4g} h (got {getattr(self, name):g} h)"
                )
        if self.ramp_min < self.step_min:
            raise _field_error(f"ramp_min must be >= step_min = {self.step_min:g} min (got {self.ramp_min:g})")
        return self

    @property
    def k_dni(self) -> float:
        return CLOUD_PRESETS[self.preset][0] if self.k_dni_min is None else self.k_dni_min

    @property
    def k_dhi(self) -> float:
        return CLOUD_PRESETS[self.preset][1] if self.k_dhi_max is None else self.k_dhi_max


class Temperature(_Block):
    t_min_c: float | None = Field(None, ge=-80.0, le=60.0, description="daily minimum; null = climate normal")
    t_max_c: float | None = Field(None, ge=-80.0, le=60.0, description="daily maximum; null = climate normal")
    t_min_time_lst: HHMM | None = Field(None, description="time of the minimum; null = sunrise")
    t_max_time_lst: HHMM | None = Field(None, description="time of the maximum; null = climate record (14:00)")

    @model_validator(mode="after")
    def _order(self) -> Temperature:
        if self.t_min_c is not None and self.t_max_c is not None and self.t_min_c > self.t_max_c:
            raise _field_error(f"t_min_c ({self.t_min_c:g}) must be <= t_max_c ({self.t_max_c:g})")
        return self


class Design(_Block):
    aircraft: str = Field("cularis", description="built-in aircraft record")
    solar_coverage: float = Field(0.3, ge=0.0, le=1.0, description="α_S, PV area / wing area")
    battery_capacity_ah: float = Field(3.195, gt=0.0, le=100.0)
    pv_efficiency_ref: float | None = Field(
        None,
        gt=0.0,
        lt=1.0,
        description=(
            "η_c,ref, the PV cell efficiency at the reference cell temperature 25 °C; the array delivers "
            "η_c,ref · η_c,a · (1 − β_ref (T_c − 25 °C)) of the irradiance on it, η_c,a being the camber factor "
            "of the PV record (0.90) and the last factor the temperature derating; "
            "null = the calibrated product η_c,ref · η_c,a of the aircraft file ÷ η_c,a"
        ),
    )
    subsystem_power_w: float | None = Field(None, ge=0.0, le=1000.0, description="P_sub; null = calibrated value")

    @field_validator("aircraft")
    @classmethod
    def _known_aircraft(cls, value: str) -> str:
        known = available("aircraft")
        if value not in known:
            raise _field_error(f"unknown aircraft {value!r}; allowed: {', '.join(known)}")
        return value


class Diamond(_Block):
    entry_leg_m: float = Field(250.0, gt=0.0, le=20000.0, description="initial straight leg, northbound")
    leg_m: float = Field(250.0, gt=0.0, le=20000.0, description="side of the diamond")


class Lawnmower(_Block):
    leg_m: float = Field(400.0, gt=0.0, le=20000.0, description="length of each parallel leg")
    spacing_m: float = Field(100.0, gt=0.0, le=5000.0, description="distance between legs")
    legs: int = Field(4, ge=2, le=100, description="number of parallel legs (even closes the loop cleanly)")


class VariableAltitude(_Block):
    climb_m: float = Field(25.0, ge=-500.0, le=500.0, description="altitude change of the upper diamond")
    transition_m: float = Field(400.0, gt=0.0, le=20000.0, description="straight transition leg")
    buffer_m: float = Field(50.0, ge=0.0, le=5000.0, description="level buffers after and before the turns")


class Mission(_Block):
    trajectory: Literal["diamond", "lawnmower", "variable_altitude_diamond", "waypoints"] = "diamond"
    waypoints_ne_m: list[tuple[float, float]] | None = Field(
        None, max_length=1000, description="closed loop of (north, east) points [m] for trajectory=waypoints"
    )
    entry_waypoints_ne_m: list[tuple[float, float]] | None = Field(
        None, max_length=1000, description="optional entry path flown once before the loop"
    )
    diamond: Diamond = Diamond()
    lawnmower: Lawnmower = Lawnmower()
    variable_altitude: VariableAltitude = VariableAltitude()
    fidelity: Literal["six_dof", "quasi_steady"] = "six_dof"
    altitude_agl_m: float = Field(100.0, gt=0.0, le=3000.0)
    airspeed_ms: float = Field(12.4, ge=8.0, le=25.0, description="true airspeed held by the autopilot")
    initial_soc: float = Field(0.70, gt=0.0, le=1.0)
    min_soc: float = Field(0.15, ge=0.0, lt=1.0)
    max_duration_h: float = Field(24.0, gt=0.0, le=72.0, description="longer flights are reported censored")

    @model_validator(mode="after")
    def _consistency(self) -> Mission:
        if self.min_soc >= self.initial_soc:
            raise _field_error(f"min_soc ({self.min_soc:g}) must be < initial_soc ({self.initial_soc:g})")
        if self.trajectory == "waypoints":
            if self.waypoints_ne_m is None or len(self.waypoints_ne_m) < 3:
                raise _field_error("trajectory 'waypoints' needs waypoints_ne_m with at least 3 loop points")
        elif self.waypoints_ne_m is not None:
            raise _field_error("waypoints_ne_m is only used with trajectory 'waypoints'")
        return self


class Uncertainty(_Block):
    battery_rel: float = Field(0.0, ge=0.0, le=0.5, description="r of α_b ~ U(1−r, 1+r) on Q, B, K, R_b")
    pv_efficiency_rel: float = Field(0.0, ge=0.0, le=0.5, description="r of α_PV ~ U(1−r, 1+r) on η_c,ref")


class MonteCarlo(_Block):
    runs: int = Field(10_000, ge=1, le=1_000_000)
    seed: int = Field(1, ge=0, le=2**63 - 1)


class MissionRequest(_Block):
    """A mission-feasibility question (INTERFACE.md). ``MissionRequest()`` is the study's default case."""

    label: str | None = Field(None, max_length=500, description="free text, not part of the request hash")
    location: Location = Location()
    date: dt.date = dt.date(2026, 7, 15)
    start_time_lst: HHMM = "12:00"
    required_duration_min: float = Field(40.0, gt=0.0, le=72 * 60.0)
    irradiance: Irradiance = Irradiance()
    clouds: Clouds = Clouds()
    temperature: Temperature = Temperature()
    design: Design = Design()
    mission: Mission = Mission()
    uncertainty: Uncertainty = Uncertainty()
    monte_carlo: MonteCarlo = MonteCarlo()

    @property
    def start_hours(self) -> float:
        return hhmm_to_hours(self.start_time_lst)

    def canonical_json(self) -> str:
        """The request with every default filled in, as sorted compact JSON (label excluded)."""
        payload = self.model_dump(mode="json", exclude={"label"})
        return json.dumps(payload, sort_keys=True, separators=(",", ":"))

    def request_hash(self) -> str:
        """``sha256:<hex>`` of :meth:`canonical_json`: equal for requests that compute the same result."""
        return "sha256:" + hashlib.sha256(self.canonical_json().encode()).hexdigest()

    def with_overrides(self, **blocks: dict) -> MissionRequest:
        """A validated copy with some blocks' fields replaced, e.g. ``monte_carlo={"runs": 20}``."""
        data = self.model_dump(mode="json")
        for block, values in blocks.items():
            if isinstance(data.get(block), dict):
                data[block] = {**data[block], **values}
            else:
                data[block] = values
        return MissionRequest.model_validate(data)
