"""Missions in wind (docs/model.md §4.6.6–§4.6.10): the engines' wind nodes, the runs' errors, the
decision and its reasons, the pattern flown, and still air left as it was."""

import copy
import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose

from simcore.jobs import UnitOutput
from simcore.mission_setup import profile_inputs
from simcore.montecarlo import concatenate, setup_for, simulate, simulate_runs
from simcore.profile import compute_profile
from simcore.records.aircraft import builtin_performance
from simcore.schemas.mission_request import MissionRequest
from simcore.schemas.study_request import StudyRequest
from simcore.studies.launch_window import at_start, start_row, window_starts
from simcore.wind.field import WindCondition, wind_vector_ne
from simcore.wind.schedule import RunWinds
from tests.test_wind_forecast import RESPONSE

#: A clear, deterministic quasi-steady case: differences between its runs are the wind's alone.
CLEAR = {
    "clouds": {"enabled": False},
    "irradiance": {"sigma_shift": 0.0},
    "mission": {"fidelity": "quasi_steady"},
}


def _request(wind: dict, runs: int = 1, **extra) -> MissionRequest:
    return MissionRequest.model_validate({**CLEAR, "monte_carlo": {"runs": runs}, "wind": wind, **extra})


def test_still_air_takes_the_path_of_before():
    assert setup_for(MissionRequest()).wind is None
    assert setup_for(MissionRequest.model_validate({"wind": {}})).wind is None
    assert setup_for(MissionRequest.model_validate({"wind": {"speed_ms": 0.0, "turbulence": "from_wind"}})).wind is None
    assert setup_for(MissionRequest.model_validate({"wind": {"gust_ms": 6.0}})).wind is not None
    result = simulate(MissionRequest.model_validate({**CLEAR, "monte_carlo": {"runs": 1}}))
    assert result.wind is None and result.decision_reasons == []
    profile = setup_for(MissionRequest.model_validate(CLEAR)).profile
    assert result.pattern.loop_time_s.median == profile.loop_period_s
    laps = np.floor((result.flight_time_min.median * 60.0 - profile.initial_duration_s) / profile.loop_period_s)
    assert result.pattern.laps_completed.median == laps


@pytest.mark.slow
def test_a_windy_batch_is_the_same_however_it_is_split():
    request = MissionRequest.model_validate(
        {
            "mission": {"fidelity": "quasi_steady"},
            "monte_carlo": {"runs": 24},
            "wind": {
                "speed_ms": 4.0,
                "direction_deg": 250.0,
                "turbulence": "from_wind",
                "uncertainty": {"speed_sigma_ms": 1.5, "direction_sigma_deg": 25.0},
            },
        }
    )
    whole = simulate_runs(request, 0, 24)
    parts = concatenate([simulate_runs(request, 0, 7), simulate_runs(request, 7, 24)])
    assert np.array_equal(whole.flight_time_min, parts.flight_time_min)
    assert np.array_equal(whole.soc.counts, parts.soc.counts)
    # the errors make the runs differ
    assert np.ptp(whole.flight_time_min) > 0.1


def test_blending_the_wind_nodes_is_close_to_flying_the_exact_wind():
    # The energy engine blends the lattice nodes around a wind (bilinear in speed and direction); here the
    # loop's lap rate and mean propulsion power of that blend against the profile flown at the exact wind.
    request = _request({"speed_ms": 5.0})
    wind = setup_for(request).wind
    inputs = profile_inputs(request)
    rng = np.random.default_rng(4)
    speeds, directions = rng.uniform(1.5, 8.5, 6), rng.uniform(0.0, 360.0, 6)
    winds = RunWinds(0, speeds[None, :], directions[None, :], speeds[None, :], np.ones((1, 6), dtype=bool))
    blend = wind.blend(winds)
    profiles = [wind.profile_for(node) for node in blend.nodes]
    for h in range(6):
        exact = compute_profile(dataclasses.replace(inputs, wind=WindCondition(speeds[h], directions[h])))
        weights, index = blend.weight[0, h], blend.index[0, h]
        rate = sum(w / profiles[i].loop_period_s for w, i in zip(weights, index, strict=True))
        power = sum(w * profiles[i].loop.prop_power_w.mean() for w, i in zip(weights, index, strict=True))
        # (worst of 26 random winds on the diamond: lap rate 0.66 %, mean power 0.003 %; docs/model.md §4.6.8)
        assert rate == pytest.approx(1.0 / exact.loop_period_s, rel=1e-2)
        assert power == pytest.approx(exact.loop.prop_power_w.mean(), rel=1e-4)


