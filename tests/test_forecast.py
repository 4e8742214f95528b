"""Forecast-driven clouds (docs/model.md §4.2.1): the hourly cover as a time-varying cloud process."""

from __future__ import annotations

import datetime as dt
import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from simcore import clouds, forecast
from simcore.draws import draw_runs
from simcore.mission import RequestError, check_request, cloud_forecast, cloud_params
from simcore.montecarlo import setup_for, simulate, simulate_runs
from simcore.request import Clouds, MissionRequest

DATA = Path(__file__).parent / "data"
OPEN_METEO = json.loads((DATA / "open_meteo_warsaw_2026-07-15.json").read_text())
DEFAULT = cloud_params(Clouds())


def hourly(covers_pct, start: str = "2026-07-15T11:00", **fields) -> list[dict]:
    first = dt.datetime.fromisoformat(start)
    return [
        {"time": (first + dt.timedelta(hours=i)).strftime("%Y-%m-%dT%H:%M"), "cloud_cover_pct": c, **fields}
        for i, c in enumerate(covers_pct)
    ]


def request(forecast_block: dict | None = None, runs: int = 400, **top) -> MissionRequest:
    clouds_block = {} if forecast_block is None else {"forecast": forecast_block}
    return MissionRequest.model_validate({"clouds": clouds_block, "monte_carlo": {"runs": runs}, **top})


def test_durations_keep_the_cover_and_the_episode_length() -> None:
    # E = 2.5 h, d = t_min + Δt = 20 min: t₀ = cE, t₁ = (1 − c)E where both are above d.
    t0, t1 = forecast.episode_durations_h([0.4, 0.5], 2.5, 1 / 3)
    assert_allclose(t0, [1.0, 1.25])
    assert_allclose(t1, [1.5, 1.25])


def test_durations_below_the_floor_stretch_the_cycle() -> None:
    # c = 0.05: cE = 0.125 h < d = 1/3 h, so t₀ = d and t₁ = d (1 − c)/c = 19 d; c = 0.95 mirrors it.
    t0, t1 = forecast.episode_durations_h([0.05, 0.95, 0.0, 1.0], 2.5, 1 / 3)
    assert_allclose(t0[:2], [1 / 3, 19 / 3])
    assert_allclose(t1[:2], [19 / 3, 1 / 3])
    assert_allclose(t0[:2] / (t0[:2] + t1[:2]), [0.05, 0.95])
    assert (t0[2], t1[2]) == (1 / 3, math.inf) and (t0[3], t1[3]) == (math.inf, 1 / 3)
    # Infinite durations never end: P(leave) = 0, so c = 0 never turns cloudy and c = 1 never clears.
    assert_array_equal(forecast.leave_probabilities([math.inf, 1 / 3], 10.0, 10.0), [0.0, 1.0])


def test_constant_forecast_gives_the_stationary_probabilities() -> None:
    fc = forecast.CloudForecast(np.arange(-1.0, 30.0), np.full(31, 0.4), None, None, 2.5)
    schedule = forecast.cloud_schedule(fc, DEFAULT, 50)
    assert_allclose(schedule.p_from_cloudy, DEFAULT.transition_probabilities[0])  # 10/(60 − 10)
    assert_allclose(schedule.p_from_clear, DEFAULT.transition_probabilities[1])  # 10/(90 − 10)
    assert schedule.clear_probability_initial == pytest.approx(DEFAULT.clear_probability)


def test_time_varying_cover_sets_the_cloudy_fraction() -> None:
    # Long hours (30 h each) of cover 0.2 then 0.7, E = 2.5 h: past the first few episodes of each
    # block the cloudy fraction is the block's cover. 4,000 runs × 60 samples per block: the
    # fraction's standard error is below 0.01 even allowing for the correlation within an episode.
    hours = np.arange(60.0)
    fc = forecast.CloudForecast(hours, np.where(hours < 30, 0.2, 0.7), None, None, 2.5)
    n = 6 * 60 + 1
    schedule = forecast.cloud_schedule(fc, DEFAULT, n)
    rng = np.random.default_rng(7)
    states = clouds.cloud_states(rng.random(4000), rng.random((4000, n)), DEFAULT, schedule)
    cloudy = states == clouds.CLOUDY
    assert cloudy[:, 0].mean() == pytest.approx(0.2, abs=0.02)  # the initial state from the take-off cover
    assert cloudy[:, 60:180].mean() == pytest.approx(0.2, abs=0.02)
    assert cloudy[:, 240:360].mean() == pytest.approx(0.7, abs=0.02)


