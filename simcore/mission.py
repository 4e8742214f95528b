"""Resolving a mission request into the parameter objects both energy engines consume.

``prepare(request)`` turns the validated :class:`~simcore.request.MissionRequest` into a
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
from dataclasses import dataclass

import numpy as np

from simcore import clearsky, patterns, temperature
from simcore.aircraft.model import Aircraft, load_aircraft
from simcore.battery import BatteryParams, load_battery
from simcore.climate import Climate, load_climate
from simcore.clouds import CloudParams
from simcore.data import load_record
from simcore.forecast import CloudForecast
from simcore.profile import FlightProfile, ProfileInputs
from simcore.profile_cache import build_profile
from simcore.pv import PVParams, load_pv
from simcore.request import Clouds, Design, Mission, MissionRequest, hhmm_to_hours
from simcore.trajectory import Trajectory, TrajectoryError, check_flyable


class RequestError(ValueError):
    """A request that passed the schema but cannot be flown; ``loc`` names the field."""

    def __init__(self, loc: tuple[str, ...], message: str) -> None:
        super().__init__(f"{'.'.join(loc)}: {message}")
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

    edition: str
    tau_override: tuple[float, float] | None  # (τ_b, τ_d) or None for the climate table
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
    start_date: dt.date
    start_lst_h: float
    latitude_deg: float
    longitude_deg: float
    standard_meridian_deg: float
    elevation_m: float
    climate: Climate
    irradiance: IrradianceModel
    clouds: CloudParams | None  # None: clear sky
    temperature_overrides: tuple[float | None, float | None, float | None, float | None]
    aircraft: Aircraft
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
    forecast: CloudForecast | None = None  # clouds.forecast on the mission clock (docs/model.md §4.2.1)

    def day_and_lst(self, t_s: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Day of year and local standard time [h] at mission time ``t_s`` (crosses midnight)."""
        return mission_clock(self.start_date, self.start_lst_h, t_s)

    def run_battery(self, battery_factor: float) -> BatteryParams:
        """The battery of one run: the design's pack scaled by the run's α_b (docs/model.md §7)."""
        return self.battery.scaled(battery_factor)

    def flight_air_temperature_c(self, day_of_year, lst_h, altitude_msl_m):
        """Air temperature at the aircraft [°C]: the ground's (Parton–Logan, or a forecast's) less the lapse.

        docs/model.md §4.3; a forecast's temperatures §4.2.1.
        """
        ground_c = self._forecast_temperature_c(day_of_year, lst_h)
        if ground_c is None:
            ground_c = self._parton_logan_c(day_of_year, lst_h)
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

    def optical_depths(self, day_of_year: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(τ_b, τ_d) on each day: the request's constant pair, or the climate table (docs/model.md §4.1)."""
        if self.irradiance.tau_override is not None:
            tau_b, tau_d = self.irradiance.tau_override
            shape = np.shape(day_of_year)
            return np.full(shape, tau_b), np.full(shape, tau_d)
        return self.climate.optical_depths(day_of_year)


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
    Each hour is placed at its start, in hours after take-off (``date`` at ``start_time_lst``).
    """
    block = request.clouds.forecast
    if block is None or not request.clouds.enabled:
        return None
    hours, offset_s = block.hours()
    to_lst = dt.timedelta(
        seconds=(0.0 if offset_s is None else request.location.standard_meridian_deg * 240.0 - offset_s)
    )
    takeoff = dt.datetime.combine(request.date, dt.time()) + dt.timedelta(hours=request.start_hours)
    start_h = np.array([(hour.start + to_lst - takeoff).total_seconds() / 3600.0 for hour in hours])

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


def trajectory_for(mission: Mission, bank_rad: float, roll_rate_rad_s: float) -> Trajectory:
    """The trajectory of a request's mission block, checked to be flyable. docs/model.md §3.

    Parameters
    ----------
    mission : Mission
        The request's ``mission`` block: the pattern and its dimensions, the altitude above ground.
    bank_rad, roll_rate_rad_s : float
        The aircraft's turn bank [rad] and roll rate [rad s-1], which set the room each turn needs.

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
    else:
        traj = patterns.from_waypoints(mission.waypoints_ne_m, mission.entry_waypoints_ne_m, agl)
    check_flyable(traj, mission.airspeed_ms, bank_rad, roll_rate_rad_s)
    return traj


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
    aircraft = load_aircraft(request.design.aircraft)
    mission = request.mission
    return ProfileInputs(
        aircraft=aircraft,
        trajectory=trajectory_for(mission, aircraft.turn.bank_rad, aircraft.turn.roll_rate_rad_s),
        airspeed_ms=mission.airspeed_ms,
        altitude_msl_m=request.location.elevation_m + mission.altitude_agl_m,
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


def check_request(request: MissionRequest) -> None:
    """Model checks (trajectory geometry, forecast span); raise :class:`RequestError` naming the field."""
    check_forecast(request)
    turn = load_aircraft(request.design.aircraft).turn
    try:
        trajectory_for(request.mission, turn.bank_rad, turn.roll_rate_rad_s)
    except TrajectoryError as err:
        raise RequestError(tuple(err.field.split(".")), err.message) from err


def _irradiance(request: MissionRequest, climate: Climate) -> IrradianceModel:
    irr = request.irradiance
    bias_b, bias_d = irr.bias_dni_wm2, irr.bias_dhi_wm2
    sigma_b, sigma_d = irr.sigma_dni_wm2, irr.sigma_dhi_wm2
    if irr.sigma_shift is not None:
        # Deterministic confidence-band shift ν = ν₀ + α_σ σ, no random draw (docs/model.md §4.1).
        bias_b = float(clearsky.sigma_shifted_bias(bias_b, sigma_b, irr.sigma_shift))
        bias_d = float(clearsky.sigma_shifted_bias(bias_d, sigma_d, irr.sigma_shift))
        sigma_b = sigma_d = 0.0
    tau = None if irr.tau_b is None else (irr.tau_b, irr.tau_d)
    return IrradianceModel(
        edition=irr.ashrae_edition or climate.edition,
        tau_override=tau,
        bias_dni_wm2=bias_b,
        bias_dhi_wm2=bias_d,
        sigma_dni_wm2=sigma_b,
        sigma_dhi_wm2=sigma_d,
        albedo0=irr.albedo,
        albedo_roughness=irr.albedo_roughness,
    )


def prepare(request: MissionRequest) -> MissionSetup:
    """Resolve a validated request into a :class:`MissionSetup` (builds or loads the flight profile)."""
    check_request(request)
    loc = request.location
    climate = load_climate(loc.climate)
    design = request.design
    aircraft = load_aircraft(design.aircraft)
    calibration = read_calibration(design.aircraft)

    pv_record = load_pv()
    pv = dataclasses.replace(pv_record, eta_ref=cell_efficiency_ref(design, calibration, pv_record))
    battery = load_battery().for_capacity(design.battery_capacity_ah)
    temp = request.temperature
    to_h = _optional_hours
    mission = request.mission
    return MissionSetup(
        request=request,
        start_date=request.date,
        start_lst_h=request.start_hours,
        latitude_deg=loc.latitude_deg,
        longitude_deg=loc.longitude_deg,
        standard_meridian_deg=loc.standard_meridian_deg,
        elevation_m=loc.elevation_m,
        climate=climate,
        irradiance=_irradiance(request, climate),
        clouds=cloud_params(request.clouds) if request.clouds.enabled else None,
        temperature_overrides=(temp.t_min_c, temp.t_max_c, to_h(temp.t_min_time_lst), to_h(temp.t_max_time_lst)),
        aircraft=aircraft,
        pv=pv,
        pv_area_m2=design.solar_coverage * aircraft.geometry.wing_area_m2,
        battery=battery,
        subsystem_power_w=(
            calibration.subsystem_power_w if design.subsystem_power_w is None else design.subsystem_power_w
        ),
        initial_soc=mission.initial_soc,
        min_soc=mission.min_soc,
        max_duration_s=mission.max_duration_h * 3600.0,
        battery_rel=request.uncertainty.battery_rel,
        pv_efficiency_rel=request.uncertainty.pv_efficiency_rel,
        seed=request.monte_carlo.seed,
        profile=flight_profile(request),
        forecast=cloud_forecast(request),
    )


def _optional_hours(value: str | None) -> float | None:
    return None if value is None else hhmm_to_hours(value)


__all__ = [
    "Calibration",
    "MissionSetup",
    "RequestError",
    "cell_efficiency_ref",
    "check_forecast",
    "check_request",
    "cloud_forecast",
    "cloud_params",
    "flight_profile",
    "mission_clock",
    "prepare",
    "profile_inputs",
    "read_calibration",
    "trajectory_for",
]