@pytest.mark.slow
def test_the_fast_engines_node_blend_flies_within_0_2_percent_of_the_exact_wind():
    # The reference engine flies each run's hours on the profile of its exact wind (docs/model.md §4.6.8).
    request = MissionRequest.model_validate(
        {
            "mission": {"fidelity": "quasi_steady"},
            "monte_carlo": {"runs": 3},
            "wind": {
                "speed_ms": 5.0,
                "direction_deg": 20.0,
                "turbulence": "light",
                "uncertainty": {"speed_sigma_ms": 1.5, "direction_sigma_deg": 20.0},
            },
        }
    )
    fast = simulate_runs(request, 0, 3).flight_time_min
    exact = simulate_runs(request, 0, 3, engine="reference").flight_time_min
    assert_allclose(fast, exact, rtol=2e-3)


def test_an_unflyable_pattern_is_a_no_go_answer_with_its_survival():
    # A 60 m loiter needs tan φ = (V + W)²/(g R): beyond the 30° limit from W ≈ 6.0 m/s at 100 m.
    request = _request({"speed_ms": 7.0, "reference_height_m": 100.0}, runs=5, mission={"trajectory": "loiter"})
    request = request.with_overrides(mission={"fidelity": "quasi_steady", "trajectory": "loiter"})
    result = simulate(request)
    assert result.decision == "no-go"
    assert result.decision_reasons[0].code == "pattern_not_flyable"
    assert "more bank" in result.decision_reasons[0].message
    assert result.success.probability == 0.0 and result.flight_time_min.max == 0.0
    assert result.pattern.ended_by_wind == 5
    assert result.survival.probability[0] == 1.0 and result.survival.probability[-1] == 0.0


def test_a_wind_above_the_limit_is_a_no_go_even_without_a_required_probability():
    # The Cularis is flown in at most 8 m/s at flight height (its record's limits)
    result = simulate(_request({"speed_ms": 8.5, "reference_height_m": 100.0, "direction_deg": 90.0}))
    assert result.decision == "no-go"
    assert [r.code for r in result.decision_reasons] == ["wind_above_limit"]
    assert "8.5 m/s from 90°" in result.decision_reason and "limit of 8 m/s" in result.decision_reason
    required = simulate(
        _request({"speed_ms": 8.5, "reference_height_m": 100.0, "direction_deg": 90.0}, required_probability=0.01)
    )
    assert required.decision == "no-go"
    assert [r.code for r in required.decision_reasons] == ["wind_above_limit", "probability_above_required"]
    calm = simulate(_request({"speed_ms": 3.0}, required_probability=0.01))
    assert calm.decision == "go" and [r.code for r in calm.decision_reasons] == ["probability_above_required"]


def test_gusts_above_the_limit_decide_too():
    result = simulate(_request({"speed_ms": 4.0, "gust_ms": 11.0}))
    # at 100 m: 5.56 + (11 − 4) = 12.56 m/s, above the 12 m/s limit
    assert result.wind.gust_ms == pytest.approx(4.0 * 10 ** (1 / 7) + 7.0)
    assert result.decision == "no-go" and result.decision_reasons[0].code == "gusts_above_limit"


