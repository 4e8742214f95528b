"""The 6-DoF flight in wind (docs/model.md §4.6.5): aerodynamics through the air, the ground track steered,
and its agreement with the quasi-steady flight in a wind of half the airspeed."""

import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from simcore.aircraft import dynamics
from simcore.engines.coupled import simulate_coupled_runs
from simcore.mission_setup import RequestError, profile_inputs
from simcore.montecarlo import simulate_runs
from simcore.profile import _closed_loop, compute_profile
from simcore.schemas.mission_request import MissionRequest
from simcore.wind import kinematics
from simcore.wind.field import WindCondition, wind_vector_ne


def _open_loop(air, seconds: float = 40.0):
    """The trimmed Cularis with its surfaces held in a steady right turn, flown open-loop for ``seconds``."""
    inputs = profile_inputs(MissionRequest())
    loop = _closed_loop(inputs)
    x = loop.start().x
    controls = np.array([loop.trim.elevator_rad, math.radians(1.5), 0.0, loop.trim.rpm])
    work = np.empty((5, dynamics.N_STATES))
    rows = []
    for _ in range(int(seconds / 0.001)):
        dynamics.rk4_step(x, controls, loop.plant, 0.001, work, air)
        rows.append(x.copy())
    return np.array(rows)


def test_the_air_mass_carries_the_aircraft_and_nothing_else_changes():
    # Galilean invariance: in a steady uniform wind, started with the same velocity through the air, the
    # attitude and the air-relative motion are those of still air, and the ground track drifts by W t.
    still = _open_loop(None)
    wind_n, wind_e = wind_vector_ne(5.0, 0.0)  # from the north: the aircraft drifts south
    air = np.array([wind_n, wind_e, 0.0, 0.0, 0.0, 0.0])
    start = profile_inputs(MissionRequest())
    loop = _closed_loop(start)
    x0 = loop.start().x
    # the same air-relative start: add the air's motion to the ground velocity in body axes
    x_wind = x0.copy()
    x_wind[0:3] = np.array(dynamics.air_relative_velocity(x0, -air))
    rows = []
    x = x_wind
    controls = np.array([loop.trim.elevator_rad, math.radians(1.5), 0.0, loop.trim.rpm])
    work = np.empty((5, dynamics.N_STATES))
    for _ in range(still.shape[0]):
        dynamics.rk4_step(x, controls, loop.plant, 0.001, work, air)
        rows.append(x.copy())
    windy = np.array(rows)
    t = np.arange(1, still.shape[0] + 1) * 0.001
    # φ, θ, ψ (to rounding and gravity's change with the latitude drifted to: 10⁻⁸ rad in 40 s)
    assert_allclose(windy[:, 6:9], still[:, 6:9], atol=1e-6)
    assert_allclose(windy[:, 9] - still[:, 9], wind_n * t, atol=1e-4)  # south by W t (0.2 mm in 200 m)
    assert_allclose(windy[:, 10] - still[:, 10], wind_e * t, atol=1e-4)
    # a circle flown in the air mass drifts downwind by W times its lap's time (W T_a of §4.6.4)
    heading = np.unwrap(still[:, 8])
    lap = np.searchsorted(heading - heading[0], 2 * np.pi)
    period = t[lap] - t[0]
    assert windy[lap, 9] - windy[0, 9] - (still[lap, 9] - still[0, 9]) == pytest.approx(-5.0 * period, abs=1e-4)


