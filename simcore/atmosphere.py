"""International Standard Atmosphere, troposphere.

docs/model.md §4.3. A standard day for the flight dynamics, so that a cached flight profile does not
depend on the time of day. Constants as in the U.S. Standard Atmosphere 1976 / ISO 2533.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

#: Sea-level standard temperature T₀ [K].
T0_K = 288.15
#: Sea-level standard pressure p₀ [Pa].
P0_PA = 101325.0
#: Tropospheric temperature lapse rate γ [K m-1].
LAPSE_RATE_K_PER_M = 0.0065
#: Specific gas constant of dry air R [J kg-1 K-1].
R_AIR = 287.05287
#: Standard gravity g₀ [m s-2].
G0_MS2 = 9.80665
#: Earth radius of the geopotential conversion R₀ [m].
R0_M = 6356766.0
#: Geopotential altitude of the tropopause, the upper limit of these formulas [m].
TROPOPAUSE_GEOPOTENTIAL_M = 11000.0
#: Sea-level standard density ρ₀ = p₀/(R T₀) ≈ 1.225 kg m-3, the reference of EAS → TAS.
RHO0 = P0_PA / (R_AIR * T0_K)


def geopotential_altitude_m(h_m: ArrayLike) -> np.ndarray:
    """Geopotential altitude h_geo = R₀ h/(R₀ + h) of a geometric altitude above sea level [m]. docs/model.md §4.3."""
    h = np.asarray(h_m, dtype=float)
    return R0_M * h / (R0_M + h)


def isa(h_m: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ISA temperature [K], pressure [Pa] and density [kg m-3] at geometric altitude ``h_m`` above sea level.

    docs/model.md §4.3::

        T = T₀ − γ h_geo,   p = p₀ (1 − γ h_geo/T₀)^(g₀/(R γ)),   ρ = p/(R T)

    Raises
    ------
    ValueError
        Above the tropopause (h_geo > 11 km), where the troposphere's formulas do not hold.
    """
    h_geo = geopotential_altitude_m(h_m)
    if np.any(h_geo > TROPOPAUSE_GEOPOTENTIAL_M):
        raise ValueError(f"ISA troposphere only: geopotential altitude must be <= {TROPOPAUSE_GEOPOTENTIAL_M:g} m")
    temperature = T0_K - LAPSE_RATE_K_PER_M * h_geo
    pressure = P0_PA * (1.0 - LAPSE_RATE_K_PER_M * h_geo / T0_K) ** (G0_MS2 / (R_AIR * LAPSE_RATE_K_PER_M))
    return temperature, pressure, pressure / (R_AIR * temperature)


def density_kgm3(h_m: ArrayLike) -> np.ndarray:
    """ISA air density at geometric altitude ``h_m`` above sea level [kg m-3]. docs/model.md §4.3."""
    return isa(h_m)[2]
