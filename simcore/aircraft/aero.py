"""Aerodynamic forces and moments in body axes from the stability-axis derivative model.

docs/model.md §1. The coefficients are linear in the flow angles, the non-dimensional rates
p* = p b/(2V), q* = q c̄/(2V), r* = r b/(2V) and the surface deflections (the drag polar is
quadratic in α); forces and moments are formed in stability axes and rotated to body axes by α.
Moments are about the reference point O of the derivatives.

The kernels are scalar, ``register_jitable`` functions: the trim calls them from Python, the 6-DoF
integrator from compiled code. The derivatives travel as one 6×6 array (:func:`derivative_table`)
whose rows multiply the regressor vectors below.
"""

from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

from simcore.aircraft.model import AeroDerivatives, LateralDerivatives, LongitudinalDerivatives

#: Row of each coefficient in :func:`derivative_table`. Drag multiplies [1, α, α², δE], lift and
#: pitching moment [1, α, q*, δE], side force, rolling and yawing moment [1, β, p*, r*, δA, δR].
DRAG, LIFT, PITCH, SIDE, ROLL, YAW = range(6)


def _longitudinal_row(d: LongitudinalDerivatives) -> list[float]:
    return [d.c0, d.alpha, d.q, d.elevator, 0.0, 0.0]


def _lateral_row(d: LateralDerivatives) -> list[float]:
    return [d.c0, d.beta, d.p, d.r, d.aileron, d.rudder]


def derivative_table(aero: AeroDerivatives) -> np.ndarray:
    """The derivatives as a 6×6 array, one row per coefficient (rows ``DRAG`` … ``YAW``)."""
    drag = aero.drag
    rows = [
        [drag.c0, drag.alpha, drag.alpha2, drag.elevator, 0.0, 0.0],
        _longitudinal_row(aero.lift),
        _longitudinal_row(aero.pitch),
        _lateral_row(aero.side),
        _lateral_row(aero.roll),
        _lateral_row(aero.yaw),
    ]
    return np.array(rows, dtype=float)


@register_jitable
def flow_angles(u: float, v: float, w: float) -> tuple[float, float, float]:
    """Airspeed V = |V_O|, angle of attack α = atan2(w, u) and sideslip β = asin(v/V). docs/model.md §1."""
    airspeed = math.sqrt(u * u + v * v + w * w)
    return airspeed, math.atan2(w, u), math.asin(v / airspeed)


@register_jitable
def _lateral(t: np.ndarray, row: int, beta: float, p_hat: float, r_hat: float, aileron: float, rudder: float) -> float:
    return (
        t[row, 0] + t[row, 1] * beta + t[row, 2] * p_hat + t[row, 3] * r_hat + t[row, 4] * aileron + t[row, 5] * rudder
    )


@register_jitable
def coefficients(
    table: np.ndarray,
    alpha: float,
    beta: float,
    p_hat: float,
    q_hat: float,
    r_hat: float,
    elevator: float,
    aileron: float,
    rudder: float,
) -> tuple[float, float, float, float, float, float]:
    """(C_D, C_Y, C_L, C_l, C_m, C_n) of docs/model.md §1 at non-dimensional rates p*, q*, r* and deflections [rad]."""
    t = table
    c_d = t[DRAG, 0] + alpha * (t[DRAG, 1] + alpha * t[DRAG, 2]) + t[DRAG, 3] * elevator
    c_l = t[LIFT, 0] + t[LIFT, 1] * alpha + t[LIFT, 2] * q_hat + t[LIFT, 3] * elevator
    c_m = t[PITCH, 0] + t[PITCH, 1] * alpha + t[PITCH, 2] * q_hat + t[PITCH, 3] * elevator
    c_y = _lateral(t, SIDE, beta, p_hat, r_hat, aileron, rudder)
    c_roll = _lateral(t, ROLL, beta, p_hat, r_hat, aileron, rudder)
    c_n = _lateral(t, YAW, beta, p_hat, r_hat, aileron, rudder)
    return c_d, c_y, c_l, c_roll, c_m, c_n


@register_jitable
def body_forces_moments(
    table: np.ndarray,
    wingspan_m: float,
    chord_m: float,
    area_m2: float,
    rho_kgm3: float,
    u: float,
    v: float,
    w: float,
    p: float,
    q: float,
    r: float,
    elevator: float,
    aileron: float,
    rudder: float,
) -> tuple[float, float, float, float, float, float]:
    """Aerodynamic force [N] and moment about O [N m] in body axes, (X, Y, Z, L, M, N). docs/model.md §1.

    F_a = q̄ S [−C_D, C_Y, −C_L] and M_a = q̄ S [b C_l, c̄ C_m, b C_n] in stability axes, q̄ = ½ρV²,
    rotated to body axes: x_b = x_s cos α − z_s sin α, z_b = x_s sin α + z_s cos α.
    """
    airspeed, alpha, beta = flow_angles(u, v, w)
    half_span_over_v = 0.5 * wingspan_m / airspeed
    c_d, c_y, c_lift, c_roll, c_m, c_n = coefficients(
        table,
        alpha,
        beta,
        p * half_span_over_v,
        0.5 * q * chord_m / airspeed,
        r * half_span_over_v,
        elevator,
        aileron,
        rudder,
    )
    qs = 0.5 * rho_kgm3 * airspeed * airspeed * area_m2
    x_s, z_s = -qs * c_d, -qs * c_lift
    roll_s, yaw_s = qs * wingspan_m * c_roll, qs * wingspan_m * c_n
    ca, sa = math.cos(alpha), math.sin(alpha)
    return (
        x_s * ca - z_s * sa,
        qs * c_y,
        x_s * sa + z_s * ca,
        roll_s * ca - yaw_s * sa,
        qs * chord_m * c_m,
        roll_s * sa + yaw_s * ca,
    )
