"""The random inputs of each Monte Carlo run (docs/model.md §7), drawn from per-run streams.

Both energy engines consume the same :class:`RunDraws`, so the reference engine can check the
fast one run by run. A run's draws depend only on (seed, run index): see :mod:`simcore.rng`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simcore import clearsky, clouds, forecast
from simcore.mission import MissionSetup
from simcore.rng import Stream, normals, uniforms


@dataclass(frozen=True)
class RunDraws:
    """Per-run random inputs for runs ``first_run … first_run + n − 1``."""

    first_run: int
    xi_b: np.ndarray  # standard normal draws of the irradiance adjustment (docs/model.md §4.1)
    xi_d: np.ndarray
    offset_dni_wm2: np.ndarray  # ν_b + σ_b ξ_b  (docs/model.md §4.1)
    offset_dhi_wm2: np.ndarray  # ν_d + σ_d √0.5 (ξ_d − ξ_b)
    k_dni: np.ndarray  # (n, grid) cloud modifiers on the cloud grid (docs/model.md §4.2); ones when clear sky
    k_dhi: np.ndarray
    cloud_step_s: float
    battery_factor: np.ndarray  # α_b: Q × α_b; B, K, R_b ÷ α_b
    pv_factor: np.ndarray  # α_PV on η_c,ref

    @property
    def n_runs(self) -> int:
        return self.offset_dni_wm2.size


def draw_runs(setup: MissionSetup, first_run: int, n_runs: int) -> RunDraws:
    """Draw the random inputs of ``n_runs`` runs starting at run index ``first_run``."""
    seed = setup.seed
    irr = setup.irradiance
    xi = normals(seed, Stream.IRRADIANCE, first_run, n_runs, 2)
    xi_b, xi_d = xi[:, 0], xi[:, 1]
    offset_b, offset_d = clearsky.irradiance_offsets(
        irr.bias_dni_wm2, irr.bias_dhi_wm2, irr.sigma_dni_wm2, irr.sigma_dhi_wm2, xi_b, xi_d
    )

    if setup.clouds is None:
        k_dni = k_dhi = np.ones((n_runs, 2))
        step_s = setup.max_duration_s
    else:
        params = setup.clouds
        n_grid = clouds.cloud_grid_size(setup.max_duration_s, params)
        schedule = None if setup.forecast is None else forecast.cloud_schedule(setup.forecast, params, n_grid)
        k_dni, k_dhi = clouds.cloud_profile(
            uniforms(seed, Stream.CLOUD_INITIAL, first_run, n_runs, 1)[:, 0],
            uniforms(seed, Stream.CLOUD_TRANSITION, first_run, n_runs, n_grid),
            uniforms(seed, Stream.CLOUD_OPAQUE, first_run, n_runs, n_grid),
            uniforms(seed, Stream.CLOUD_LEVEL, first_run, n_runs, n_grid),
            params,
            schedule,
        )
        step_s = params.step_min * 60.0

    u = uniforms(seed, Stream.UNCERTAINTY, first_run, n_runs, 2)
    battery_factor = 1.0 - setup.battery_rel + 2.0 * setup.battery_rel * u[:, 0]
    pv_factor = 1.0 - setup.pv_efficiency_rel + 2.0 * setup.pv_efficiency_rel * u[:, 1]
    return RunDraws(
        first_run=first_run,
        xi_b=xi_b,
        xi_d=xi_d,
        offset_dni_wm2=offset_b,
        offset_dhi_wm2=offset_d,
        k_dni=np.ascontiguousarray(k_dni, dtype=float),
        k_dhi=np.ascontiguousarray(k_dhi, dtype=float),
        cloud_step_s=step_s,
        battery_factor=battery_factor,
        pv_factor=pv_factor,
    )
