"""Clear-sky irradiance, its adjustment and the wing projection (docs/model.md §4.1); the τ climate table."""

from __future__ import annotations

import numpy as np
import pvlib
import pytest
from numpy.testing import assert_allclose

from simcore import clearsky, sun
from simcore.climate import TAU_REFERENCE_DAYS, load_climate


@pytest.fixture(scope="module")
def warsaw():
    return load_climate("warsaw")


def test_extraterrestrial_pins() -> None:
    # n = 365: cos(360°) = 1, I = 1353 · 1.033 = 1397.649 W/m².
    # n = 182: cos(179.507°) = −0.999963, I = 1353 · 0.9670012 = 1308.353 W/m².
    assert_allclose(clearsky.extraterrestrial_normal_wm2([365, 182]), [1397.649, 1308.353], atol=1e-3)


def test_air_mass_is_kasten_young() -> None:
    # Zenith: 1/(1 + 0.50572 · 96.07995^−1.6364) = 1/(1 + 0.50572 · 5.6960e-4) = 0.999712.
    assert_allclose(clearsky.air_mass(0.5 * np.pi), 0.999712, atol=1e-6)
    altitude_deg = np.linspace(0.0, 90.0, 181)
    expected = pvlib.atmosphere.get_relative_airmass(90.0 - altitude_deg, model="kastenyoung1989")
    assert_allclose(clearsky.air_mass(np.deg2rad(altitude_deg)), expected, rtol=1e-10)
    assert np.isnan(clearsky.air_mass(-0.01))


def test_exponent_sets_differ_and_are_pinned() -> None:
    # τ_b = 0.4, τ_d = 2.3:
    # 2009: a_b = 1.219 − 0.043·0.4 − 0.151·2.3 − 0.204·0.92 = 0.66682
    #       a_d = 0.202 + 0.852·0.4 − 0.007·2.3 − 0.357·0.92 = 0.19826
    # 2013: a_b = 1.454 − 0.406·0.4 − 0.268·2.3 + 0.021·0.92 = 0.69452
    #       a_d = 0.507 + 0.205·0.4 − 0.080·2.3 − 0.190·0.92 = 0.23020
    assert_allclose(clearsky.ashrae_exponents(0.4, 2.3, "2009"), (0.66682, 0.19826), atol=1e-10)
    assert_allclose(clearsky.ashrae_exponents(0.4, 2.3, "2013"), (0.69452, 0.23020), atol=1e-10)
    assert_allclose(clearsky.ashrae_exponents(0.4, 2.3, "2017"), clearsky.ashrae_exponents(0.4, 2.3, "2013"))


def test_unknown_edition_is_refused() -> None:
    with pytest.raises(ValueError, match="2005"):
        clearsky.ashrae_exponents(0.4, 2.3, "2005")


def test_optical_depths_on_the_21st_and_between(warsaw) -> None:
    tau_b, tau_d = warsaw.optical_depths(TAU_REFERENCE_DAYS)
    assert_allclose(tau_b, warsaw.tau_b)
    assert_allclose(tau_d, warsaw.tau_d)
    # 21 June is day 172, 21 May day 141.
    assert TAU_REFERENCE_DAYS[5] == 172 and TAU_REFERENCE_DAYS[4] == 141
    # 5 January: 15 of the 31 days from 21 Dec (355) to 21 Jan (21 + 365), wrapping the year.
    tau_b, tau_d = warsaw.optical_depths(5)
    assert_allclose(tau_b, 0.317 + (0.323 - 0.317) * 15 / 31)
    assert_allclose(tau_d, 2.331 + (2.314 - 2.331) * 15 / 31)


def test_climate_record_names_its_edition(warsaw) -> None:
    assert warsaw.edition == "2017"
    assert "Lindenberg" in warsaw.tau_station
    with pytest.raises(ValueError):
        warsaw.tau_b[0] = 1.0


