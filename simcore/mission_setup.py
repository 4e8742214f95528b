"""Resolving a mission request into the parameter objects both energy engines consume.

``prepare(request)`` turns the validated :class:`~simcore.schemas.mission_request.MissionRequest` into a
:class:`MissionSetup`: the climate record, the irradiance adjustment, the cloud parameters, the
PV and battery parameters of the design (with the calibrated values of docs/model.md §9), and the
flight profile. Everything downstream (the fast engine, the reference engine, the studies) reads
the setup and never the raw request, so "null means the default" is decided here, once.

This is the one module that turns request blocks into the physics' parameter objects
(:func:`cloud_params`, :func:`trajectory_for`, :func:`profile_inputs`); the physics modules
themselves never see the request schema.
"""

from __future__ import annotations

import calendar
import dataclasses
import datetime as dt
import functools
import json
import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from simcore import clearsky, patterns, site, site_checks, sun, temperature
from simcore.aircraft.model import Aircraft
from simcore.aircraft.performance import PerformanceAircraft
from simcore.battery import BatteryParams, load_battery
from simcore.climate import Climate, load_climate, mid_month_interp
from simcore.clock import StartClock
from simcore.clouds.forecast import CloudForecast
from simcore.clouds.process import CloudParams
from simcore.data import load_record
from simcore.profile import FlightProfile, ProfileInputs, lap_limit
from simcore.profile_cache import build_profile
from simcore.pv import PVParams, load_pv
from simcore.records import aircraft as records
from simcore.records.battery_pack import (
    BEST_CELL_SPECIFIC_ENERGY_WH_PER_KG,
    CellPack,
    GenericPack,
    pack_energy_wh,
    pack_params,
    usable_energy_wh,
)
from simcore.records.climate import (
    FALLBACK_TEMPERATURE_WARNING,
    ClimateRecord,
    builtin_names,
    builtin_record,
    fallback_climate,
)
from simcore.schemas.mission_request import (
    SIX_DOF_DESIGN,
    Clouds,
    Design,
    Location,
    Mission,
    MissionRequest,
    hhmm_to_hours,
)
from simcore.trajectory import Trajectory, TrajectoryError, check_flyable, check_lap_duration
from simcore.wind import turbulence as wind_turbulence
from simcore.wind.field import WindCondition
from simcore.wind.forecast import forecast_hours, steady_hours
from simcore.wind.limits import aircraft_limits
from simcore.wind.open_meteo import hourly_wind
from simcore.wind.pattern import flown_pattern
from simcore.wind.schedule import TurbulenceSource, WindHours, WindSetup, turbulence_sensitivity

#: Time the SPA table of a mission covers past its maximum duration (the cloud grid's margin) [s].
SUN_TABLE_MARGIN_S = 3.0 * 3600.0
#: ASHRAE edition of τ values given in a request without a record's table to take it from.
DEFAULT_ASHRAE_EDITION = "2017"


class RequestError(ValueError):
    """A request that passed the schema but cannot be flown; ``loc`` names the field."""

    def __init__(self, loc: tuple[str | int, ...], message: str) -> None:
        super().__init__(f"{'.'.join(str(part) for part in loc)}: {message}")
        self.loc = loc
        self.message = message


@dataclass(frozen=True)
class Calibration:
    """The two constants fixed by the calibration anchors of docs/model.md §9 (aircraft data file)."""

    subsystem_power_w: float
    pv_efficiency_product: float  # η_c,ref · η_c,a


@dataclass(frozen=True)
class IrradianceModel:
    """Clear-sky model choice and the local adjustment of docs/model.md §4.1."""

    clear_sky: str  # "ashrae" or "ineichen"
    edition: str | None  # ASHRAE edition of the τ values (ashrae only)
    tau_override: tuple[float, float] | None  # (τ_b, τ_d) or None for the climate table
    linke_turbidity: tuple[float, ...] | None  # 12 mid-month T_L (ineichen only)
    nominal_bias_wm2: tuple[float, float]  # ν₀ of DNI and DHI, before any σ-shift
    nominal_sigma_wm2: tuple[float, float]  # σ of DNI and DHI, before any σ-shift
    bias_dni_wm2: float  # ν_b (already shifted by α_σ σ_b when sigma_shift is set)
    bias_dhi_wm2: float
    sigma_dni_wm2: float  # σ used with random ξ; 0 when the deterministic shift is used
    sigma_dhi_wm2: float
    albedo0: float
    albedo_roughness: float


