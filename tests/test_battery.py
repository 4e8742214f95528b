"""Tremblay battery, current filter and CC–CV charger (docs/model.md §5)."""

from __future__ import annotations

import dataclasses
import math

import numba
import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from simcore import battery
from simcore.battery import BatteryParams, load_battery

REF = load_battery()


def _tremblay_discharge_closed_form(it_ah, current_a, p: BatteryParams):
    """Settled constant-current discharge curve (i* = i), written out independently of the module."""
    q = p.capacity_ah
    return (
        p.e0_v
        - p.k_v_per_ah * q / (q - it_ah) * (current_a + it_ah)
        + p.a_v * np.exp(-p.b_per_ah * it_ah)
        - p.r_ohm * current_a
    )


def _run(p: BatteryParams, soc0: float, p_net_w, dt_s: float, i_star0_a: float = 0.0):
    """Step the battery through a net-power sequence; returns per-step arrays."""
    it, _, integral, _ = battery.initial_state(p, soc0)
    i_star = i_star0_a
    volt = battery.terminal_voltage_v(
        it, i_star, i_star, p.e0_v, p.k_v_per_ah, p.capacity_ah, p.a_v, p.b_per_ah, p.r_ohm
    )
    n = len(p_net_w)
    out = {key: np.empty(n) for key in ("v", "i", "i_cmd", "it", "i_star", "integral")}
    for k, power in enumerate(p_net_w):
        out["i_cmd"][k] = battery.commanded_current_a(power, volt, p.eta_charge)
        it, i_star, integral, volt, current = battery.battery_step(
            it, i_star, integral, volt, power, dt_s, *p.step_args()
        )
        out["v"][k], out["i"][k], out["it"][k] = volt, current, it
        out["i_star"][k], out["integral"][k] = i_star, integral
    return out


def _constant_current(p: BatteryParams, current_a: float, it0_ah: float, i_star0_a: float, dt_s: float, n: int):
    """Drive battery_step at a constant current: P = −i V_prev η gives i_cmd = i exactly."""
    it, i_star, integral = it0_ah, i_star0_a, 0.0
    volt = battery.terminal_voltage_v(
        it, i_star, current_a, p.e0_v, p.k_v_per_ah, p.capacity_ah, p.a_v, p.b_per_ah, p.r_ohm
    )
    vs, its, stars = np.empty(n), np.empty(n), np.empty(n)
    for k in range(n):
        power = -current_a * volt * p.eta_charge
        it, i_star, integral, volt, current = battery.battery_step(
            it, i_star, integral, volt, power, dt_s, *p.step_args()
        )
        assert current == pytest.approx(current_a, rel=1e-12)
        vs[k], its[k], stars[k] = volt, it, i_star
    return vs, its, stars


# --- parameters -----------------------------------------------------------------------------------


def test_reference_string_is_the_model_record():
    # docs/model.md §5: the reference 3S string and our charger defaults.
    assert dataclasses.astuple(REF)[:10] == (3.195, 12.036, 0.03438, 0.58448, 20.354, 0.037, 12.6, 0.95, 30.0, 1.0)
    assert REF.kp_a_per_v > 0.0 and REF.ki_a_per_vs > 0.0
    assert REF.step_args() == dataclasses.astuple(REF)


def test_scaled_pack_follows_the_capacity_rule():
    two = REF.scaled(2.0)
    assert_allclose(
        [two.capacity_ah, two.k_v_per_ah, two.b_per_ah, two.r_ohm, two.kp_a_per_v, two.ki_a_per_vs],
        [6.390, REF.k_v_per_ah / 2, REF.b_per_ah / 2, REF.r_ohm / 2, REF.kp_a_per_v * 2, REF.ki_a_per_vs * 2],
        rtol=1e-15,
    )
    assert (two.e0_v, two.a_v, two.v_max_v, two.eta_charge) == (REF.e0_v, REF.a_v, REF.v_max_v, REF.eta_charge)
    assert_allclose(dataclasses.astuple(REF.for_capacity(6.390)), dataclasses.astuple(two), rtol=1e-14)
    with pytest.raises(ValueError, match="factor"):
        REF.scaled(0.0)
    with pytest.raises(ValueError, match="eta_charge"):
        dataclasses.replace(REF, eta_charge=1.2)


# --- Tremblay voltage -----------------------------------------------------------------------------


