"""Hold steps of a settled pack (docs/model.md §6): a long-endurance aircraft at its charger's CV limit."""

import numpy as np
import pytest

from simcore.engines import fast as energy
from simcore.engines.draws import draw_runs
from simcore.montecarlo import setup_for, simulate_runs
from simcore.schemas.mission_request import MissionRequest

#: An AtlantikSolar loiter on a clear day: the pack fills by noon and sits at V_max for hours.
LOITER = {
    "start_time_lst": "10:00",
    "clouds": {"enabled": False},
    "design": {"aircraft": "atlantiksolar"},
    "mission": {"initial_soc": 0.6, "max_duration_h": 28.0},
}
FINE = {"energy_step_s": 0.1, "night_step_s": None, "clear_step_s": None, "hold_step_s": None}


def _soc_trace(request: MissionRequest, runs: int, **steps) -> np.ndarray:
    """(chunks, runs): each run's SOC at the end of every 600 s chunk."""
    setup = setup_for(request)
    draws = draw_runs(setup, 0, runs)
    state = energy.initial_state(setup, draws)
    trace = []
    for t in np.arange(0.0, setup.max_duration_s, energy.CHUNK_S):
        energy.advance(setup, draws, state, float(t), float(t) + energy.CHUNK_S, **steps)
        trace.append(state.soc.copy())
    return np.array(trace)


@pytest.mark.slow
def test_the_soc_trace_of_a_day_at_the_cv_limit_stays_within_a_thousandth_of_the_fine_kernel():
    # The fine kernel (0.1 s, no long steps) equals the reference engine (test_engine.py).
    request = MissionRequest.model_validate(LOITER)
    fast = _soc_trace(request, 3)
    fine = _soc_trace(request, 3, **FINE)
    # The pack settles at the CV limit (SOC 0.9934) and stays there for hours: what the hold steps cover.
    settled = np.all(np.abs(fine - fine.max(axis=0)) < 1e-5, axis=1)
    assert settled.sum() * energy.CHUNK_S >= 6 * 3600
    assert np.max(np.abs(fast - fine) / fine) <= 1e-3
    without_hold = _soc_trace(request, 3, hold_step_s=None)
    assert not np.array_equal(fast, without_hold)  # the hold step is taken
    assert np.max(np.abs(fast - without_hold)) <= 1e-4


def test_the_flight_time_after_a_day_at_the_cv_limit_stays_within_a_thousandth_of_the_fine_kernel():
    # SOC_min 0.47: the runs land before dawn, after a day at the CV limit and a night.
    request = MissionRequest.model_validate({**LOITER, "mission": {**LOITER["mission"], "min_soc": 0.47}})
    fast = simulate_runs(request, 0, 4)
    fine = simulate_runs(request, 0, 4, **FINE)
    assert not fine.censored.any() and not fast.censored.any()
    np.testing.assert_allclose(fast.flight_time_min, fine.flight_time_min, rtol=1e-3)
    np.testing.assert_allclose(fast.soc.min_soc, fine.soc.min_soc, rtol=1e-3)
    # Block means alone across the limiter's kinks (the evening, when the lap's surplus swings about
    # the charger's limit) fly every run longer than the fine kernel; resolving the kinks (docs/model.md
    # §6, "Steps across a kink") takes most of that optimism away, run by run.
    block_means = simulate_runs(request, 0, 4, resolve_kinks=False)
    optimism = block_means.flight_time_min / fine.flight_time_min - 1.0
    assert np.all(optimism > 3e-4)
    assert np.all(np.abs(fast.flight_time_min / fine.flight_time_min - 1.0) < 0.5 * optimism)