def test_warsaw_sanity_figure(warsaw) -> None:
    # reference/warsaw.md: 15 June (day 166), solar noon, 2013/2017 set: α_e ≈ 61.1°, m ≈ 1.14,
    # DNI ≈ 838 W/m², DHI ≈ 122 W/m². By hand with the model's interpolation:
    # δ = 23.45° sin(360° · 450/365) = 23.3144°, α_e = 90 − (52.2297 − 23.3144) = 61.0847°;
    # m = 1/(0.875341 + 0.50572 · 67.16465^−1.6364) = 1.14174;
    # τ_b = 0.410 − 0.003 · 25/31 = 0.407581, τ_d = 2.267 + 0.033 · 25/31 = 2.293613;
    # a_b = 0.693456, a_d = 0.229457; I = 1353 (1 + 0.033 cos 163.726°) = 1310.141 W/m²;
    # DNI = 1310.141 exp(−0.407581 · 1.14174^0.693456) = 838.04 W/m²,
    # DHI = 1310.141 exp(−2.293613 · 1.14174^0.229457) = 123.16 W/m² (the reference's 122 rounds
    # the intermediate values; it is within 1.2 W/m²).
    lst_noon = 12.0 - sun.equation_of_time_min(166) / 60.0 - (warsaw.longitude_deg - 15.0) / 15.0
    altitude, _ = sun.solar_position(166, lst_noon, warsaw.latitude_deg, warsaw.longitude_deg, 15.0)
    assert_allclose(np.rad2deg(altitude), 61.0847, atol=1e-4)
    assert_allclose(clearsky.air_mass(altitude), 1.14174, atol=1e-5)
    tau_b, tau_d = warsaw.optical_depths(166)
    dni, dhi = clearsky.clear_sky_irradiance(altitude, 166, tau_b, tau_d, warsaw.edition)
    assert_allclose([dni, dhi], [838.04, 123.16], atol=0.02)
    assert_allclose([dni, dhi], [838.0, 122.0], atol=1.5)
    # The 2009 set's exponents differ, hence a different irradiance for the same τ.
    dni_2009, dhi_2009 = clearsky.clear_sky_irradiance(altitude, 166, tau_b, tau_d, "2009")
    assert abs(dni_2009 - dni) > 1.0 and abs(dhi_2009 - dhi) > 1.0


def test_no_irradiance_with_the_sun_down() -> None:
    dni, dhi = clearsky.clear_sky_irradiance(np.deg2rad([-10.0, 0.0, 10.0]), 172, 0.4, 2.3, "2017")
    assert_allclose(dni[:2], 0.0)
    assert_allclose(dhi[:2], 0.0)
    assert dni[2] > 0.0 and dhi[2] > 0.0


def test_sigma_shifted_bias() -> None:
    # ν₀ + α_σ σ: 50 + 2 · 40 = 130 and 10 − 3 · 5 = −5 W/m².
    assert_allclose(clearsky.sigma_shifted_bias([50.0, 10.0], [40.0, 5.0], [2.0, -3.0]), [130.0, -5.0])


def test_adjustment_noise_statistics() -> None:
    # Deviations: σ_b ξ_b and σ_d √0.5 (ξ_d − ξ_b): corr = −σ_b σ_d √0.5 / (σ_b σ_d) = −0.7071 and
    # std of the DHI term = σ_d √0.5 √2 = σ_d. A high sun and large I keep clipping out of it.
    rng = np.random.default_rng(7)
    xi_b, xi_d = rng.standard_normal((2, 400_000))
    dni_hat, dhi_hat = clearsky.adjusted_irradiance(800.0, 120.0, 1.0, 50.0, 10.0, 40.0, 5.0, xi_b, xi_d)
    assert_allclose(np.mean(dni_hat), 850.0, atol=0.5)
    assert_allclose(np.mean(dhi_hat), 130.0, atol=0.1)
    assert_allclose(np.std(dni_hat), 40.0, rtol=0.01)
    assert_allclose(np.std(dhi_hat), 5.0, rtol=0.01)
    assert_allclose(np.corrcoef(dni_hat, dhi_hat)[0, 1], -np.sqrt(0.5), atol=0.005)


