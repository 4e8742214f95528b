"""Mission-start optimisation (docs/model.md §8, §9) and its common random numbers."""

import numpy as np
import pytest

from simcore.calibration import BEST_CLEAR_SKY_MIN
from simcore.montecarlo import simulate_runs
from simcore.schemas.mission_request import MissionRequest, hhmm_to_hours
from simcore.studies.best_start import best_start, is_deterministic, scan_plan
from simcore.studies.start_times import daylight_starts_min, sunrise_sunset_min

JUNE_15 = MissionRequest().with_overrides(date="2026-06-15")
CLEAR_MEDIAN = JUNE_15.with_overrides(clouds={"enabled": False}, irradiance={"sigma_shift": 0.0})


@pytest.mark.slow
def test_best_start_of_15_june_is_11_15_with_the_anchor_flight():
    # docs/model.md §9: default design, clear sky, median irradiance: the best start of 15 June comes out
    # within ±15 min of 11:15 LST, and its flight is the calibrated 45 min 11 s (± 30 s).
    answer = best_start(CLEAR_MEDIAN)
    assert abs(hhmm_to_hours(answer["best_start_lst"]) - hhmm_to_hours("11:15")) <= 0.25
    assert answer["flight_time_min"] == pytest.approx(BEST_CLEAR_SKY_MIN, abs=0.5)
    assert answer["criterion"] == "flight_time" and answer["runs_per_start"] == 1
    flights = [s["flight_time_min"] for s in answer["scan"]]
    assert answer["flight_time_min"] == max(flights)
    # the scan covers sunrise to sunset on the 15-min clock grid
    rise, sets = sunrise_sunset_min(CLEAR_MEDIAN.date, CLEAR_MEDIAN.location)
    minutes = [hhmm_to_hours(s["start_lst"]) * 60.0 for s in answer["scan"]]
    assert rise <= minutes[0] < rise + 15.0 and sets - 15.0 < minutes[-1] <= sets
    assert set(np.diff(minutes)) == {15.0}


def test_start_grid_lies_on_the_clock_between_sunrise_and_sunset():
    for date in ("2026-01-10", "2026-06-21", "2026-10-03"):
        request = MissionRequest().with_overrides(date=date)
        rise, sets = sunrise_sunset_min(request.date, request.location)
        for step in (7, 15, 60):
            starts = daylight_starts_min(request.date, request.location, step)
            assert np.all(starts % step == 0)
            assert starts[0] >= rise and starts[0] - step < rise
            assert starts[-1] <= sets and starts[-1] + step > sets


def test_runs_per_start_follow_the_randomness_of_the_request():
    assert is_deterministic(CLEAR_MEDIAN)
    assert scan_plan(CLEAR_MEDIAN)[1] == 1
    no_sigma = JUNE_15.with_overrides(
        clouds={"enabled": False}, irradiance={"sigma_dni_wm2": 0.0, "sigma_dhi_wm2": 0.0}
    )
    assert is_deterministic(no_sigma)
    drawn = JUNE_15.with_overrides(clouds={"enabled": False}, monte_carlo={"runs": 77})
    assert not is_deterministic(drawn) and scan_plan(drawn)[1] == 77
    uncertain = CLEAR_MEDIAN.with_overrides(uncertainty={"battery_rel": 0.1}, monte_carlo={"runs": 50})
    assert scan_plan(uncertain)[1] == 50
    assert scan_plan(JUNE_15.with_overrides(monte_carlo={"runs": 30}))[1] == 30


def test_clear_sky_with_draws_takes_the_median_of_the_runs():
    request = CLEAR_MEDIAN.with_overrides(irradiance={"sigma_shift": None}, monte_carlo={"runs": 40})
    answer = best_start(request, step_min=240)
    for entry in answer["scan"]:
        runs = simulate_runs(request.with_overrides(start_time_lst=entry["start_lst"]), 0, 40).flight_time_min
        assert entry["flight_time_min"] == pytest.approx(float(np.median(runs)), abs=1e-12)
        assert entry["success_probability"] == pytest.approx(np.mean(runs >= request.required_duration_min))


CLOUDY = JUNE_15.with_overrides(required_duration_min=40.0, monte_carlo={"runs": 200, "seed": 7})


@pytest.mark.slow
def test_with_clouds_the_success_probability_rises_then_falls_monotonically():
    # Starts whose whole flight ends before solar noon (11:36 LST on 15 June) see more sun at every
    # mission time when started later; starts after noon see less. With common random numbers each
    # run meets the same clouds relative to take-off at every start, so each run's flight time, and
    # hence the success probability, must be monotone on both segments — no sampling noise.
    answer = best_start(CLOUDY, step_min=30)
    assert answer["criterion"] == "success_probability" and answer["runs_per_start"] == 200
    scan = {s["start_lst"]: s["success_probability"] for s in answer["scan"]}
    morning = [p for start, p in scan.items() if "07:00" <= start <= "10:30"]
    afternoon = [p for start, p in scan.items() if start >= "11:45"]
    assert np.all(np.diff(morning) >= 0.0) and morning[-1] > morning[0]
    assert np.all(np.diff(afternoon) <= 0.0) and afternoon[0] > afternoon[-1]
    best = answer["success_probability"]
    assert best == max(scan.values()) and best > max(morning[0], afternoon[-1])
    assert "10:30" <= answer["best_start_lst"] <= "12:30"


def test_common_random_numbers_make_start_differences_far_less_noisy():
    # ΔP between two neighbouring starts, replicated over seeds: with the same seed at both starts
    # (the scan's choice) its variance is far below that of independent seeds per start.
    starts = ("09:30", "10:00")
    crn, independent = [], []
    for seed in range(12):

        def p(start, s):
            req = CLOUDY.with_overrides(start_time_lst=start, monte_carlo={"runs": 100, "seed": s})
            return np.mean(simulate_runs(req, 0, 100).flight_time_min >= CLOUDY.required_duration_min)

        crn.append(p(starts[1], seed) - p(starts[0], seed))
        independent.append(p(starts[1], 1000 + seed) - p(starts[0], seed))
    assert np.var(crn, ddof=1) < 0.25 * np.var(independent, ddof=1)
    assert np.all(np.array(crn) >= 0.0)  # later morning start: never a run lost


def test_starts_that_all_succeed_tie_and_the_answer_says_how_the_best_was_chosen():
    # Clouds, 10 min required: every start of the day flies it, all at 100 %.
    easy = MissionRequest().with_overrides(required_duration_min=10.0, monte_carlo={"runs": 4})
    out = best_start(easy, step_min=120)
    tie = out["tie"]
    assert out["criterion"] == "success_probability"
    assert tie["count"] == tie["of"] == len(out["scan"]) > 1 and tie["probability"] == 1.0
    longest = max(s["flight_time_min"] for s in out["scan"])
    assert out["flight_time_min"] == longest and tie["chosen_by"] == "median_flight_time"
    assert out["answer"].endswith(
        f"(all {tie['count']} starts tie at 100.0 %; {out['best_start_lst']} has the longest median flight "
        f"({longest:.1f} min))"
    )