def test_the_kinks_of_the_limiter_and_a_line_across_zero():
    # docs/model.md §6, "Steps across a kink". The charger's kink P* = max(−i_PI, 0) V / η with
    # i_PI = −(K_p (V_max − V) + K_i ∫e dt): the 3S string's V_max 12.6 V, η 0.95, K_p 16, K_i 0.6.
    kink = energy._cv_kink_w.py_func
    pack = (12.6, 0.95, 16.0, 0.6)
    assert kink(12.5, 0.0, *pack) == pytest.approx(1.6 * 12.5 / 0.95)  # i_PI = −1.6 A
    assert kink(12.5, 0.5, *pack) == pytest.approx(1.9 * 12.5 / 0.95)  # and K_i ∫e = 0.3 A more
    assert kink(12.7, 0.0, *pack) == 0.0  # above V_max the PI asks for no charge
    # A line from −10 W to +30 W at η 0.9: a quarter of the step draws 5 W / 0.9, the rest stores
    # 15 W × 0.9, q = 8.7361 W stored: the net power 9.7068 W, less than the 10 W of the mean.
    across = energy._across_zero_w.py_func
    q = 0.25 * -5.0 / 0.9 + 0.75 * 15.0 * 0.9
    assert q / 0.9 == pytest.approx(9.70679, abs=1e-5)
    assert across(-10.0, 30.0, 0.9) == pytest.approx(q / 0.9)
    # Symmetric about zero: the mean stores nothing, the line draws 0.25 · 10 (1/0.9 − 0.9) W.
    assert across(-10.0, 10.0, 0.9) == pytest.approx(0.25 * 10.0 * (0.9 - 1.0 / 0.9) * 0.9)
    assert across(-10.0, 10.0, 1.0) == pytest.approx(0.0, abs=1e-12)  # no loss: the mean itself
    # The line's slope per step: central from the last step (1 s) to the next (1 s) over 2 steps;
    # from a 3 s long step to the next 1 s step over 3 steps; without a next, from the last to the mean.
    slope = energy._line_slope_w.py_func
    assert slope(5.0, 0.0, 1, 20.0, 1, 1) == pytest.approx(10.0)
    assert slope(5.0, 0.0, 3, 30.0, 1, 1) == pytest.approx(10.0)
    assert slope(5.0, 2.0, 1, 0.0, 0, 1) == pytest.approx(3.0)


def test_settled_and_least_net_power():
    # docs/model.md §6, "Hold steps of a settled pack": the 3S string (Q 3.195 Ah, K_p 16, K_i 0.6).
    pack = (3.195, 12.036, 0.03438, 0.58448, 20.354, 0.037)  # Q, E0, K, A, B, R
    settled = energy._settled.py_func
    assert settled(0.0, 1e-4, 0.0, 12.7, *pack, 12.6, 16.0, 0.6)  # full: no step can add charge
    assert not settled(0.0, 1e-3, 0.0, 12.7, *pack, 12.6, 16.0, 0.6)  # its filtered current still 3 × 10⁻⁴ C
    # Rest voltage at V_max (it* where E0 − K Q it/(Q − it) + A e^(−B it) = 12.6)
    from scipy.optimize import brentq

    def rest(it):
        q, e0, k, a, b, r = pack
        return energy._terminal_voltage_v(it, 0.0, 0.0, e0, k, q, a, b, r)

    it_star = brentq(lambda it: rest(it) - 12.6, 1e-6, 0.1)
    assert settled(it_star, 0.0, 0.0, 12.6, *pack, 12.6, 16.0, 0.6)
    assert not settled(it_star, 0.0, 0.0, 12.59, *pack, 12.6, 16.0, 0.6)  # P current 0.16 A: the charger acts
    assert not settled(it_star + 1e-4, 0.0, 0.0, 12.6, *pack, 12.6, 16.0, 0.6)  # the pack still takes charge
    assert not settled(it_star, 0.0, 0.01, 12.6, *pack, 12.6, 16.0, 0.6)  # K_i ∫e = 6 mA > 0.32 mA
    # The least cloud modifier of a block: at an end, or at a grid node inside it.
    grid = np.array([[1.0, 0.2, 0.9, 0.9]])
    assert energy._least_modifier.py_func(grid, 0, 300.0, 900.0, 600.0) == 0.2
    assert energy._least_modifier.py_func(grid, 0, 1200.0, 1260.0, 600.0) == 0.9
    assert energy._least_modifier.py_func(grid, 0, 0.0, 300.0, 600.0) == pytest.approx(0.6)


