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
