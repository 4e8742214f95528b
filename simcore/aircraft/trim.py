"""Trim: steady, straight, symmetric flight at a given airspeed and altitude.

docs/model.md §1. Longitudinal equations only, with the gyroscopic moment zero (Ω = 0). The unknowns
are the elevator δE₀, the engine speed ω₀ [rpm] and the pitch angle θ₀; the residuals are the
body X-force, Z-force and the pitching moment about O (aerodynamic, thrust r_T × F_T and
gravity r_C × F_g), solved by Levenberg–Marquardt (``scipy.optimize.least_squares(method="lm")``).

The same balance serves three more cases. A flight-path angle γ tilts the velocity (α = θ − γ),
for climbs and descents. A load factor n multiplies the weight in the aircraft's plane of
symmetry: the symmetric-plane balance of a steady coordinated turn banked at φ = acos(1/n),
with the turn's small pitch and yaw rates neglected (the quasi-steady approximation). And the
engine-off glide (:func:`glide`) solves for the glide angle instead of the engine speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from simcore.aircraft import aero, propulsion
from simcore.aircraft.model import Aircraft
from simcore.atmosphere import density_kgm3
from simcore.gravity import gravity_ms2

#: Convergence bound on each residual, relative to the weight (forces) and weight × c̄ (moment) [-].
RESIDUAL_TOLERANCE = 1e-9


class TrimError(RuntimeError):
    """The trim did not converge; the message holds the residuals."""


@dataclass(frozen=True)
class TrimResult:
    """A trimmed flight condition (docs/model.md §1).

    Attributes
    ----------
    elevator_rad : float
        δE₀ [rad] (positive trailing edge down).
    rpm : float
        ω₀, engine speed [rpm].
    theta_rad : float
        θ₀, pitch angle in the plane of symmetry [rad].
    alpha_rad : float
        Angle of attack α₀ = θ₀ − γ [rad].
    cl, cd : float
        Lift and drag coefficients [-].
    lift_to_drag : float
        C_L/C_D [-].
    thrust_n : float
        Propeller thrust [N].
    shaft_power_w : float
        Mechanical power absorbed by the propeller [W].
    prop_power_w : float
        Electrical propulsion power P_P drawn from the battery side [W].
    residuals : tuple of float
        X-force [N], Z-force [N] and pitching moment [N m] left at the solution.
    airspeed_ms, altitude_msl_m, load_factor, flight_path_rad : float
        The condition that was trimmed.
    density_kgm3, gravity_ms2 : float
        ρ and g used.
    warnings : tuple of str
        Propeller-range clamps met at the solution.
    """

    elevator_rad: float
    rpm: float
    theta_rad: float
    alpha_rad: float
    cl: float
    cd: float
    lift_to_drag: float
    thrust_n: float
    shaft_power_w: float
    prop_power_w: float
    residuals: tuple[float, float, float]
    airspeed_ms: float
    altitude_msl_m: float
    load_factor: float
    flight_path_rad: float
    density_kgm3: float
    gravity_ms2: float
    warnings: tuple[str, ...] = ()


def _balance(
    aircraft: Aircraft,
    table: np.ndarray,
    elevator: float,
    rpm: float,
    theta: float,
    gamma: float,
    airspeed_ms: float,
    rho: float,
    weight_n: float,
    warnings: list[str] | None,
) -> tuple[np.ndarray, float]:
    """Body X-force, Z-force [N] and pitching moment about O [N m] with Ω = 0, φ = β = 0; and the thrust."""
    geo, prop = aircraft.geometry, aircraft.propeller
    alpha = theta - gamma
    u, w = airspeed_ms * math.cos(alpha), airspeed_ms * math.sin(alpha)
    fx, _, fz, _, my, _ = aero.body_forces_moments(
        table, geo.wingspan_m, geo.mean_chord_m, geo.wing_area_m2, rho, u, 0.0, w, 0.0, 0.0, 0.0, elevator, 0.0, 0.0
    )
    thrust = float(propulsion.thrust_n(rho, rpm, airspeed_ms, prop, warnings))
    gx, gz = -weight_n * math.sin(theta), weight_n * math.cos(theta)
    r_c, r_t = aircraft.mass.cg_offset_m, prop.thrust_point_m
    # (r_T × [T, 0, 0])_y = z_T T;  (r_C × F_g)_y = z_C g_x − x_C g_z
    moment = my + r_t[2] * thrust + r_c[2] * gx - r_c[0] * gz
    return np.array([fx + thrust + gx, fz + gz, moment]), thrust


def _solve(
    aircraft: Aircraft,
    airspeed_ms: float,
    altitude_msl_m: float,
    latitude_deg: float,
    load_factor: float,
    flight_path_rad: float | None,
) -> TrimResult:
    """Levenberg–Marquardt on (δE, ω, θ) at a given γ, or on (δE, θ, γ) with ω = 0 when γ is None."""
    if load_factor < 1.0:
        raise ValueError(f"load_factor must be >= 1 (got {load_factor:g})")
    rho = float(density_kgm3(altitude_msl_m))
    g = float(gravity_ms2(math.radians(latitude_deg), altitude_msl_m))
    weight = aircraft.mass.mass_kg * g * load_factor
    scale = np.array([weight, weight, weight * aircraft.geometry.mean_chord_m])
    prop = aircraft.propeller
    table = aero.derivative_table(aircraft.aero)
    gliding = flight_path_rad is None

    def condition(x: np.ndarray) -> tuple[float, float, float, float]:
        """(δE, ω, θ, γ) from the unknowns."""
        if gliding:
            return float(x[0]), 0.0, float(x[1]), float(x[2])
        return float(x[0]), float(x[1]), float(x[2]), float(flight_path_rad)

    def scaled(x: np.ndarray) -> np.ndarray:
        return _balance(aircraft, table, *condition(x), airspeed_ms, rho, weight, [])[0] / scale

    if gliding:
        guess, x_scale = np.array([0.0, 0.0, -0.05]), np.array([0.1, 0.1, 0.1])
    else:
        # Start where the propeller works mid-range (J = 0.5): a larger J may clamp C_T and flatten the residual.
        guess = np.array([0.0, 60.0 * airspeed_ms / (0.5 * prop.diameter_m), flight_path_rad + 0.05])
        x_scale = np.array([0.1, 1000.0, 0.1])
    solution = least_squares(scaled, guess, method="lm", x_scale=x_scale, xtol=1e-15, ftol=1e-15, gtol=1e-15)
    elevator, rpm, theta, gamma = condition(solution.x)
    notes: list[str] = []
    residual, thrust = _balance(aircraft, table, elevator, rpm, theta, gamma, airspeed_ms, rho, weight, notes)
    if not np.all(np.abs(residual / scale) < RESIDUAL_TOLERANCE) or not (prop.rpm_min <= rpm <= prop.rpm_max):
        raise TrimError(
            f"trim at V = {airspeed_ms:g} m/s, h = {altitude_msl_m:g} m, n = {load_factor:g}, "
            f"γ = {math.degrees(gamma):g}° did not converge: residuals X = {residual[0]:.3e} N, "
            f"Z = {residual[1]:.3e} N, M = {residual[2]:.3e} N m at δE = {math.degrees(elevator):.3f}°, "
            f"ω = {rpm:.1f} rpm, θ = {math.degrees(theta):.3f}° ({solution.message})"
        )
    alpha = theta - gamma
    coeffs = aero.coefficients(table, alpha, 0.0, 0.0, 0.0, 0.0, elevator, 0.0, 0.0)
    cd, cl = float(coeffs[0]), float(coeffs[2])
    shaft = float(propulsion.shaft_power_w(rho, rpm, airspeed_ms, prop, notes))
    return TrimResult(
        elevator_rad=elevator,
        rpm=rpm,
        theta_rad=theta,
        alpha_rad=alpha,
        cl=cl,
        cd=cd,
        lift_to_drag=cl / cd,
        thrust_n=thrust,
        shaft_power_w=shaft,
        prop_power_w=shaft / (prop.eta_motor * prop.eta_esc),
        residuals=(float(residual[0]), float(residual[1]), float(residual[2])),
        airspeed_ms=airspeed_ms,
        altitude_msl_m=altitude_msl_m,
        load_factor=load_factor,
        flight_path_rad=gamma,
        density_kgm3=rho,
        gravity_ms2=g,
        warnings=tuple(dict.fromkeys(notes)),
    )


def trim(
    aircraft: Aircraft,
    airspeed_ms: float,
    altitude_msl_m: float,
    latitude_deg: float = 52.2297,
    load_factor: float = 1.0,
    flight_path_rad: float = 0.0,
) -> TrimResult:
    """Trim the aircraft in steady symmetric flight. docs/model.md §1.

    Parameters
    ----------
    aircraft : Aircraft
        The aircraft.
    airspeed_ms : float
        True airspeed V [m s-1].
    altitude_msl_m : float
        Altitude above mean sea level, for the ISA density and the gravity [m].
    latitude_deg : float
        Latitude for the WGS-84 gravity [deg].
    load_factor : float
        n ≥ 1; the weight n m g is balanced in the plane of symmetry (n = 1/cos φ in a level turn).
    flight_path_rad : float
        γ, climb (+) or descent (−) angle of the velocity [rad]. A descent steeper than the
        engine-off glide (:func:`glide`) has no trim: it would need negative thrust.

    Raises
    ------
    TrimError
        When Levenberg–Marquardt does not bring every residual below :data:`RESIDUAL_TOLERANCE`
        (relative) with an engine speed within the propeller's range; the message lists them.
    """
    return _solve(aircraft, airspeed_ms, altitude_msl_m, latitude_deg, load_factor, flight_path_rad)


def glide(
    aircraft: Aircraft,
    airspeed_ms: float,
    altitude_msl_m: float,
    latitude_deg: float = 52.2297,
    load_factor: float = 1.0,
) -> TrimResult:
    """Engine-off steady glide at ``airspeed_ms``: unknowns δE, θ and the glide angle γ (ω = 0). docs/model.md §1."""
    return _solve(aircraft, airspeed_ms, altitude_msl_m, latitude_deg, load_factor, None)
