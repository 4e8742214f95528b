"""International Standard Atmosphere, troposphere (docs/model.md §4.3)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from simcore import atmosphere


def test_geopotential_altitude() -> None:
    # 6356766 · 1000/(6356766 + 1000) = 999.84271 m.
    assert_allclose(atmosphere.geopotential_altitude_m([0.0, 1000.0]), [0.0, 999.84271], atol=1e-5)


def test_sea_level_and_reference_density() -> None:
    temperature, pressure, density = atmosphere.isa(0.0)
    assert_allclose([temperature, pressure, density], [288.15, 101325.0, 1.2250], atol=1e-4)
    # ρ₀ = 101325/(287.05287 · 288.15) = 1.225000 kg/m³.
    assert_allclose(atmosphere.RHO0, 1.225, atol=1e-6)


@pytest.mark.parametrize(
    ("h_m", "t_k", "p_pa", "rho"),
    [
        (1000.0, 281.651, 89876.0, 1.1117),
        (2000.0, 275.154, 79501.0, 1.0066),
        (5000.0, 255.676, 54048.0, 0.73643),
        (11000.0, 216.774, 22700.0, 0.36480),
    ],
)
def test_against_us_standard_atmosphere_1976(h_m: float, t_k: float, p_pa: float, rho: float) -> None:
    # U.S. Standard Atmosphere 1976, Table I (geometric altitude), printed to 5–6 digits.
    temperature, pressure, density = atmosphere.isa(h_m)
    assert_allclose(temperature, t_k, atol=1e-3)
    assert_allclose(pressure, p_pa, rtol=2e-5)
    assert_allclose(density, rho, rtol=5e-5)


def test_density_function_and_vectorisation() -> None:
    heights = np.array([[0.0, 100.0], [206.0, 3000.0]])
    assert_allclose(atmosphere.density_kgm3(heights), atmosphere.isa(heights)[2])
    assert atmosphere.density_kgm3(heights).shape == (2, 2)
    assert np.all(np.diff(atmosphere.density_kgm3(np.linspace(0.0, 9000.0, 50))) < 0.0)


def test_above_the_tropopause_is_refused() -> None:
    with pytest.raises(ValueError, match="troposphere"):
        atmosphere.isa(11100.0)
