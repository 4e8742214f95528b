"""Air temperature: the Parton–Logan diurnal cycle at the ground and the lapse to flight height.

docs/model.md §4.3 (Parton & Logan 1981, Agric. Meteorol. 23, 205–216). A sinusoid rises from the
daily minimum T_min at t_m to the maximum T_max at t_n and holds until sunset; after sunset the
temperature decays exponentially toward the next day's minimum, which it reaches at the next t_m.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from simcore.climate import Climate
from simcore.sun import sunrise_sunset_lst_h

HOURS_PER_DAY = 24.0


class _Day(NamedTuple):
    """What the Parton–Logan branches need of one day [h LST, °C]."""

    sunset_h: np.ndarray
    t_min_time_h: np.ndarray
    t_max_time_h: np.ndarray
    t_min_c: np.ndarray
    t_max_c: np.ndarray


def parton_logan_day_c(
    lst_h: ArrayLike, t_min_c: ArrayLike, t_max_c: ArrayLike, t_min_time_h: ArrayLike, t_max_time_h: ArrayLike
) -> np.ndarray:
    """Day branch T_a = T_min + (T_max − T_min) sin((π/2)(t − t_m)/(t_n − t_m)) [°C].

    docs/model.md §4.3; valid from t_m to sunset.
    """
    t = np.asarray(lst_h, dtype=float)
    t_m = np.asarray(t_min_time_h, dtype=float)
    t_n = np.asarray(t_max_time_h, dtype=float)
    t_lo = np.asarray(t_min_c, dtype=float)
    return t_lo + (np.asarray(t_max_c, dtype=float) - t_lo) * np.sin(0.5 * np.pi * (t - t_m) / (t_n - t_m))


def parton_logan_night_c(
    hours_after_sunset: ArrayLike,
    night_length_h: ArrayLike,
    t_sunset_c: ArrayLike,
    t_min_next_c: ArrayLike,
    night_decay: ArrayLike,
) -> np.ndarray:
    """Night branch T_a = (T_min,next − T_ss e^−b + (T_ss − T_min,next) e^(−b n/Z)) / (1 − e^−b) [°C].

    docs/model.md §4.3. Equal to T_ss at n = 0 and to T_min,next at n = Z.

    Parameters
    ----------
    hours_after_sunset : array_like
        n, time since sunset [h].
    night_length_h : array_like
        Z, from sunset to the next day's minimum [h].
    t_sunset_c, t_min_next_c : array_like
        Temperature at sunset and the next day's minimum [°C].
    night_decay : array_like
        b [-] (2.2 in docs/model.md §4.3; the climate record holds it).
    """
    b = np.asarray(night_decay, dtype=float)
    t_ss = np.asarray(t_sunset_c, dtype=float)
    t_next = np.asarray(t_min_next_c, dtype=float)
    decay = np.exp(-b * np.asarray(hours_after_sunset, dtype=float) / np.asarray(night_length_h, dtype=float))
    return (t_next - t_ss * np.exp(-b) + (t_ss - t_next) * decay) / (1.0 - np.exp(-b))


def ground_air_temperature_c(
    day_of_year: ArrayLike,
    lst_h: ArrayLike,
    climate: Climate,
    latitude_deg: ArrayLike,
    longitude_deg: ArrayLike,
    standard_meridian_deg: ArrayLike,
    t_min_c: float | None = None,
    t_max_c: float | None = None,
    t_min_time_h: float | None = None,
    t_max_time_h: float | None = None,
) -> np.ndarray:
    """Ground air temperature T_a at (day of year, local standard time) [°C].

    docs/model.md §4.3, for times that may cross midnight: ``lst_h`` outside [0, 24) moves to the
    neighbouring day. On day d, from t_m to sunset t_ss the day branch with day d's extremes;
    after sunset the night branch from T_ss(d) toward T_min(d + 1), with Z = t_m(d + 1) + 24 − t_ss(d)
    (the night length when t_m is sunrise), so the curve is continuous at sunset and at t_m;
    before t_m the previous night's branch.

    Parameters
    ----------
    day_of_year, lst_h : array_like
        Day of year n and local standard time [h], broadcast together.
    climate : Climate
        Daily extremes (interpolated by day), t_n, t_m and the night coefficient b.
    latitude_deg, longitude_deg, standard_meridian_deg : array_like
        Where sunrise and sunset are computed [deg].
    t_min_c, t_max_c : float, optional
        Daily extremes for every day [°C]; None = the climate's normals.
    t_min_time_h, t_max_time_h : float, optional
        Times of the minimum and maximum [h LST]; None = the climate's (a minimum at sunrise when
        the climate gives none).

    Raises
    ------
    ValueError
        If the minimum does not come before the maximum on some day.
    """
    total_h = (np.asarray(day_of_year, dtype=float) - 1.0) * HOURS_PER_DAY + np.asarray(lst_h, dtype=float)
    day = np.floor(total_h / HOURS_PER_DAY) + 1.0
    t = total_h - (day - 1.0) * HOURS_PER_DAY
    minimum_time_h = climate.t_min_time_h if t_min_time_h is None else t_min_time_h
    maximum_time_h = climate.t_max_time_h if t_max_time_h is None else t_max_time_h

    def daily(offset: float) -> _Day:
        d = day + offset
        sunrise, sunset = sunrise_sunset_lst_h(d, latitude_deg, longitude_deg, standard_meridian_deg)
        lo, hi = climate.daily_extremes_c(d)
        return _Day(
            sunset_h=sunset,
            t_min_time_h=sunrise if minimum_time_h is None else np.broadcast_to(minimum_time_h, sunrise.shape),
            t_max_time_h=np.broadcast_to(maximum_time_h, sunrise.shape),
            t_min_c=lo if t_min_c is None else np.broadcast_to(t_min_c, lo.shape),
            t_max_c=hi if t_max_c is None else np.broadcast_to(t_max_c, hi.shape),
        )

    def day_branch(d: _Day, at_h: np.ndarray) -> np.ndarray:
        return parton_logan_day_c(at_h, d.t_min_c, d.t_max_c, d.t_min_time_h, d.t_max_time_h)

    def night_branch(evening: _Day, morning: _Day, hours_after: np.ndarray) -> np.ndarray:
        length_h = morning.t_min_time_h + HOURS_PER_DAY - evening.sunset_h
        t_sunset = day_branch(evening, evening.sunset_h)
        return parton_logan_night_c(hours_after, length_h, t_sunset, morning.t_min_c, climate.night_decay)

    previous, today, following = daily(-1.0), daily(0.0), daily(1.0)
    if np.any(today.t_max_time_h <= today.t_min_time_h):
        raise ValueError("the time of the daily minimum must come before the time of the maximum")
    return np.select(
        [t < today.t_min_time_h, t <= today.sunset_h],
        [night_branch(previous, today, t + HOURS_PER_DAY - previous.sunset_h), day_branch(today, t)],
        default=night_branch(today, following, t - today.sunset_h),
    )


def flight_air_temperature_c(
    ground_c: ArrayLike, altitude_agl_m: ArrayLike, lapse_rate_k_per_m: ArrayLike
) -> np.ndarray:
    """Air temperature at flight height T_air = T_a − γ h_agl [°C]. docs/model.md §4.3."""
    return np.asarray(ground_c, dtype=float) - np.asarray(lapse_rate_k_per_m, dtype=float) * np.asarray(
        altitude_agl_m, dtype=float
    )
