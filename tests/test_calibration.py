"""The calibration anchors of docs/model.md §9, held at the default fidelity with the stored constants."""

import pytest

from simcore.calibration import (
    BATTERY_ONLY_MIN,
    BEST_CLEAR_SKY_MIN,
    anchor_day_request,
    battery_only_min,
    best_clear_sky_min,
    calibrate,
    clear_sky_request,
)
from simcore.mission_setup import read_calibration
from simcore.montecarlo import simulate
from simcore.schemas.mission_request import MissionRequest, hhmm_to_hours
from simcore.studies.best_start import best_start

BASE = MissionRequest()
STORED = read_calibration(BASE.design.aircraft)


def test_battery_only_anchor_21_min_50_s():
    # Anchor 1: solar area 0, default mission, SOC 70 % → 15 %: 21 min 50 s ± 10 s.
    assert abs(battery_only_min(BASE, STORED.subsystem_power_w) - BATTERY_ONLY_MIN) * 60.0 <= 10.0


def test_best_clear_sky_anchor_45_min_11_s():
    # Anchor 2: 15 June 11:15 LST, clear sky, median irradiance, default design: 45 min 11 s ± 30 s.
    t = best_clear_sky_min(BASE, STORED.subsystem_power_w, STORED.pv_efficiency_product)
    assert abs(t - BEST_CLEAR_SKY_MIN) * 60.0 <= 30.0
    # the stored product is physically plausible (docs/model.md §9)
    assert 0.15 <= STORED.pv_efficiency_product <= 0.25


def test_stored_constants_reproduce_the_anchors_through_the_public_path():
    # The request path (null = calibrated defaults) gives the same answer as the explicit values.
    result = simulate(anchor_day_request(BASE))
    assert abs(result.flight_time_min.median - BEST_CLEAR_SKY_MIN) * 60.0 <= 30.0
    battery_only = simulate(clear_sky_request(BASE, solar_coverage=0.0))
    assert abs(battery_only.flight_time_min.median - BATTERY_ONLY_MIN) * 60.0 <= 10.0


@pytest.mark.slow
def test_best_start_of_15_june_comes_out_near_11_15():
    # A check of the solar geometry, not a fit: the longest clear-sky flight of that day starts
    # within ±15 min of 11:15 LST.
    scan = best_start(anchor_day_request(BASE), step_min=15.0)
    best_start_lst, best_time = scan["best_start_lst"], scan["flight_time_min"]
    assert abs(hhmm_to_hours(best_start_lst) - hhmm_to_hours("11:15")) <= 0.25
    assert best_time == pytest.approx(BEST_CLEAR_SKY_MIN, abs=0.5)


def test_calibration_command_rederives_the_stored_constants():
    result = calibrate(BASE)
    assert result.subsystem_power_w == pytest.approx(STORED.subsystem_power_w, abs=0.01)
    assert result.pv_efficiency_product == pytest.approx(STORED.pv_efficiency_product, abs=1e-4)
    assert result.battery_only_min == pytest.approx(BATTERY_ONLY_MIN, abs=1e-3)
    assert result.best_clear_sky_min == pytest.approx(BEST_CLEAR_SKY_MIN, abs=1e-3)
