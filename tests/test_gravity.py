"""WGS-84 normal gravity and the latitude update (docs/model.md §4.4)."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose

from simcore import gravity


def test_gravity_on_the_ellipsoid() -> None:
    # Equator: g_e = 9.7803253359. Pole: g_e (1 + k)/√(1 − e²) = 9.8321849379 (WGS-84 g_p).
    # 45°: g_e (1 + k/2)/√(1 − e²/2) = 9.7803253359 · 1.0009659263/0.9983250022 = 9.8061977694.
    latitudes = np.deg2rad([0.0, 45.0, 90.0])
    assert_allclose(gravity.gravity_ms2(latitudes, 0.0), [9.7803253359, 9.8061977694, 9.8321849379], atol=1e-10)


def test_height_factor() -> None:
    # Equator, 1000 m: R_e = a, (6378137/6379137)² = 0.9996865025, g = 9.7772592288.
    assert_allclose(gravity.gravity_ms2(0.0, 1000.0), 9.7772592288, atol=1e-10)
    # Pole: R_e = b.
    assert_allclose(gravity.geocentric_radius_m(np.deg2rad([0.0, 90.0])), [6378137.0, 6356752.3142], atol=1e-6)
    # About −3.09e-6 s⁻² per metre near the ground, the free-air gradient.
    gradient = np.diff(gravity.gravity_ms2(np.deg2rad(52.2297), [0.0, 100.0]))[0] / 100.0
    assert_allclose(gradient, -3.09e-6, rtol=0.01)


def test_meridian_radius() -> None:
    # Equator a (1 − e²) = 6335439.327 m; pole a/√(1 − e²) = 6399593.626 m; Warsaw:
    # sin² 52.2297° = 0.62484695, 1 − e² sin² L = 0.99581704, R_m = 6375399.556 m.
    radii = gravity.meridian_radius_m(np.deg2rad([0.0, 90.0, 52.2297]))
    assert_allclose(radii, [6335439.327, 6399593.626, 6375399.556], atol=1e-3)


def test_latitude_after_one_km_north() -> None:
    # ΔL = 1000/6375399.556 rad = 0.0089870°: 111.27 km per degree of latitude at Warsaw.
    lat0 = np.deg2rad(52.2297)
    delta_deg = np.rad2deg(gravity.latitude_after_north_rad(lat0, 1000.0) - lat0)
    assert_allclose(delta_deg, 0.0089870, atol=1e-7)
    assert_allclose(delta_deg, 1.0 / 111.2, rtol=1e-3)
    # Southward is the mirror, and an array of displacements maps sample by sample.
    north = np.array([-1000.0, 0.0, 1000.0])
    assert_allclose(np.rad2deg(gravity.latitude_after_north_rad(lat0, north) - lat0), [-delta_deg, 0.0, delta_deg])
