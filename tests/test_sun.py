"""Solar geometry (docs/model.md §4.1): hand-derived pins and cross-checks against pvlib."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pvlib
import pytest
from numpy.testing import assert_allclose

from simcore import sun

WARSAW = {"latitude_deg": 52.2297, "longitude_deg": 21.0122, "standard_meridian_deg": 15.0}
# Fixed UTC+1 (CET without daylight saving), the model's local standard time.
CET = "Etc/GMT-1"


def test_declination_pins() -> None:
    # Day 172: 23.45° sin(360° · 456/365) = 23.45° sin(449.753°) = 23.45° sin(89.753°) = 23.4498°.
    assert_allclose(np.rad2deg(sun.declination_rad(172)), 23.4498, atol=1e-4)
    # Day 81: 284 + 81 = 365, sin(360°) = 0: the model's March equinox.
    assert_allclose(sun.declination_rad(81), 0.0, atol=1e-12)
    # Day 355: 360° · 639/365 = 630.247°, sin(270.247°) = −0.99999: −23.4498°.
    assert_allclose(np.rad2deg(sun.declination_rad(355)), -23.4498, atol=1e-4)


def test_declination_is_coopers_formula() -> None:
    days = np.arange(1, 366)
    assert_allclose(sun.declination_rad(days), pvlib.solarposition.declination_cooper69(days), rtol=1e-12, atol=1e-15)


def test_equation_of_time_pins() -> None:
    # Day 1: B = 0, ET = 229.2 (0.000075 + 0.001868 − 0.014615) = 229.2 · (−0.012672) = −2.90442 min.
    assert_allclose(sun.equation_of_time_min(1), -2.90442, atol=1e-5)
    # Day 307 (3 Nov): B = 301.808°, cos B = 0.52708, sin B = −0.84982, cos 2B = −0.44438,
    # sin 2B = −0.89584: ET = 229.2 (0.000075 + 0.000985 + 0.027260 + 0.006495 + 0.036631) = 16.375 min.
    assert_allclose(sun.equation_of_time_min(307), 16.375, atol=1e-3)


def test_equation_of_time_close_to_spencer_in_pvlib() -> None:
    # pvlib prints Spencer's original 0.0000075 and 0.040849 where docs/model.md (Duffie & Beckman) has
    # 0.000075 and 0.04089: at most 229.2 · (0.0000675 + 0.000041) ≈ 0.025 min apart.
    days = np.arange(1, 366)
    assert_allclose(sun.equation_of_time_min(days), pvlib.solarposition.equation_of_time_spencer71(days), atol=0.03)


def test_apparent_solar_time_and_hour_angle() -> None:
    # Warsaw: (21.0122 − 15)/15 h = 0.400813 h; day 1: ET/60 = −0.048407 h → AST = 12.352406 h.
    ast = sun.apparent_solar_time_h(12.0, 1, 21.0122, 15.0)
    assert_allclose(ast, 12.0 + 6.0122 / 15.0 - 2.90442 / 60.0, atol=1e-6)
    assert_allclose(np.rad2deg(sun.hour_angle_rad([12.0, 13.0, 6.0])), [0.0, 15.0, -90.0], atol=1e-12)
    # Wrapped to [−180°, 180°): 25 h is 1 h past midnight, i.e. −165°.
    assert_allclose(np.rad2deg(sun.hour_angle_rad(25.0)), -165.0, atol=1e-12)


def test_hour_angle_matches_pvlib() -> None:
    times = pd.date_range("2026-03-01", periods=48, freq="37min", tz=CET)
    doy = times.day_of_year.to_numpy()
    lst = times.hour.to_numpy() + times.minute.to_numpy() / 60.0
    ast = sun.apparent_solar_time_h(lst, doy, WARSAW["longitude_deg"], WARSAW["standard_meridian_deg"])
    expected = pvlib.solarposition.hour_angle(times, WARSAW["longitude_deg"], sun.equation_of_time_min(doy))
    wrapped = (expected + 180.0) % 360.0 - 180.0
    assert_allclose(np.rad2deg(sun.hour_angle_rad(ast)), wrapped, atol=1e-9)


def test_solar_noon_position() -> None:
    # At AST = 12 the sun is due south (180°) at α_e = 90° − (L − δ); day 172: 90 − (52.2297 − 23.4498).
    lst_noon = 12.0 - sun.equation_of_time_min(172) / 60.0 - 6.0122 / 15.0
    altitude, azimuth = sun.solar_position(172, lst_noon, **WARSAW)
    assert_allclose(np.rad2deg(altitude), 90.0 - (52.2297 - 23.4498), atol=1e-4)
    assert_allclose(np.rad2deg(azimuth), 180.0, atol=1e-4)


def test_morning_east_afternoon_west() -> None:
    altitude, azimuth = sun.solar_position(172, [8.0, 16.0], **WARSAW)
    assert np.all(altitude > 0.0)
    assert 0.0 < azimuth[0] < np.pi < azimuth[1] < 2.0 * np.pi


def test_analytical_formulas_match_pvlib() -> None:
    # Same δ and h_s fed to pvlib's own analytical zenith/azimuth: the formulas agree to rounding.
    rng = np.random.default_rng(3)
    doy = rng.integers(1, 366, 500)
    lst = rng.uniform(0.0, 24.0, 500)
    lat = rng.uniform(-70.0, 70.0, 500)
    altitude, azimuth = sun.solar_position(doy, lst, lat, 21.0122, 15.0)
    delta = sun.declination_rad(doy)
    h_s = sun.hour_angle_rad(sun.apparent_solar_time_h(lst, doy, 21.0122, 15.0))
    zenith = pvlib.solarposition.solar_zenith_analytical(np.deg2rad(lat), h_s, delta)
    expected_az = pvlib.solarposition.solar_azimuth_analytical(np.deg2rad(lat), h_s, delta, zenith)
    assert_allclose(altitude, 0.5 * np.pi - zenith, atol=1e-10)
    daz = (azimuth - expected_az + np.pi) % (2.0 * np.pi) - np.pi
    assert_allclose(daz, 0.0, atol=1e-6)


def test_position_against_nrel_spa_over_a_year() -> None:
    # Every hour of 2026 in Warsaw against the NREL SPA ephemeris (geometric elevation, no
    # refraction, like the model). Cooper's declination departs from the ephemeris by up to about
    # 1.1° (largest in autumn) and the Spencer-type ET by up to about 0.9 min (0.23° of hour
    # angle); measured: altitude within 1.0° while the sun is up (1.16° over all hours),
    # azimuth within 0.71°. Tolerances 1.25° and 1.0° leave room for rounding, not for a sign or
    # convention error (which would show as tens of degrees).
    times = pd.date_range("2026-01-01", periods=8760, freq="h", tz=CET)
    reference = pvlib.solarposition.get_solarposition(
        times, WARSAW["latitude_deg"], WARSAW["longitude_deg"], method="nrel_numpy"
    )
    doy = times.day_of_year.to_numpy()
    lst = times.hour.to_numpy().astype(float)
    altitude, azimuth = sun.solar_position(doy, lst, **WARSAW)
    elevation_error = np.rad2deg(altitude) - reference["elevation"].to_numpy()
    assert np.abs(elevation_error).max() < 1.25
    up = reference["elevation"].to_numpy() > 0.0
    azimuth_error = (np.rad2deg(azimuth) - reference["azimuth"].to_numpy() + 180.0) % 360.0 - 180.0
    assert np.abs(azimuth_error[up]).max() < 1.0


def test_latitude_array_follows_each_sample() -> None:
    lat = np.array([52.0, 52.1, 52.2])
    altitude, azimuth = sun.solar_position(172, 12.0, lat, 21.0122, 15.0)
    for k, value in enumerate(lat):
        alt_k, az_k = sun.solar_position(172, 12.0, value, 21.0122, 15.0)
        assert_allclose([altitude[k], azimuth[k]], [alt_k, az_k], rtol=1e-14)
    # Further north at noon in June: lower sun, by the latitude step (α_e = 90° − (L − δ) near noon).
    assert_allclose(np.diff(np.rad2deg(altitude)), -0.1, atol=2e-3)


def test_sunrise_sunset_geometric_pvlib() -> None:
    # pvlib's geometric sunrise/sunset with our δ and ET: same equations, solved independently.
    times = pd.date_range("2026-01-01", periods=365, freq="D", tz=CET)
    doy = times.day_of_year.to_numpy()
    rise, set_, _ = pvlib.solarposition.sun_rise_set_transit_geometric(
        times, WARSAW["latitude_deg"], WARSAW["longitude_deg"], sun.declination_rad(doy), sun.equation_of_time_min(doy)
    )
    sunrise, sunset = sun.sunrise_sunset_lst_h(doy, **WARSAW)
    assert_allclose(sunrise, (rise - times).total_seconds() / 3600.0, atol=1e-6)
    assert_allclose(sunset, (set_ - times).total_seconds() / 3600.0, atol=1e-6)


def test_sunrise_sunset_are_zero_altitude() -> None:
    doy = np.array([1, 80, 172, 266, 355])
    sunrise, sunset = sun.sunrise_sunset_lst_h(doy, **WARSAW)
    for times in (sunrise, sunset):
        altitude, _ = sun.solar_position(doy, times, **WARSAW)
        assert_allclose(altitude, 0.0, atol=1e-9)
    # Day 172 in Warsaw: cos h₀ = −tan 23.4498° tan 52.2297° = −0.43377 · 1.29057 = −0.55981,
    # h₀ = 124.043° = 8.2695 h, so the day lasts 16.539 h.
    assert_allclose(sunset[2] - sunrise[2], 16.539, atol=1e-3)


@pytest.mark.parametrize(
    ("day", "length_h"),
    [(172, 24.0), (355, 0.0)],
    ids=["polar-day", "polar-night"],
)
def test_polar_day_and_night_are_clipped(day: int, length_h: float) -> None:
    sunrise, sunset = sun.sunrise_sunset_lst_h(day, 80.0, 21.0122, 15.0)
    assert_allclose(sunset - sunrise, length_h, atol=1e-12)
    # Both straddle solar noon symmetrically.
    noon = 12.0 - sun.equation_of_time_min(day) / 60.0 - 6.0122 / 15.0
    assert_allclose(0.5 * (sunrise + sunset), noon, atol=1e-12)
