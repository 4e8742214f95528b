"""The sun anywhere, read on the operator's clock: cross-checks against pvlib's SPA (docs/model.md §4.1, §4.5).

Tolerance. The model's sun (Cooper's declination, Spencer's equation of time, a 365-day year, no
refraction) differs from NREL's SPA (Reda & Andreas 2004, ±0.0003°) by up to 1.17° in the
direction of the sun over hourly samples of a year at 11 sites from 78° N to 78° S (measured with
``sun.solar_position`` against ``spa_python``'s true, unrefracted position). Almost all of it is
the declination: Cooper's sinusoid ignores the orbit's eccentricity and is off by up to ~1.1° in
spring and autumn; the equation of time is within 1 min (0.25°). The direction test therefore
allows 1.25° of great-circle separation; the azimuth alone is not compared, since near the zenith
a small error in direction is a large one in azimuth.
"""

from __future__ import annotations

import datetime as dt

import numpy as np
import pandas as pd
import pvlib
import pytest

from simcore import clock, sun
from simcore.studies.start_times import day_of_year

#: Great-circle separation allowed between the model's sun and SPA's [deg] (module docstring).
DIRECTION_TOLERANCE_DEG = 1.25

SITES = {
    # name: (latitude, longitude, IANA zone)
    "warsaw": (52.2297, 21.0122, "Europe/Warsaw"),
    "sydney": (-33.8688, 151.2093, "Australia/Sydney"),  # southern hemisphere, DST in January
    "lima": (-12.0464, -77.0428, "America/Lima"),  # tropics: the sun north at noon in June
    "singapore": (1.3521, 103.8198, "Asia/Singapore"),  # UTC+8 at 104° E: noon near 13:00
    "longyearbyen": (78.2232, 15.6267, "Arctic/Longyearbyen"),  # polar day and night
    "mcmurdo": (-77.8419, 166.6863, "Antarctica/McMurdo"),  # southern polar day in December
    "fiji": (-17.7134, 178.0650, "Pacific/Fiji"),  # next to the date line, east side
    "apia": (-13.8507, -171.7514, "Pacific/Apia"),  # west of 180° on a UTC+13 clock
    "kiritimati": (1.8721, -157.4278, "Pacific/Kiritimati"),  # UTC+14
}
DATES = [dt.date(2026, m, d) for m, d in ((1, 15), (3, 20), (5, 5), (6, 21), (9, 23), (11, 10), (12, 21))]


def _unit_vector(altitude_rad: np.ndarray, azimuth_rad: np.ndarray) -> np.ndarray:
    cos_alt = np.cos(altitude_rad)
    return np.stack([cos_alt * np.cos(azimuth_rad), cos_alt * np.sin(azimuth_rad), np.sin(altitude_rad)])


def _model_sun_on_clock(name: str, date: dt.date, local_h: float) -> tuple[float, float, pd.Timestamp]:
    """The model's sun at a clock time of a site, and the UTC instant of that clock time."""
    lat, lon, zone = SITES[name]
    start = clock.start_from_local(date, local_h, zone, None, lon)
    alt, az = sun.solar_position(day_of_year(start.lst_date), start.lst_h, lat, lon, start.standard_meridian_deg)
    utc = pd.Timestamp(clock.local_to_utc(date, local_h, zone))
    return float(alt), float(az), utc


@pytest.mark.parametrize("name", sorted(SITES))
def test_sun_on_the_operators_clock_matches_spa(name: str) -> None:
    lat, lon, _ = SITES[name]
    model, instants = [], []
    for date in DATES:
        for local_h in np.arange(0.0, 24.0, 1.0):
            try:
                alt, az, utc = _model_sun_on_clock(name, date, float(local_h))
            except clock.ClockError:  # an hour skipped by daylight saving
                continue
            model.append((alt, az))
            instants.append(utc)
    spa = pvlib.solarposition.spa_python(pd.DatetimeIndex(instants), lat, lon)
    alt, az = np.array(model).T
    reference = _unit_vector(np.deg2rad(spa["elevation"].to_numpy()), np.deg2rad(spa["azimuth"].to_numpy()))
    separation_deg = np.rad2deg(np.arccos(np.clip((_unit_vector(alt, az) * reference).sum(axis=0), -1.0, 1.0)))
    assert separation_deg.max() < DIRECTION_TOLERANCE_DEG


@pytest.mark.parametrize(
    ("name", "date", "azimuth_deg"),
    [
        ("warsaw", dt.date(2026, 7, 15), 180.0),  # north of the tropics: the sun due south
        ("sydney", dt.date(2026, 1, 15), 0.0),  # southern hemisphere: due north
        ("lima", dt.date(2026, 6, 21), 0.0),  # tropics, winter side: north of the aircraft
        ("singapore", dt.date(2026, 6, 21), 0.0),  # 1.35° N under a 23.4° N sun: north
        ("singapore", dt.date(2026, 12, 21), 180.0),
    ],
)
def test_sun_at_solar_noon_is_on_the_meridian(name: str, date: dt.date, azimuth_deg: float) -> None:
    lat, lon, zone = SITES[name]
    meridian = clock.zone_meridian_deg(zone, date)
    n = day_of_year(date)
    rise, sets = sun.sunrise_sunset_lst_h(n, lat, lon, meridian)
    noon_lst = 0.5 * (rise + sets)
    alt, az = sun.solar_position(n, noon_lst, lat, lon, meridian)
    assert np.rad2deg(alt) > 0.0
    assert abs((np.rad2deg(az) - azimuth_deg + 180.0) % 360.0 - 180.0) < 0.5


def test_solar_noon_near_the_date_line_is_on_the_day() -> None:
    # Kiritimati's clock (UTC+14, meridian 210°) runs 24.5 h ahead of its longitude: solar noon
    # is 12:29 LST of the same day (22:29 UTC the day before), not 36:29.
    lat, lon, zone = SITES["kiritimati"]
    date = dt.date(2026, 7, 15)
    rise, sets = sun.sunrise_sunset_lst_h(day_of_year(date), lat, lon, clock.zone_meridian_deg(zone, date))
    assert 0.0 < rise < 12.5 < sets < 24.0
    spa = pvlib.solarposition.sun_rise_set_transit_spa(pd.DatetimeIndex([pd.Timestamp(date, tz=zone)]), lat, lon)
    transit = spa["transit"].iloc[0].tz_convert(zone)
    assert abs((transit.hour + transit.minute / 60.0) - 0.5 * (rise + sets)) < 2.0 / 60.0


@pytest.mark.parametrize(
    ("name", "date", "up"),
    [
        ("longyearbyen", dt.date(2026, 12, 21), False),  # polar night
        ("longyearbyen", dt.date(2026, 6, 21), True),  # midnight sun
        ("mcmurdo", dt.date(2026, 6, 21), False),
        ("mcmurdo", dt.date(2026, 12, 21), True),
    ],
)
def test_polar_day_and_night_all_day_long(name: str, date: dt.date, up: bool) -> None:
    altitudes = [np.rad2deg(_model_sun_on_clock(name, date, float(h))[0]) for h in np.arange(0.0, 24.0, 0.25)]
    assert (min(altitudes) > 0.0) if up else (max(altitudes) < 0.0)
