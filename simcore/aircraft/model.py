"""The aircraft as a typed record: geometry, mass, aerodynamic derivatives, propeller, autopilot.

docs/model.md §1–§2. An aircraft is a TOML record in ``simcore/data/aircraft/<name>.toml`` with a
comment per value; :func:`load_aircraft` reads it into frozen dataclasses. The drag polar
coefficients C_D0, C_D1, C_D2 are not stored in the record: the loader fits them by ordinary least
squares (:func:`fit_drag_polar`) to the polar table that the record names, so a user can drop in
the Type-1 (fixed speed) polar exported by XFLR5.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from simcore.autopilot.gains import AutopilotGains
from simcore.data import load_record, record_path


@dataclass(frozen=True)
class Geometry:
    """Reference geometry of the aerodynamic derivatives.

    Attributes
    ----------
    wingspan_m : float
        Wingspan b [m].
    length_m : float
        Fuselage length [m] (descriptive; not used by the equations).
    wing_area_m2 : float
        Reference wing area S [m2].
    mean_chord_m : float
        Mean aerodynamic chord c̄ [m].
    """

    wingspan_m: float
    length_m: float
    wing_area_m2: float
    mean_chord_m: float


@dataclass(frozen=True)
class MassProperties:
    """Mass, inertia about the reference point O and the centre-of-gravity offset (docs/model.md §1).

    Attributes
    ----------
    mass_kg : float
        Take-off mass m [kg], constant over the flight.
    ixx_kgm2, iyy_kgm2, izz_kgm2 : float
        Moments of inertia about the body axes through O [kg m2].
    ixz_kgm2 : float
        Product of inertia I_xz [kg m2]; I_xy = I_yz = 0 by symmetry.
    cg_offset_m : tuple of float
        r_C, the centre of gravity relative to O in body axes [m].
    """

    mass_kg: float
    ixx_kgm2: float
    iyy_kgm2: float
    izz_kgm2: float
    ixz_kgm2: float
    cg_offset_m: tuple[float, float, float]

    @property
    def inertia_kgm2(self) -> np.ndarray:
        """The inertia matrix I_O (positive-definite convention, I_xz off-diagonal with a minus sign)."""
        return np.array(
            [
                [self.ixx_kgm2, 0.0, -self.ixz_kgm2],
                [0.0, self.iyy_kgm2, 0.0],
                [-self.ixz_kgm2, 0.0, self.izz_kgm2],
            ]
        )


@dataclass(frozen=True)
class LongitudinalDerivatives:
    """One longitudinal coefficient C = C_0 + C_α α + C_q q* + C_δE δE (lift C_L or pitching moment C_m)."""

    c0: float
    alpha: float
    q: float
    elevator: float


@dataclass(frozen=True)
class LateralDerivatives:
    """One lateral coefficient C = C_0 + C_β β + C_p p* + C_r r* + C_δA δA + C_δR δR (C_Y, C_l or C_n)."""

    c0: float
    beta: float
    p: float
    r: float
    aileron: float
    rudder: float


@dataclass(frozen=True)
class DragPolar:
    """C_D = C_D0 + C_D1 α + C_D2 α² + C_DδE δE, α in radians (docs/model.md §1)."""

    c0: float
    alpha: float
    alpha2: float
    elevator: float


@dataclass(frozen=True)
class AeroDerivatives:
    """The stability-axis aerodynamic model of docs/model.md §1 (all angles and rates in radians).

    Rates enter non-dimensionally: p* = p b/(2V), q* = q c̄/(2V), r* = r b/(2V). Moments are about the
    reference point O.
    """

    drag: DragPolar
    side: LateralDerivatives
    lift: LongitudinalDerivatives
    roll: LateralDerivatives
    pitch: LongitudinalDerivatives
    yaw: LateralDerivatives


@dataclass(frozen=True)
class PropellerRegression:
    """Polynomial C(J, β_p) = c0 + j J + j2 J² + j3 J³ + beta β + beta2 β² + beta3 β³ + beta_j β J + beta_j2 β J².

    docs/model.md §1 (Budinger et al. 2020 regressions for APC-type fixed-pitch propellers).
    """

    c0: float = 0.0
    j: float = 0.0
    j2: float = 0.0
    j3: float = 0.0
    beta: float = 0.0
    beta2: float = 0.0
    beta3: float = 0.0
    beta_j: float = 0.0
    beta_j2: float = 0.0


@dataclass(frozen=True)
class Propeller:
    """Fixed-pitch propeller, its rotor and the motor chain (docs/model.md §1).

    Attributes
    ----------
    diameter_m : float
        Propeller diameter D [m].
    pitch_m : float
        Geometric pitch k_p [m]; β_p = k_p/D.
    thrust : PropellerRegression
        C_T(J, β_p).
    power : PropellerRegression
        C_P(J, β_p).
    thrust_point_m : tuple of float
        r_T, the point of application of the thrust relative to O in body axes [m].
    rotor_inertia_kgm2 : float
        I_eng, polar inertia of propeller and motor bell about the shaft [kg m2].
    spin_direction : int
        s_rot = +1 for a rotor spinning about +x (clockwise seen from behind), −1 otherwise.
    eta_motor, eta_esc : float
        Motor and speed-controller efficiencies η_motor, η_ESC [-].
    rpm_min, rpm_max : float
        Range of the engine-speed command [rpm].
    advance_ratio_max : float
        Upper end of the regressions' validity in J; beyond it they are evaluated at this bound.
    """

    diameter_m: float
    pitch_m: float
    thrust: PropellerRegression
    power: PropellerRegression
    thrust_point_m: tuple[float, float, float]
    rotor_inertia_kgm2: float
    spin_direction: int
    eta_motor: float
    eta_esc: float
    rpm_min: float
    rpm_max: float
    advance_ratio_max: float

    @property
    def pitch_ratio(self) -> float:
        """β_p = k_p/D [-]."""
        return self.pitch_m / self.diameter_m


@dataclass(frozen=True)
class TurnPerformance:
    """How the aircraft turns: the bank of a coordinated turn and the roll rate into and out of it.

    Attributes
    ----------
    bank_rad : float
        Bank angle of the coordinated turns of the quasi-steady profile, and the bank-command limit
        of the autopilot's heading loop [rad]; the turn radius is V²/(g tan φ).
    roll_rate_rad_s : float
        Constant roll rate of the quasi-steady profile's roll-in and roll-out [rad s-1].
    """

    bank_rad: float
    roll_rate_rad_s: float


@dataclass(frozen=True)
class Aircraft:
    """One aircraft record (docs/model.md §1). Built by :func:`load_aircraft`.

    ``record`` is the parsed data file as read (read-only), for the tables other models own
    (``[calibration]``, PV and battery references).
    """

    name: str
    geometry: Geometry
    mass: MassProperties
    aero: AeroDerivatives
    propeller: Propeller
    turn: TurnPerformance
    autopilot: AutopilotGains
    record: Mapping[str, Any] = dataclasses.field(compare=False, repr=False)

    def flight_fingerprint(self) -> str:
        """SHA-256 of every value that shapes the flight (every typed part; not the name or ``record``)."""
        payload = {f.name: dataclasses.asdict(getattr(self, f.name)) for f in dataclasses.fields(self)[1:-1]}
        text = json.dumps(payload, sort_keys=True, separators=(",", ":"), default=float)
        return hashlib.sha256(text.encode()).hexdigest()


def fit_drag_polar(alpha_rad: ArrayLike, cd: ArrayLike) -> tuple[float, float, float]:
    """Ordinary least-squares fit of C_D = C_D0 + C_D1 α + C_D2 α² to a polar table. docs/model.md §1.

    Y = X Θ + ε with X_i = [1, α_i, α_i²]; Θ̂ minimises |Y − X Θ|², solved with
    :func:`numpy.linalg.lstsq` (QR/SVD) rather than the normal equations (XᵀX)⁻¹XᵀY, which square
    the condition number.

    Parameters
    ----------
    alpha_rad : array_like
        Angles of attack α_i [rad].
    cd : array_like
        Drag coefficients C_D,i [-].

    Returns
    -------
    tuple of float
        (C_D0, C_D1 [rad-1], C_D2 [rad-2]).
    """
    alpha = np.asarray(alpha_rad, dtype=float)
    y = np.asarray(cd, dtype=float)
    if alpha.ndim != 1 or alpha.shape != y.shape:
        raise ValueError("alpha_rad and cd must be 1-D arrays of equal length")
    if np.unique(alpha).size < 3:
        raise ValueError("a quadratic drag polar needs at least 3 distinct angles of attack")
    design = np.column_stack([np.ones_like(alpha), alpha, alpha**2])
    theta, *_ = np.linalg.lstsq(design, y, rcond=None)
    return float(theta[0]), float(theta[1]), float(theta[2])


def read_polar(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Angle of attack [deg] and C_D columns of a polar table.

    Reads comma-separated tables with a header row (the shipped format) and XFLR5 polar exports
    (whitespace-separated, a free-text preamble, a header row naming ``alpha`` and ``CD``). Lines
    starting with ``#`` are comments.
    """
    header: list[str] | None = None
    rows: list[list[float]] = []
    for raw in path.read_text().splitlines():
        line = raw.strip()
        if not line or line.startswith("#") or set(line) <= {"-", "_", " "}:
            continue
        fields = [f for f in line.replace(",", " ").split() if f]
        if header is None:
            lowered = [f.lower() for f in fields]
            if "alpha" in lowered or "alpha_deg" in lowered:
                header = lowered
            continue
        rows.append([float(f) for f in fields])
    if header is None or not rows:
        raise ValueError(f"{path}: no polar table (a header row with 'alpha' and 'CD' followed by numbers)")
    table = np.array(rows)
    alpha_col = header.index("alpha_deg") if "alpha_deg" in header else header.index("alpha")
    if "cd" not in header:
        raise ValueError(f"{path}: the polar table has no 'CD' column")
    return table[:, alpha_col], table[:, header.index("cd")]


