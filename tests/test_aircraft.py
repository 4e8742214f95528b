"""The aircraft record, the drag-polar fit and the propeller model (docs/model.md §1)."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

from simcore.aircraft import propulsion
from simcore.aircraft.model import fit_drag_polar, load_aircraft, read_polar
from simcore.autopilot.gains import AutopilotGains
from simcore.data import load_record, record_path


@pytest.fixture(scope="module")
def cularis():
    return load_aircraft("cularis")


def test_record_geometry_and_symmetry(cularis):
    geo = cularis.geometry
    assert (geo.wingspan_m, geo.length_m, geo.wing_area_m2, geo.mean_chord_m) == (2.6, 1.14, 0.42, 0.163)
    inertia = cularis.mass.inertia_kgm2
    assert_allclose(inertia, inertia.T)
    # I_xy = I_yz = 0 by symmetry; I_O positive definite.
    assert inertia[0, 1] == inertia[1, 2] == 0.0
    assert np.all(np.linalg.eigvalsh(inertia) > 0.0)
    assert cularis.propeller.pitch_ratio == pytest.approx(0.1397 / 0.3048)
    assert (cularis.propeller.eta_motor, cularis.propeller.eta_esc) == (0.80, 0.95)


def test_calibration_table_is_present_for_the_energy_calibration():
    table = load_record("aircraft", "cularis")["calibration"]
    assert set(table) == {"subsystem_power_w", "pv_efficiency_product"}


def test_polar_fit_recovers_known_coefficients():
    alpha = np.radians(np.arange(-4.0, 11.0))
    truth = (0.031, 0.012, 0.9)
    cd = truth[0] + truth[1] * alpha + truth[2] * alpha**2
    assert_allclose(fit_drag_polar(alpha, cd), truth, rtol=1e-10)


def test_polar_fit_matches_numpy_polyfit_on_noisy_data():
    rng = np.random.default_rng(7)
    alpha = np.radians(np.linspace(-5.0, 12.0, 40))
    cd = 0.03 + 0.02 * alpha + 0.8 * alpha**2 + 2.0 * alpha**4 + rng.normal(0.0, 5e-4, alpha.size)
    c2, c1, c0 = np.polyfit(alpha, cd, 2)
    assert_allclose(fit_drag_polar(alpha, cd), (c0, c1, c2), rtol=1e-9)


def test_polar_fit_needs_three_angles():
    with pytest.raises(ValueError, match="3 distinct"):
        fit_drag_polar([0.0, 0.1, 0.1], [0.03, 0.04, 0.04])


def test_loader_fits_the_shipped_polar_table(cularis):
    alpha_deg, cd = read_polar(record_path("aircraft", "cularis").parent / "cularis_polar.csv")
    c2, c1, c0 = np.polyfit(np.radians(alpha_deg), cd, 2)
    drag = cularis.aero.drag
    assert_allclose((drag.c0, drag.alpha, drag.alpha2), (c0, c1, c2), rtol=1e-9)


def test_read_polar_accepts_an_xflr5_export(tmp_path):
    text = """xflr5 v6.61

 Plane name :        Cularis
 Polar name :        T1-12.4 m/s-VLM2

 Freestream speed :  12.400 m/s

   alpha      Beta       CL          CDi        CDv        CD         CY         Cl         Cm         Cn
 _________  ________   ________   ________   ________   ________   ________   ________   ________   ________
  -2.000     0.000    -0.0020     0.0003     0.0392     0.0395     0.0000     0.0000     0.0350     0.0000
   0.000     0.000     0.1900     0.0010     0.0382     0.0392     0.0000     0.0000     0.0200     0.0000
   4.000     0.000     0.5740     0.0090     0.0351     0.0441     0.0000     0.0000    -0.0320     0.0000
