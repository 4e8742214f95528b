"""The reference energy engine: one run at a time, at the profile's 0.1 s step, equation by equation.

This is the oracle for :mod:`simcore.engines.fast` and the speed baseline. It shares with the fast
engine only the parameter objects (:class:`~simcore.mission_setup.MissionSetup`, the per-run
:class:`~simcore.engines.draws.RunDraws`) and the pure physics functions; every quantity of docs/model.md
§4–§6 is evaluated at every step from scalars, in the order the model states them.
"""

from __future__ import annotations

import math

import numpy as np

from simcore import battery, clearsky, pv
from simcore.engines.draws import RunDraws
from simcore.gravity import latitude_after_north_rad
from simcore.mission_setup import MissionSetup
from simcore.wind.field import WindCondition


def simulate_run(setup: MissionSetup, draws: RunDraws, index: int) -> tuple[float, bool]:
    """Flight time [s] of run ``draws.first_run + index`` and whether it was censored at the maximum.

    In wind each hour flies the profile of the run's own wind in that hour, exactly (not the
    blend of wind nodes of the fast engine, docs/model.md §4.6.8), from take-off at its own lap
    phase, with the turbulence's power added; the run lands when its pattern becomes unflyable.
    """
    profile = setup.profile
    dt_s = profile.dt_s
    hourly, extra_w, stop_s = _exact_wind(setup, draws, index)
    n_steps = int(round(setup.max_duration_s / dt_s))
    if hourly is not None:
        hour_of_step = setup.wind.hours.hour_at(np.arange(n_steps) * dt_s).tolist()
    irr = setup.irradiance
    p = setup.pv
    pack = setup.run_battery(float(draws.battery_factor[index]))
    pack_args = pack.step_args()
    eta_ref = p.eta_ref * float(draws.pv_factor[index])
    xi_b, xi_d = float(draws.xi_b[index]), float(draws.xi_d[index])
    k_dni_grid, k_dhi_grid = draws.k_dni[index], draws.k_dhi[index]
    grid_t_s = np.arange(k_dni_grid.size) * draws.cloud_step_s
    lat0_rad = math.radians(setup.latitude_deg)
    n_init = profile.initial.t_s.size
    n_loop = profile.loop.t_s.size

    it, i_star, integral, volt = battery.initial_state(pack, setup.initial_soc)
    soc = setup.initial_soc
    # What depends on the clock alone is evaluated at every step's time at once (the same numbers, element
    # by element): the day (§4.5), the ground air temperature (§4.3), the sun's extraterrestrial
    # irradiance and the clear sky's constants of the day (§4.1), the cloud modifiers (§4.2).
    step_t_s = np.arange(n_steps) * dt_s
    step_day, step_lst_h = setup.day_and_lst(step_t_s)
    ground_air_c = setup.ground_air_temperature_c(step_day, step_lst_h).tolist()
    day_constants = {int(day): setup.clear_sky_day_constants(day) for day in np.unique(step_day)}
    step_i0 = setup.extraterrestrial_wm2(step_t_s)
    k_dni_steps = np.interp(step_t_s, grid_t_s, k_dni_grid)
    k_dhi_steps = np.interp(step_t_s, grid_t_s, k_dhi_grid)

    for k in range(n_steps):
        t_s = k * dt_s
        p_extra = 0.0
        if hourly is not None:
            if t_s >= stop_s:
                return stop_s, False
            hour = hour_of_step[k]
            profile, p_extra = hourly[hour], extra_w[hour]
            n_init, n_loop = profile.initial.t_s.size, profile.loop.t_s.size
        seg, j = (profile.initial, k) if k < n_init else (profile.loop, (k - n_init) % n_loop)
        phi, theta, psi = float(seg.phi_rad[j]), float(seg.theta_rad[j]), float(seg.psi_rad[j])

        # §4.1 sun and clear sky at the aircraft's latitude (§4.4)
        day = step_day[k]
        lat_deg = math.degrees(float(latitude_after_north_rad(lat0_rad, float(seg.north_m[j]))))
        altitude, azimuth = setup.solar_position(t_s, lat_deg)
        dni, dhi = setup.clear_sky_irradiance(
            altitude, day, None if step_i0 is None else step_i0[k], day_constants[int(day)]
        )
        dni_hat, dhi_hat = clearsky.adjusted_irradiance(
            dni, dhi, altitude, irr.bias_dni_wm2, irr.bias_dhi_wm2, irr.sigma_dni_wm2, irr.sigma_dhi_wm2, xi_b, xi_d
        )
        # §4.2 cloud modifiers, linearly interpolated from the cloud grid
        dni_hat = dni_hat * k_dni_steps[k]
        dhi_hat = dhi_hat * k_dhi_steps[k]
        irradiance = float(
            clearsky.wing_irradiance_wm2(
                dni_hat, dhi_hat, altitude, azimuth, phi, theta, psi, irr.albedo0, irr.albedo_roughness
            )
        )

        # §4.3 air temperature at flight height
        t_air = float(setup.lapse_to_flight_c(ground_air_c[k], float(seg.altitude_msl_m[j])))

        # §5 PV chain
        airspeed = float(seg.airspeed_ms[j])
        t_cell = pv.cell_temperature_c(t_air, irradiance, airspeed)
        eta_cell = pv.cell_efficiency(eta_ref, p.beta_ref_per_k, p.t_ref_c, t_cell)
        p_solar = pv.array_power_w(p.eta_camber, eta_cell, setup.pv_area_m2, irradiance)
        p_loss = pv.mppt_loss_w(p_solar, p.mppt_a_w, p.mppt_b, p.mppt_c_per_w)
        p_net = pv.net_power_w(p_solar, p_loss, float(seg.prop_power_w[j]) + p_extra, setup.subsystem_power_w)

        # §5 battery management and Tremblay battery
        it, i_star, integral, volt, _ = battery.battery_step(it, i_star, integral, volt, p_net, dt_s, *pack_args)
        soc_new = battery.state_of_charge(it, pack.capacity_ah, pack.ageing)
        if soc_new <= setup.min_soc:  # §3: the mission ends at SOC_min
            frac = (soc - setup.min_soc) / (soc - soc_new) if soc > soc_new else 1.0
            return t_s + frac * dt_s, False
        soc = soc_new
    return setup.max_duration_s, True


def _exact_wind(setup: MissionSetup, draws: RunDraws, index: int):
    """(each hour's exact profile, each hour's turbulence power [W], stop time [s]) of a run; Nones in still air."""
    if draws.wind is None:
        return None, None, None
    winds = draws.wind.winds
    hourly = [
        setup.wind.profile_for(WindCondition(float(speed), float(direction)))
        for speed, direction in zip(winds.speed_ms[index], winds.direction_deg[index], strict=True)
    ]
    return hourly, draws.wind.extra_power_w[index], float(draws.wind.stop_s[index])