def test_voltages_of_the_reference_string_are_plausible():
    v = lambda it, i: battery.terminal_voltage_v(  # noqa: E731
        it, i, i, REF.e0_v, REF.k_v_per_ah, REF.capacity_ah, REF.a_v, REF.b_per_ah, REF.r_ohm
    )
    q = REF.capacity_ah
    # Full and at rest: E₀ + A = 12.036 + 0.58448 (4.2 V per cell).
    assert_allclose(v(0.0, 0.0), 12.62048, atol=1e-12)
    # Half discharged at 1C (i = i* = Q = 3.195 A, it = Q/2): K Q/(Q − it) = 2K = 0.06876 Ω,
    # V = 12.036 − 0.06876 · (3.195 + 1.5975) − 0.037 · 3.195 + A e^(−32.5) = 11.5882527 V.
    assert_allclose(v(q / 2, q), 11.5882527, atol=1e-7)
    # The nominal 11.1 V (3.7 V per cell) band: mid-capacity at the battery-only mission current
    # (1.5C: 1.76 Ah in 21.8 min) lies between 11.1 and 11.5 V; at 0.2C the curve sits higher.
    assert 11.1 < v(q / 2, 1.5 * q) < 11.5
    assert 11.5 < v(q / 2, 0.2 * q) < 12.0
    # End of the exponential zone (it = 3/B, A e^(−3) left): about 12.06 V at rest.
    assert 12.0 < v(3.0 / REF.b_per_ah, 0.0) < 12.1


def test_charge_branch_by_hand():
    # it = 0.5 Ah, i* = i = −1 A (charging):
    # K Q = 0.03438 · 3.195 = 0.1098441 V;  K Q/(it + 0.1 Q) = 0.1098441/0.8195 = 0.1340379 Ω;
    # K Q/(Q − it) · it = 0.1098441/2.695 · 0.5 = 0.0203792 V;  A e^(−10.177) = 2.223e-5 V;
    # V = 12.036 + 0.1340379 − 0.0203792 + 0.0000222 + 0.037 = 12.1866809 V.
    v = battery.terminal_voltage_v(0.5, -1.0, -1.0, *_tremblay_args(REF))
    assert_allclose(v, 12.1866809, atol=1e-7)
    # The branches meet at i* = 0, and the charge branch uses the larger polarisation near full.
    args = _tremblay_args(REF)
    v_rest = battery.terminal_voltage_v(0.2, 0.0, 0.0, *args)
    assert battery.terminal_voltage_v(0.2, -1e-12, 0.0, *args) == pytest.approx(v_rest, abs=1e-12)
    assert battery.terminal_voltage_v(0.2, -1.0, 0.0, *args) - v_rest > -(
        battery.terminal_voltage_v(0.2, 1.0, 0.0, *args) - v_rest
    )


def _tremblay_args(p: BatteryParams):
    return p.e0_v, p.k_v_per_ah, p.capacity_ah, p.a_v, p.b_per_ah, p.r_ohm


@pytest.mark.parametrize("dt_s", [0.1, 1.0])
def test_constant_current_discharge_follows_the_closed_form(dt_s):
    # Settled filter (i* = i from the start): the stepped voltage is the closed-form curve at the
    # independently integrated charge it = it₀ + i t / 3600, down to SOC 10 %.
    i = REF.capacity_ah  # 1C
    n = int(0.85 * 3600 / dt_s)
    vs, its, _ = _constant_current(REF, i, 0.05 * REF.capacity_ah, i, dt_s, n)
    it_expected = 0.05 * REF.capacity_ah + i * dt_s * np.arange(1, n + 1) / 3600.0
    assert_allclose(its, it_expected, rtol=1e-12)
    assert_allclose(vs, _tremblay_discharge_closed_form(it_expected, i, REF), atol=1e-9)
    assert vs[-1] < 11.0  # the knee near empty


def test_discharge_from_rest_converges_to_the_closed_form():
    # From i* = 0 the filter settles as e^(−t/T): after 10 T the gap K Q/(Q − it) (i − i*) < 2e-5 V.
    i = 1.5 * REF.capacity_ah
    n = int(10 * REF.t_filter_s / 0.1)
    vs, its, stars = _constant_current(REF, i, 0.3 * REF.capacity_ah, 0.0, 0.1, n)
    assert_allclose(stars[-1], i * (1 - math.exp(-10.0)), rtol=1e-10)
    assert_allclose(vs[-1], _tremblay_discharge_closed_form(its[-1], i, REF), atol=2e-5)
    assert vs[0] - _tremblay_discharge_closed_form(its[0], i, REF) > 0.1  # polarisation not yet built