@dataclass(frozen=True)
class MissionSetup:
    """Everything a mission batch needs, resolved from a request (parameter objects only)."""

    request: MissionRequest
    start_date: dt.date  # in LST
    start_lst_h: float
    start_clock: StartClock
    latitude_deg: float
    longitude_deg: float
    standard_meridian_deg: float
    elevation_m: float
    climate: Climate
    irradiance: IrradianceModel
    clouds: CloudParams | None  # None: clear sky
    temperature_overrides: tuple[float | None, float | None, float | None, float | None]
    aircraft: Aircraft | PerformanceAircraft
    pv: PVParams  # eta_ref = η_c,ref from the request or the calibration (cell_efficiency_ref)
    pv_area_m2: float
    battery: BatteryParams  # scaled to the design capacity
    subsystem_power_w: float
    initial_soc: float
    min_soc: float
    max_duration_s: float
    battery_rel: float
    pv_efficiency_rel: float
    seed: int
    profile: FlightProfile
    notes: tuple[str, ...] = ()  # what the result's warnings say about the resolution (fallbacks)
    forecast: CloudForecast | None = None  # clouds.forecast on the mission clock (docs/model.md §4.2.1)
    flight_key: str | None = None  # what the flight and its environment depend on (:func:`flight_key`)
    wind: WindSetup | None = None  # the wind (docs/model.md §4.6); None: still air, ``profile`` is flown
    spa_sun: sun.SpaSun | None = None  # NREL's SPA over the mission; None: the study's sun (docs/model.md §4.1)
    start_unix_s: float = 0.0  # take-off in Unix time [s]
    temperature_source: str = "climate record warsaw"  # temperature_source() of the request

    def day_and_lst(self, t_s: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Day of year and local standard time [h] at mission time ``t_s`` (crosses midnight)."""
        return mission_clock(self.start_date, self.start_lst_h, t_s)

    @property
    def sun_position(self) -> str:
        """``irradiance.sun_position`` of the request: "spa" or "study" (docs/model.md §4.1)."""
        return "study" if self.spa_sun is None else "spa"

    def solar_position(self, t_s, latitude_deg) -> tuple[np.ndarray, np.ndarray]:
        """Solar altitude and azimuth [rad] at mission time ``t_s`` seen from ``latitude_deg`` (docs/model.md §4.1).

        The study's sun (geometric altitude, §4.1) or SPA's apparent, refracted one.
        """
        if self.spa_sun is None:
            day, lst_h = self.day_and_lst(t_s)
            return sun.solar_position(day, lst_h, latitude_deg, self.longitude_deg, self.standard_meridian_deg)
        return self.spa_sun.position(self.start_unix_s + np.asarray(t_s, dtype=float), latitude_deg)

    def extraterrestrial_wm2(self, t_s) -> np.ndarray | None:
        """I at mission time ``t_s`` [W m-2]: SPA's TSI/R², or None for the study's I₀ (1 + 0.033 cos) (§4.1)."""
        if self.spa_sun is None:
            return None
        return self.spa_sun.extraterrestrial_wm2(self.start_unix_s + np.asarray(t_s, dtype=float))

    def sun_table(self, unix_from_s: float, unix_to_s: float) -> sun.SpaSun | None:
        """SPA over another span of absolute time at the site (the yearly scans' days), or None with the study's sun."""
        if self.spa_sun is None:
            return None
        return sun.SpaSun.at(self.latitude_deg, self.longitude_deg, self.elevation_m, unix_from_s, unix_to_s)

    def run_battery(self, battery_factor: float) -> BatteryParams:
        """The battery of one run: the design's pack scaled by the run's α_b (docs/model.md §7)."""
        return self.battery.scaled(battery_factor)

    def flight_air_temperature_c(self, day_of_year, lst_h, altitude_msl_m):
        """Air temperature at the aircraft [°C]: the ground's (Parton–Logan, or a forecast's) less the lapse.

        docs/model.md §4.3; a forecast's temperatures §4.2.1.
        """
        return self.lapse_to_flight_c(self.ground_air_temperature_c(day_of_year, lst_h), altitude_msl_m)

    def ground_air_temperature_c(self, day_of_year, lst_h) -> np.ndarray:
        """Ground air temperature T_a [°C]: a forecast's (§4.2.1), else the Parton–Logan curve (§4.3)."""
        ground_c = self._forecast_temperature_c(day_of_year, lst_h)
        return self._parton_logan_c(day_of_year, lst_h) if ground_c is None else ground_c

    def lapse_to_flight_c(self, ground_c, altitude_msl_m) -> np.ndarray:
        """The ground air temperature carried to ``altitude_msl_m`` by the lapse rate [°C] (§4.3)."""
        return temperature.flight_air_temperature_c(
            ground_c, np.asarray(altitude_msl_m) - self.elevation_m, self.climate.lapse_rate_k_per_m
        )

    def _forecast_temperature_c(self, day_of_year, lst_h) -> np.ndarray | None:
        if self.forecast is None or self.forecast.temperature_c is None:
            return None
        year_days = 366 if calendar.isleap(self.start_date.year) else 365
        days_after = np.mod(np.asarray(day_of_year) - self.start_date.timetuple().tm_yday, year_days)
        return self.forecast.ground_temperature_c(24.0 * days_after + np.asarray(lst_h) - self.start_lst_h)

    def _parton_logan_c(self, day_of_year, lst_h) -> np.ndarray:
        t_min_c, t_max_c, t_min_time_h, t_max_time_h = self.temperature_overrides
        return temperature.ground_air_temperature_c(
            day_of_year,
            lst_h,
            self.climate,
            self.latitude_deg,
            self.longitude_deg,
            self.standard_meridian_deg,
            t_min_c=t_min_c,
            t_max_c=t_max_c,
            t_min_time_h=t_min_time_h,
            t_max_time_h=t_max_time_h,
        )

    def clear_sky_ratios(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The clear sky's global and horizontal beam over its diffuse irradiance at the site, (G/D, B/D) [-].

        docs/model.md §4.2.1: what turns a forecast deck's τ and β into the DHI modifier. The
        adjusted clear sky of §4.1 at its bias (no random draw), at mission times ``t_s``.
        """
        day, _ = self.day_and_lst(t_s)
        altitude, _ = self.solar_position(t_s, self.latitude_deg)
        dni, dhi = self.clear_sky_irradiance(altitude, day, self.extraterrestrial_wm2(t_s))
        irr = self.irradiance
        beam = np.maximum(dni + irr.bias_dni_wm2, 0.0) * np.sin(np.maximum(altitude, 0.0)) * (altitude > 0.0)
        diffuse = np.maximum(dhi + irr.bias_dhi_wm2, 0.0) * (altitude > 0.0)
        return _ratios(beam, diffuse)

    def optical_depths(self, day_of_year: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(τ_b, τ_d) on each day: the request's constant pair, or the climate table (docs/model.md §4.1)."""
        if self.irradiance.tau_override is not None:
            tau_b, tau_d = self.irradiance.tau_override
            shape = np.shape(day_of_year)
            return np.full(shape, tau_b), np.full(shape, tau_d)
        return self.climate.optical_depths(day_of_year)

    def clear_sky_day_constants(self, day_of_year) -> tuple:
        """What the clear-sky model takes from the day alone: (Linke turbidity,) for Ineichen–Perez, else
        (τ_b, τ_d) (docs/model.md §4.1)."""
        if self.irradiance.clear_sky == "ineichen":
            return (mid_month_interp(day_of_year, self.irradiance.linke_turbidity),)
        return self.optical_depths(day_of_year)

    def clear_sky_irradiance(
        self, altitude_rad, day_of_year, extraterrestrial_wm2=None, day_constants=None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Clear-sky DNI and DHI [W m-2] of the setup's model: ASHRAE or Ineichen–Perez (docs/model.md §4.1).

        ``extraterrestrial_wm2`` is the sun model's I (:meth:`extraterrestrial_wm2`); None, the study's.
        ``day_constants`` is what :meth:`clear_sky_day_constants` gave for ``day_of_year`` (None: computed
        here), for a caller that evaluates one day at many times.
        """
        irr = self.irradiance
        if day_constants is None:
            day_constants = self.clear_sky_day_constants(day_of_year)
        if irr.clear_sky == "ineichen":
            (linke,) = day_constants
            return clearsky.ineichen_perez(altitude_rad, day_of_year, linke, self.elevation_m, extraterrestrial_wm2)
        tau_b, tau_d = day_constants
        return clearsky.clear_sky_irradiance(altitude_rad, day_of_year, tau_b, tau_d, irr.edition, extraterrestrial_wm2)


def _ratios(beam_horizontal: np.ndarray, diffuse: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(G/D, B/D); (1, 0) where there is no diffuse light (the sun down)."""
    lit = diffuse > 0.0
    safe = np.where(lit, diffuse, 1.0)
    return np.where(lit, (beam_horizontal + diffuse) / safe, 1.0), np.where(lit, beam_horizontal / safe, 0.0)


def mission_clock(start_date: dt.date, start_lst_h: float, t_s: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Day of year (1–366) and LST hours for times ``t_s`` after a start; the day advances at midnight."""
    hours = start_lst_h + np.asarray(t_s, dtype=float) / 3600.0
    day_offset = np.floor(hours / 24.0).astype(np.int64)
    lst_h = hours - 24.0 * day_offset
    span = int(day_offset.max(initial=0)) + 1
    days = np.array([(start_date + dt.timedelta(days=k)).timetuple().tm_yday for k in range(span)])
    return days[day_offset], lst_h


def read_calibration(aircraft_name: str) -> Calibration:
    """The calibrated P_sub and η_c,ref η_c,a stored in the aircraft data file (docs/model.md §9)."""
    table = load_record("aircraft", aircraft_name)["calibration"]
    return Calibration(float(table["subsystem_power_w"]), float(table["pv_efficiency_product"]))


def cloud_params(clouds: Clouds) -> CloudParams:
    """Cloud parameters of a request's ``clouds`` block (preset → k_min,DNI, k_max,DHI). docs/model.md §4.2."""
    return CloudParams(
        mean_cloudy_h=clouds.mean_cloudy_h,
        mean_clear_h=clouds.mean_clear_h,
        min_dwell_min=clouds.min_dwell_min,
        p_opaque=clouds.p_opaque,
        ramp_min=clouds.ramp_min,
        step_min=clouds.step_min,
        k_dni_min=clouds.k_dni,
        k_dhi_max=clouds.k_dhi,
    )


def cloud_forecast(request: MissionRequest) -> CloudForecast | None:
    """The request's ``clouds.forecast`` on the mission clock, or None. docs/model.md §4.2.1.

    A forecast time is the site's clock at ``utc_offset_seconds`` from UTC (null: local standard
    time); local standard time is UTC + λ_std/15 h, λ_std = ``location.standard_meridian_deg``.
    Each hour is placed at its start, in hours after take-off (the start in LST, docs/model.md §4.5).
    """
    block = request.clouds.forecast
    if block is None or not request.clouds.enabled:
        return None
    hours, offset_s = block.hours()
    start_h = hours_after_takeoff(request, [hour.start for hour in hours], offset_s)

    def column(name: str) -> np.ndarray:
        return np.array([np.nan if getattr(h, name) is None else getattr(h, name) for h in hours], dtype=float)

    layers = np.column_stack([column(f"cloud_cover_{layer}_pct") for layer in ("low", "mid", "high")]) / 100.0
    temperature_c = column("temperature_c")
    return CloudForecast(
        hour_start_h=start_h,
        cover=column("cloud_cover_pct") / 100.0,
        layer_cover=None if np.isnan(layers).all() else layers,
        temperature_c=None if np.isnan(temperature_c).all() else temperature_c,
        episode_h=block.episode_h,
    )


def hours_after_takeoff(request: MissionRequest, times: list[dt.datetime], offset_s: int | None) -> np.ndarray:
    """Forecast times (the site's clock at ``offset_s`` from UTC; None: LST) in hours after take-off.

    Local standard time is UTC + λ_std/15 h, λ_std = ``location.standard_meridian_deg``
    (docs/model.md §4.2.1, §4.5).
    """
    start = request.start_clock()
    to_lst = dt.timedelta(seconds=(0.0 if offset_s is None else start.standard_meridian_deg * 240.0 - offset_s))
    takeoff = dt.datetime.combine(start.lst_date, dt.time()) + dt.timedelta(hours=start.lst_h)
    return np.array([(when + to_lst - takeoff).total_seconds() / 3600.0 for when in times])


def check_forecast(request: MissionRequest) -> None:
    """A forecast must span take-off to ``required_duration_min`` after it (docs/model.md §4.2.1).

    Beyond its last hour the last hour's cover persists, so a flight may outlast the forecast.

    Raises
    ------
    RequestError
        Naming ``clouds.forecast.hourly`` (or ``clouds.forecast.open_meteo.hourly``).
    """
    forecast = cloud_forecast(request)
    if forecast is None:
        return
    required_h = request.required_duration_min / 60.0
    if not forecast.covers(required_h):
        source = ("hourly",) if request.clouds.forecast.hourly is not None else ("open_meteo", "hourly")
        first, last = forecast.hour_start_h[0], forecast.hour_start_h[-1] + 1.0
        raise RequestError(
            ("clouds", "forecast", *source),
            f"the forecast spans {first:+.2f} h to {last:+.2f} h from take-off (local standard time); it must "
            f"cover take-off to the required duration, 0 h to {required_h:+.2f} h",
        )


def trajectory_for(
    mission: Mission, bank_rad: float, roll_rate_rad_s: float, min_loiter_leg_m: float = 0.0
) -> Trajectory:
    """The trajectory of a request's mission block, checked to be flyable. docs/model.md §3.

    Flyable: every turn fits its legs, and one lap (entry path and loop) takes no longer than the
    flight may last, nor, at the ``six_dof`` fidelity, than :data:`simcore.profile.MAX_SIX_DOF_LAP_S`
    (:func:`simcore.profile.lap_limit`).

    Parameters
    ----------
    mission : Mission
        The request's ``mission`` block: the pattern and its dimensions, the altitude above ground.
    bank_rad, roll_rate_rad_s : float
        The aircraft's turn bank [rad] and roll rate [rad s-1], which set the room each turn needs.
    min_loiter_leg_m : float
        Shortest leg of a loiter polygon the flight can follow (:func:`loiter_trajectory`) [m].

    Raises
    ------
    TrajectoryError
        Naming the request field of the first problem found.
    """
    agl = mission.altitude_agl_m
    if mission.trajectory == "diamond":
        traj = patterns.diamond(mission.diamond.entry_leg_m, mission.diamond.leg_m, agl)
    elif mission.trajectory == "lawnmower":
        grid = mission.lawnmower
        traj = patterns.lawnmower(grid.leg_m, grid.spacing_m, grid.legs, agl)
    elif mission.trajectory == "variable_altitude_diamond":
        va = mission.variable_altitude
        traj = patterns.variable_altitude_diamond(
            mission.diamond.entry_leg_m, mission.diamond.leg_m, va.transition_m, va.climb_m, va.buffer_m, agl
        )
    elif mission.trajectory == "loiter":
        traj = loiter_trajectory(mission, bank_rad, roll_rate_rad_s, min_loiter_leg_m)
    else:
        traj = patterns.from_waypoints(mission.waypoints_ne_m, mission.entry_waypoints_ne_m, agl)
    if mission.trajectory != "loiter":  # the loiter polygon is checked as it is chosen
        check_flyable(traj, mission.airspeed_ms, bank_rad, roll_rate_rad_s)
    check_lap_duration(traj, mission.airspeed_ms, *lap_limit(mission.fidelity, mission.max_duration_h * 3600.0))
    return traj


#: Sides of the loiter polygon, most first: the finest polygon whose legs hold their turns is flown.
LOITER_SIDES = (24, 18, 16, 12, 10, 8, 6, 5, 4, 3)
#: Shortest loiter leg the 6-DoF autopilot follows, in acceptance radii: a shorter leg is within
#: R_t of its end soon after its start, and the pure pursuit skips it (docs/model.md §2).
SIX_DOF_LOITER_LEG_PER_ACCEPTANCE = 2.4


def loiter_trajectory(mission: Mission, bank_rad: float, roll_rate_rad_s: float, min_leg_m: float = 0.0) -> Trajectory:
    """The loiter circle as the finest flyable regular polygon of :data:`LOITER_SIDES` (docs/model.md §3).

    The quasi-steady flight turns at each corner, so the legs need only hold their turns; the
    6-DoF autopilot needs legs of at least ``min_leg_m`` as well, and its pursuit rounds the
    polygon's corners toward the circle (a pentagon for the default 60 m).

    Raises
    ------
    TrajectoryError
        Naming ``mission.loiter.radius_m`` when even a square is too tight for the aircraft's turns.
    """
    error: TrajectoryError | None = None
    radius = mission.loiter.radius_m
    for sides in LOITER_SIDES:
        if 2.0 * radius * math.tan(math.pi / sides) < min_leg_m:
            continue
        traj = patterns.loiter(radius, sides, mission.altitude_agl_m)
        try:
            check_flyable(traj, mission.airspeed_ms, bank_rad, roll_rate_rad_s)
        except TrajectoryError as err:
            error = err
            continue
        return traj
    raise TrajectoryError(
        "mission.loiter.radius_m",
        f"a loiter of {radius:g} m radius is too tight for this aircraft at {mission.airspeed_ms:g} m/s"
        + (f" ({error.message})" if error else f" (its autopilot needs legs of at least {min_leg_m:.0f} m)"),
    )


def profile_inputs(request: MissionRequest) -> ProfileInputs:
    """What the request's flight profile is computed from (docs/model.md §3).

    The aircraft of ``design.aircraft`` flies the trajectory of the ``mission`` block at its
    airspeed and fidelity; the start's altitude above sea level is the site elevation plus the
    mission's altitude above ground, and gravity is taken at the site's latitude.

    Raises
    ------
    TrajectoryError
        If the trajectory cannot be flown (see :func:`trajectory_for`).
    """
    aircraft = records.flight_model(request.design.aircraft)
    mission = request.mission
    return ProfileInputs(
        aircraft=aircraft,
        trajectory=trajectory_for(
            mission, aircraft.turn.bank_rad, aircraft.turn.roll_rate_rad_s, _min_loiter_leg_m(aircraft, mission)
        ),
        airspeed_ms=mission.airspeed_ms,
        altitude_msl_m=site_elevation_m(request.location) + mission.altitude_agl_m,
        latitude_deg=request.location.latitude_deg,
        fidelity=mission.fidelity,
    )


def flight_profile(request: MissionRequest) -> FlightProfile:
    """The flight profile of a mission request at ``mission.fidelity``, from the profile cache (docs/model.md §3)."""
    return build_profile(profile_inputs(request))


def cell_efficiency_ref(design: Design, calibration: Calibration, pv: PVParams) -> float:
    """η_c,ref of a design: the cell efficiency at the reference temperature T_ref [-]. docs/model.md §5, §9.

    The array delivers P_solar = η_c,a η_c,T S_PV I_T with η_c,T = η_c,ref (1 − β_ref (T_c − T_ref)),
    so η_c,ref is multiplied by the PV record's camber factor η_c,a whether it comes from the
    request or from the calibration.

    Parameters
    ----------
    design : Design
        The request's ``design`` block; ``pv_efficiency_ref`` is η_c,ref itself when set.
    calibration : Calibration
        The aircraft file's calibrated product η_c,ref η_c,a, used when ``pv_efficiency_ref`` is null.
    pv : PVParams
        The PV record, for η_c,a.

    Returns
    -------
    float
        ``design.pv_efficiency_ref``, or ``calibration.pv_efficiency_product / pv.eta_camber``.
    """
    if design.pv_efficiency_ref is not None:
        return design.pv_efficiency_ref
    return calibration.pv_efficiency_product / pv.eta_camber


def check_wind_forecast(request: MissionRequest) -> None:
    """A wind forecast must span take-off to ``required_duration_min`` after it, as the clouds' (§4.2.1, §4.6.3).

    Raises
    ------
    RequestError
        Naming ``wind.forecast.open_meteo.hourly``.
    """
    block = request.wind.forecast
    if block is None:
        return
    hourly = hourly_wind(block.open_meteo)
    stamp_h = hours_after_takeoff(request, hourly.times, hourly.utc_offset_seconds)
    required_h = request.required_duration_min / 60.0
    if stamp_h[0] > 1e-9 or stamp_h[-1] + 1.0 < required_h - 1e-9:
        raise RequestError(
            ("wind", "forecast", "open_meteo", "hourly"),
            f"the wind forecast spans {stamp_h[0]:+.2f} h to {stamp_h[-1] + 1.0:+.2f} h from take-off (local standard "
            f"time); it must cover take-off to the required duration, 0 h to {required_h:+.2f} h",
        )


def wind_hours(request: MissionRequest) -> WindHours:
    """The central wind at flight height hour by hour (docs/model.md §4.6.3): steady, or the forecast's.

    A forecast's hours are kept from the one holding take-off to the last starting before the
    maximum duration (the last persists); their error positions stay the forecast's own.
    """
    wind = request.wind
    height = request.mission.altitude_agl_m
    duration_s = request.mission.max_duration_h * 3600.0
    if wind.forecast is None:
        return steady_hours(
            wind.speed_ms,
            wind.direction_deg,
            wind.reference_height_m,
            wind.shear_exponent,
            wind.gust_ms,
            height,
            request.start_clock().lst_h,
            duration_s,
            by_clock_hour=wind.uncertainty.enabled,
        )
    hourly = hourly_wind(wind.forecast.open_meteo)
    stamp_h = hours_after_takeoff(request, hourly.times, hourly.utc_offset_seconds)
    hours = forecast_hours(hourly, stamp_h, height, wind.shear_exponent, wind.gust_ms)
    first = max(int(np.searchsorted(hours.start_s, 0.0, side="right")) - 1, 0)
    stop = max(int(np.searchsorted(hours.start_s, duration_s, side="left")), first + 1)
    keep = slice(first, stop)
    return dataclasses.replace(
        hours,
        start_s=hours.start_s[keep],
        error_index=hours.error_index[keep],
        speed_ms=hours.speed_ms[keep],
        direction_deg=hours.direction_deg[keep],
        w20_ms=hours.w20_ms[keep],
        gust_ms=None if hours.gust_ms is None else hours.gust_ms[keep],
        shear_exponent=hours.shear_exponent[keep],
        labels=hours.labels[keep],
    )


def turbulence_source(request: MissionRequest) -> TurbulenceSource:
    """Where the mission's turbulence comes from (docs/model.md §4.6.2)."""
    given = request.wind.turbulence
    height = request.mission.altitude_agl_m
    if not isinstance(given, str):
        return TurbulenceSource("given", height, wind_turbulence.isotropic_turbulence(given.sigma_ms, given.length_m))
    if given == "from_wind":
        return TurbulenceSource(given, height, None)
    if given == "none":
        return TurbulenceSource(given, height, wind_turbulence.isotropic_turbulence(0.0, 1.0))
    return TurbulenceSource(given, height, wind_turbulence.level_turbulence(given, height))


def wind_setup(request: MissionRequest, inputs: ProfileInputs) -> WindSetup | None:
    """The mission's wind (docs/model.md §4.6), or None in still air (no wind in the physics)."""
    wind = request.wind
    if not wind.moves_air:
        return None
    aircraft = inputs.aircraft
    limits = aircraft_limits(aircraft)
    return WindSetup(
        hours=wind_hours(request),
        height_agl_m=request.mission.altitude_agl_m,
        speed_sigma_ms=wind.uncertainty.speed_sigma_ms,
        direction_sigma_deg=wind.uncertainty.direction_sigma_deg,
        hour_correlation=wind.uncertainty.hour_correlation,
        pattern=flown_pattern(
            aircraft,
            inputs.trajectory,
            inputs.airspeed_ms,
            inputs.altitude_msl_m,
            inputs.latitude_deg,
            limits.max_bank_rad,
            inputs.fidelity,
        ),
        limits=limits,
        turbulence=turbulence_source(request),
        sensitivity=turbulence_sensitivity(aircraft, inputs.airspeed_ms, inputs.altitude_msl_m, inputs.latitude_deg),
        profile_for=functools.partial(node_profile, inputs),
    )


def node_profile(inputs: ProfileInputs, wind: WindCondition) -> FlightProfile:
    """The flight profile of ``inputs`` flown in ``wind``, from the profile cache (docs/model.md §4.6.8)."""
    return build_profile(dataclasses.replace(inputs, wind=wind))


def check_request(request: MissionRequest) -> None:
    """Checks that need the model (climate, trajectory geometry, forecast span); raise :class:`RequestError`."""
    check_forecast(request)
    check_wind_forecast(request)
    for loc, (collection, name) in request.stored_names().items():
        builtin = records.builtin_names() if collection == "aircraft" else builtin_names()
        raise RequestError(
            loc,
            f"unknown {loc[-1]} {name!r}: not built in ({', '.join(builtin)}); a stored record is computed "
            "from its content, which the service and the CLI put in the request's place",
        )
    irr = request.irradiance
    if irr.model == "ashrae" and irr.tau_b is None and site_climate(request.location).tau_b is None:
        raise RequestError(
            ("irradiance", "model"),
            "ashrae needs τ: give irradiance.tau_b and tau_d, a climate record with an ASHRAE τ table, or use ineichen",
        )
    if request.mission.fidelity == "six_dof" and records.record_kind(request.design.aircraft) == records.PERFORMANCE:
        raise RequestError(
            ("mission", "fidelity"),
            "a performance aircraft record has no 6-DoF model (derivatives, inertia, autopilot): "
            "use fidelity 'quasi_steady'",
        )
    aircraft = records.flight_model(request.design.aircraft)
    check_pack_capacity(request.design, aircraft)
    turn = aircraft.turn
    try:
        trajectory_for(
            request.mission, turn.bank_rad, turn.roll_rate_rad_s, _min_loiter_leg_m(aircraft, request.mission)
        )
    except TrajectoryError as err:
        raise RequestError(tuple(err.field.split(".")), err.message) from err


def most_capacity_ah(design: Design, aircraft: Aircraft | PerformanceAircraft | None = None) -> float:
    """The largest ``battery_capacity_ah`` of ``design``'s pack that its aircraft could carry [Ah].

    The pack scales as parallel strings do (:func:`pack_sizing`); at most
    :data:`~simcore.records.battery_pack.BEST_CELL_SPECIFIC_ENERGY_WH_PER_KG` per kilogram of the
    whole aircraft, the bound its own record's pack is held to (docs/model.md §5).
    """
    aircraft = records.flight_model(design.aircraft) if aircraft is None else aircraft
    mass_kg = aircraft.mass_kg if isinstance(aircraft, PerformanceAircraft) else aircraft.mass.mass_kg
    return BEST_CELL_SPECIFIC_ENERGY_WH_PER_KG * mass_kg / pack_sizing(design, aircraft).wh_per_ah


def check_pack_capacity(design: Design, aircraft: Aircraft | PerformanceAircraft) -> None:
    """Refuse a ``battery_capacity_ah`` above :func:`most_capacity_ah`: energy no aircraft of its mass carries."""
    if design.battery_capacity_ah is None:
        return
    most = most_capacity_ah(design, aircraft)
    if design.battery_capacity_ah > most:
        sizing = pack_sizing(design, aircraft)
        raise RequestError(
            ("design", "battery_capacity_ah"),
            f"{design.battery_capacity_ah:g} Ah is {sizing.energy_wh:.0f} Wh, more than the "
            f"{BEST_CELL_SPECIFIC_ENERGY_WH_PER_KG:.0f} Wh/kg of the best cells known could store in the whole "
            f"aircraft's mass (at most {most:.4g} Ah)",
        )


def site_elevation_m(location: Location) -> float:
    """The site's ground elevation [m]: the request's, else looked up (pvlib's map, docs/model.md §4.1)."""
    if location.elevation_m is not None:
        return location.elevation_m
    return site.elevation_m(location.latitude_deg, location.longitude_deg)


def site_climate(location: Location) -> Climate:
    """The climate of a request's site: the named or inlined record, else the fallback (docs/model.md §4.3)."""
    record = location.climate
    if isinstance(record, ClimateRecord):
        return record.climate()
    if isinstance(record, str):
        return load_climate(record)
    return fallback_climate(site_elevation_m(location))


def local_adjustment(request: MissionRequest, climate: Climate) -> tuple[float, float, float, float]:
    """(ν₀,b, ν₀,d, σ_b, σ_d) [W m-2]: the request's, else the climate record's, else 0 (docs/model.md §4.1)."""
    irr = request.irradiance
    pairs = (
        (irr.bias_dni_wm2, climate.bias_dni_wm2),
        (irr.bias_dhi_wm2, climate.bias_dhi_wm2),
        (irr.sigma_dni_wm2, climate.sigma_dni_wm2),
        (irr.sigma_dhi_wm2, climate.sigma_dhi_wm2),
    )
    bias_b, bias_d, sigma_b, sigma_d = (
        given if given is not None else (recorded if recorded is not None else 0.0) for given, recorded in pairs
    )
    return bias_b, bias_d, sigma_b, sigma_d


def clear_sky_model(request: MissionRequest, climate: Climate) -> str:
    """``irradiance.model``, or by default ashrae where τ is known (given or the record's), else ineichen."""
    irr = request.irradiance
    if irr.model is not None:
        return irr.model
    return "ashrae" if irr.tau_b is not None or climate.tau_b is not None else "ineichen"


def _min_loiter_leg_m(aircraft: Aircraft | PerformanceAircraft, mission: Mission) -> float:
    """The shortest loiter leg the flight of ``mission.fidelity`` follows [m] (:func:`loiter_trajectory`)."""
    if mission.fidelity != "six_dof" or isinstance(aircraft, PerformanceAircraft):
        return 0.0
    return SIX_DOF_LOITER_LEG_PER_ACCEPTANCE * aircraft.autopilot.pursuit.acceptance_radius_m


def _irradiance(request: MissionRequest, climate: Climate) -> IrradianceModel:
    irr = request.irradiance
    model = clear_sky_model(request, climate)
    tau = None if irr.tau_b is None else (irr.tau_b, irr.tau_d)
    linke = None
    if model == "ineichen":
        loc = request.location
        linke = (
            tuple(float(v) for v in climate.linke_turbidity)
            if climate.linke_turbidity is not None
            else site.linke_turbidity_monthly(loc.latitude_deg, loc.longitude_deg)
        )
    bias_b, bias_d, sigma_b, sigma_d = local_adjustment(request, climate)
    nominal = ((bias_b, bias_d), (sigma_b, sigma_d))
    if irr.sigma_shift is not None:
        # Deterministic confidence-band shift ν = ν₀ + α_σ σ, no random draw (docs/model.md §4.1).
        bias_b = float(clearsky.sigma_shifted_bias(bias_b, sigma_b, irr.sigma_shift))
        bias_d = float(clearsky.sigma_shifted_bias(bias_d, sigma_d, irr.sigma_shift))
        sigma_b = sigma_d = 0.0
    return IrradianceModel(
        clear_sky=model,
        edition=(irr.ashrae_edition or climate.edition or DEFAULT_ASHRAE_EDITION) if model == "ashrae" else None,
        tau_override=tau,
        linke_turbidity=linke,
        nominal_bias_wm2=nominal[0],
        nominal_sigma_wm2=nominal[1],
        bias_dni_wm2=bias_b,
        bias_dhi_wm2=bias_d,
        sigma_dni_wm2=sigma_b,
        sigma_dhi_wm2=sigma_d,
        albedo0=climate.albedo0 if irr.albedo is None else irr.albedo,
        albedo_roughness=climate.albedo_roughness if irr.albedo_roughness is None else irr.albedo_roughness,
    )


#: ``assumptions.temperature_source`` of the ISA fallback (docs/model.md §4.3).
FALLBACK_TEMPERATURE_SOURCE = "fallback (ISA)"


def temperature_source(request: MissionRequest, forecast: CloudForecast | None) -> str:
    """Where the ground air temperature comes from (docs/model.md §4.2.1, §4.3).

    ``forecast`` where the forecast gives temperatures (they replace the Parton–Logan curve);
    else ``request`` where the request gives both daily extremes; else the climate record's
    normals, ``climate record <name>``; else the ISA fallback.
    """
    if forecast is not None and forecast.temperature_c is not None and not np.isnan(forecast.temperature_c).all():
        return "forecast"
    temp = request.temperature
    if temp.t_min_c is not None and temp.t_max_c is not None:
        return "request"
    record = request.location.climate
    if record is None:
        return FALLBACK_TEMPERATURE_SOURCE
    return f"climate record {record if isinstance(record, str) else record.name}"


def _notes(request: MissionRequest, source: str) -> tuple[str, ...]:
    fallback = (FALLBACK_TEMPERATURE_WARNING,) if source == FALLBACK_TEMPERATURE_SOURCE else ()
    return (*fallback, *site_warnings(request))


def site_places(request: MissionRequest) -> list[site_checks.Place]:
    """The places the request's climate record and forecasts belong to (docs/model.md §4.7)."""
    places = []
    record = request.location.climate
    if isinstance(record, str):
        record = builtin_record(record)
    if isinstance(record, ClimateRecord) and record.site is not None:
        where = record.site
        if where.latitude_deg is not None and where.longitude_deg is not None:
            places.append(
                site_checks.Place(
                    f"climate record {record.name}", where.latitude_deg, where.longitude_deg, where.elevation_m
                )
            )
    clouds = request.clouds.forecast if request.clouds.enabled else None
    wind = request.wind.forecast
    for what, response in (
        ("the cloud forecast (Open-Meteo)", None if clouds is None else clouds.open_meteo),
        ("the wind forecast (Open-Meteo)", None if wind is None else wind.open_meteo),
    ):
        place = site_checks.forecast_place(what, response)
        if place is not None:
            places.append(place)
    return places


def site_warnings(request: MissionRequest) -> list[str]:
    """A climate record, elevation or forecast of a place more than 50 km from the site, in words (§4.7)."""
    loc = request.location
    return site_checks.site_warnings(
        loc.latitude_deg, loc.longitude_deg, loc.elevation_m, site_places(request), site.elevation_m
    )


#: Request fields that set only the energy system and the batch (docs/model.md §5, §7): the flight
#: profile, the sky, the temperatures and every check but the forecast's span read none of them, so
#: requests differing only in these share one resolved flight (:func:`flight_key`). A test varies
#: each and checks that the profile and the run-independent environment stay the same.
ENERGY_SYSTEM_FIELDS: tuple[tuple[str, ...], ...] = (
    ("design", "solar_coverage"),
    ("design", "battery_capacity_ah"),
    ("design", "pv_efficiency_ref"),
    ("design", "subsystem_power_w"),
    ("mission", "initial_soc"),
    ("mission", "min_soc"),
    ("required_duration_min",),
    ("required_probability",),
    ("uncertainty",),
    ("monte_carlo",),
)
#: Resolved flights kept per process (:func:`prepare`).
FLIGHT_MEMO_SIZE = 32

_flights: OrderedDict[str, MissionSetup] = OrderedDict()


def flight_key(request: MissionRequest) -> str:
    """The request less its label and :data:`ENERGY_SYSTEM_FIELDS` as sorted JSON: equal for requests flying alike."""
    payload = request.model_dump(mode="json", exclude={"label"})
    for *blocks, name in ENERGY_SYSTEM_FIELDS:
        holder = payload
        for block in blocks:
            holder = holder[block]
        holder.pop(name, None)
    return json.dumps(payload, sort_keys=True, separators=(",", ":"))


def prepare(request: MissionRequest) -> MissionSetup:
    """Resolve a validated request into a :class:`MissionSetup` (builds or loads the flight profile).

    The flight — profile, site, sky, temperatures and their checks — is resolved once per
    :func:`flight_key` and kept; the energy system is resolved from each request.
    """
    check_forecast(request)
    check_wind_forecast(request)
    key = flight_key(request)
    flight = _flights.get(key)
    if flight is None:
        flight = _resolve_flight(request, key)
        _flights[key] = flight
        while len(_flights) > FLIGHT_MEMO_SIZE:
            _flights.popitem(last=False)
    else:
        _flights.move_to_end(key)
    return _with_energy_system(flight, request)


def _resolve_flight(request: MissionRequest, key: str) -> MissionSetup:
    """The flight of :func:`prepare`: every check and every part of the setup, the flight profile included."""
    check_request(request)
    loc = request.location
    climate = site_climate(loc)
    start = request.start_clock()
    aircraft = records.flight_model(request.design.aircraft)
    temp = request.temperature
    to_h = _optional_hours
    mission = request.mission
    # Take-off in Unix time: LST is UTC + λ_std/15° h (docs/model.md §4.5).
    start_unix_s = (
        calendar.timegm(start.lst_date.timetuple()) + 3600.0 * start.lst_h - 240.0 * start.standard_meridian_deg
    )
    max_duration_s = mission.max_duration_h * 3600.0
    forecast = cloud_forecast(request)
    temperatures = temperature_source(request, forecast)
    spa = None
    if request.irradiance.sun_position == "spa":
        # The cloud grid runs a few samples past the maximum duration (docs/model.md §4.2).
        end_unix_s = start_unix_s + max_duration_s + SUN_TABLE_MARGIN_S
        spa = sun.SpaSun.at(loc.latitude_deg, loc.longitude_deg, site_elevation_m(loc), start_unix_s, end_unix_s)
    return MissionSetup(
        start_date=start.lst_date,
        start_lst_h=start.lst_h,
        start_clock=start,
        latitude_deg=loc.latitude_deg,
        longitude_deg=loc.longitude_deg,
        standard_meridian_deg=start.standard_meridian_deg,
        elevation_m=site_elevation_m(loc),
        climate=climate,
        irradiance=_irradiance(request, climate),
        clouds=cloud_params(request.clouds) if request.clouds.enabled else None,
        temperature_overrides=(temp.t_min_c, temp.t_max_c, to_h(temp.t_min_time_lst), to_h(temp.t_max_time_lst)),
        aircraft=aircraft,
        max_duration_s=max_duration_s,
        profile=flight_profile(request),
        notes=_notes(request, temperatures),
        forecast=forecast,
        temperature_source=temperatures,
        spa_sun=spa,
        start_unix_s=start_unix_s,
        flight_key=key,
        wind=wind_setup(request, profile_inputs(request)),
        **_energy_fields(request, aircraft),
    )


def _with_energy_system(flight: MissionSetup, request: MissionRequest) -> MissionSetup:
    """The resolved flight with the energy system and the batch of ``request`` (its :data:`ENERGY_SYSTEM_FIELDS`)."""
    return dataclasses.replace(flight, **_energy_fields(request, flight.aircraft))


def _energy_fields(request: MissionRequest, aircraft: Aircraft | PerformanceAircraft) -> dict[str, object]:
    """The fields of a :class:`MissionSetup` that its request's :data:`ENERGY_SYSTEM_FIELDS` set (and the request)."""
    pv, pv_area_m2, battery, subsystem_power_w = _energy_system(request.design, aircraft)
    return {
        "request": request,
        "pv": pv,
        "pv_area_m2": pv_area_m2,
        "battery": battery,
        "subsystem_power_w": subsystem_power_w,
        "initial_soc": request.mission.initial_soc,
        "min_soc": request.mission.min_soc,
        "battery_rel": request.uncertainty.battery_rel,
        "pv_efficiency_rel": request.uncertainty.pv_efficiency_rel,
        "seed": request.monte_carlo.seed,
    }


def _energy_system(
    design: Design, aircraft: Aircraft | PerformanceAircraft
) -> tuple[PVParams, float, BatteryParams, float]:
    """PV parameters, PV area [m2], pack and P_sub [W] of a design (docs/model.md §5, §9).

    A 6-DoF record takes the PV record, the study's pack and the calibration of its data file; a
    performance record brings its own PV, pack and avionics draw. Explicit design values override.
    """
    if isinstance(aircraft, PerformanceAircraft):
        record = aircraft.record
        pv_spec = record.pv
        loss = pv_spec.mppt_loss
        pv = PVParams(
            eta_ref=pv_spec.module_efficiency if design.pv_efficiency_ref is None else design.pv_efficiency_ref,
            beta_ref_per_k=pv_spec.temperature_coefficient_per_k,
            t_ref_c=25.0,
            eta_camber=pv_spec.camber_factor,
            mppt_a_w=0.0 if loss is None else loss.a_w,
            mppt_b=1.0 - pv_spec.mppt_efficiency if loss is None else loss.b,
            mppt_c_per_w=0.0 if loss is None else loss.c_per_w,
        )
        wing_area_m2 = aircraft.wing_area_m2
        area = pv_spec.area_m2 if design.solar_coverage is None else design.solar_coverage * wing_area_m2
        pack = pack_params(record.battery)
        sub_w = record.avionics_power_w
    else:
        calibration = read_calibration(aircraft.name)
        pv_record = load_pv()
        pv = dataclasses.replace(pv_record, eta_ref=cell_efficiency_ref(design, calibration, pv_record))
        coverage = SIX_DOF_DESIGN["solar_coverage"] if design.solar_coverage is None else design.solar_coverage
        area = coverage * aircraft.geometry.wing_area_m2
        pack = load_battery().for_capacity(SIX_DOF_DESIGN["battery_capacity_ah"])
        sub_w = calibration.subsystem_power_w
    if design.battery_capacity_ah is not None:
        pack = pack.for_capacity(design.battery_capacity_ah)
    return pv, area, pack, sub_w if design.subsystem_power_w is None else design.subsystem_power_w


#: Cut-off of a pack that names none, as a share of its constant voltage E₀: 3.0 V of a 4.0 V cell
#: (:func:`simcore.records.battery_pack.pack_energy_wh`).
CUTOFF_SHARE_OF_E0 = 0.75


@dataclass(frozen=True)
class PackSizing:
    """The pack a design flies and its place in a builder's units (docs/model.md §5)."""

    capacity_ah: float  # Q of the pack flown
    energy_wh: float  # usable energy of the full pack at 0.2 C (a generic pack: its nominal energy, scaled)
    source: str  # where the pack comes from, in words
    wh_per_ah: float  # energy per Ah of capacity: the pack scales as parallel strings do
    cell: str | None = None  # the library cell of a cell pack
    series: int | None = None
    parallel: int | None = None
    cell_capacity_ah: float | None = None  # Q of one string of that cell


@dataclass(frozen=True)
class ArraySizing:
    """The PV array a design flies: its area, the wing's and the coverage (docs/model.md §5)."""

    area_m2: float
    wing_area_m2: float
    coverage: float  # area / wing area
    source: str


def _pack_words(spec) -> str:
    if isinstance(spec, CellPack):
        return f"{spec.series}S{spec.parallel}P of {spec.cell}"
    if isinstance(spec, GenericPack):
        return f"{spec.chemistry} {spec.energy_wh:g} Wh at {spec.nominal_voltage_v:g} V"
    return "Tremblay parameters"


@functools.lru_cache(maxsize=64)
def _record_pack(spec) -> tuple[float, float]:
    """(Q [Ah], usable energy [Wh]) of a record's pack."""
    return pack_params(spec).capacity_ah, pack_energy_wh(spec)


@functools.cache
def _study_pack() -> tuple[float, float]:
    """(Q [Ah], usable energy at 0.2 C [Wh]) of the study's string (``li_ion_3s.toml``)."""
    pack = load_battery()
    return pack.capacity_ah, usable_energy_wh(pack, CUTOFF_SHARE_OF_E0 * pack.e0_v)


def pack_sizing(design: Design, aircraft: Aircraft | PerformanceAircraft | None = None) -> PackSizing:
    """The pack of ``design``: capacity, usable energy and where they come from (docs/model.md §5).

    A pack scales as parallel strings do (:meth:`~simcore.battery.BatteryParams.scaled`), its
    usable energy with its capacity: ``battery_capacity_ah`` multiplies the record's pack energy by
    the capacity ratio. ``aircraft`` is the design's flight model when already resolved.
    """
    aircraft = records.flight_model(design.aircraft) if aircraft is None else aircraft
    cell = series = parallel = cell_q = None
    if isinstance(aircraft, PerformanceAircraft):
        spec = aircraft.record.battery
        base_q, base_wh = _record_pack(spec)
        what = f"aircraft record {aircraft.record.name}: {_pack_words(spec)}"
        if isinstance(spec, CellPack):
            cell, series, parallel, cell_q = spec.cell, spec.series, spec.parallel, base_q / spec.parallel
    else:
        base_q, base_wh = _study_pack()
        what = f"the study's 3S Li-ion string of {aircraft.name} (li_ion_3s)"
    per_ah = base_wh / base_q
    if design.battery_capacity_ah is None:
        return PackSizing(base_q, base_wh, what, per_ah, cell, series, parallel, cell_q)
    q = design.battery_capacity_ah
    scaled = "" if math.isclose(q, base_q, rel_tol=1e-9) else f" scaled from {base_q:g} Ah"
    source = f"design.battery_capacity_ah ({q:g} Ah): {what}{scaled}"
    return PackSizing(q, per_ah * q, source, per_ah, cell, series, parallel, cell_q)


def array_sizing(design: Design) -> ArraySizing:
    """The PV array of ``design``: cell area, wing area, coverage and where they come from (docs/model.md §5)."""
    aircraft = records.flight_model(design.aircraft)
    if isinstance(aircraft, PerformanceAircraft):
        wing = aircraft.wing_area_m2
        record_area = aircraft.record.pv.area_m2
        what = f"aircraft record {aircraft.record.name}"
    else:
        wing = aircraft.geometry.wing_area_m2
        record_area = SIX_DOF_DESIGN["solar_coverage"] * wing
        what = f"the study's coverage of {aircraft.name}"
    if design.solar_coverage is None:
        return ArraySizing(record_area, wing, record_area / wing, what)
    area = design.solar_coverage * wing
    return ArraySizing(area, wing, design.solar_coverage, "design.solar_coverage")


def _optional_hours(value: str | None) -> float | None:
    return None if value is None else hhmm_to_hours(value)


__all__ = [
    "ENERGY_SYSTEM_FIELDS",
    "ArraySizing",
    "Calibration",
    "MissionSetup",
    "PackSizing",
    "RequestError",
    "array_sizing",
    "cell_efficiency_ref",
    "check_forecast",
    "check_request",
    "check_wind_forecast",
    "clear_sky_model",
    "cloud_forecast",
    "cloud_params",
    "flight_key",
    "flight_profile",
    "local_adjustment",
    "mission_clock",
    "pack_sizing",
    "prepare",
    "profile_inputs",
    "read_calibration",
    "site_climate",
    "site_elevation_m",
    "site_places",
    "site_warnings",
    "trajectory_for",
    "wind_hours",
    "wind_setup",
]
