"""Climate records: a site's clear-sky turbidity, albedo, temperature normals and local bias.

docs/model.md §4.1 (τ tables on the 21st of each month, interpolated linearly in day of year, wrapping
December → January; or monthly Linke turbidity at mid-month for Ineichen–Perez) and §4.3 (daily
temperature extremes, interpolated between mid-month values). Built-in records are the commented
TOML files of ``simcore/data/climates``; stored records have the same shape
(:func:`climate_from_mapping`).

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
    edition : str or None
        ASHRAE Handbook edition of the τ table; selects the exponent set of §4.1 (None without a τ table).
    tau_station : str
        Station of the τ table.
    latitude_deg, longitude_deg, standard_meridian_deg : float or None
        Site latitude (north positive), longitude and standard-time meridian (east positive) [deg];
        None for a record that is not tied to one site.
    elevation_m : float or None
        Ground elevation above sea level [m].
    albedo0, albedo_roughness : float
        Briegleb α₀ and d_r of the ground [-].
    tau_b, tau_d : numpy.ndarray or None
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
    linke_turbidity : numpy.ndarray or None
        Linke turbidity factor T_L (air mass 2) at mid-month, shape (12,) [-], for Ineichen–Perez.
    bias_dni_wm2, bias_dhi_wm2, sigma_dni_wm2, sigma_dhi_wm2 : float or None
        The local bias ν₀ and variability σ of the clear-sky model at the site [W m-2]; None = 0.
    """

    name: str
    description: str
    source: str
    edition: str | None
    tau_station: str
    latitude_deg: float | None
    longitude_deg: float | None
    standard_meridian_deg: float | None
    elevation_m: float | None
    albedo0: float
    albedo_roughness: float
    tau_b: np.ndarray | None
    tau_d: np.ndarray | None
    t_min_c: np.ndarray
    t_max_c: np.ndarray
    t_min_time_h: float | None
    t_max_time_h: float
    night_decay: float
    lapse_rate_k_per_m: float
    linke_turbidity: np.ndarray | None = None
    bias_dni_wm2: float | None = None
    bias_dhi_wm2: float | None = None
    sigma_dni_wm2: float | None = None
    sigma_dhi_wm2: float | None = None

    def optical_depths(self, day_of_year: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """τ_b and τ_d on ``day_of_year``, linear between the 21sts, wrapping December → January."""
        if self.tau_b is None or self.tau_d is None:
            raise ValueError(f"climate {self.name!r} has no ASHRAE τ table")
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


def mid_month_interp(day_of_year: ArrayLike, monthly: ArrayLike) -> np.ndarray:
    """Monthly values placed at mid-month, linear in day of year between them, wrapping December → January.

    The interpolation pvlib applies to its Linke turbidity climatology (docs/model.md §4.1).
    """
    return _periodic_interp(day_of_year, MID_MONTH_DAYS, _monthly(monthly, "monthly values"))


def load_climate(name: str) -> Climate:
    """The built-in climate record ``name`` (``simcore/data/climates/<name>.toml``).

    Raises
    ------
    KeyError
        For an unknown record (the message names the known ones).
    ValueError
        For a record whose monthly tables do not have 12 values.
    """
    return climate_from_mapping(load_record("climates", name))


def _optional_float(table: dict, key: str) -> float | None:
    value = table.get(key)
    return None if value is None else float(value)


def climate_from_mapping(record: dict) -> Climate:
    """A :class:`Climate` from a record's mapping (the TOML layout of ``simcore/data/climates``).

    ``optical_depth`` (an ASHRAE τ table) or ``linke_turbidity`` (12 values) or both; ``site`` and
    ``irradiance`` (ν₀, σ) optional.
    """
    site = record.get("site") or {}
    tau = record.get("optical_depth")
    temperature = record["temperature"]
    t_min_time = temperature.get("t_min_time", "sunrise")
    bias = record.get("irradiance") or {}
    linke = record.get("linke_turbidity")
    return Climate(
        name=record["name"],
        description=record.get("description", ""),
        source=record.get("source", ""),
        edition=None if tau is None else str(tau["edition"]),
        tau_station="" if tau is None else tau.get("station", ""),
        latitude_deg=_optional_float(site, "latitude_deg"),
        longitude_deg=_optional_float(site, "longitude_deg"),
        standard_meridian_deg=_optional_float(site, "standard_meridian_deg"),
        elevation_m=_optional_float(site, "elevation_m"),
        albedo0=float(record["albedo"]["albedo0"]),
        albedo_roughness=float(record["albedo"].get("roughness", 0.4)),
        tau_b=None if tau is None else _monthly(tau["tau_b"], "tau_b"),
        tau_d=None if tau is None else _monthly(tau["tau_d"], "tau_d"),
        t_min_c=_monthly(temperature["t_min_c"], "t_min_c"),
        t_max_c=_monthly(temperature["t_max_c"], "t_max_c"),
        t_min_time_h=None if t_min_time == "sunrise" else float(t_min_time),
        t_max_time_h=float(temperature.get("t_max_time_h", 14.0)),
        night_decay=float(temperature.get("night_decay", 2.2)),
        lapse_rate_k_per_m=float(temperature.get("lapse_rate_k_per_m", 0.0065)),
        linke_turbidity=None if linke is None else _monthly(linke, "linke_turbidity"),
        bias_dni_wm2=_optional_float(bias, "bias_dni_wm2"),
        bias_dhi_wm2=_optional_float(bias, "bias_dhi_wm2"),
        sigma_dni_wm2=_optional_float(bias, "sigma_dni_wm2"),
        sigma_dhi_wm2=_optional_float(bias, "sigma_dhi_wm2"),
    )