# --- filter, charge, SOC --------------------------------------------------------------------------


@pytest.mark.parametrize("dt_s", [0.1, 1.0])
def test_filter_is_the_exact_step_response(dt_s):
    # H(s) = 1/(T s + 1), unit step: i*(t) = 1 − e^(−t/T) at every step, whatever the step size.
    t = dt_s * np.arange(1, int(120 / dt_s) + 1)
    i_star, got = 0.0, []
    for _ in t:
        i_star = battery.filtered_current_a(i_star, 1.0, dt_s, 30.0)
        got.append(i_star)
    assert_allclose(got, 1.0 - np.exp(-t / 30.0), rtol=1e-12, atol=1e-15)


def test_filter_matches_scipy_zero_order_hold():
    # scipy's ZOH discretisation of 1/(T s + 1) driven by a piecewise-constant current.
    dt_s, t_filter_s = 0.5, 30.0
    rng = np.random.default_rng(3)
    u = rng.uniform(-8.0, 6.0, 400)
    num, den, _ = signal.cont2discrete(([1.0], [t_filter_s, 1.0]), dt_s, method="zoh")
    expected = signal.lfilter(num.ravel(), den, u)  # expected[k] = i* after u[0..k−1]
    i_star, got = 0.0, [0.0]
    for value in u[:-1]:
        i_star = battery.filtered_current_a(i_star, value, dt_s, t_filter_s)
        got.append(i_star)
    assert_allclose(got, expected, rtol=1e-10, atol=1e-12)
    assert battery.filtered_current_a(2.0, 5.0, 0.1, 0.0) == 5.0  # T = 0: no filter


def test_charge_and_state_of_charge():
    # it₀ = (1 − 0.7) · 3.195 · 1.0 = 0.9585 Ah; with λ = 0.9: 0.86265 Ah; SOC inverts it.
    assert_allclose(battery.initial_extracted_charge_ah(0.7, 3.195, 1.0), 0.9585, rtol=1e-14)
    assert_allclose(battery.initial_extracted_charge_ah(0.7, 3.195, 0.9), 0.86265, rtol=1e-14)
    assert_allclose(battery.state_of_charge(0.86265, 3.195, 0.9), 0.7, rtol=1e-14)
    # 4.83 A for 0.1 s: 4.83 · 0.1 / 3600 = 1.3416667e-4 Ah.
    assert_allclose(battery.extracted_charge_ah(1.0, 4.83, 0.1), 1.00013416666667, rtol=1e-14)
    it0, i_star0, integral0, v0 = battery.initial_state(REF, 0.7)
    assert (it0, i_star0, integral0) == pytest.approx((0.9585, 0.0, 0.0))
    assert v0 == battery.terminal_voltage_v(0.9585, 0.0, 0.0, *_tremblay_args(REF))


# --- power conversion and charger -----------------------------------------------------------------


def test_commanded_current_both_signs():
    # Charging 10 W at 12 V: −10 · 0.95 / 12 = −0.7916667 A (the converter loses 5 % on the way in).
    assert_allclose(battery.commanded_current_a(10.0, 12.0, 0.95), -0.79166667, rtol=1e-8)
    # Drawing 10 W at 12 V: 10 / (12 · 0.95) = 0.8771930 A (and 5 % more on the way out).
    assert_allclose(battery.commanded_current_a(-10.0, 12.0, 0.95), 0.87719298, rtol=1e-8)
    assert battery.commanded_current_a(0.0, 12.0, 0.95) == 0.0


@pytest.mark.parametrize(
    ("i_cmd", "v", "integral", "expected_i", "expected_integrate"),
    [
        (2.0, 12.7, 5.0, 2.0, False),  # discharging: the charger stays out, the integrator holds
        (-5.0, 12.59, 1.0, -(16.0 * 0.01 + 0.6 * 1.0), True),  # CV: i_PI = −(16 · 0.01 + 0.6 · 1) = −0.76 A
        (-1.0, 12.4, 0.0, -1.0, False),  # CC: i_PI = −3.2 A would charge harder; clamp, no windup
        (-1.0, 12.61, 5.0, -1.0, True),  # clamped at i_cmd above V_max: the stale integrator unwinds
        (-1.0, 12.65, 0.0, 0.0, False),  # above V_max the PI asks for discharge: clamp at 0, hold
        (-1.0, 12.59, -2.0, 0.0, True),  # clamp at 0 below V_max: the integrator recovers
    ],
)
def test_cccv_limiter_cases(i_cmd, v, integral, expected_i, expected_integrate):
    current, integrate = battery.cccv_current_a(i_cmd, v, 12.6, 16.0, 0.6, integral)
    assert current == pytest.approx(expected_i, rel=1e-12)
    assert integrate is expected_integrate
    assert i_cmd <= current <= 0.0 or i_cmd >= 0.0


