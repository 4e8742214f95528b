"""Normal gravity of the WGS-84 ellipsoid and the latitude reached by flying north.

docs/model.md §4.4: Somigliana's closed formula with an inverse-square height factor on the local
geocentric radius, and the meridian radius of curvature for the latitude update. Constants of
NIMA TR8350.2, *Department of Defense World Geodetic System 1984*.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

#: Normal gravity at the equator g_e [m s-2].
GRAVITY_EQUATOR_MS2 = 9.7803253359
#: Somigliana constant k [-].
SOMIGLIANA_K = 0.00193185265241
#: First eccentricity squared e² [-].
ECCENTRICITY_SQUARED = 0.00669437999014
#: Semi-major axis a [m].
SEMI_MAJOR_AXIS_M = 6378137.0
#: Semi-minor axis b [m].
SEMI_MINOR_AXIS_M = 6356752.3142


def geocentric_radius_m(latitude_rad: ArrayLike) -> np.ndarray:
    """R_e = a b / √(a² sin² L + b² cos² L), the radius used by the height factor [m]. docs/model.md §4.4."""
    lat = np.asarray(latitude_rad, dtype=float)
    a, b = SEMI_MAJOR_AXIS_M, SEMI_MINOR_AXIS_M
    return a * b / np.sqrt((a * np.sin(lat)) ** 2 + (b * np.cos(lat)) ** 2)


def gravity_ms2(latitude_rad: ArrayLike, altitude_m: ArrayLike) -> np.ndarray:
    """Gravity g = g_e (1 + k sin² L)/√(1 − e² sin² L) · (R_e/(R_e + h))² [m s-2].

    docs/model.md §4.4.

    Parameters
    ----------
    latitude_rad : array_like
        Geodetic latitude L [rad].
    altitude_m : array_like
        Height h above the ellipsoid (mean sea level here) [m].
    """
    sin2 = np.sin(np.asarray(latitude_rad, dtype=float)) ** 2
    surface = GRAVITY_EQUATOR_MS2 * (1.0 + SOMIGLIANA_K * sin2) / np.sqrt(1.0 - ECCENTRICITY_SQUARED * sin2)
    radius = geocentric_radius_m(latitude_rad)
    return surface * (radius / (radius + np.asarray(altitude_m, dtype=float))) ** 2


def meridian_radius_m(latitude_rad: ArrayLike) -> np.ndarray:
    """Meridian radius of curvature R_m = a (1 − e²)/(1 − e² sin² L)^(3/2) [m]. docs/model.md §4.4."""
    sin2 = np.sin(np.asarray(latitude_rad, dtype=float)) ** 2
    return SEMI_MAJOR_AXIS_M * (1.0 - ECCENTRICITY_SQUARED) / (1.0 - ECCENTRICITY_SQUARED * sin2) ** 1.5


def latitude_after_north_rad(latitude0_rad: ArrayLike, north_m: ArrayLike) -> np.ndarray:
    """Latitude after a north displacement x_n, L₀ + x_n/R_m(L₀) [rad]. docs/model.md §4.4.

    R_m is taken at the starting latitude: over the few kilometres of a mission its change is
    below 10⁻⁶ relative.
    """
    lat0 = np.asarray(latitude0_rad, dtype=float)
    return lat0 + np.asarray(north_m, dtype=float) / meridian_radius_m(lat0)
