"""The performance kind of aircraft record: what a builder knows, flown by the quasi-steady fidelity.

docs/model.md §1.1. Mass, wing area and span, a drag polar (C_D0 and Oswald factor, or a table
of (C_L, C_D)) with the propulsion chain's efficiency, or a measured level-flight electric power
at one airspeed and air density; the avionics draw, the PV modules and the battery pack.

Power in quasi-steady flight at airspeed V, density ρ, load factor n and flight-path angle γ::

    C_L = 2 n m g cos γ / (ρ V² S)
    C_D = C_D0 + C_L² / (π e AR)          (or the least-squares parabola of the polar table)
    P   = (½ ρ V² S C_D · V + m g V sin γ) / η

A measured level power P_m at (V_m, ρ_m) scales this curve through its point: P × P_m / P(V_m, ρ_m,
1, 0) (with the polar when given, else with e = ``DEFAULT_OSWALD`` and the C_D0 that reproduces
the point). The angle of attack, needed only for the wing's attitude toward the sun, is
C_L / a with the finite-wing lift slope a = 2π AR / (2 + √(AR² + 4)) (Helmbold).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator, model_validator
from pydantic_core import PydanticCustomError

from simcore.aircraft.model import TurnPerformance
from simcore.atmosphere import density_kgm3
from simcore.batteries import BatterySpec
from simcore.gravity import gravity_ms2

#: Oswald factor assumed when only a measured level power is given [-].
DEFAULT_OSWALD = 0.85
#: Sea-level ISA density, for the stall check of a record [kg m-3].
SEA_LEVEL_DENSITY_KGM3 = 1.225
_G0 = 9.80665


def _error(message: str) -> PydanticCustomError:
    return PydanticCustomError("value_error", message)


class _Rec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Wing(_Rec):
    area_m2: float = Field(gt=0.0, le=200.0, description="reference wing area S")
    span_m: float = Field(gt=0.0, le=100.0, description="wingspan b")


class Drag(_Rec):
    """C_D0 with the Oswald factor, or a polar table of (C_L, C_D) with C_L strictly increasing."""

    cd0: float | None = Field(None, gt=0.0, lt=1.0)
    oswald: float | None = Field(None, gt=0.0, le=1.0)
    polar: list[tuple[float, float]] | None = Field(None, min_length=3, max_length=500)

    @field_validator("polar")
    @classmethod
    def _monotonic(cls, value: list[tuple[float, float]] | None) -> list[tuple[float, float]] | None:
        if value is None:
            return value
        cl = np.array([p[0] for p in value])
        cd = np.array([p[1] for p in value])
        if np.any(np.diff(cl) <= 0.0):
            raise _error("drag.polar: C_L must increase strictly from row to row (a polar that is not monotonic)")
        if np.any(cd <= 0.0):
            raise _error("drag.polar: every C_D must be > 0")
        return value

    @model_validator(mode="after")
    def _one_way(self) -> Drag:
        if self.polar is None and (self.cd0 is None or self.oswald is None):
            raise _error("drag needs cd0 and oswald, or polar")
        if self.polar is not None and (self.cd0 is not None or self.oswald is not None):
            raise _error("drag takes cd0 and oswald, or polar, not both")
        return self


class LevelPower(_Rec):
    electric_w: float = Field(gt=0.0, le=100_000.0, description="measured electric power in level flight")
    airspeed_ms: float = Field(gt=0.0, le=100.0)
    air_density_kgm3: float = Field(1.225, gt=0.3, le=1.5)


class Propulsion(_Rec):
    efficiency: float = Field(0.6, gt=0.0, le=1.0, description="η = η_ESC η_motor η_propeller")
    max_electric_w: float | None = Field(None, gt=0.0, le=100_000.0, description="flights asking more are flagged")


class MpptLoss(_Rec):
    a_w: float = Field(ge=0.0)
    b: float = Field(ge=0.0, lt=1.0)
    c_per_w: float = Field(ge=0.0)


class Pv(_Rec):
    area_m2: float = Field(ge=0.0, le=200.0, description="PV area S_PV (≤ the wing area)")
    module_efficiency: float = Field(gt=0.0, lt=1.0, description="η_c,ref at 25 °C")
    temperature_coefficient_per_k: float = Field(0.0041, ge=0.0, le=0.02, description="β_ref")
    camber_factor: float = Field(1.0, gt=0.0, le=1.0, description="η_c,a")
    mppt_efficiency: float | None = Field(0.95, gt=0.0, le=1.0, description="a constant MPPT efficiency")
    mppt_loss: MpptLoss | None = Field(None, description="or the loss a + b P + c P² of docs/model.md §5")


class Turn(_Rec):
    bank_deg: float = Field(30.0, gt=0.0, le=60.0)
    roll_rate_deg_s: float = Field(30.0, gt=0.0, le=360.0)


class PerformanceRecord(_Rec):
    """An aircraft as its builder knows it (INTERFACE.md, "Any aircraft")."""

    kind: Literal["performance"] = "performance"
    name: str = Field(pattern=r"^[a-z0-9][a-z0-9_.-]{0,63}$", description="lower case, digits, . _ -")
    description: str = Field("", max_length=500)
    mass_kg: float = Field(gt=0.0, le=1000.0)
    wing: Wing
    cruise_airspeed_ms: float = Field(gt=0.0, le=100.0)
    cl_max: float = Field(1.3, gt=0.2, le=3.0, description="maximum lift coefficient (stall)")
    drag: Drag | None = None
    level_power: LevelPower | None = None
    propulsion: Propulsion = Propulsion()
    avionics_power_w: float = Field(0.0, ge=0.0, le=10_000.0)
    pv: Pv
    battery: BatterySpec
    turn: Turn = Turn()

    @field_validator("pv")
    @classmethod
    def _pv_on_the_wing(cls, value: Pv, info: ValidationInfo) -> Pv:
        wing = info.data.get("wing")
        if wing is not None and value.area_m2 > wing.area_m2:
            raise _error(f"pv.area_m2 ({value.area_m2:g} m2) is larger than the wing ({wing.area_m2:g} m2)")
        return value

    @model_validator(mode="after")
    def _flyable(self) -> PerformanceRecord:
        if self.drag is None and self.level_power is None:
            raise _error("give drag (with propulsion.efficiency) or level_power")
        stall = math.sqrt(2.0 * self.mass_kg * _G0 / (SEA_LEVEL_DENSITY_KGM3 * self.wing.area_m2 * self.cl_max))
        if self.cruise_airspeed_ms < stall:
            raise _error(
                f"cruise_airspeed_ms ({self.cruise_airspeed_ms:g} m/s) is below the sea-level stall speed "
                f"{stall:.2f} m/s with cl_max = {self.cl_max:g}"
            )
        if self.level_power is not None and self.level_power.airspeed_ms < stall:
            raise _error(f"level_power.airspeed_ms is below the sea-level stall speed {stall:.2f} m/s")
        if self.drag is None:
            performance_aircraft(self)  # the C_D0 the measured point implies must be positive
        return self

    def content_hash(self) -> str:
        """``sha256:<hex>`` of the record's canonical JSON."""
        text = json.dumps(self.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))
        return "sha256:" + hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True)