def test_cccv_integrator_update_and_limit():
    assert battery.cccv_integral_update(1.0, 12.5, 12.6, 0.1, True) == pytest.approx(1.0 + 0.1 * 0.1)
    assert battery.cccv_integral_update(1.0, 12.5, 12.6, 0.1, False) == 1.0
    # While charging at i_cmd = −1.2 A with K_i = 0.6: 0 ≤ ∫e ≤ 1.2/0.6 = 2 V s.
    assert battery.cccv_integral_limit(5.0, -1.2, 0.6) == pytest.approx(2.0)
    assert battery.cccv_integral_limit(-1.0, -1.2, 0.6) == 0.0
    assert battery.cccv_integral_limit(1.5, -1.2, 0.6) == 1.5
    assert battery.cccv_integral_limit(5.0, 3.0, 0.6) == 5.0  # discharging: held


@pytest.mark.parametrize("dt_s", [0.1, 1.0])
def test_cccv_charge_at_large_surplus(dt_s):
    # 80 W of surplus from SOC 0.7 (i_cmd ≈ −6.3 A, about 2C) for an hour: the CV phase holds
    # V_max within 10 mV (the PI's ramp error and the entry transient, both ~8 mV), the current
    # never exceeds the command nor turns into a discharge, tapers monotonically once the CV phase
    # has settled, and the pack ends full.
    n = int(3600 / dt_s)
    run = _run(REF, 0.7, np.full(n, 80.0), dt_s)
    assert run["v"].max() <= REF.v_max_v + 0.010
    assert np.all(run["i"] <= 0.0)
    assert np.all(run["i"] >= run["i_cmd"])
    assert run["i"][0] == run["i_cmd"][0] < -6.0
    settled = slice(int(10 / dt_s), None)
    assert np.all(np.diff(np.abs(run["i"][settled])) <= 1e-12)
    assert abs(run["i"][-1]) < 1e-3
    soc_end = battery.state_of_charge(run["it"][-1], REF.capacity_ah, REF.ageing)
    assert 0.999 < soc_end < 1.0


@pytest.mark.parametrize("dt_s", [0.1, 1.0])
def test_cc_phase_does_not_wind_up_the_integrator(dt_s):
    # 40 W from SOC 0.3: the current is clamped at the command for about 27 min while V < V_max;
    # the integrator stays exactly at zero throughout, then the CV phase takes over smoothly.
    n = int(5400 / dt_s)
    run = _run(REF, 0.3, np.full(n, 40.0), dt_s)
    clamped = run["i"] == run["i_cmd"]
    cc_end = int(np.argmin(clamped))
    assert cc_end * dt_s > 1500.0
    assert np.all(run["integral"][:cc_end] == 0.0)
    assert np.all(run["v"][:cc_end] < REF.v_max_v)
    assert run["v"].max() <= REF.v_max_v + 0.010
    assert abs(run["i"][-1]) < 1e-3


@pytest.mark.parametrize("dt_s", [0.1, 1.0])
def test_cv_after_a_cloud_passage(dt_s):
    # 15 min at 80 W into the CV phase, 10 min at 2 W (clamped at the command), 10 min at 80 W.
    # During the lull the integrator is bounded by the command and then held; when the surplus
    # returns it does not carry the earlier CV current, so the voltage overshoot stays at the
    # ~8 mV of a fresh CV entry instead of the ~45 mV a stale integrator gives.
    t = dt_s * np.arange(int(2100 / dt_s))
    power = np.where(t < 900.0, 80.0, np.where(t < 1500.0, 2.0, 80.0))
    run = _run(REF, 0.7, power, dt_s)
    lull = (t >= 900.0 + dt_s) & (t < 1500.0)
    assert np.ptp(run["integral"][lull]) == 0.0
    assert run["integral"][lull][0] * REF.ki_a_per_vs <= -run["i_cmd"][lull][0] + 1e-12
    assert run["v"].max() <= REF.v_max_v + 0.010
    assert np.all(run["i"] >= run["i_cmd"]) and np.all(run["i"] <= 0.0)


