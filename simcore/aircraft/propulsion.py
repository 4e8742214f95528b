"""Fixed-pitch propeller and electric drive: thrust, shaft power and the electrical power drawn.

docs/model.md §1. With n = ω/60 [rev s-1], J = V/(n D) and β_p = k_p/D:

    T   = ρ n² D⁴ C_T(J, β_p)
    P_P = ρ n³ D⁵ C_P(J, β_p) / (η_motor η_ESC)

C_T and C_P are the polynomial regressions of Budinger et al. (2020), "Scaling laws and
similarity models for the preliminary design of multirotor drones", Aerospace Science and
Technology 98, 105658 (doi:10.1016/j.ast.2019.105658), with coefficients from the aircraft record.
Outside the fitted range they can turn negative (windmilling); they are clamped at 0. Beyond
``advance_ratio_max`` (an idling propeller) the regressions are evaluated at that bound, where the
record's coefficients are negative and clamp to 0: the cubic term would otherwise turn them
positive again far outside the data. Every clamp, of J as of C_T or C_P, is reported with what
was clamped (:func:`clamp_messages`); nothing is clamped silently.

The scalar kernels are ``register_jitable`` so that the 6-DoF integrator can call them.
"""

from __future__ import annotations

import warnings as _warnings

import numpy as np
from numba.extending import register_jitable
from numpy.typing import ArrayLike

from simcore.aircraft.model import Propeller, PropellerRegression

#: A float or an array of floats: the kernels serve scalars under numba and arrays from Python.
FloatArray = float | np.ndarray

#: Rotational speed below which the propeller is stopped: J is not evaluated, T = P = 0 [rev s-1].
_STOPPED_REV_S = 1e-9


#: Clamp flags of the compiled propeller (:func:`simcore.aircraft.dynamics.propeller`), one bit each.
CLAMP_THRUST, CLAMP_POWER, CLAMP_ADVANCE_RATIO = 1, 2, 4
#: What each clamp does, by flag.
CLAMPS = {
    CLAMP_ADVANCE_RATIO: "propeller advance ratio J above advance_ratio_max = {j_max:g} clamped to it for C_T and C_P",
    CLAMP_THRUST: "propeller thrust coefficient C_T < 0 clamped to 0",
    CLAMP_POWER: "propeller power coefficient C_P < 0 clamped to 0",
}


class PropellerRangeWarning(UserWarning):
    """A propeller coefficient or the advance ratio was clamped outside the regression's range."""


def clamp_messages(counts: dict[int, int], j_max: float, counted: str) -> list[str]:
    """One message per kind of propeller clamp met, saying what was clamped and how often. docs/model.md §1.

    Parameters
    ----------
    counts : dict of int to int
        Number of clamps by flag (:data:`CLAMP_THRUST`, …); kinds counted 0 are left out.
    j_max : float
        The propeller's ``advance_ratio_max`` [-].
    counted : str
        What the numbers count, written after them: ``"integration steps"``, ``"point(s) at J = …"``.

    Returns
    -------
    list of str
        In the order of :data:`CLAMPS`.
    """
    return [
        f"{CLAMPS[flag].format(j_max=j_max)} in {counts[flag]} {counted}, outside the regression's range"
        for flag in CLAMPS
        if counts.get(flag, 0)
    ]


def regression_vector(regression: PropellerRegression) -> np.ndarray:
    """The nine coefficients in the order used by :func:`regression_value`."""
    r = regression
    return np.array([r.c0, r.j, r.j2, r.j3, r.beta, r.beta2, r.beta3, r.beta_j, r.beta_j2])


@register_jitable
def regression_value(c: np.ndarray, J: FloatArray, beta: FloatArray) -> FloatArray:
    """C(J, β) = c0 + j J + j2 J² + j3 J³ + beta β + beta2 β² + beta3 β³ + beta_j β J + beta_j2 β J²."""
    return (
        c[0]
        + J * (c[1] + J * (c[2] + J * c[3]))
        + beta * (c[4] + beta * (c[5] + beta * c[6]))
        + beta * J * (c[7] + J * c[8])
    )


@register_jitable
def advance_ratio(airspeed_ms: FloatArray, rev_s: FloatArray, diameter_m: float) -> FloatArray:
    """J = V/(n D); a stopped propeller gets a finite stand-in (its thrust and power are 0 anyway)."""
    return airspeed_ms / (np.maximum(rev_s, _STOPPED_REV_S) * diameter_m)


@register_jitable
def unclamped_coefficients(
    J: FloatArray, beta: FloatArray, thrust_c: np.ndarray, power_c: np.ndarray, j_max: float
) -> tuple[FloatArray, FloatArray]:
    """C_T and C_P from the regressions, J limited to ``j_max``, before clamping."""
    Jc = np.minimum(J, j_max)
    return regression_value(thrust_c, Jc, beta), regression_value(power_c, Jc, beta)