def test_layers_make_low_cloud_more_opaque_than_high_cloud() -> None:
    layers = np.array([[0.8, 0.0, 0.0], [0.0, 0.0, 0.8], [0.4, 0.0, 0.4], [np.nan, np.nan, np.nan]])
    p_op, lo, span = forecast.layer_opacity(layers, 0.5)
    low, high = forecast.LAYER_OPACITY["low"], forecast.LAYER_OPACITY["high"]
    assert_allclose(p_op, [low[0], high[0], 0.5 * (low[0] + high[0]), 0.5])
    # Mean opacity of an episode: p_op + (1 − p_op)(min + range/2).
    mean = p_op + (1 - p_op) * (lo + span / 2)
    assert mean[0] > mean[2] > mean[1]
    # Partial range of the mix, weighted by the layers' shares of partial episodes: 0.3 and 1.0.
    assert_allclose(lo[2], (0.3 * low[1] + 1.0 * high[1]) / 1.3)
    assert (lo[3], span[3]) == (clouds.PARTIAL_OPACITY_MIN, clouds.PARTIAL_OPACITY_RANGE)


def test_constant_forecast_is_the_stationary_process_within_sampling_error() -> None:
    # c = 0.3, E = 3 h ⇔ t₀ = 0.9 h, t₁ = 2.1 h. Same seed, 4,000 runs: the two P(success) must agree
    # within 3 standard errors of a difference of independent estimates, 3 √(2 p (1 − p)/n).
    runs = 4000
    stationary = simulate(
        MissionRequest.model_validate(
            {"clouds": {"mean_cloudy_h": 0.9, "mean_clear_h": 2.1}, "monte_carlo": {"runs": runs}}
        )
    )
    driven = simulate(request({"hourly": hourly([30] * 30), "episode_h": 3.0}, runs=runs))
    p = stationary.success.probability
    assert 0.05 < p < 0.95
    assert abs(driven.success.probability - p) <= 3.0 * math.sqrt(2 * p * (1 - p) / runs)
    assert driven.flight_time_min.median == pytest.approx(stationary.flight_time_min.median, rel=0.02)


def test_success_falls_as_the_cover_rises() -> None:
    probabilities = [
        simulate(request({"hourly": hourly([c] * 30)}, runs=600)).success.probability for c in (0, 25, 50, 75, 100)
    ]
    assert all(a > b for a, b in itertools.pairwise(probabilities)), probabilities


def test_zero_cover_is_the_clear_sky() -> None:
    clear = simulate_runs(request(None, clouds={"enabled": False}), 0, 50)
    cover0 = simulate_runs(request({"hourly": hourly([0] * 30)}), 0, 50)
    assert_array_equal(cover0.flight_time_min, clear.flight_time_min)


def test_full_cover_is_one_overcast_episode() -> None:
    draws = draw_runs(setup_for(request({"hourly": hourly([100] * 30)})), 0, 40)
    assert np.all(draws.k_dni < 1.0)
    # One episode, one opacity per run: the modifier is constant along the grid.
    assert_allclose(draws.k_dni, draws.k_dni[:, :1] * np.ones_like(draws.k_dni))


def test_request_without_a_forecast_is_unchanged() -> None:
    r = MissionRequest()
    assert r.clouds.forecast is None
    assert r.request_hash() == MissionRequest.model_validate(json.loads(r.canonical_json())).request_hash()
    assert setup_for(r).forecast is None


