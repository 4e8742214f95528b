"""Trim of steady symmetric flight (docs/model.md §1)."""

from __future__ import annotations

import dataclasses
import math

import pytest
from numpy.testing import assert_allclose

from simcore.aircraft.model import load_aircraft
from simcore.aircraft.trim import TrimError, glide, trim
from simcore.atmosphere import density_kgm3
from simcore.gravity import gravity_ms2

# The default mission: 12.4 m/s at 100 m above the 106 m Warsaw site.
AIRSPEED, ALTITUDE, LATITUDE = 12.4, 206.0, 52.2297


@pytest.fixture(scope="module")
def aircraft():
    return load_aircraft()


@pytest.fixture(scope="module")
def level(aircraft):
    return trim(aircraft, AIRSPEED, ALTITUDE, LATITUDE)


def test_trim_converges_to_round_off(level):
    assert max(abs(r) for r in level.residuals) < 1e-8


def test_default_aircraft_meets_the_design_targets_of_model_1(level):
    assert 0.45 <= level.cl <= 0.55
    assert 12.0 <= level.lift_to_drag <= 16.0
    assert 3500.0 <= level.rpm <= 5500.0
    # Battery-side propulsion power of this class with a 12×5.5 propeller.
    assert 35.0 <= level.prop_power_w <= 45.0
    assert level.warnings == ()


def _weight(aircraft, load_factor=1.0):
    return aircraft.mass.mass_kg * float(gravity_ms2(math.radians(LATITUDE), ALTITUDE)) * load_factor


def test_wind_axis_balance_holds(aircraft, level):
    # Independent of the body-axis residuals: in level flight with thrust along x at angle of attack α,
    #   lift:  q̄ S C_L + T sin α = W,    drag:  T cos α = q̄ S C_D.
    qs = 0.5 * float(density_kgm3(ALTITUDE)) * AIRSPEED**2 * aircraft.geometry.wing_area_m2
    a = level.alpha_rad
    assert_allclose(qs * level.cl + level.thrust_n * math.sin(a), _weight(aircraft), rtol=1e-9)
    assert_allclose(level.thrust_n * math.cos(a), qs * level.cd, rtol=1e-9)
    assert level.theta_rad == level.alpha_rad  # level: γ = 0


def test_turn_trim_balances_the_load_factor(aircraft, level):
    bank = math.radians(30.0)
    n = 1.0 / math.cos(bank)
    turn = trim(aircraft, AIRSPEED, ALTITUDE, LATITUDE, load_factor=n)
    qs = 0.5 * turn.density_kgm3 * AIRSPEED**2 * aircraft.geometry.wing_area_m2
    assert_allclose(qs * turn.cl + turn.thrust_n * math.sin(turn.alpha_rad), _weight(aircraft, n), rtol=1e-9)
    assert turn.prop_power_w > level.prop_power_w
    assert turn.elevator_rad < level.elevator_rad  # more up-elevator for more lift


def test_climb_power_covers_the_rate_of_climb(aircraft, level):
    gamma = math.atan2(25.0, 300.0)
    climb = trim(aircraft, AIRSPEED, ALTITUDE, LATITUDE, flight_path_rad=gamma)
    assert climb.theta_rad == pytest.approx(climb.alpha_rad + gamma)
    # Extra shaft power ≈ W V sin γ / η_prop; η_prop = T V / P_shaft lies between the two trims' values.
    extra = _weight(aircraft) * AIRSPEED * math.sin(gamma)
    eta_level = level.thrust_n * AIRSPEED / level.shaft_power_w
    eta_climb = climb.thrust_n * AIRSPEED / climb.shaft_power_w
    added = climb.shaft_power_w - level.shaft_power_w
    assert extra / max(eta_level, eta_climb) * 0.9 < added < extra / min(eta_level, eta_climb) * 1.1


def test_glide_angle_is_the_drag_to_lift_ratio(aircraft):
    # Engine off, wind axes: L = W cos γ, D = −W sin γ, so tan(−γ) = C_D/C_L exactly.
    result = glide(aircraft, AIRSPEED, ALTITUDE, LATITUDE)
    assert result.rpm == 0.0 and result.thrust_n == 0.0 and result.prop_power_w == 0.0
    assert_allclose(math.tan(-result.flight_path_rad), result.cd / result.cl, rtol=1e-9)
    assert max(abs(r) for r in result.residuals) < 1e-8


def test_descent_steeper_than_the_glide_has_no_trim(aircraft):
    steep = glide(aircraft, AIRSPEED, ALTITUDE, LATITUDE).flight_path_rad - math.radians(1.0)
    with pytest.raises(TrimError, match="residuals"):
        trim(aircraft, AIRSPEED, ALTITUDE, LATITUDE, flight_path_rad=steep)


def test_airspeed_beyond_the_engine_range_raises(aircraft):
    weak = dataclasses.replace(aircraft, propeller=dataclasses.replace(aircraft.propeller, rpm_max=4000.0))
    with pytest.raises(TrimError, match=r"X = .* N, Z = .* N, M = .* N m"):
        trim(weak, AIRSPEED, ALTITUDE, LATITUDE)


def test_load_factor_below_one_is_rejected(aircraft):
    with pytest.raises(ValueError, match="load_factor"):
        trim(aircraft, AIRSPEED, ALTITUDE, LATITUDE, load_factor=0.9)