def test_adjustment_median_clip_and_night() -> None:
    dni_hat, dhi_hat = clearsky.adjusted_irradiance(
        [800.0, 5.0, 800.0], [120.0, 2.0, 120.0], [1.0, 0.01, -0.1], 50.0, 10.0, 40.0, 5.0, [0.0, -3.0, 0.0], 0.0
    )
    # Median model (ξ = 0): I + ν. Near sunrise with ξ_b = −3: 5 + 50 − 120 < 0 → 0 and the DHI
    # gains 5 √0.5 · 3 = 10.607: 2 + 10 + 10.607. Sun down: 0 whatever the bias.
    assert_allclose(dni_hat, [850.0, 0.0, 0.0])
    assert_allclose(dhi_hat, [130.0, 12.0 + 15.0 * np.sqrt(0.5), 0.0])


def _incidence_by_rotation(altitude, azimuth, phi, theta, psi):
    """cos λ_i from the rotation matrices of docs/model.md §1: wing normal −z_b in NED against the sun vector."""
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    rx = np.array([[1, 0, 0], [0, cf, sf], [0, -sf, cf]])
    ry = np.array([[ct, 0, -st], [0, 1, 0], [st, 0, ct]])
    rz = np.array([[cp, sp, 0], [-sp, cp, 0], [0, 0, 1]])
    normal_ned = (rx @ ry @ rz).T @ np.array([0.0, 0.0, -1.0])
    sun_ned = np.array([np.cos(altitude) * np.cos(azimuth), np.cos(altitude) * np.sin(azimuth), -np.sin(altitude)])
    return normal_ned @ sun_ned


def test_incidence_cosine_matches_rotation_matrices() -> None:
    rng = np.random.default_rng(11)
    angles = rng.uniform([0.0, 0.0, -1.0, -0.6, -np.pi], [1.5, 2 * np.pi, 1.0, 0.6, np.pi], size=(200, 5))
    expected = [_incidence_by_rotation(*row) for row in angles]
    assert_allclose(clearsky.incidence_cosine(*angles.T), expected, atol=1e-12)


def test_incidence_sign_convention() -> None:
    altitude, azimuth = np.deg2rad(30.0), np.deg2rad(90.0)  # sun low in the east
    # Level wings, any heading: cos λ_i = sin α_e.
    headings = np.deg2rad([0.0, 45.0, 200.0])
    assert_allclose(clearsky.incidence_cosine(altitude, azimuth, 0.0, 0.0, headings), 0.5, atol=1e-12)
    # Heading north, banked right (right wing down, toward the east) by 20°: sin(30° + 20°).
    toward = clearsky.incidence_cosine(altitude, azimuth, np.deg2rad(20.0), 0.0, 0.0)
    away = clearsky.incidence_cosine(altitude, azimuth, np.deg2rad(-20.0), 0.0, 0.0)
    assert_allclose(toward, np.sin(np.deg2rad(50.0)), atol=1e-12)
    assert toward > 0.5 > away
    # Heading east toward the sun, nose down by 10°: the wing faces it more, sin(30° + 10°).
    assert_allclose(
        clearsky.incidence_cosine(altitude, azimuth, 0.0, np.deg2rad(-10.0), 0.5 * np.pi),
        np.sin(np.deg2rad(40.0)),
        atol=1e-12,
    )


def test_wing_tilt() -> None:
    tilt = clearsky.wing_tilt_rad(np.deg2rad([0.0, 30.0, 0.0]), np.deg2rad([0.0, 0.0, -20.0]))
    assert_allclose(np.rad2deg(tilt), [0.0, 30.0, 20.0], atol=1e-12)


def test_briegleb_albedo() -> None:
    # Sun at the zenith (cos θ_z = 1): 0.24 · 1.4/1.8 = 0.186667; at the horizon: 0.24 · 1.4 = 0.336;
    # at 30° (cos θ_z = 0.5): 0.24 · 1.4/1.4 = 0.24.
    albedo = clearsky.briegleb_albedo(0.24, 0.4, np.deg2rad([90.0, 0.0, 30.0]))
    assert_allclose(albedo, [0.24 * 1.4 / 1.8, 0.336, 0.24], atol=1e-12)


