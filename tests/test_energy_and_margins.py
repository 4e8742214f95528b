"""What the result says a flight assumed and spent (docs/model.md §7): energy per run, the margins of
perpetual flight (excess time, charge margin), multi-day flights, the temperature source."""

from __future__ import annotations

import datetime as dt

import numpy as np
import pytest

from simcore import montecarlo, pv
from simcore.engines import fast as energy
from simcore.mission_setup import FALLBACK_TEMPERATURE_SOURCE
from simcore.montecarlo import RunSamples, concatenate, setup_for, simulate_runs, summarize
from simcore.records import aircraft as records
from simcore.records import battery_pack as batteries
from simcore.records.climate import FALLBACK_TEMPERATURE_WARNING
from simcore.schemas.mission_request import MissionRequest

QS = {"fidelity": "quasi_steady"}


def _request(**blocks) -> MissionRequest:
    blocks["mission"] = {**QS, **blocks.get("mission", {})}
    return MissionRequest().with_overrides(**blocks)


def test_the_energy_of_a_battery_only_flight_is_its_load():
    # No PV: nothing collected; consumed = ∫ (P_P + P_sub) dt over the flight, summed here from the 0.1 s profile.
    request = _request(design={"solar_coverage": 0.0}, clouds={"enabled": False}, monte_carlo={"runs": 1})
    samples = simulate_runs(request, 0, 1)
    setup = setup_for(request)
    flight_s = float(samples.flight_time_min[0]) * 60.0
    n = int(flight_s / setup.profile.dt_s)
    load_wh = setup.profile.window(0, n)["prop_power_w"].sum() * setup.profile.dt_s + setup.subsystem_power_w * flight_s
    assert samples.ledger.pv_wh[0] == 0.0 == samples.ledger.pv_clear_sky_wh[0]
    assert samples.ledger.consumed_wh[0] == pytest.approx(load_wh / 3600.0, rel=2e-3)


def test_the_pv_energy_is_the_array_output_over_the_flight():
    # A clear 15 min, censored so every run flies it all: the kernel's sum against the array output of
    # the 1 s block means assembled here, and twice the area gives twice the energy.
    request = _request(clouds={"enabled": False}, irradiance={"sigma_shift": 0.0}, mission={"max_duration_h": 0.25},
                       monte_carlo={"runs": 1})  # fmt: skip
    setup = setup_for(request)
    env = energy.wing_environment(setup, 0, int(900.0 / setup.profile.dt_s)).block_means(10)
    irr = setup.irradiance
    irradiance = env.f_dni * np.maximum(env.dni_wm2 + irr.bias_dni_wm2, 0) + env.f_dhi * np.maximum(
        env.dhi_wm2 + irr.bias_dhi_wm2, 0
    )
    p = setup.pv
    power = [pv.solar_power_w(g, t, v, setup.pv_area_m2, p.eta_ref, p.beta_ref_per_k, p.t_ref_c, p.eta_camber)
             for g, t, v in zip(irradiance, env.t_air_c, env.airspeed_ms, strict=True)]  # fmt: skip
    samples = simulate_runs(request, 0, 1)
    assert samples.censored[0]
    assert samples.ledger.pv_wh[0] == pytest.approx(sum(power) / 3600.0, rel=5e-4)
    assert samples.ledger.pv_clear_sky_wh[0] == samples.ledger.pv_wh[0]
    # Twice the area: twice the energy, to the difference between a 3 s block's array output and its
    # three 1 s blocks' (the cell temperature's curvature), since which steps a run takes depends on
    # where its net power crosses the limiter's kinks (docs/model.md §6).
    doubled = simulate_runs(request.with_overrides(design={"solar_coverage": 0.6}), 0, 1)
    assert doubled.ledger.pv_wh[0] == pytest.approx(2.0 * samples.ledger.pv_wh[0], rel=2e-5)


def test_clouds_take_energy_and_the_result_says_how_much():
    request = _request(clouds={"preset": "heavy"}, monte_carlo={"runs": 60})
    result = montecarlo.simulate(request)
    e = result.energy
    assert e.pv_wh.median < e.pv_clear_sky_wh.median
    assert e.pv_wh.p05 <= e.pv_wh.median <= e.pv_wh.p95
    assert e.consumed_wh.median > 0.0
    # The default flight never reaches a night: no margins of perpetual flight.
    assert result.events.excess_time_h is None and result.events.charge_margin_h is None


def test_the_ledger_merges_to_the_same_numbers_however_the_runs_are_split():
    request = _request(clouds={"preset": "moderate"}, monte_carlo={"runs": 7})
    whole = simulate_runs(request, 0, 7)
    parts = concatenate([simulate_runs(request, 4, 7), simulate_runs(request, 0, 4)])
    again = RunSamples.from_bytes(parts.to_bytes())
    for name in ("pv_wh", "pv_clear_sky_wh", "consumed_wh", "excess_time_h", "charge_margin_h"):
        np.testing.assert_array_equal(getattr(whole.ledger, name), getattr(again.ledger, name))
    assert summarize(request, whole).energy == summarize(request, again).energy