def _tapering_pack():
    """The AtlantikSolar pack half-way down its CV taper (state at 11:30 of the loiter, then 60 s of
    0.1 s steps under a 200 W surplus, so that the loop has settled) and its parameters."""
    from simcore import battery

    params = setup_for(MissionRequest.model_validate(LOITER)).battery
    args = params.step_args()
    state = (1.071, -4.8, 7.994, 25.2118)
    for _ in range(600):
        state = battery.battery_step(*state, 200.0, 0.1, *args)[:4]
    return params, args, state


def _steps(state, args, dt_s, duration_s, p_net_w=200.0):
    from simcore import battery

    for _ in range(int(round(duration_s / dt_s))):
        state = battery.battery_step(*state, p_net_w, dt_s, *args)[:4]
    return state


def test_a_cv_step_follows_the_fine_steps_of_the_charger_closer_than_one_second_steps():
    # docs/model.md §6, "CV steps": the closed loop integrated in ten 60 s steps against 6,000 steps of
    # 0.1 s under a surplus the PI curtails (the state no longer depends on it).
    from simcore import battery

    params, args, state = _tapering_pack()
    p = params
    n_sub = battery.cv_substeps(60.0, p.k_v_per_ah, p.r_ohm, p.t_filter_s, p.kp_a_per_v, p.ki_a_per_vs)
    loop = 1.0 + p.kp_a_per_v * p.r_ohm  # the bound of the rates, by hand
    rate = (1.0 + p.kp_a_per_v * 10.0 * p.k_v_per_ah / loop) / p.t_filter_s + p.ki_a_per_vs * p.r_ohm / loop
    assert n_sub == int(np.ceil(60.0 * rate)) >= 2
    it, i_star, integral = state[:3]
    for _ in range(10):
        it, i_star, integral, v, i = battery.cv_step(
            it, i_star, integral, 60.0, n_sub, p.capacity_ah, p.e0_v, p.k_v_per_ah, p.a_v, p.b_per_ah, p.r_ohm,
            p.v_max_v, p.t_filter_s, p.kp_a_per_v, p.ki_a_per_vs,
        )  # fmt: skip
    fine = _steps(state, args, 0.1, 600.0)
    one_second = _steps(state, args, 1.0, 600.0)
    assert state[0] - fine[0] > 0.4  # it charged 0.4 Ah in the ten minutes
    assert abs(it - fine[0]) < 3e-5 < abs(one_second[0] - fine[0])
    assert abs(v - fine[3]) < 1e-4 and -2.0 < i < -1.0  # at V_max, still charging
    # The same net power in the fine steps at 150 W and 400 W: the PI alone sets the current.
    assert _steps(state, args, 0.1, 600.0, 150.0) == _steps(state, args, 0.1, 600.0, 400.0) == fine


def test_without_a_current_filter_a_pack_takes_no_cv_step():
    from simcore import battery

    assert battery.cv_substeps(60.0, 0.002, 0.035, 0.0, 16.0, 0.6) == 0


def test_cv_steps_change_the_loiter_by_less_than_its_distance_from_the_fine_kernel():
    request = MissionRequest.model_validate({**LOITER, "mission": {**LOITER["mission"], "min_soc": 0.47}})
    with_cv = simulate_runs(request, 0, 4)
    without = simulate_runs(request, 0, 4, cv_steps=False)
    assert not np.array_equal(with_cv.flight_time_min, without.flight_time_min)  # CV steps are taken
    np.testing.assert_allclose(with_cv.flight_time_min, without.flight_time_min, rtol=1e-5)
    # The first full charge falls inside a CV step, its crossing interpolated: within 3 s of the 1 s steps'.
    full = with_cv.soc.full_charge_t_min
    assert np.all(np.abs(full - without.soc.full_charge_t_min) < 3.0 / 60.0)
    assert np.all(np.abs(full * 60.0 - np.round(full * 60.0)) > 1e-6)  # not at a step's end
