"""Cascaded autopilot (docs/model.md §2): pure pursuit, PID/FF/actuator modules, closed-loop modes, tracking."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from simcore.aircraft import flight
from simcore.aircraft.model import load_aircraft
from simcore.autopilot import control, guidance
from simcore.patterns import diamond, from_waypoints
from simcore.trajectory import wrap_angle

V, ALTITUDE, LATITUDE = 12.4, 206.0, 52.2297

# Route S=(0,0) → E=(100,0) (north) → (100,100), closed back to S.
POINTS = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]])
NEXT = np.array([1, 2, 0], dtype=np.int64)


def test_pure_pursuit_hand_worked_geometry():
    # P = (10, 3): 3 m right of the northbound segment, λ = 10/100. L₁ = max(30, 3 + 10) = 30.
    # |r_PS + ξ r_SE|² = L₁²: (100 ξ − 10)² + 3² = 900 → ξ = (10 + √891)/100 = 0.398496 (larger root);
    # R = (39.8496, 0), ψ_cmd = atan2(0 − 3, 39.8496 − 10) = −0.100167 rad.
    r_n, r_e, progress, cross = guidance.pursuit_point(0.0, 0.0, 100.0, 0.0, 10.0, 3.0, 30.0, 10.0)
    assert_allclose((r_n, r_e), ((10.0 + math.sqrt(891.0)), 0.0), atol=1e-12)
    assert_allclose((progress, cross), (0.1, 3.0), atol=1e-12)
    psi, segment, _, _ = guidance.pursue(POINTS, NEXT, 0, 10.0, 3.0, 30.0, 10.0, 35.0)
    assert segment == 0
    assert_allclose(psi, math.atan2(-3.0, math.sqrt(891.0)), atol=1e-12)


def test_look_ahead_grows_with_the_cross_track_error():
    # d = 50 m > L₁,min: L₁ = 50 + 10 = 60 and the look-ahead point is 60 m from P.
    r_n, r_e, _, cross = guidance.pursuit_point(0.0, 0.0, 1000.0, 0.0, 100.0, -50.0, 30.0, 10.0)
    assert cross == -50.0
    assert_allclose(math.hypot(r_n - 100.0, r_e + 50.0), 60.0, rtol=1e-12)
    assert r_n > 100.0  # the forward root


def test_beyond_the_segment_end_aim_at_it():
    r_n, r_e, _, _ = guidance.pursuit_point(0.0, 0.0, 100.0, 0.0, 95.0, 2.0, 30.0, 10.0)
    assert (r_n, r_e) == (100.0, 0.0)


def test_switch_by_acceptance_radius():
    # |r_PE| = 30 m ≤ R_t = 35 m at λ = 0.7 < 1: next segment (100,0) → (100,100), heading east-ish.
    psi, segment, progress, cross = guidance.pursue(POINTS, NEXT, 0, 70.0, 0.0, 30.0, 10.0, 35.0)
    assert segment == 1
    assert_allclose((progress, cross), (0.0, 30.0), atol=1e-12)  # P lies 30 m right (south) of the eastbound course
    assert 0.0 < psi < math.pi / 2


def test_switch_by_progress_beyond_one():
    # |r_PE| = 51 m > R_t but λ = 110/100 > 1: the segment is done.
    _, segment, _, _ = guidance.pursue(POINTS, NEXT, 0, 110.0, -50.0, 30.0, 10.0, 35.0)
    assert segment == 1
    _, segment, _, _ = guidance.pursue(POINTS, NEXT, 0, 50.0, 40.0, 30.0, 10.0, 35.0)
    assert segment == 0
    # The loop wraps from its last segment to the first.
    _, segment, _, _ = guidance.pursue(POINTS, NEXT, 2, 5.0, 5.0, 30.0, 10.0, 35.0)
    assert segment == 0


def test_heading_errors_wrap_to_minus_pi_pi():
    assert_allclose(wrap_angle(math.radians(190.0)), math.radians(-170.0))
    assert_allclose(wrap_angle(math.pi), -math.pi)
    assert_allclose(wrap_angle(-math.pi), -math.pi)


def _pid_row(kp=1.0, ki=0.0, kd=0.0, tau=0.1, i_limit=10.0, out_limit=10.0):
    return np.array([kp, ki, kd, tau, i_limit, out_limit])


def test_pid_integrator_holds_while_saturated():
    ap = np.zeros(3)
    row = _pid_row(kp=1.0, ki=2.0, out_limit=1.5, i_limit=5.0)
    out = [control.pid_update(ap, 0, row, 1.0, 0.01, k == 0) for k in range(200)]
    # kp e = 1 reaches the limit 1.5 once I = 0.5 (t = 0.25 s); then integration stops.
    assert max(out) == 1.5
    assert_allclose(ap[0], 0.5, atol=0.021)
    # Error reversed: the integrator unwinds at once, the output leaves the limit.
    back = control.pid_update(ap, 0, row, -1.0, 0.01, False)
    assert_allclose(back, -1.0 + ap[0])


def test_pid_integrator_limit_and_filtered_derivative():
    ap = np.zeros(3)
    row = _pid_row(kp=0.0, ki=1.0, i_limit=0.3, out_limit=10.0)
    for k in range(1000):
        control.pid_update(ap, 0, row, 1.0, 0.01, k == 0)
    assert ap[0] == 0.3
    # Derivative of a ramp e = t through the first-order filter: ė_f → 1 with time constant τ.
    ap = np.zeros(3)
    row = _pid_row(kp=0.0, kd=1.0, tau=0.1)
    dt = 0.001
    out = [control.pid_update(ap, 0, row, k * dt, dt, k == 0) for k in range(101)]
    # Backward-Euler filter: ė_f(t = 0.1 s) = 1 − (τ/(τ + dt))^100 ≈ 1 − e^(−1).
    assert_allclose(out[-1], 1.0 - (0.1 / 0.101) ** 100, rtol=1e-9)


def test_feed_forward_is_pd_of_the_command():
    ap = np.zeros(2)
    gains = np.array([0.5, 0.2, 1e-9])  # nearly unfiltered derivative
    control.feed_forward_update(ap, 0, gains, 0.0, 0.01, True)
    out = control.feed_forward_update(ap, 0, gains, 0.1, 0.01, False)
    assert_allclose(out, 0.5 * 0.1 + 0.2 * 0.1 / 0.01, rtol=1e-6)


def test_actuator_rate_limit_lag_and_saturation():
    row = np.array([2.0, 0.05, -0.3, 0.3])  # 2 rad/s, τ = 50 ms, ±0.3 rad
    dt = 0.001
    ap = np.zeros(2)
    out = [control.actuator_update(ap, 0, row, 1.0, dt) for _ in range(1000)]
    # The rate limiter ramps at 2 rad/s; the output saturates at the mechanical limit.
    assert_allclose(ap[0], 1.0)
    assert max(out) == 0.3
    # Below the rate limit the lag is first order: 1 − e^(−t/τ) of a small step after t = τ.
    ap = np.zeros(2)
    small = [control.actuator_update(ap, 0, row, 0.001, dt) for _ in range(50)]
    assert_allclose(small[-1], 0.001 * (1.0 - math.exp(-0.05 / 0.05)), rtol=1e-9)


@pytest.fixture(scope="module")
def aircraft():
    return load_aircraft()


def test_linearised_closed_loop_modes_are_stable(aircraft):
    # A long northbound leg, in steady flight: the Jacobian of the closed-loop map (plant + autopilot).
    setup = flight.closed_loop(aircraft, from_waypoints([(0, 0), (5000, 0), (5000, 3000)]), V, ALTITUDE, LATITUDE)
    state = setup.start()
    setup.fly(state, 2000)
    finite = flight.linear_modes(setup, state)
    assert finite.size > 20
    assert finite.real.max() < -0.02
    oscillatory = finite[np.abs(finite.imag) > 0.1]
    assert (-oscillatory.real / np.abs(oscillatory)).min() > 0.2


def test_open_loop_spiral_mode_is_what_the_autopilot_stabilises(aircraft):
    # Without the autopilot the aircraft has a (slow) divergent spiral: C_lβ C_nr < C_nβ C_lr here.
    setup = flight.closed_loop(aircraft, from_waypoints([(0, 0), (5000, 0), (5000, 3000)]), V, ALTITUDE, LATITUDE)
    from simcore.aircraft import dynamics

    x = setup.start().x
    controls = setup.law.trim_controls
    out = np.empty(dynamics.N_STATES)
    jac = np.empty((8, 8))
    for k in range(8):
        up, down = x.copy(), x.copy()
        up[k] += 1e-6
        down[k] -= 1e-6
        dynamics.derivatives(up, controls, setup.plant, out)
        f_up = out[:8].copy()
        dynamics.derivatives(down, controls, setup.plant, out)
        jac[:, k] = (f_up - out[:8]) / 2e-6
    real = np.linalg.eigvals(jac)
    real = real[np.abs(real.imag) < 1e-9].real
    assert 0.0 < real.max() < 0.1


@pytest.fixture(scope="module")
def default_flight(aircraft):
    """Three laps of the default diamond flown continuously, sampled at 0.1 s."""
    setup = flight.closed_loop(aircraft, diamond(), V, ALTITUDE, LATITUDE)
    return setup, flight.continuous_flight(setup, 31.0 + 3 * 78.0, 0.1)


def _on_straight_legs(setup, history, after_s):
    traj = setup.trajectory
    lengths = np.array([np.hypot(*np.subtract(*traj.leg(i))) for i in range(traj.waypoints_ne_m.shape[0])])
    segment = history["segment"].astype(int)
    along = history["progress"] * lengths[segment]
    # Away from the turns: more than 40 m from both ends of the leg (a 90° turn leads by 34 m).
    return (history["t_s"] > after_s) & (along > 40.0) & (along < lengths[segment] - 40.0)


def test_default_mission_tracks_the_diamond(default_flight):
    setup, h = default_flight
    after_first_loop = 31.0 + 78.0
    straight = _on_straight_legs(setup, h, after_first_loop)
    assert straight.sum() > 500
    assert np.abs(h["cross_track_m"][straight]).max() < 5.0
    assert np.degrees(np.abs(h["beta_rad"][straight])).max() < 2.0
    later = h["t_s"] > after_first_loop
    assert np.abs(h["altitude_msl_m"] - h["altitude_cmd_m"])[later].max() < 2.0
    assert np.abs(h["airspeed_ms"][straight] - V).max() < 0.3
    # Turns are flown at the bank limit, with every leg heading reached.
    assert np.degrees(np.abs(h["phi_rad"]).max()) == pytest.approx(30.0, abs=2.5)