def test_forecast_enters_the_request_hash() -> None:
    a = request({"hourly": hourly([30] * 30)})
    b = request({"hourly": hourly([30] * 29 + [40])})
    assert a.request_hash() != b.request_hash() != MissionRequest().request_hash()


def test_clock_times_become_hours_after_takeoff_in_lst() -> None:
    # Warsaw, standard meridian 15°E (LST = UTC + 1 h); a forecast in CEST (UTC + 2 h): 13:00 CEST
    # is 12:00 LST, which is take-off at the default 12:00 LST.
    fc = cloud_forecast(request({"hourly": hourly([50] * 3, start="2026-07-15T13:00"), "utc_offset_seconds": 7200}))
    assert_allclose(fc.hour_start_h, [0.0, 1.0, 2.0])
    # No offset: the times are LST already.
    fc = cloud_forecast(request({"hourly": hourly([50] * 3, start="2026-07-15T11:00")}))
    assert_allclose(fc.hour_start_h, [-1.0, 0.0, 1.0])


def test_forecast_must_cover_takeoff_to_the_required_duration() -> None:
    # Take-off 12:00 LST, 40 min required: an hour from 12:00 suffices, one from 12:30 or ending at 12:00 does not.
    check_request(request({"hourly": hourly([50], start="2026-07-15T12:00")}))
    for start in ("2026-07-15T12:30", "2026-07-15T11:00"):
        with pytest.raises(RequestError) as err:
            check_request(request({"hourly": hourly([50], start=start)}))
        assert err.value.loc == ("clouds", "forecast", "hourly")
    with pytest.raises(RequestError) as err:
        check_request(request({"hourly": hourly([50] * 2, start="2026-07-15T12:00")}, required_duration_min=180))
    assert err.value.loc == ("clouds", "forecast", "hourly")


def test_last_hour_persists_after_the_forecast() -> None:
    fc = forecast.CloudForecast(np.array([0.0, 1.0]), np.array([0.1, 0.9]), None, None, 2.5)
    schedule = forecast.cloud_schedule(fc, DEFAULT, 30)
    assert_array_equal(schedule.p_from_cloudy[6:], schedule.p_from_cloudy[-1])
    assert schedule.p_from_cloudy[0] != schedule.p_from_cloudy[-1]


def test_forecast_temperatures_replace_parton_logan() -> None:
    hours = hourly([50] * 4, start="2026-07-15T11:00")
    for hour, t in zip(hours, (20.0, 22.0, 26.0, 30.0), strict=True):
        hour["temperature_c"] = t
    setup = setup_for(request({"hourly": hours}))
    # At take-off (12:00 LST = the second hour) and 30 min later: linear between hours, at the ground.
    day, lst = setup.day_and_lst(np.array([0.0, 1800.0]))
    assert_allclose(setup.flight_air_temperature_c(day, lst, np.full(2, setup.elevation_m)), [22.0, 24.0])
    # Without temperatures the Parton–Logan curve stays.
    plain = setup_for(request({"hourly": hourly([50] * 4)}))
    default = setup_for(MissionRequest())
    assert_allclose(
        plain.flight_air_temperature_c(day, lst, np.full(2, plain.elevation_m)),
        default.flight_air_temperature_c(day, lst, np.full(2, default.elevation_m)),
    )


@pytest.mark.parametrize(
    ("block", "message"),
    [
        ({"hourly": hourly([50, 50]), "open_meteo": OPEN_METEO}, "exactly one"),
        ({}, "exactly one"),
        ({"hourly": hourly([50]) + hourly([50], start="2026-07-15T13:00")}, "exactly one hour"),
        ({"hourly": hourly([120])}, "less than or equal to 100"),
        ({"hourly": [{"time": "15 July", "cloud_cover_pct": 5}]}, "ISO 8601"),
    ],
)
def test_bad_forecasts_name_the_field(block: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message) as err:
        request(block)
    assert "clouds.forecast" in str(err.value).replace("\n", ".").replace(" ", "") or "forecast" in str(err.value)