def _longitudinal(table: Mapping[str, float]) -> LongitudinalDerivatives:
    return LongitudinalDerivatives(
        c0=float(table["c0"]), alpha=float(table["alpha"]), q=float(table["q"]), elevator=float(table["elevator"])
    )


def _lateral(table: Mapping[str, float]) -> LateralDerivatives:
    return LateralDerivatives(**{f.name: float(table[f.name]) for f in dataclasses.fields(LateralDerivatives)})


def _vector3(values: list[float], what: str) -> tuple[float, float, float]:
    if len(values) != 3:
        raise ValueError(f"{what} must have 3 components (x, y, z), got {len(values)}")
    x, y, z = (float(v) for v in values)
    return x, y, z


def aircraft_from_record(name: str, record: Mapping[str, Any], polar_dir: Path) -> Aircraft:
    """Build an :class:`Aircraft` from a parsed record; the polar table path is relative to ``polar_dir``."""
    geo = record["geometry"]
    mass = record["mass"]
    aero = record["aero"]
    prop = record["propeller"]
    turn = record["turn"]
    alpha_deg, cd = read_polar(polar_dir / aero["drag"]["polar_table"])
    c_d0, c_d1, c_d2 = fit_drag_polar(np.radians(alpha_deg), cd)
    spin = int(prop["spin_direction"])
    if spin not in (-1, 1):
        raise ValueError(f"propeller.spin_direction must be +1 or -1, got {spin}")
    return Aircraft(
        name=name,
        geometry=Geometry(
            wingspan_m=float(geo["wingspan_m"]),
            length_m=float(geo["length_m"]),
            wing_area_m2=float(geo["wing_area_m2"]),
            mean_chord_m=float(geo["mean_chord_m"]),
        ),
        mass=MassProperties(
            mass_kg=float(mass["mass_kg"]),
            ixx_kgm2=float(mass["ixx_kgm2"]),
            iyy_kgm2=float(mass["iyy_kgm2"]),
            izz_kgm2=float(mass["izz_kgm2"]),
            ixz_kgm2=float(mass["ixz_kgm2"]),
            cg_offset_m=_vector3(mass["cg_offset_m"], "mass.cg_offset_m"),
        ),
        aero=AeroDerivatives(
            drag=DragPolar(c0=c_d0, alpha=c_d1, alpha2=c_d2, elevator=float(aero["drag"]["elevator"])),
            side=_lateral(aero["side"]),
            lift=_longitudinal(aero["lift"]),
            roll=_lateral(aero["roll"]),
            pitch=_longitudinal(aero["pitch"]),
            yaw=_lateral(aero["yaw"]),
        ),
        propeller=Propeller(
            diameter_m=float(prop["diameter_m"]),
            pitch_m=float(prop["pitch_m"]),
            thrust=PropellerRegression(**{k: float(v) for k, v in prop["thrust_coefficient"].items()}),
            power=PropellerRegression(**{k: float(v) for k, v in prop["power_coefficient"].items()}),
            thrust_point_m=_vector3(prop["thrust_point_m"], "propeller.thrust_point_m"),
            rotor_inertia_kgm2=float(prop["rotor_inertia_kgm2"]),
            spin_direction=spin,
            eta_motor=float(prop["eta_motor"]),
            eta_esc=float(prop["eta_esc"]),
            rpm_min=float(prop["rpm_min"]),
            rpm_max=float(prop["rpm_max"]),
            advance_ratio_max=float(prop["advance_ratio_max"]),
        ),
        turn=TurnPerformance(
            bank_rad=math.radians(float(turn["bank_deg"])),
            roll_rate_rad_s=math.radians(float(turn["roll_rate_deg_s"])),
        ),
        autopilot=AutopilotGains.from_record(record["autopilot"]),
        record=MappingProxyType(dict(record)),
    )


def load_aircraft(name: str = "cularis") -> Aircraft:
    """Load the built-in aircraft record ``name`` (``simcore/data/aircraft/<name>.toml``). docs/model.md §1."""
    return aircraft_from_record(name, load_record("aircraft", name), record_path("aircraft", name).parent)