@pytest.mark.slow
def test_an_aircraft_record_without_limits_says_it_was_not_checked():
    request = MissionRequest.model_validate(
        {
            **CLEAR,
            "design": {"aircraft": "atlantiksolar"},
            "monte_carlo": {"runs": 1},
            "wind": {"speed_ms": 3.0, "gust_ms": 6.0},
        }
    )
    assert request.model_dump(mode="json")["design"]["aircraft"] == "atlantiksolar"
    inline = builtin_performance("atlantiksolar").model_dump(mode="json")
    del inline["limits"]
    request = request.with_overrides(design={"aircraft": inline})
    result = simulate(request)
    assert result.decision is None
    assert [r.code for r in result.decision_reasons] == ["wind_limit_not_stated", "gust_limit_not_stated"]


def test_turbulence_costs_power_and_flight_time():
    medians = {}
    for level in ("none", "light", "moderate"):
        result = simulate(_request({"speed_ms": 3.0, "turbulence": level}))
        medians[level] = result.flight_time_min.median
        assert result.wind.turbulence.level == level
    assert medians["none"] > medians["light"] > medians["moderate"]
    light = simulate(_request({"speed_ms": 3.0, "turbulence": "light"})).wind.turbulence
    assert light.sigma_w_ms == pytest.approx(0.1 * 15 * 1852 / 3600) and light.power_w == pytest.approx(3.42, abs=0.05)


def test_the_result_states_the_wind_at_flight_height():
    result = simulate(_request({"speed_ms": 5.0, "direction_deg": 200.0, "turbulence": "from_wind"}))
    wind = result.wind
    assert wind.height_agl_m == 100.0 and wind.speed_ms == pytest.approx(5.0 * 10 ** (1 / 7))
    assert wind.direction_deg == 200.0 and wind.shear_exponent == pytest.approx(1 / 7)
    assert wind.hourly is None  # a steady wind
    # from_wind: W₂₀ from the 10 m wind by the same law, σ_w = 0.1 W₂₀
    assert wind.turbulence.sigma_w_ms == pytest.approx(0.1 * 5.0 * (6.096 / 10.0) ** (1 / 7), rel=1e-4)
    # the pattern over the ground: the diamond's lap in this wind
    inputs = profile_inputs(_request({"speed_ms": 5.0}))
    lap = compute_profile(dataclasses.replace(inputs, wind=WindCondition(wind.speed_ms, 200.0))).loop_period_s
    assert result.pattern.loop_time_s.median == pytest.approx(lap, rel=5e-3)


def test_each_runs_error_belongs_to_an_hour_of_the_clock_common_to_every_start():
    wind = {"speed_ms": 4.0, "uncertainty": {"speed_sigma_ms": 2.0, "direction_sigma_deg": 30.0}}
    early, late = (setup_for(_request(wind, runs=50, start_time_lst=start)).wind for start in ("10:00", "13:00"))
    a, b = early.run_winds(1, 0, 50), late.run_winds(1, 0, 50)
    # early's hour 3 (13:00–14:00) is late's hour 0
    assert_allclose(a.speed_ms[:, 3], b.speed_ms[:, 0])
    assert_allclose(a.direction_deg[:, 3], b.direction_deg[:, 0])
    # and consecutive hours are correlated as the AR(1) says (ρ = 0.9 by default)
    errors = a.speed_ms[:, 1:] - 4.0 * 10 ** (1 / 7)
    rho = np.mean(errors[:, 1:] * errors[:, :-1]) / np.mean(errors**2)
    assert rho == pytest.approx(0.9, abs=0.1)