def test_level_wing_sees_beam_and_diffuse_only() -> None:
    # λ_t = 0: I_T = Î_bn sin α_e + Î_dh, no ground reflection.
    total = clearsky.wing_irradiance_wm2(850.0, 130.0, np.deg2rad(30.0), 2.0, 0.0, 0.0, 1.0, 0.24, 0.4)
    assert_allclose(total, 850.0 * 0.5 + 130.0, atol=1e-10)


def test_banked_wing_by_hand() -> None:
    # Sun at α_e = 30° in the north (α_s = 0), heading east, banked 60° left: the left wing (the
    # north side) is down, so the wing normal leans 60° from the vertical toward the north and
    # points 30° above the northern horizon, straight at the sun: cos λ_i = 1.
    # λ_t = 60°: cos²30° = 0.75, sin²30° = 0.25;
    # α_r = 0.24 · 1.4/(1 + 0.8 · 0.5) = 0.24. I_T = 850 + 130 · 0.75 + 0.24 (850 · 0.5 + 130) · 0.25.
    total = clearsky.wing_irradiance_wm2(
        850.0, 130.0, np.deg2rad(30.0), 0.0, np.deg2rad(-60.0), 0.0, 0.5 * np.pi, 0.24, 0.4
    )
    assert_allclose(total, 850.0 + 97.5 + 0.24 * 555.0 * 0.25, atol=1e-9)


def test_factor_form_equals_term_by_term() -> None:
    rng = np.random.default_rng(5)
    m = 2000
    altitude = rng.uniform(-0.3, 1.5, m)
    azimuth = rng.uniform(0.0, 2.0 * np.pi, m)
    phi, theta, psi = rng.uniform(-1.2, 1.2, m), rng.uniform(-0.5, 0.5, m), rng.uniform(-np.pi, np.pi, m)
    dni_hat, dhi_hat = rng.uniform(0.0, 1000.0, m), rng.uniform(0.0, 300.0, m)
    dni_hat, dhi_hat = np.where(altitude > 0, dni_hat, 0.0), np.where(altitude > 0, dhi_hat, 0.0)
    f_dni, f_dhi = clearsky.wing_irradiance_factors(altitude, azimuth, phi, theta, psi, 0.24, 0.4)
    direct = clearsky.wing_irradiance_wm2(dni_hat, dhi_hat, altitude, azimuth, phi, theta, psi, 0.24, 0.4)
    assert_allclose(f_dni * dni_hat + f_dhi * dhi_hat, direct, rtol=1e-12, atol=1e-9)
    # The sample covers the branches: wings facing away from the sun, and the sun down.
    cos_i = clearsky.incidence_cosine(altitude, azimuth, phi, theta, psi)
    assert np.any((cos_i < 0.0) & (altitude > 0.0)) and np.any(altitude <= 0.0)
    assert np.all(f_dni[altitude <= 0.0] == 0.0) and np.all(f_dhi[altitude <= 0.0] == 0.0)


@pytest.mark.parametrize("model", ["ashrae", "ineichen"])
def test_the_day_constants_given_once_give_the_clear_sky_computed_every_time(model):
    # The reference engine takes a day's τ (or Linke turbidity) once and passes it with every step.
    from simcore.montecarlo import setup_for
    from simcore.schemas.mission_request import MissionRequest

    setup = setup_for(MissionRequest().with_overrides(irradiance={"model": model}))
    altitude = np.radians(np.array([5.0, 30.0, 61.0]))
    for day in (1, 196, 366):
        constants = setup.clear_sky_day_constants(day)
        assert len(constants) == (1 if model == "ineichen" else 2)
        given = setup.clear_sky_irradiance(altitude, day, None, constants)
        computed = setup.clear_sky_irradiance(altitude, day)
        for a, b in zip(given, computed, strict=True):
            np.testing.assert_array_equal(a, b)
            assert np.all(a >= 0.0) and np.any(a > 0.0)
