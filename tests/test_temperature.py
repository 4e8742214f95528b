"""Parton–Logan air temperature and the climate's daily extremes (docs/model.md §4.3)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from simcore import sun, temperature
from simcore.climate import MID_MONTH_DAYS, load_climate

SITE = (52.2297, 21.0122, 15.0)
JULY_15 = 196


@pytest.fixture(scope="module")
def warsaw():
    return load_climate("warsaw")


def _ground(warsaw, day, lst, **overrides):
    return temperature.ground_air_temperature_c(day, lst, warsaw, *SITE, **overrides)


def test_day_branch_pins() -> None:
    # T_min = 10, T_max = 20, t_m = 6, t_n = 14: T(6) = 10, T(14) = 20 and
    # T(10) = 10 + 10 sin(π/4) = 17.0711; past t_n it falls again: T(18) = T(10).
    values = temperature.parton_logan_day_c([6.0, 14.0, 10.0, 18.0], 10.0, 20.0, 6.0, 14.0)
    assert_allclose(values, [10.0, 20.0, 10.0 + 10.0 * np.sqrt(0.5), 10.0 + 10.0 * np.sqrt(0.5)], atol=1e-12)


def test_night_branch_pins() -> None:
    # T_ss = 20, T_min,next = 10, b = 2.2, Z = 10 h. n = Z/2: e^−2.2 = 0.1108032, e^−1.1 = 0.3328711,
    # (10 − 20 · 0.1108032 + 10 · 0.3328711)/(1 − 0.1108032) = 11.112648/0.8891968 = 12.497399.
    values = temperature.parton_logan_night_c([0.0, 5.0, 10.0], 10.0, 20.0, 10.0, 2.2)
    assert_allclose(values, [20.0, 12.497399, 10.0], atol=1e-6)


def test_climate_extremes_mid_month_and_wrapping(warsaw) -> None:
    assert MID_MONTH_DAYS[6] == 197  # 16 July
    assert_allclose(warsaw.daily_extremes_c(197), (14.0, 25.0))
    # 1 January: 16 of the 31 days from 16 Dec (350) to 16 Jan (16 + 365).
    t_min, t_max = warsaw.daily_extremes_c(1)
    assert_allclose(t_min, -2.3 + (-3.9 + 2.3) * 16 / 31)
    assert_allclose(t_max, 2.4 + (1.1 - 2.4) * 16 / 31)


def test_ground_cycle_hits_the_extremes_at_their_times(warsaw) -> None:
    sunrise, _ = sun.sunrise_sunset_lst_h(JULY_15, *SITE)
    t_min, t_max = warsaw.daily_extremes_c(JULY_15)
    assert_allclose(_ground(warsaw, JULY_15, [float(sunrise), 14.0]), [t_min, t_max], atol=1e-9)
    day = np.linspace(0.0, 24.0, 24 * 60 + 1)
    values = _ground(warsaw, JULY_15, day)
    assert day[np.argmax(values)] == 14.0
    assert values.max() <= t_max + 1e-12


def test_ground_is_continuous_at_sunset_dawn_and_midnight(warsaw) -> None:
    sunrise, sunset = sun.sunrise_sunset_lst_h(JULY_15, *SITE)
    eps = 1e-7
    for edge in (float(sunrise), float(sunset)):
        before, after = _ground(warsaw, JULY_15, [edge - eps, edge + eps])
        assert_allclose(before, after, atol=1e-5)
    # Midnight, by crossing it with lst_h ≥ 24 and with the next day number.
    late, early = _ground(warsaw, [JULY_15, JULY_15 + 1], [24.0 - eps, 0.0])
    assert_allclose(late, early, atol=1e-5)
    assert_allclose(_ground(warsaw, JULY_15, 25.5), _ground(warsaw, JULY_15 + 1, 1.5), atol=1e-12)
    assert_allclose(_ground(warsaw, JULY_15, -1.0), _ground(warsaw, JULY_15 - 1, 23.0), atol=1e-12)


def test_night_reaches_the_next_minimum_at_dawn(warsaw) -> None:
    # Just before dawn the previous night's branch, which by construction ends at T_min of the day.
    sunrise, _ = sun.sunrise_sunset_lst_h(JULY_15 + 1, *SITE)
    t_min_next, _ = warsaw.daily_extremes_c(JULY_15 + 1)
    assert_allclose(_ground(warsaw, JULY_15 + 1, float(sunrise) - 1e-9), t_min_next, atol=1e-6)
    # Night values lie between the next minimum and the sunset temperature, decreasing.
    _, sunset = sun.sunrise_sunset_lst_h(JULY_15, *SITE)
    night = _ground(warsaw, JULY_15, np.linspace(float(sunset), 24.0 + float(sunrise) - 1e-6, 50))
    assert np.all(np.diff(night) < 0.0)


def test_overrides(warsaw) -> None:
    # One pair of extremes for every day, minimum at 05:00 and maximum at 15:00.
    overrides = {"t_min_c": 8.0, "t_max_c": 30.0, "t_min_time_h": 5.0, "t_max_time_h": 15.0}
    values = _ground(warsaw, JULY_15, [5.0, 15.0, 10.0], **overrides)
    # T(10) = 8 + 22 sin((π/2) · 5/10) = 8 + 22 sin(π/4) = 23.5563.
    assert_allclose(values, [8.0, 30.0, 8.0 + 22.0 * np.sqrt(0.5)], atol=1e-9)
    before, after = _ground(warsaw, JULY_15, [5.0 - 1e-7, 5.0 + 1e-7], **overrides)
    assert_allclose(before, after, atol=1e-5)


def test_minimum_after_maximum_is_refused(warsaw) -> None:
    with pytest.raises(ValueError, match="before the time of the maximum"):
        _ground(warsaw, JULY_15, 12.0, t_min_time_h=15.0, t_max_time_h=14.0)


def test_flight_air_temperature(warsaw) -> None:
    # 20 °C at the ground, 100 m above it at γ = 0.0065 K/m: 20 − 0.65 = 19.35 °C.
    assert_allclose(temperature.flight_air_temperature_c(20.0, 100.0, warsaw.lapse_rate_k_per_m), 19.35)