def test_the_autopilot_crabs_along_a_leg_in_a_cross_wind():
    inputs = profile_inputs(MissionRequest())
    profile = compute_profile(dataclasses.replace(inputs, wind=WindCondition(6.0, 90.0)))
    loop = profile.loop
    dt = loop.t_s[1] - loop.t_s[0]
    north_rate, east_rate = np.gradient(loop.north_m) / dt, np.gradient(loop.east_m) / dt
    course = np.arctan2(east_rate, north_rate)
    level = np.abs(loop.phi_rad) < math.radians(0.5)
    # on the straight parts the track holds the legs' courses (135°, 225°, 315°, 45°) …
    courses = np.radians([135.0, 225.0, 315.0, 45.0])
    off = np.min(np.abs(np.angle(np.exp(1j * (course[level][:, None] - courses[None, :])))), axis=1)
    assert np.percentile(off, 90) < math.radians(1.0)
    # … while the nose points into the wind by each leg's wind-triangle crab
    crab, _, _ = kinematics.wind_triangle(courses, 12.4, *wind_vector_ne(6.0, 90.0))
    nose = np.angle(np.exp(1j * (loop.psi_rad - course)))
    for leg_course, leg_crab in zip(courses, crab, strict=True):
        on_leg = level & (np.abs(np.angle(np.exp(1j * (course - leg_course)))) < math.radians(1.5))
        assert np.count_nonzero(on_leg) > 10
        assert np.median(nose[on_leg]) == pytest.approx(float(leg_crab), abs=math.radians(1.0))


@pytest.mark.parametrize("direction", [0.0, 45.0])
@pytest.mark.slow
def test_six_dof_and_quasi_steady_agree_within_2_percent_in_a_wind_of_half_the_airspeed(direction):
    wind = {"speed_ms": 6.2, "direction_deg": direction, "reference_height_m": 100.0}
    base = {
        "clouds": {"enabled": False},
        "irradiance": {"sigma_shift": 0.0},
        "monte_carlo": {"runs": 1},
        "wind": wind,
    }
    flights, loops = {}, {}
    for fidelity in ("six_dof", "quasi_steady"):
        request = MissionRequest.model_validate({**base, "mission": {"fidelity": fidelity}})
        inputs = profile_inputs(request)
        loops[fidelity] = compute_profile(dataclasses.replace(inputs, wind=WindCondition(6.2, direction))).loop_period_s
        flights[fidelity] = float(simulate_runs(request, 0, 1).flight_time_min[0])
    assert loops["six_dof"] == pytest.approx(loops["quasi_steady"], rel=0.02)
    assert flights["six_dof"] == pytest.approx(flights["quasi_steady"], rel=0.02)
    # the loop over the ground is longer than in still air (76.7 s): a head wind costs more than a tail wind gives
    assert loops["quasi_steady"] > 90.0


CLEAR_ONE = {"clouds": {"enabled": False}, "irradiance": {"sigma_shift": 0.0}, "monte_carlo": {"runs": 1}}


@pytest.mark.slow
def test_decoupled_flight_in_wind_is_within_one_percent_of_the_coupled_flight():
    # The coupled reference flies the whole mission through the wind (docs/model.md §3, §4.6.5).
    request = MissionRequest.model_validate({**CLEAR_ONE, "wind": {"speed_ms": 4.0, "direction_deg": 300.0}})
    coupled, flown_s, _ = simulate_coupled_runs(request)
    decoupled = simulate_runs(request, 0, 1)
    assert not coupled.censored.any() and coupled.flight_time_min[0] * 60.0 < flown_s
    assert decoupled.flight_time_min[0] == pytest.approx(coupled.flight_time_min[0], rel=0.01)


def test_the_coupled_reference_flies_one_steady_wind_and_gusts_only_at_six_dof():
    forecast = MissionRequest.model_validate({**CLEAR_ONE, "wind": {"uncertainty": {"speed_sigma_ms": 1.0}}})
    with pytest.raises(RequestError) as info:
        simulate_coupled_runs(forecast)
    assert info.value.loc == ("wind",)
    turbulent = MissionRequest.model_validate(
        {**CLEAR_ONE, "wind": {"speed_ms": 3.0, "turbulence": "light"}, "mission": {"fidelity": "quasi_steady"}}
    )
    with pytest.raises(RequestError) as info:
        simulate_coupled_runs(turbulent)
    assert info.value.loc == ("mission", "fidelity")