def propeller_coefficients(
    J: ArrayLike, beta_p: ArrayLike, prop: Propeller, warnings: list[str] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Thrust and power coefficients C_T(J, β_p), C_P(J, β_p), clamped at ≥ 0. docs/model.md §1.

    Parameters
    ----------
    J : array_like
        Advance ratio V/(n D) [-].
    beta_p : array_like
        Pitch-to-diameter ratio k_p/D [-].
    prop : Propeller
        Supplies the regression coefficients and the range bound ``advance_ratio_max``.
    warnings : list of str, optional
        Receives one message per kind of clamp met (J beyond ``advance_ratio_max``, C_T < 0,
        C_P < 0), naming what was clamped. Without it a :class:`PropellerRangeWarning` is issued
        instead: a clamp is never silent.

    Returns
    -------
    tuple of numpy.ndarray
        (C_T, C_P) [-].
    """
    c_t, c_p = unclamped_coefficients(
        np.asarray(J, dtype=float),
        np.asarray(beta_p, dtype=float),
        regression_vector(prop.thrust),
        regression_vector(prop.power),
        prop.advance_ratio_max,
    )
    j = np.asarray(J, dtype=float)
    messages = []
    for flag, clamped in (
        (CLAMP_ADVANCE_RATIO, np.asarray(j > prop.advance_ratio_max)),
        (CLAMP_THRUST, np.asarray(c_t < 0.0)),
        (CLAMP_POWER, np.asarray(c_p < 0.0)),
    ):
        if clamped.any():
            j_at = np.broadcast_to(j, clamped.shape)[clamped]
            counted = f"point(s) at J = {j_at.min():.3f}…{j_at.max():.3f}"
            messages += clamp_messages({flag: int(clamped.sum())}, prop.advance_ratio_max, counted)
    if messages:
        if warnings is None:
            for message in messages:
                _warnings.warn(message, PropellerRangeWarning, stacklevel=2)
        else:
            warnings.extend(messages)
    return np.maximum(c_t, 0.0), np.maximum(c_p, 0.0)


def _coefficients_at(
    rho_kgm3: ArrayLike, rpm: ArrayLike, airspeed_ms: ArrayLike, prop: Propeller, warnings: list[str] | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rev_s = np.asarray(rpm, dtype=float) / 60.0
    J = advance_ratio(np.asarray(airspeed_ms, dtype=float), rev_s, prop.diameter_m)
    running = rev_s > _STOPPED_REV_S
    # A stopped propeller's stand-in J is not a clamp worth reporting.
    c_t, c_p = propeller_coefficients(np.where(running, J, 0.0), prop.pitch_ratio, prop, warnings)
    return rev_s, np.where(running, c_t, 0.0), np.where(running, c_p, 0.0)


def thrust_n(
    rho_kgm3: ArrayLike, rpm: ArrayLike, airspeed_ms: ArrayLike, prop: Propeller, warnings: list[str] | None = None
) -> np.ndarray:
    """Propeller thrust T = ρ n² D⁴ C_T(J, β_p) [N]. docs/model.md §1.

    Parameters
    ----------
    rho_kgm3 : array_like
        Air density ρ [kg m-3].
    rpm : array_like
        Engine speed ω [rpm]; 0 is a stopped propeller (T = 0).
    airspeed_ms : array_like
        True airspeed V [m s-1].
    prop : Propeller
        Propeller data.
    warnings : list of str, optional
        See :func:`propeller_coefficients`.
    """
    rev_s, c_t, _ = _coefficients_at(rho_kgm3, rpm, airspeed_ms, prop, warnings)
    return np.asarray(rho_kgm3, dtype=float) * rev_s**2 * prop.diameter_m**4 * c_t


def shaft_power_w(
    rho_kgm3: ArrayLike, rpm: ArrayLike, airspeed_ms: ArrayLike, prop: Propeller, warnings: list[str] | None = None
) -> np.ndarray:
    """Mechanical power absorbed by the propeller ρ n³ D⁵ C_P(J, β_p) [W]. docs/model.md §1."""
    rev_s, _, c_p = _coefficients_at(rho_kgm3, rpm, airspeed_ms, prop, warnings)
    return np.asarray(rho_kgm3, dtype=float) * rev_s**3 * prop.diameter_m**5 * c_p


def electrical_power_w(
    rho_kgm3: ArrayLike,
    rpm: ArrayLike,
    airspeed_ms: ArrayLike,
    prop: Propeller,
    eta_motor: float,
    eta_esc: float,
    warnings: list[str] | None = None,
) -> np.ndarray:
    """Electrical power drawn by the propulsion P_P = ρ n³ D⁵ C_P / (η_motor η_ESC) [W]. docs/model.md §1."""
    return shaft_power_w(rho_kgm3, rpm, airspeed_ms, prop, warnings) / (eta_motor * eta_esc)