def test_full_pack_accepts_no_charge():
    # At it = 0 the pack is full: any surplus is curtailed and it never goes negative.
    it, _, _, _, current = battery.battery_step(0.0, 0.0, 0.0, 12.0, 50.0, 1.0, *REF.step_args())
    assert (it, current) == (0.0, 0.0)
    # 1e-4 Ah short of full, the 1-s step takes 1e-4 · 3600 = 0.36 A instead of the commanded ~4 A.
    it, _, _, _, current = battery.battery_step(1e-4, 0.0, 0.0, 12.0, 50.0, 1.0, *REF.step_args())
    assert current == pytest.approx(-0.36, rel=1e-12)
    assert it == 0.0


@pytest.mark.parametrize("dt_s", [0.1, 1.0])
def test_two_strings_at_twice_the_current_behave_like_one(dt_s):
    # docs/model.md §5 scaling: a 2-string pack under twice the power has twice the current and the same
    # voltage and SOC history as one string, in discharge and through a CC–CV charge.
    two = REF.scaled(2.0)
    t = dt_s * np.arange(int(1800 / dt_s))
    power = np.where(t < 600.0, -55.0, 60.0)
    one_run = _run(REF, 0.9, power, dt_s)
    two_run = _run(two, 0.9, 2.0 * power, dt_s)
    assert_allclose(two_run["v"], one_run["v"], rtol=1e-12)
    assert_allclose(two_run["i"], 2.0 * one_run["i"], rtol=1e-9, atol=1e-12)
    soc = lambda run, p: battery.state_of_charge(run["it"], p.capacity_ah, p.ageing)  # noqa: E731
    assert_allclose(soc(two_run, two), soc(one_run, REF), rtol=1e-12)
    assert one_run["v"].max() > 12.55  # the charge reached the CV phase


# --- numba ----------------------------------------------------------------------------------------

_SCALAR_CASES = [
    (battery.commanded_current_a, (25.0, 12.1, 0.95)),
    (battery.commanded_current_a, (-40.0, 11.4, 0.95)),
    (battery.cccv_current_a, (-5.0, 12.59, 12.6, 16.0, 0.6, 1.0)),
    (battery.cccv_current_a, (-1.0, 12.61, 12.6, 16.0, 0.6, 5.0)),
    (battery.cccv_current_a, (3.0, 12.0, 12.6, 16.0, 0.6, 1.0)),
    (battery.cccv_integral_update, (1.0, 12.5, 12.6, 0.1, True)),
    (battery.cccv_integral_limit, (5.0, -1.2, 0.6)),
    (battery.filtered_current_a, (1.0, 4.0, 0.1, 30.0)),
    (battery.terminal_voltage_v, (1.2, 3.0, 3.1, *_tremblay_args(REF))),
    (battery.terminal_voltage_v, (0.2, -2.0, -2.1, *_tremblay_args(REF))),
    (battery.extracted_charge_ah, (1.0, 4.83, 0.1)),
    (battery.initial_extracted_charge_ah, (0.7, 3.195, 0.95)),
    (battery.state_of_charge, (1.0, 3.195, 0.95)),
    (battery.battery_step, (0.9585, 0.5, 0.0, 12.0, 30.0, 0.1, *REF.step_args())),
    (battery.battery_step, (0.3, -2.0, 3.0, 12.58, 60.0, 1.0, *REF.step_args())),
]


@pytest.mark.parametrize(("func", "args"), _SCALAR_CASES, ids=lambda c: getattr(c, "__name__", ""))
def test_njit_compiles_and_matches_python(func, args):
    compiled = numba.njit(func)
    assert_allclose(np.asarray(compiled(*args), dtype=float), np.asarray(func(*args), dtype=float), rtol=1e-14)


def test_njit_battery_trajectory_matches_python():
    step = numba.njit(battery.battery_step)
    state_py = state_jit = battery.initial_state(REF, 0.9)
    for k in range(3000):
        power = 60.0 if (k // 200) % 2 else -50.0
        state_py = battery.battery_step(*state_py[:4], power, 0.5, *REF.step_args())
        state_jit = step(*state_jit[:4], power, 0.5, *REF.step_args())
        assert_allclose(state_jit, state_py, rtol=1e-13, atol=1e-15)