class PointDrag:
    """C_D(C_L) = c0 + c1 C_L + c2 C_L² [-]."""

    c0: float
    c1: float
    c2: float

    def cd(self, cl: np.ndarray | float) -> np.ndarray | float:
        return self.c0 + self.c1 * cl + self.c2 * cl * cl


@dataclass(frozen=True)
class FlightPoint:
    """A quasi-steady flight condition of a performance aircraft (what the quasi-steady profile reads)."""

    alpha_rad: float
    prop_power_w: float
    flight_path_rad: float
    cl: float


@dataclass(frozen=True)
class PerformanceAircraft:
    """A performance record's flight model (module docstring)."""

    name: str
    mass_kg: float
    wing_area_m2: float
    span_m: float
    cl_max: float
    drag: PointDrag
    efficiency: float
    power_scale: float  # P_m / P(V_m, ρ_m) of a measured level power; 1 without one
    max_electric_w: float | None
    turn: TurnPerformance
    record: PerformanceRecord = field(compare=False, repr=False)

    @property
    def aspect_ratio(self) -> float:
        return self.span_m**2 / self.wing_area_m2

    @property
    def lift_slope_per_rad(self) -> float:
        """Helmbold's finite-wing lift slope 2π AR / (2 + √(AR² + 4)) [rad-1]."""
        ar = self.aspect_ratio
        return 2.0 * math.pi * ar / (2.0 + math.sqrt(ar * ar + 4.0))

    def flight_fingerprint(self) -> str:
        """SHA-256 of what shapes the flight (the record without its name, description, PV and battery)."""
        flight = self.record.model_dump(
            mode="json", exclude={"name", "description", "pv", "battery", "avionics_power_w"}
        )
        return hashlib.sha256(json.dumps(flight, sort_keys=True).encode()).hexdigest()

    def electric_power_w(
        self,
        airspeed_ms: float,
        density_kgm3: float,
        gravity: float,
        load_factor: float = 1.0,
        gamma_rad: float = 0.0,
    ) -> tuple[float, float]:
        """(P, C_L): electric propulsion power [W] and lift coefficient at the condition (module docstring)."""
        return _power_w(self.drag, self.efficiency, self.mass_kg, self.wing_area_m2, airspeed_ms, density_kgm3,
                        gravity, load_factor, gamma_rad, self.power_scale)  # fmt: skip


def _power_w(drag, efficiency, mass_kg, area_m2, airspeed_ms, density, gravity, load_factor, gamma_rad, scale):
    q = 0.5 * density * airspeed_ms**2
    cl = load_factor * mass_kg * gravity * math.cos(gamma_rad) / (q * area_m2)
    drag_n = q * area_m2 * drag.cd(cl)
    power = (drag_n * airspeed_ms + mass_kg * gravity * airspeed_ms * math.sin(gamma_rad)) / efficiency
    return power * scale, cl


