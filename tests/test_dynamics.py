"""Rigid-body 6-DoF dynamics (docs/model.md §1): equilibrium, conservation laws, gyroscopic sign, glide energy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from simcore.aircraft import aero, dynamics, propulsion
from simcore.aircraft.model import load_aircraft
from simcore.aircraft.trim import glide, trim

V, ALTITUDE, LATITUDE = 12.4, 206.0, 52.2297
DT = 0.001


@pytest.fixture(scope="module")
def aircraft():
    return load_aircraft()


@pytest.fixture(scope="module")
def plant(aircraft):
    return dynamics.plant_for(aircraft, LATITUDE, 100.0, 300.0)


def _vacuum(plant, gravity_ms2=0.0, cg_m=None, rotor_inertia=None):
    """The plant without air (no aerodynamic force, no thrust) and with a constant gravity."""
    cg = plant.cg_m if cg_m is None else np.asarray(cg_m, dtype=float)
    minv = np.linalg.inv(dynamics.mass_matrix(plant.mass_kg, plant.inertia, cg))
    return plant._replace(
        density_table=np.zeros_like(plant.density_table),
        gravity_table=np.full_like(plant.gravity_table, gravity_ms2),
        gravity_per_north=0.0,
        cg_m=cg,
        mass_matrix_inv=minv,
        rotor_inertia=plant.rotor_inertia if rotor_inertia is None else rotor_inertia,
    )


def _integrate(x, controls, plant, seconds):
    work = np.empty((5, dynamics.N_STATES))
    states = [x.copy()]
    for _ in range(int(round(seconds / DT))):
        dynamics.rk4_step(x, controls, plant, DT, work)
        states.append(x.copy())
    return np.array(states)


def _kinetic_energy(states, plant):
    """T = ½ m V·V + m V·(Ω × r_C) + ½ Ω·I_O Ω: the kinetic energy written about O."""
    v, w = states[:, 0:3], states[:, 3:6]
    m = plant.mass_kg
    coupling = m * np.einsum("ij,ij->i", v, np.cross(w, plant.cg_m))
    return 0.5 * m * np.einsum("ij,ij->i", v, v) + coupling + 0.5 * np.einsum("ij,jk,ik->i", w, plant.inertia, w)


def _body_to_earth(phi, theta, psi):
    """R_BEᵀ for Tait–Bryan 3-2-1 angles (docs/model.md §1: R_BE = R_x(φ) R_y(θ) R_z(ψ))."""
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    rx = np.array([[1, 0, 0], [0, cf, sf], [0, -sf, cf]])
    ry = np.array([[ct, 0, -st], [0, 1, 0], [st, 0, ct]])
    rz = np.array([[cp, sp, 0], [-sp, cp, 0], [0, 0, 1]])
    return (rx @ ry @ rz).T


def test_trim_is_an_equilibrium_of_the_six_dof_equations(aircraft, plant):
    t = trim(aircraft, V, ALTITUDE, LATITUDE)
    x = dynamics.trimmed_state(V, t.alpha_rad, t.theta_rad, 0.3, ALTITUDE)
    out = np.empty(dynamics.N_STATES)
    thrust, power, flags = dynamics.derivatives(x, np.array([t.elevator_rad, 0.0, 0.0, t.rpm]), plant, out)
    assert_allclose(out[:9], 0.0, atol=1e-10)
    assert_allclose((thrust, power, flags), (t.thrust_n, t.prop_power_w, 0), rtol=1e-9)
    # Level flight on heading 0.3 rad: the NED velocity is V along the course, nothing vertical.
    assert_allclose(out[9:], [V * math.cos(0.3), V * math.sin(0.3), 0.0], atol=1e-10)


def test_propeller_flags_name_each_clamp(plant):
    # At 12.4 m/s the trim's 4301 rpm gives J = 0.568, inside the regression; 2000 rpm gives
    # J = 12.4 / (2000/60 · 0.3048) = 1.220 > advance_ratio_max = 1, where C_T and C_P are negative.
    all_three = propulsion.CLAMP_THRUST | propulsion.CLAMP_POWER | propulsion.CLAMP_ADVANCE_RATIO
    assert dynamics.propeller(plant, 1.2, 4301.0, V)[2] == 0
    thrust, power, flags = dynamics.propeller(plant, 1.2, 2000.0, V)
    assert (thrust, power, flags) == (0.0, 0.0, all_three)
    # A regression trusted only up to J = 0.5 clamps J at the trim, and nothing else.
    thrust, _, flags = dynamics.propeller(plant._replace(j_max=0.5), 1.2, 4301.0, V)
    assert flags == propulsion.CLAMP_ADVANCE_RATIO and thrust > 0.0


def test_torque_free_body_conserves_energy_and_momentum_with_the_cg_offset(plant):
    # No air, no gravity, no rotor: F = M = 0, so the kinetic energy and the inertial linear momentum
    # R_EB Π, Π = m (V + Ω × r_C), are constant — this exercises the 6×6 coupling through r_C.
    free = _vacuum(plant, cg_m=[0.05, 0.01, 0.04], rotor_inertia=0.0)
    x = np.zeros(dynamics.N_STATES)
    x[:6] = [10.0, 0.4, 0.8, 0.6, -0.9, 0.5]
    states = _integrate(x, np.zeros(4), free, 3.0)
    energy = _kinetic_energy(states, free)
    assert_allclose(energy, energy[0], rtol=1e-10)
    momentum = free.mass_kg * (states[:, 0:3] + np.cross(states[:, 3:6], free.cg_m))
    inertial = np.array([_body_to_earth(*s[6:9]) @ p for s, p in zip(states, momentum, strict=True)])
    assert_allclose(inertial, np.broadcast_to(inertial[0], inertial.shape), atol=1e-9)
    assert np.ptp(states[:, 3:6], axis=0).max() > 0.1  # the body did tumble


def test_gyroscopic_moment_sign_conserves_total_angular_momentum(aircraft, plant):
    # With M_P = −Ω × h_rot the only moment (r_C = 0, no air, no gravity), H = I_O Ω + h_rot obeys
    # dH/dt|body = −Ω × H, so |H| is conserved; the opposite sign would conserve |I_O Ω − h_rot| instead.
    gyro = _vacuum(plant, cg_m=[0.0, 0.0, 0.0])
    rpm = 6000.0
    h_rot = np.array([gyro.rotor_inertia * rpm * 2.0 * math.pi / 60.0, 0.0, 0.0])
    assert aircraft.propeller.spin_direction == 1 and h_rot[0] > 0.0
    x = np.zeros(dynamics.N_STATES)
    x[:6] = [10.0, 0.0, 0.0, 0.5, 0.8, -0.6]
    states = _integrate(x, np.array([0.0, 0.0, 0.0, rpm]), gyro, 5.0)
    omega_i = states[:, 3:6] @ gyro.inertia.T
    total = np.linalg.norm(omega_i + h_rot, axis=1)
    assert_allclose(total, total[0], rtol=1e-10)
    wrong_sign = np.linalg.norm(omega_i - h_rot, axis=1)
    assert np.ptp(wrong_sign) > 1e-3 * wrong_sign[0]


def test_engine_off_glide_loses_total_energy_at_the_drag_power_rate(aircraft, plant):
    g = 9.81
    constant_g = plant._replace(gravity_table=np.full_like(plant.gravity_table, g), gravity_per_north=0.0)
    gl = glide(aircraft, V, ALTITUDE, LATITUDE)
    x = dynamics.trimmed_state(V + 0.6, gl.alpha_rad, gl.theta_rad, 0.0, ALTITUDE)  # a phugoid on top
    states = _integrate(x, np.array([gl.elevator_rad, 0.0, 0.0, 0.0]), constant_g, 10.0)
    # Total energy: kinetic about O plus m g times the height of the centre of gravity.
    cg_down = states[:, 11] + np.array([(_body_to_earth(*s[6:9]) @ constant_g.cg_m)[2] for s in states])
    energy = _kinetic_energy(states, constant_g) - constant_g.mass_kg * g * cg_down
    # Aerodynamic power F_a·V_O + M_a·Ω (thrust and gravity do no work on the total energy).
    power = []
    for s in states:
        rho = float(
            np.interp(
                -s[11], constant_g.table_h0_m + np.arange(constant_g.density_table.size), constant_g.density_table
            )
        )
        f = aero.body_forces_moments(
            constant_g.aero_table,
            constant_g.wingspan_m,
            constant_g.chord_m,
            constant_g.area_m2,
            rho,
            *s[:6],
            gl.elevator_rad,
            0.0,
            0.0,
        )
        power.append(np.dot(f[:3], s[:3]) + np.dot(f[3:], s[3:6]))
    power = np.array(power)
    integrated = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * DT)])
    assert_allclose(energy - energy[0], integrated, atol=1e-4 * abs(integrated[-1]))
    # In the glide the aerodynamic power is the drag power −D V (β = 0, Ω ≈ 0).
    s = states[-1]
    airspeed, alpha, beta = aero.flow_angles(*s[:3])
    rho = constant_g.density_table[int(round(-s[11] - constant_g.table_h0_m))]
    c_d = aero.coefficients(constant_g.aero_table, alpha, beta, 0, 0, 0, gl.elevator_rad, 0, 0)[0]
    drag_power = -0.5 * rho * airspeed**3 * constant_g.area_m2 * c_d
    assert_allclose(power[-1], drag_power, rtol=1e-2)
    assert energy[-1] < energy[0]


def test_flow_angles():
    airspeed, alpha, beta = aero.flow_angles(10.0, 1.0, 2.0)
    assert_allclose(airspeed, math.sqrt(105.0))
    assert_allclose(alpha, math.atan2(2.0, 10.0))
    assert_allclose(beta, math.asin(1.0 / math.sqrt(105.0)))


def test_euler_kinematics_and_position_rate(plant):
    # φ̇ = p + (q sφ + r cφ) tan θ, θ̇ = q cφ − r sφ, ψ̇ = (q sφ + r cφ)/cθ; ṙ_n = R_BEᵀ V_O.
    x = np.zeros(dynamics.N_STATES)
    x[:9] = [12.0, 0.5, 0.8, 0.1, 0.2, -0.3, 0.4, 0.15, 2.0]
    x[11] = -ALTITUDE
    out = np.empty(dynamics.N_STATES)
    dynamics.derivatives(x, np.zeros(4), plant, out)
    p, q, r, phi, theta = 0.1, 0.2, -0.3, 0.4, 0.15
    assert_allclose(out[6], p + (q * math.sin(phi) + r * math.cos(phi)) * math.tan(theta))
    assert_allclose(out[7], q * math.cos(phi) - r * math.sin(phi))
    assert_allclose(out[8], (q * math.sin(phi) + r * math.cos(phi)) / math.cos(theta))
    assert_allclose(out[9:], _body_to_earth(phi, theta, 2.0) @ x[:3], rtol=1e-12)


def test_environment_tables_follow_isa_and_wgs84(plant):
    from simcore.atmosphere import density_kgm3
    from simcore.gravity import gravity_ms2, latitude_after_north_rad

    rho, g = dynamics.environment(plant, 800.0, 231.4)
    assert_allclose(rho, density_kgm3(231.4), rtol=1e-7)
    lat = latitude_after_north_rad(math.radians(LATITUDE), 800.0)
    assert_allclose(g, gravity_ms2(lat, 231.4), rtol=1e-10)
