"""PV chain: cell temperature, efficiency, array output, MPPT loss and net power (docs/model.md §5)."""

from __future__ import annotations

import dataclasses

import numba
import numpy as np
import pvlib
import pytest
from numpy.testing import assert_allclose

from simcore import pv
from simcore.pv import PVParams, load_pv

MONO = load_pv()


def test_default_record_is_the_model_defaults():
    # docs/model.md §5, PV defaults (ours).
    assert dataclasses.astuple(MONO) == (0.22, 0.0041, 25.0, 0.90, 0.2, 0.01, 0.0005)
    assert MONO.replace(eta_ref=0.242).eta_ref == 0.242
    assert MONO.replace(eta_ref=0.242).eta_camber == MONO.eta_camber
    with pytest.raises(ValueError, match="eta_ref"):
        MONO.replace(eta_ref=1.5)
    with pytest.raises(KeyError, match="mono_si"):
        load_pv("no_such_cells")


def test_cell_temperature_by_hand():
    # T_air = 20 °C, I_T = 800 W m-2, V = 12.4 m/s: h = 5.7 + 3.8 · 12.4 = 52.82 W m-2 K-1,
    # T_c = 20 + 0.25 / 52.82 · 800 = 20 + 3.786444 = 23.786444 °C.
    assert_allclose(pv.cell_temperature_c(20.0, 800.0, 12.4), 23.786444, atol=1e-6)
    # Still air: 20 + 0.25 / 5.7 · 800 = 55.087719 °C.
    assert_allclose(pv.cell_temperature_c(20.0, 800.0, 0.0), 55.087719, atol=1e-6)
    assert pv.cell_temperature_c(-5.0, 0.0, 12.4) == -5.0


def test_cell_temperature_is_pvlib_faiman():
    # T_air + 0.25 I/(5.7 + 3.8 V) = T_air + I/(U₀ + U₁ V) with U₀ = 5.7/0.25, U₁ = 3.8/0.25.
    irradiance = np.array([0.0, 150.0, 600.0, 1100.0])
    t_air = np.array([-10.0, 5.0, 18.0, 30.0])
    speed = np.array([0.0, 8.0, 12.4, 20.0])
    expected = pvlib.temperature.faiman(irradiance, t_air, speed, u0=22.8, u1=15.2)
    assert_allclose(pv.cell_temperature_c(t_air, irradiance, speed), expected, rtol=1e-12)


def test_cell_temperature_falls_with_airspeed():
    speeds = np.linspace(0.0, 30.0, 31)
    t_cell = np.array([pv.cell_temperature_c(20.0, 900.0, v) for v in speeds])
    assert np.all(np.diff(t_cell) < 0.0)
    assert np.all(t_cell > 20.0)


def test_efficiency_falls_with_cell_temperature_at_beta():
    # η(T_ref) = η_ref; η(35 °C) = 0.22 (1 − 0.0041 · 10) = 0.21098; slope −η_ref β = −9.02e-4 K-1.
    eta = lambda t: pv.cell_efficiency(MONO.eta_ref, MONO.beta_ref_per_k, MONO.t_ref_c, t)  # noqa: E731
    assert eta(25.0) == 0.22
    assert_allclose(eta(35.0), 0.21098, rtol=1e-12)
    temps = np.linspace(-20.0, 80.0, 11)
    assert_allclose(np.diff(eta(temps)) / np.diff(temps), -0.22 * 0.0041, rtol=1e-9)


def test_solar_power_by_hand():
    # I_T = 800 W m-2, T_air = 20 °C, V = 12.4 m/s, S_PV = 0.3 · 0.42 = 0.126 m2:
    # T_c = 23.786444 °C (above); η_c,T = 0.22 (1 − 0.0041 · (23.786444 − 25)) = 0.22109464;
    # P_solar = 0.90 · 0.22109464 · 0.126 · 800 = 90.72 · 0.22109464 = 20.057705 W.
    p = pv.solar_power_w(800.0, 20.0, 12.4, 0.126, MONO.eta_ref, MONO.beta_ref_per_k, MONO.t_ref_c, MONO.eta_camber)
    assert_allclose(p, 20.057705, atol=1e-6)
    assert pv.solar_power_w(0.0, 20.0, 12.4, 0.126, 0.22, 0.0041, 25.0, 0.9) == 0.0


def test_array_power_is_pvlib_pvwatts():
    # PVWatts: P = I/1000 · P_dc0 (1 + γ (T_c − T_ref)) with P_dc0 = η_c,a η_ref S_PV · 1000 W m-2 and
    # γ = −β_ref is the same linear derating as docs/model.md §5.
    area = 0.126
    irradiance = np.array([50.0, 300.0, 700.0, 1000.0])
    t_cell = np.array([0.0, 20.0, 40.0, 60.0])
    pdc0 = MONO.eta_camber * MONO.eta_ref * area * 1000.0
    expected = pvlib.pvsystem.pvwatts_dc(irradiance, t_cell, pdc0, -MONO.beta_ref_per_k, temp_ref=MONO.t_ref_c)
    eta_cell = pv.cell_efficiency(MONO.eta_ref, MONO.beta_ref_per_k, MONO.t_ref_c, t_cell)
    assert_allclose(pv.array_power_w(MONO.eta_camber, eta_cell, area, irradiance), expected, rtol=1e-12)


def test_mppt_loss():
    a, b, c = MONO.mppt_a_w, MONO.mppt_b, MONO.mppt_c_per_w
    assert pv.mppt_loss_w(0.0, a, b, c) == 0.0
    assert pv.mppt_loss_w(-1.0, a, b, c) == 0.0
    # 10 W: 0.2 + 0.01 · 10 + 0.0005 · 100 = 0.35 W;  40 W: 0.2 + 0.4 + 0.8 = 1.4 W.
    assert_allclose(pv.mppt_loss_w(10.0, a, b, c), 0.35, rtol=1e-12)
    assert_allclose(pv.mppt_loss_w(40.0, a, b, c), 1.4, rtol=1e-12)


def test_net_power():
    # 20 W from the array, 0.6 W MPPT loss, 45 W propulsion, 6 W subsystems: −31.6 W (discharge).
    assert_allclose(pv.net_power_w(20.0, 0.6, 45.0, 6.0), -31.6, rtol=1e-12)
    assert pv.net_power_w(60.0, 2.0, 45.0, 6.0) > 0.0


def test_parameters_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        MONO.eta_ref = 0.3  # type: ignore[misc]
    assert isinstance(MONO, PVParams)


_SCALAR_CASES = [
    (pv.cell_temperature_c, (18.0, 850.0, 12.4)),
    (pv.cell_efficiency, (0.22, 0.0041, 25.0, 41.3)),
    (pv.array_power_w, (0.9, 0.21, 0.126, 850.0)),
    (pv.solar_power_w, (850.0, 18.0, 12.4, 0.126, 0.22, 0.0041, 25.0, 0.9)),
    (pv.mppt_loss_w, (23.0, 0.2, 0.01, 0.0005)),
    (pv.mppt_loss_w, (0.0, 0.2, 0.01, 0.0005)),
    (pv.net_power_w, (23.0, 0.7, 44.0, 6.5)),
]


@pytest.mark.parametrize(("func", "args"), _SCALAR_CASES, ids=lambda c: getattr(c, "__name__", ""))
def test_njit_compiles_and_matches_python(func, args):
    assert_allclose(numba.njit(func)(*args), func(*args), rtol=1e-15)