def _atlantiksolar(hours: float, runs: int = 2, **mission) -> MissionRequest:
    # The 28 h flight of 30 June 2015 (docs/validation.md): take-off 11:14 LST at 57 % SOC, a clear sky.
    return MissionRequest.model_validate(
        {
            "date": "2026-06-30",
            "start_time_lst": "11:14",
            "clouds": {"enabled": False},
            "irradiance": {"sigma_shift": 0.0},
            "design": {"aircraft": "atlantiksolar"},
            "mission": {"initial_soc": 0.57, "min_soc": 0.05, "max_duration_h": hours, **mission},
            "monte_carlo": {"runs": runs},
        }
    )


def test_the_margins_of_a_day_and_night():
    request = _atlantiksolar(28.0)
    result = summarize(request, simulate_runs(request, 0, 2))
    events, used = result.events, result.energy
    assert result.censored == 2 and events.excess_time_h.runs == 2 and events.charge_margin_h.runs == 2
    # Excess time: the energy left above min_soc at the morning balance point (the dawn minimum of
    # the SOC) over the night's power; the night draws the load, the pack holds its nominal energy.
    night_w = used.consumed_wh.median / 28.0
    by_hand_h = (
        (events.min_soc.median - 0.05)
        * batteries.pack_energy_wh(records.performance_record("atlantiksolar").battery)
        / night_w
    )
    assert events.excess_time_h.median == pytest.approx(by_hand_h, rel=0.06)
    # Charge margin: from the first full charge to the evening, when the SOC leaves full (0.99).
    soc = result.soc
    full_from = events.first_full_charge_t_min.median
    t = np.array(soc.t_min)
    leaves = t[(t > full_from) & (np.array(soc.median) < 0.99)][0]
    assert events.charge_margin_h.median * 60.0 == pytest.approx(leaves - full_from, abs=2 * soc.step_min)
    # The 81.5 h record flight at 47.6° N: 6.8 h excess time and 6.2 h charge margin (Oettershagen et al. 2017).
    assert 4.0 <= events.excess_time_h.median <= 10.0 and 3.0 <= events.charge_margin_h.median <= 9.0


@pytest.mark.slow
def test_a_four_day_flight_keeps_its_thinnest_margins():
    four = _atlantiksolar(96.0, runs=1)
    assert four.mission.max_duration_h == 96.0
    result = summarize(four, simulate_runs(four, 0, 1))
    first = summarize(_atlantiksolar(28.0, runs=1), simulate_runs(_atlantiksolar(28.0, runs=1), 0, 1))
    assert result.censored == 1
    # The smallest over the flight's three mornings and four days: no more than the first's.
    assert result.events.excess_time_h.median <= first.events.excess_time_h.median + 1e-9
    assert result.events.charge_margin_h.median <= first.events.charge_margin_h.median + 1e-9
    assert result.soc.t_min[-1] >= 95 * 60.0 and result.soc.step_min == 10.0


def test_a_long_cloudy_flight_takes_fewer_runs_at_once_and_the_same_answer(monkeypatch):
    request = _request(mission={"max_duration_h": 96.0}, monte_carlo={"runs": 5})
    setup = setup_for(request)
    assert montecarlo.run_block(setup) < montecarlo.RUN_BLOCK  # 96 h of cloud grid per run
    assert montecarlo.run_block(setup_for(MissionRequest())) == montecarlo.RUN_BLOCK
    whole = simulate_runs(request, 0, 5)
    monkeypatch.setattr(montecarlo, "CLOUD_CELLS_PER_BLOCK", 2 * 600)  # two runs at a time
    assert montecarlo.run_block(setup) == 2
    split = simulate_runs(request, 0, 5)
    np.testing.assert_array_equal(split.flight_time_min, whole.flight_time_min)
    np.testing.assert_array_equal(split.ledger.pv_wh, whole.ledger.pv_wh)


def _hours(start: str, n: int, **fields) -> list[dict]:
    first = dt.datetime.fromisoformat(start)
    return [{"time": (first + dt.timedelta(hours=i)).strftime("%Y-%m-%dT%H:%M"), "cloud_cover_pct": 20, **fields}
            for i in range(n)]  # fmt: skip


MADRID = {"name": "Madrid", "latitude_deg": 40.4168, "longitude_deg": -3.7038, "timezone": "Europe/Madrid"}


@pytest.mark.parametrize(
    ("blocks", "source"),
    [
        ({}, "climate record warsaw"),
        ({"temperature": {"t_min_c": 10.0, "t_max_c": 20.0}}, "request"),
        ({"location": MADRID}, FALLBACK_TEMPERATURE_SOURCE),
        ({"location": MADRID, "clouds": {"forecast": {"hourly": _hours("2026-07-15T11:00", 4, temperature_c=30.0)}}},
         "forecast"),
        ({"location": MADRID, "clouds": {"forecast": {"hourly": _hours("2026-07-15T11:00", 4)}}},
         FALLBACK_TEMPERATURE_SOURCE),
    ],
)  # fmt: skip
def test_the_result_states_the_temperature_source_and_warns_only_of_the_fallback(blocks, source):
    request = MissionRequest.model_validate({**blocks, "clouds": {"enabled": False, **blocks.get("clouds", {})},
                                             "monte_carlo": {"runs": 1}})  # fmt: skip
    if "forecast" in blocks.get("clouds", {}):
        request = MissionRequest.model_validate({**blocks, "monte_carlo": {"runs": 1}})
    result = summarize(request, simulate_runs(request, 0, 1))
    assert result.assumptions.temperature_source == source
    assert (FALLBACK_TEMPERATURE_WARNING in result.warnings) == (source == FALLBACK_TEMPERATURE_SOURCE)
