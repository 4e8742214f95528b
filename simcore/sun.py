"""Solar geometry: declination, equation of time, apparent solar time and the sun's position.

docs/model.md §4.1. Cooper's (1969) declination and the Spencer (1971) Fourier series for the equation
of time, as used by Duffie & Beckman, *Solar Engineering of Thermal Processes*. Both are accurate
to about 0.5–1° in declination and a fraction of a minute in time; no atmospheric refraction is
applied (the altitude is geometric). The year is taken as 365 days throughout.

All functions are vectorised (numpy broadcasting); angles are radians unless the name says ``_deg``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

#: Days per year in the periodic terms of docs/model.md §4.1.
DAYS_PER_YEAR = 365.0
#: Amplitude of Cooper's declination formula [deg].
DECLINATION_AMPLITUDE_DEG = 23.45
#: Rotation of the Earth relative to the sun [deg h-1].
DEGREES_PER_HOUR = 15.0


def declination_rad(day_of_year: ArrayLike) -> np.ndarray:
    """Solar declination δ_s = 23.45° sin(360° (284 + n)/365) [rad].

    docs/model.md §4.1 (Cooper 1969).

    Parameters
    ----------
    day_of_year : array_like
        Day of year n, 1 = 1 January (fractional values allowed).
    """
    n = np.asarray(day_of_year, dtype=float)
    return np.deg2rad(DECLINATION_AMPLITUDE_DEG) * np.sin(2.0 * np.pi * (284.0 + n) / DAYS_PER_YEAR)


def equation_of_time_min(day_of_year: ArrayLike) -> np.ndarray:
    """Equation of time ET [min], apparent minus mean solar time.

    docs/model.md §4.1 (Spencer 1971 as written by Duffie & Beckman), with B = 360° (n − 1)/365.
    """
    b = 2.0 * np.pi * (np.asarray(day_of_year, dtype=float) - 1.0) / DAYS_PER_YEAR
    return 229.2 * (
        0.000075 + 0.001868 * np.cos(b) - 0.032077 * np.sin(b) - 0.014615 * np.cos(2.0 * b) - 0.04089 * np.sin(2.0 * b)
    )


def apparent_solar_time_h(
    lst_h: ArrayLike, day_of_year: ArrayLike, longitude_deg: ArrayLike, standard_meridian_deg: ArrayLike
) -> np.ndarray:
    """Apparent solar time AST = LST + ET/60 + (l_local − l_ST)/15 [h].

    docs/model.md §4.1. Longitudes are east positive; ``lst_h`` is local standard time (no daylight saving).
    """
    lst = np.asarray(lst_h, dtype=float)
    offset_deg = np.asarray(longitude_deg, dtype=float) - np.asarray(standard_meridian_deg, dtype=float)
    return lst + equation_of_time_min(day_of_year) / 60.0 + offset_deg / DEGREES_PER_HOUR


def hour_angle_rad(ast_h: ArrayLike) -> np.ndarray:
    """Hour angle h_s = 15° (AST − 12) [rad], negative before solar noon.

    docs/model.md §4.1. The result is wrapped to [−π, π): equal for every trigonometric use, and it
    keeps the afternoon test h_s > 0 of the azimuth right for times given past midnight
    (AST ≥ 24 h) or before it (AST < 0 h).
    """
    h = np.deg2rad(DEGREES_PER_HOUR * (np.asarray(ast_h, dtype=float) - 12.0))
    return (h + np.pi) % (2.0 * np.pi) - np.pi


def solar_position(
    day_of_year: ArrayLike,
    lst_h: ArrayLike,
    latitude_deg: ArrayLike,
    longitude_deg: ArrayLike,
    standard_meridian_deg: ArrayLike,
) -> tuple[np.ndarray, np.ndarray]:
    """Solar altitude α_e and azimuth α_s (from north, clockwise) [rad].

    docs/model.md §4.1::

        α_e = asin( sin δ sin L + cos δ cos L cos h_s )
        α_s = acos( (sin δ cos L − cos δ sin L cos h_s) / cos α_e ),  α_s ← 2π − α_s if h_s > 0

    Both arguments are clipped to [−1, 1] against rounding. At the zenith (cos α_e = 0) the
    azimuth is undefined and returned as 0 (north) or π depending on rounding.

    Parameters
    ----------
    day_of_year : array_like
        Day of year n.
    lst_h : array_like
        Local standard time [h].
    latitude_deg : array_like
        Latitude L, north positive [deg]; may vary sample by sample (it follows the aircraft's
        north displacement).
    longitude_deg, standard_meridian_deg : array_like
        Site longitude and the standard-time meridian, east positive [deg].

    Returns
    -------
    altitude_rad, azimuth_rad : numpy.ndarray
        Broadcast shape of the inputs; azimuth in [0, 2π).
    """
    delta = declination_rad(day_of_year)
    h_s = hour_angle_rad(apparent_solar_time_h(lst_h, day_of_year, longitude_deg, standard_meridian_deg))
    lat = np.deg2rad(np.asarray(latitude_deg, dtype=float))
    sin_d, cos_d = np.sin(delta), np.cos(delta)
    sin_l, cos_l = np.sin(lat), np.cos(lat)
    cos_h = np.cos(h_s)
    altitude = np.arcsin(np.clip(sin_d * sin_l + cos_d * cos_l * cos_h, -1.0, 1.0))
    cos_alt = np.cos(altitude)
    numerator = sin_d * cos_l - cos_d * sin_l * cos_h
    ratio = np.divide(numerator, cos_alt, out=np.ones(np.broadcast(numerator, cos_alt).shape), where=cos_alt > 0.0)
    azimuth = np.arccos(np.clip(ratio, -1.0, 1.0))
    azimuth = np.where(h_s > 0.0, 2.0 * np.pi - azimuth, azimuth)
    return altitude, azimuth


def sunrise_sunset_lst_h(
    day_of_year: ArrayLike,
    latitude_deg: ArrayLike,
    longitude_deg: ArrayLike,
    standard_meridian_deg: ArrayLike,
) -> tuple[np.ndarray, np.ndarray]:
    """Sunrise and sunset in local standard time [h], where the altitude of §4.1 crosses 0.

    docs/model.md §4.1 solved for α_e = 0: cos h_0 = −tan δ tan L, AST = 12 ∓ h_0/15°, and
    LST = AST − ET/60 − (l_local − l_ST)/15 with the day's ET (no refraction, no solar disc, so
    consistent with :func:`solar_position`). Polar cases are handled by clipping cos h_0 to
    [−1, 1]: polar night gives sunrise = sunset = solar noon (a day of zero length), polar day
    gives sunrise = solar noon − 12 h and sunset = solar noon + 12 h.
    """
    delta = declination_rad(day_of_year)
    lat = np.deg2rad(np.asarray(latitude_deg, dtype=float))
    half_day_h = np.rad2deg(np.arccos(np.clip(-np.tan(delta) * np.tan(lat), -1.0, 1.0))) / DEGREES_PER_HOUR
    # LST of solar noon: the AST shift of apparent_solar_time_h, inverted.
    # Wrapped into the day: east of the date line a zone's meridian may lie a day away (l_ST > 180°).
    noon_lst_h = np.mod(12.0 - apparent_solar_time_h(0.0, day_of_year, longitude_deg, standard_meridian_deg), 24.0)
    return noon_lst_h - half_day_h, noon_lst_h + half_day_h
