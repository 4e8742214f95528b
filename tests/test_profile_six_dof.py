"""The decoupled 6-DoF profile (docs/model.md §3): periodicity, closure, agreement with the continuous flight."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from simcore import profile as prof
from simcore import profile_cache
from simcore.aircraft import flight
from simcore.aircraft.model import load_aircraft
from simcore.aircraft.propulsion import PropellerRangeWarning
from simcore.figures.profile import profile_figure
from simcore.mission_setup import flight_profile, profile_inputs
from simcore.montecarlo import simulate
from simcore.patterns import diamond, from_waypoints, lawnmower, variable_altitude_diamond
from simcore.schemas.mission_request import MissionRequest
from sortie.commands import profile as profile_command

V, ALTITUDE, LATITUDE = 12.4, 206.0, 52.2297


def _inputs(aircraft, trajectory, fidelity="quasi_steady"):
    return prof.ProfileInputs(aircraft, trajectory, V, ALTITUDE, LATITUDE, fidelity)


@pytest.fixture(scope="module")
def aircraft():
    return load_aircraft()


@pytest.fixture(scope="module")
def decoupled(aircraft):
    setup = flight.closed_loop(aircraft, diamond(), V, ALTITUDE, LATITUDE)
    return setup, flight.decoupled_flight(setup, 0.1)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SORTIE_PROFILE_CACHE", str(tmp_path / "profiles"))
    profile_cache._memo.clear()
    yield tmp_path / "profiles"
    profile_cache._memo.clear()


def test_loop_becomes_periodic(decoupled):
    _, result = decoupled
    assert result.periodicity <= 1.0
    assert 2 <= result.laps < flight.MAX_LAPS
    assert result.warnings == ()


def test_periodicity_measure_is_the_worst_difference_over_its_tolerance(decoupled):
    setup, _ = decoupled
    a = {name: 1.0 for name in flight.PERIODICITY_TOLERANCES}
    a.update({f"integrator_{k}": 0.0 for k in range(6)})
    assert flight.periodicity_error(a, dict(a), setup.law) == 0.0
    b = dict(a, altitude_msl_m=1.0 + 2.0 * flight.PERIODICITY_TOLERANCES["altitude_msl_m"])
    assert_allclose(flight.periodicity_error(a, b, setup.law), 2.0)
    # Headings compare modulo a turn.
    c = dict(a, psi_rad=1.0 + 2.0 * math.pi)
    assert flight.periodicity_error(a, c, setup.law) < 1e-9


def test_loop_closes_and_joins_the_initial_segment(decoupled):
    _, result = decoupled
    loop, initial = result.loop, result.initial
    # Sample times are the simulation's: each segment's duration is split into whole samples.
    loop_step, initial_step = np.diff(loop["t_s"][:2])[0], np.diff(initial["t_s"][:2])[0]
    assert_allclose((loop_step, initial_step), 0.1, atol=0.05 / min(loop["t_s"].size, initial["t_s"].size) + 1e-12)
    for name, trig in (("north_m", math.cos), ("east_m", math.sin)):
        one_more = loop[name][-1] + loop_step * loop["airspeed_ms"][-1] * trig(loop["psi_rad"][-1])
        assert_allclose(one_more, loop[name][0], atol=0.1)
        # The splice of the decoupling: the first crossing is a little off the periodic track (the
        # transient of the 135° turn), so the initial segment ends within a metre of the loop start.
        joined = initial[name][-1] + initial_step * initial["airspeed_ms"][-1] * trig(initial["psi_rad"][-1])
        assert_allclose(joined, loop[name][0], atol=1.0)
    assert_allclose(loop["altitude_msl_m"][-1], loop["altitude_msl_m"][0], atol=0.05)
    assert_allclose(loop["prop_power_w"][-1], loop["prop_power_w"][0], rtol=0.01)


def test_default_request_flies_six_dof(cache):
    profile = flight_profile(MissionRequest())
    assert profile.fidelity == "six_dof"
    assert profile.warnings == ()
    assert profile.initial.north_m[0] == 0.0 and profile.initial.east_m[0] == 0.0
    assert list(cache.glob("six_dof-*.npz"))
    profile_cache._memo.clear()
    assert flight_profile(MissionRequest()) == profile


@pytest.mark.slow
def test_decoupled_energy_matches_the_continuous_flight(cache):
    # 20 minutes: the periodic loop stands in for every lap after the first crossing.
    request = MissionRequest()
    n = 12_000
    decoupled = flight_profile(request).expand(n)
    notes: list[str] = []
    continuous = prof.continuous_samples(profile_inputs(request), n, notes)
    assert_allclose(continuous["t_s"], decoupled["t_s"])
    energy_decoupled = decoupled["prop_power_w"].sum() * 0.1
    energy_continuous = continuous["prop_power_w"].sum() * 0.1
    assert_allclose(energy_decoupled, energy_continuous, rtol=1e-3)
    assert_allclose(decoupled["altitude_msl_m"], continuous["altitude_msl_m"], atol=2.0)
    assert notes == []  # the default mission clamps nothing


def test_six_dof_and_quasi_steady_agree_on_the_energy(aircraft):
    six = prof.six_dof_profile(_inputs(aircraft, diamond(), "six_dof"))
    quasi = prof.quasi_steady_profile(_inputs(aircraft, diamond()))
    assert_allclose(six.loop.prop_power_w.mean(), quasi.loop.prop_power_w.mean(), rtol=0.02)
    assert_allclose(six.loop_period_s, quasi.loop_period_s, rtol=0.03)
    assert_allclose(six.loop.airspeed_ms, V, atol=0.5)


@pytest.mark.slow
def test_variable_altitude_diamond_climbs_and_descends(aircraft):
    six = prof.six_dof_profile(_inputs(aircraft, variable_altitude_diamond(), "six_dof"))
    altitude = six.loop.altitude_msl_m
    assert_allclose((altitude.min(), altitude.max()), (206.0, 231.0), atol=3.0)
    climbing = np.gradient(altitude) > 0.05
    descending = np.gradient(altitude) < -0.05
    assert six.loop.prop_power_w[climbing].mean() > 55.0
    assert six.loop.prop_power_w[descending].mean() < 10.0


def test_profile_command_writes_a_plot_page(cache, tmp_path, capsys):
    parser = argparse.ArgumentParser()
    profile_command.register(parser.add_subparsers())
    out = tmp_path / "profile.html"
    args = parser.parse_args(["profile", "--fidelity", "quasi_steady", "--html", str(out), "--json"])
    assert args.handler(args) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["fidelity"] == "quasi_steady"
    assert summary["turn_mean_power_w"] > summary["straight_power_w"]
    page = out.read_text()
    assert "propulsion power P_P [W]" in page and "altitude above sea level [m]" in page


def test_profile_figure_plots_the_profile():
    request = MissionRequest(mission={"fidelity": "quasi_steady"})
    profile = prof.quasi_steady_profile(_inputs(load_aircraft(), diamond()))
    fig = profile_figure(request, profile)
    track = next(t for t in fig.data if t.name == "loop")
    assert_allclose(track.x, profile.loop.east_m)
    assert_allclose(track.y, profile.loop.north_m)
    power = next(t for t in fig.data if t.name == "P_P")
    assert_allclose(power.y[-profile.loop.n_samples :], profile.loop.prop_power_w)


def test_profile_command_rejects_an_invalid_request(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"mission": {"diamond": {"leg_m": 30.0}}}))
    parser = argparse.ArgumentParser()
    profile_command.register(parser.add_subparsers())
    args = parser.parse_args(["profile", str(bad)])
    assert args.handler(args) == 2
    assert "mission.diamond.leg_m" in capsys.readouterr().err


@pytest.mark.slow
def test_user_waypoints_with_an_entry_path_and_the_lawnmower_fly_six_dof(aircraft):
    square = from_waypoints([(300, 0), (300, 300), (0, 300), (0, 0)], entry_ne=[(-200.0, 100.0)])
    for trajectory in (square, lawnmower()):
        six = prof.six_dof_profile(_inputs(aircraft, trajectory, "six_dof"))
        quasi = prof.quasi_steady_profile(_inputs(aircraft, trajectory))
        assert six.warnings == ()
        assert six.initial.north_m[0] == 0.0 and six.initial.east_m[0] == 0.0
        assert_allclose(six.loop_period_s, quasi.loop_period_s, rtol=0.03)
        # The loop passes through every waypoint's neighbourhood (fly-by turns cut the corners).
        track = np.column_stack([six.loop.north_m, six.loop.east_m]) + trajectory.start_ne_m
        nearest = np.min(np.hypot(*(track[:, None, :] - trajectory.loop_ne_m[None, :, :]).transpose(2, 0, 1)), axis=0)
        assert nearest.max() < 25.0


def test_a_clamp_in_the_trim_and_in_flight_is_reported(aircraft):
    # A propeller regression trusted only up to J = 0.5: the trim at 12.4 m/s runs beyond it
    # (J = 0.685), so the trim and every integration step evaluate C_T and C_P at the bound.
    narrow = dataclasses.replace(aircraft, propeller=dataclasses.replace(aircraft.propeller, advance_ratio_max=0.5))
    setup = flight.closed_loop(narrow, diamond(), V, ALTITUDE, LATITUDE)
    clamp = "propeller advance ratio J above advance_ratio_max = 0.5 clamped to it for C_T and C_P"
    assert setup.trim.warnings and setup.trim.warnings[0].startswith(clamp)
    state = setup.start()
    setup.fly(state, 200)
    notes = setup.warnings(state)
    assert notes[0] == f"trim: {setup.trim.warnings[0]}"
    assert notes[1:] == [f"{clamp} in 200 integration steps, outside the regression's range"]
    # The continuous flight (the coupled reference) reports them too, never silently.
    received: list[str] = []
    flight.continuous_flight(setup, 0.1, 0.1, warnings=received)
    assert received[1:] == [f"{clamp} in 100 integration steps, outside the regression's range"]
    with pytest.warns(PropellerRangeWarning) as caught:
        flight.continuous_flight(setup, 0.1, 0.1)
    assert [str(w.message) for w in caught] == received


@pytest.mark.slow
def test_propeller_clamps_reach_the_mission_result(cache):
    # In the descents of the variable-altitude diamond the autopilot throttles back until the
    # propeller windmills (C_T, C_P < 0) and, briefly, idles beyond the regression's J range.
    request = MissionRequest(mission={"trajectory": "variable_altitude_diamond"}, monte_carlo={"runs": 20})
    result = simulate(request)
    found = result.warnings
    assert found == list(flight_profile(request).warnings)
    for what in (
        "propeller advance ratio J above advance_ratio_max = 1 clamped to it for C_T and C_P in ",
        "propeller thrust coefficient C_T < 0 clamped to 0 in ",
        "propeller power coefficient C_P < 0 clamped to 0 in ",
    ):
        assert any(
            w.startswith(what) and w.endswith("integration steps, outside the regression's range")
            for w in result.warnings
        )