def test_a_start_into_the_afternoons_stronger_wind_loses_for_that_reason():
    # The forecast's wind grows through the afternoon (RESPONSE: 3 → 8 m/s at 10 m, 13:00–17:00 CEST).
    windy = copy.deepcopy(RESPONSE)
    windy["hourly"]["time"] = [f"2026-07-15T{h:02d}:00" for h in range(8, 14)]
    base = {**CLEAR, "wind": {"forecast": {"open_meteo": windy}}, "required_probability": 0.5}
    early = simulate(MissionRequest.model_validate({**base, "start_time_local": "08:00",
                                                    "location": {"timezone": "Europe/Warsaw"},
                                                    "monte_carlo": {"runs": 1}}))  # fmt: skip
    late = simulate(MissionRequest.model_validate({**base, "start_time_local": "12:00",
                                                   "location": {"timezone": "Europe/Warsaw"},
                                                   "monte_carlo": {"runs": 1}}))  # fmt: skip
    assert early.wind.hourly[0].speed_ms < late.wind.hourly[0].speed_ms
    assert early.decision != "no-go" or "wind" not in early.decision_reason
    assert late.decision == "no-go" and late.decision_reasons[0].code == "wind_above_limit"


def test_the_hourly_wind_follows_the_forecast():
    request = MissionRequest.model_validate(
        {**CLEAR, "monte_carlo": {"runs": 1}, "wind": {"forecast": {"open_meteo": RESPONSE}},
         "mission": {"fidelity": "quasi_steady", "max_duration_h": 3.0}}
    )  # fmt: skip
    wind = simulate(request).wind
    assert [h.time_local for h in wind.hourly] == ["2026-07-15T13:00", "2026-07-15T14:00", "2026-07-15T15:00"]
    speeds = [h.speed_ms for h in wind.hourly]
    assert speeds == sorted(speeds) and speeds[0] < speeds[-1]
    north, _ = wind_vector_ne(1.0, wind.hourly[0].direction_deg)
    assert north < 0.0  # from the north (0–15°): the air moves south


@pytest.mark.slow
def test_atlantiksolars_night_in_wind_and_turbulence_ends_lower_than_in_still_air():
    # docs/validation.md §2: the 28 h flight of 30 June 2015 with a 3.5 m/s west wind at 10 m
    base = {
        **CLEAR,
        "date": "2026-06-30",
        "start_time_lst": "11:14",
        "design": {"aircraft": "atlantiksolar"},
        "mission": {"fidelity": "quasi_steady", "airspeed_ms": 8.4, "initial_soc": 0.57, "min_soc": 0.05,
                    "max_duration_h": 28.0},
        "monte_carlo": {"runs": 1},
    }  # fmt: skip
    dawn = {}
    for name, wind in (("still", {}), ("light", {"speed_ms": 3.5, "direction_deg": 270.0, "turbulence": "light"})):
        result = simulate(MissionRequest.model_validate({**base, "wind": wind}))
        assert result.censored == 1  # still flying after 28 h
        dawn[name] = result.events.min_soc.median
    assert dawn["light"] < dawn["still"] - 0.05  # the flight's dawn: about 35 %
    assert dawn["light"] > 0.3


def test_a_launch_windows_later_start_into_stronger_wind_is_a_no_go_for_that_reason():

    windy = copy.deepcopy(RESPONSE)
    windy["hourly"]["time"] = [f"2026-07-15T{h:02d}:00" for h in range(8, 14)]
    request = MissionRequest.model_validate(
        {**CLEAR, "wind": {"forecast": {"open_meteo": windy}}, "required_probability": 0.5,
         "location": {"timezone": "Europe/Warsaw"}, "start_time_local": "09:00", "monte_carlo": {"runs": 2}}
    )  # fmt: skip
    study = StudyRequest.model_validate(
        {"kind": "launch-window", "request": request.model_dump(mode="json"),
         "options": {"from": "08:00", "to": "12:00", "step_min": 240}}
    )  # fmt: skip
    rows = {}
    for start in window_starts(study):
        case = at_start(request, start)
        samples = simulate_runs(case, 0, 2)
        rows[start] = start_row(case, [UnitOutput({}, {}, samples.to_bytes())], 2)
    assert rows["08:00"]["decision_reasons"][0]["code"] != "wind_above_limit"
    assert rows["12:00"]["decision"] == "no-go"
    assert rows["12:00"]["decision_reasons"][0]["code"] == "wind_above_limit"