"""
    path = tmp_path / "T1.txt"
    path.write_text(text)
    alpha_deg, cd = read_polar(path)
    assert_allclose(alpha_deg, [-2.0, 0.0, 4.0])
    assert_allclose(cd, [0.0395, 0.0392, 0.0441])


def test_flight_fingerprint_follows_the_flight_data(cularis):
    heavier = dataclasses.replace(cularis, mass=dataclasses.replace(cularis.mass, mass_kg=2.2))
    assert heavier.flight_fingerprint() != cularis.flight_fingerprint()
    assert load_aircraft("cularis").flight_fingerprint() == cularis.flight_fingerprint()


def test_autopilot_angles_are_read_in_degrees(cularis):
    record = load_record("aircraft", "cularis")["autopilot"]
    assert cularis.autopilot.heading.output_limit == pytest.approx(math.radians(record["heading"]["output_limit_deg"]))
    assert cularis.autopilot.engine.maximum == record["engine"]["maximum"]
    broken = {**record, "heading": {**record["heading"], "kq": 1.0}}
    with pytest.raises(KeyError, match="kq"):
        AutopilotGains.from_record(broken)


# Propeller: β_p = 0.1397/0.3048 = 0.458333; at J = 0.5 term by term (docs/model.md §1)
#   C_T = 0.02791 − 0.032715 + 0.054390 + 0.057420 − 0.027779 − 0.05876 + 0.00263 + 0.021401 = 0.044497
#   C_P = 0.01813 + 0.001715 − 0.028499 + 0.075020 − 0.022890 − 0.030875 + 0.017300 = 0.029901
# With ρ = 1.2, n = 80 rev/s (4800 rpm) and V = J n D = 12.192 m/s:
#   T = ρ n² D⁴ C_T = 1.2 · 6400 · 0.0086310 · 0.044497 = 2.9495 N
#   P_shaft = ρ n³ D⁵ C_P = 1.2 · 512000 · 0.0026307 · 0.029901 = 48.329 W, P_P = P_shaft/(0.8 · 0.95) = 63.590 W
def test_propeller_at_a_hand_computed_advance_ratio(cularis):
    prop = cularis.propeller
    c_t, c_p = propulsion.propeller_coefficients(0.5, prop.pitch_ratio, prop)
    assert_allclose((c_t, c_p), (0.044497, 0.029901), atol=2e-6)
    airspeed = 0.5 * 80.0 * prop.diameter_m
    assert_allclose(propulsion.thrust_n(1.2, 4800.0, airspeed, prop), 2.9495, rtol=1e-4)
    assert_allclose(propulsion.shaft_power_w(1.2, 4800.0, airspeed, prop), 48.329, rtol=1e-4)
    assert_allclose(propulsion.electrical_power_w(1.2, 4800.0, airspeed, prop, 0.8, 0.95), 63.590, rtol=1e-4)


def test_negative_coefficients_are_clamped_and_reported(cularis):
    prop = cularis.propeller
    # At J = 0.9 both regressions are negative (windmilling): C_T = −0.0527, C_P = −0.0240.
    notes: list[str] = []
    c_t, c_p = propulsion.propeller_coefficients(np.array([0.5, 0.9]), prop.pitch_ratio, prop, notes)
    assert c_t[1] == 0.0 and c_p[1] == 0.0 and c_t[0] > 0.0
    assert len(notes) == 2 and "C_T < 0 clamped" in notes[0] and "C_P < 0 clamped" in notes[1]
    with pytest.warns(propulsion.PropellerRangeWarning, match="clamped"):
        propulsion.propeller_coefficients(0.9, prop.pitch_ratio, prop)


def test_far_outside_the_range_the_cubic_does_not_make_thrust(cularis):
    prop = cularis.propeller
    # The C_T cubic turns positive again near J ≈ 7.6; beyond advance_ratio_max it is held at its bound.
    raw = propulsion.regression_value(propulsion.regression_vector(prop.thrust), 10.0, prop.pitch_ratio)
    assert raw > 0.0
    notes: list[str] = []
    assert propulsion.thrust_n(1.2, 100.0, 12.4, prop, notes) == 0.0
    # 100 rpm at 12.4 m/s: J = 12.4 / (100/60 · 0.3048) = 24.409, held at advance_ratio_max = 1.
    assert notes[0].startswith("propeller advance ratio J above advance_ratio_max = 1 clamped to it")
    assert "in 1 point(s) at J = 24.409" in notes[0]
    assert "C_T < 0 clamped to 0" in notes[1] and "C_P < 0 clamped to 0" in notes[2]


def test_an_advance_ratio_beyond_the_bound_is_reported_even_without_a_negative_coefficient(cularis):
    # An aircraft whose regression is trusted only up to J = 0.5: at J = 0.6 the coefficients are
    # those at J = 0.5 (C_T = 0.044497 > 0, C_P = 0.029901 > 0, hand-computed above), and the clamp of J is reported.
    prop = dataclasses.replace(cularis.propeller, advance_ratio_max=0.5)
    notes: list[str] = []
    c_t, c_p = propulsion.propeller_coefficients(np.array([0.4, 0.6, 0.7]), prop.pitch_ratio, prop, notes)
    assert_allclose((c_t[1], c_p[1]), (0.044497, 0.029901), atol=2e-6)
    assert c_t[1] == c_t[2] and c_p[1] == c_p[2]
    assert notes == [
        "propeller advance ratio J above advance_ratio_max = 0.5 clamped to it for C_T and C_P "
        "in 2 point(s) at J = 0.600…0.700, outside the regression's range"
    ]
    with pytest.warns(propulsion.PropellerRangeWarning, match="advance ratio J above advance_ratio_max"):
        propulsion.propeller_coefficients(0.6, prop.pitch_ratio, prop)


def test_stopped_propeller_makes_no_thrust_and_draws_no_power(cularis):
    prop = cularis.propeller
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert propulsion.thrust_n(1.2, 0.0, 12.4, prop) == 0.0
        assert propulsion.electrical_power_w(1.2, 0.0, 12.4, prop, 0.8, 0.95) == 0.0