def _polar(record: PerformanceRecord, aspect_ratio: float) -> PointDrag:
    drag = record.drag
    if drag.polar is not None:
        table = np.array(drag.polar, dtype=float)
        cl, cd = table[:, 0], table[:, 1]
        c2, c1, c0 = np.linalg.lstsq(np.column_stack([cl**2, cl, np.ones_like(cl)]), cd, rcond=None)[0]
        return PointDrag(float(c0), float(c1), float(c2))
    return PointDrag(float(drag.cd0), 0.0, 1.0 / (math.pi * float(drag.oswald) * aspect_ratio))


def performance_aircraft(record: PerformanceRecord) -> PerformanceAircraft:
    """The flight model of a performance record.

    Raises
    ------
    pydantic_core.PydanticCustomError
        When a measured level power alone implies C_D0 ≤ 0 (a power too low for the mass and wing).
    """
    area, span = record.wing.area_m2, record.wing.span_m
    ar = span * span / area
    efficiency = record.propulsion.efficiency
    scale = 1.0
    measured = record.level_power
    if record.drag is not None:
        drag = _polar(record, ar)
        if measured is not None:
            model_w, _ = _power_w(drag, efficiency, record.mass_kg, area, measured.airspeed_ms,
                                  measured.air_density_kgm3, _G0, 1.0, 0.0, 1.0)  # fmt: skip
            scale = measured.electric_w / model_w
    else:
        q = 0.5 * measured.air_density_kgm3 * measured.airspeed_ms**2
        cl = record.mass_kg * _G0 / (q * area)
        induced = 1.0 / (math.pi * DEFAULT_OSWALD * ar)
        cd0 = measured.electric_w * efficiency / (q * area * measured.airspeed_ms) - induced * cl * cl
        if cd0 <= 0.0:
            raise _error(
                f"level_power.electric_w ({measured.electric_w:g} W) is less than the induced power alone "
                f"at {measured.airspeed_ms:g} m/s with efficiency {efficiency:g} (C_D0 would be {cd0:.4f})"
            )
        drag = PointDrag(cd0, 0.0, induced)
    return PerformanceAircraft(
        name=record.name,
        mass_kg=record.mass_kg,
        wing_area_m2=area,
        span_m=span,
        cl_max=record.cl_max,
        drag=drag,
        efficiency=efficiency,
        power_scale=scale,
        max_electric_w=record.propulsion.max_electric_w,
        turn=TurnPerformance(math.radians(record.turn.bank_deg), math.radians(record.turn.roll_rate_deg_s)),
        record=record,
    )


class PerformanceTrims:
    """Flight points of a performance aircraft at (altitude, climb angle, load factor), as the quasi-steady
    profile asks them of a trim (:mod:`simcore.aircraft.quasi_steady`)."""

    def __init__(self, aircraft: PerformanceAircraft, airspeed_ms: float, latitude_deg: float) -> None:
        self.aircraft, self.airspeed_ms, self.latitude_deg = aircraft, airspeed_ms, latitude_deg
        self.warnings: list[str] = []

    def at(self, altitude_msl_m: float, gamma_rad: float, load_factor: float = 1.0) -> FlightPoint:
        ac = self.aircraft
        rho = float(density_kgm3(altitude_msl_m))
        g = float(gravity_ms2(math.radians(self.latitude_deg), altitude_msl_m))
        power, cl = ac.electric_power_w(self.airspeed_ms, rho, g, load_factor, gamma_rad)
        if cl > ac.cl_max:
            self.warnings.append(f"C_L {cl:.2f} above cl_max {ac.cl_max:g} at load factor {load_factor:.2f}")
        if power < 0.0:
            self.warnings.append(
                f"a descent at {math.degrees(gamma_rad):.2f}° is steeper than the engine-off glide: flown engine-off"
            )
            power = 0.0
        if ac.max_electric_w is not None and power > ac.max_electric_w:
            self.warnings.append(f"propulsion asks {power:.0f} W, above max_electric_w {ac.max_electric_w:g} W")
        self.warnings = list(dict.fromkeys(self.warnings))
        return FlightPoint(cl / ac.lift_slope_per_rad, power, gamma_rad, cl)

    def bank_table(self, altitude_msl_m: float, gamma_rad: float, max_bank_rad: float) -> tuple[np.ndarray, ...]:
        """Bank grid [rad] with α [rad] and P_P [W] on it (turns at their load factor 1/cos φ)."""
        banks = np.linspace(0.0, max_bank_rad, 16)
        points = [self.at(altitude_msl_m, gamma_rad, 1.0 / math.cos(b)) for b in banks]
        return banks, np.array([p.alpha_rad for p in points]), np.array([p.prop_power_w for p in points])
