"""Climate records: a site with its ASHRAE optical depths, albedo and temperature normals.

docs/model.md §4.1 (τ tables on the 21st of each month, interpolated linearly in day of year, wrapping
December → January) and §4.3 (daily temperature extremes, interpolated between mid-month values).
Records are the commented TOML files of ``simcore/data/climates``.

Days of year refer to a 365-day year, as everywhere in the solar geometry of §4.1; day 366 of a
leap year wraps onto 1 January.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from simcore.data import load_record

DAYS_PER_YEAR = 365
_MONTH_LENGTHS = np.array([31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31])
_FIRST_DAY = 1 + np.concatenate([[0], np.cumsum(_MONTH_LENGTHS)[:-1]])
#: Day of year of the 21st of each month, the reference days of the ASHRAE τ tables.
TAU_REFERENCE_DAYS = (_FIRST_DAY + 20).astype(float)
#: Day of year of the middle of each month, where the monthly temperature normals are placed.
MID_MONTH_DAYS = _FIRST_DAY + 0.5 * (_MONTH_LENGTHS - 1)


def _monthly(values: ArrayLike, what: str) -> np.ndarray:
    array = np.array(values, dtype=float)
    if array.shape != (12,):
        raise ValueError(f"{what} must have 12 monthly values, got shape {array.shape}")
    array.flags.writeable = False
    return array


def _periodic_interp(day_of_year: ArrayLike, days: np.ndarray, values: np.ndarray) -> np.ndarray:
    return np.interp(np.asarray(day_of_year, dtype=float), days, values, period=DAYS_PER_YEAR)


@dataclass(frozen=True, eq=False)
class Climate:
    """A site and its climate (docs/model.md §4.1, §4.3).

    Monthly arrays are read-only, January first. Equality is identity (the record holds arrays).

    Attributes
    ----------
    name, description, source : str
        Record name, a one-line description and the sources of its values.
    edition : str
        ASHRAE Handbook edition of the τ table; selects the exponent set of §4.1.
    tau_station : str
        Station of the τ table.
    latitude_deg, longitude_deg, standard_meridian_deg : float
        Site latitude (north positive), longitude and standard-time meridian (east positive) [deg].
    elevation_m : float
        Ground elevation above sea level [m].
    albedo0, albedo_roughness : float
        Briegleb α₀ and d_r of the ground [-].
    tau_b, tau_d : numpy.ndarray
        ASHRAE pseudo-optical depths on the 21st of each month, shape (12,) [-].
    t_min_c, t_max_c : numpy.ndarray
        Normals of the daily minimum and maximum air temperature, shape (12,) [°C].
    t_min_time_h : float or None
        Time of the daily minimum [h LST]; None means sunrise.
    t_max_time_h : float
        Time of the daily maximum [h LST].
    night_decay : float
        Parton–Logan night-branch coefficient b [-].
    lapse_rate_k_per_m : float
        γ of the air temperature at flight height T_air = T_a − γ h_agl [K m-1].
    """

    name: str
    description: str
    source: str
    edition: str
    tau_station: str
    latitude_deg: float
    longitude_deg: float
    standard_meridian_deg: float
    elevation_m: float
    albedo0: float
    albedo_roughness: float
    tau_b: np.ndarray
    tau_d: np.ndarray
    t_min_c: np.ndarray
    t_max_c: np.ndarray
    t_min_time_h: float | None
    t_max_time_h: float
    night_decay: float
    lapse_rate_k_per_m: float

    def optical_depths(self, day_of_year: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """τ_b and τ_d on ``day_of_year``, linear between the 21sts, wrapping December → January."""
        return (
            _periodic_interp(day_of_year, TAU_REFERENCE_DAYS, self.tau_b),
            _periodic_interp(day_of_year, TAU_REFERENCE_DAYS, self.tau_d),
        )

    def daily_extremes_c(self, day_of_year: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Daily minimum and maximum air temperature [°C], linear between mid-month normals, wrapping."""
        return (
            _periodic_interp(day_of_year, MID_MONTH_DAYS, self.t_min_c),
            _periodic_interp(day_of_year, MID_MONTH_DAYS, self.t_max_c),
        )


def load_climate(name: str) -> Climate:
    """The built-in climate record ``name`` (``simcore/data/climates/<name>.toml``).

    Raises
    ------
    KeyError
        For an unknown record (the message names the known ones).
    ValueError
        For a record whose monthly tables do not have 12 values.
    """
    record = load_record("climates", name)
    site = record["site"]
    tau = record["optical_depth"]
    temperature = record["temperature"]
    t_min_time = temperature["t_min_time"]
    return Climate(
        name=record["name"],
        description=record["description"],
        source=record["source"],
        edition=str(tau["edition"]),
        tau_station=tau["station"],
        latitude_deg=float(site["latitude_deg"]),
        longitude_deg=float(site["longitude_deg"]),
        standard_meridian_deg=float(site["standard_meridian_deg"]),
        elevation_m=float(site["elevation_m"]),
        albedo0=float(record["albedo"]["albedo0"]),
        albedo_roughness=float(record["albedo"]["roughness"]),
        tau_b=_monthly(tau["tau_b"], "tau_b"),
        tau_d=_monthly(tau["tau_d"], "tau_d"),
        t_min_c=_monthly(temperature["t_min_c"], "t_min_c"),
        t_max_c=_monthly(temperature["t_max_c"], "t_max_c"),
        t_min_time_h=None if t_min_time == "sunrise" else float(t_min_time),
        t_max_time_h=float(temperature["t_max_time_h"]),
        night_decay=float(temperature["night_decay"]),
        lapse_rate_k_per_m=float(temperature["lapse_rate_k_per_m"]),
    )
