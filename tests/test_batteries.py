"""Battery packs of aircraft records (simcore/records/battery_pack.py): the datasheet fit, the cell library,
generic packs and the plausibility refusals (docs/model.md §5)."""

import dataclasses
import json
import math

import numpy as np
import pytest
from pydantic import ValidationError
from scipy import optimize

from simcore import battery
from simcore.aircraft.performance import PerformanceRecord
from simcore.battery import BatteryParams, terminal_voltage_v
from simcore.records import aircraft as records
from simcore.records import battery_pack as batteries
from sortie.cli import main

#: An NCA-like cell read at 1 C (the extraction of Tremblay's 2007 model missed its nominal point by 2.29 V).
NCA_1C = {
    "full_voltage_v": 4.2,
    "exponential_voltage_v": 3.9,
    "exponential_capacity_ah": 0.3,
    "nominal_voltage_v": 3.5,
    "nominal_capacity_ah": 2.8,
    "capacity_ah": 3.2,
    "r_ohm": 0.03,
    "current_a": 3.2,
}
#: The LiFePO₄ points the generic LiFePO₄ pack used to take (the 2007 extraction missed them by 233 mV).
LIFEPO4_0P2C = {
    "full_voltage_v": 3.45,
    "exponential_voltage_v": 3.32,
    "exponential_capacity_ah": 0.125,
    "nominal_voltage_v": 3.2,
    "nominal_capacity_ah": 2.25,
    "capacity_ah": 2.5,
    "r_ohm": 0.008,
    "current_a": 0.5,
    "charge_voltage_v": 3.6,
}
#: Worked examples of datasheet extraction published with the model's Simulink implementation
#: (MathWorks, Simscape Electrical "Battery" block documentation): the Panasonic HHR650D (NiMH,
#: 1.3 A) and the A123 ANR26650M1 (LiFePO₄, 1 C) datasheets.
PANASONIC_HHR650D = {
    "full_voltage_v": 1.39,
    "exponential_voltage_v": 1.28,
    "exponential_capacity_ah": 1.3,
    "nominal_voltage_v": 1.18,
    "nominal_capacity_ah": 6.25,
    "capacity_ah": 7.0,
    "r_ohm": 0.002,
    "current_a": 1.3,
}
POINT_SETS = {
    "nca-1c": NCA_1C,
    "nca-0.2c": {**NCA_1C, "current_a": 0.64},
    "lifepo4-0.2c": LIFEPO4_0P2C,
    "hhr650d": PANASONIC_HHR650D,
    **{name: batteries.cell_points(name).model_dump(exclude_none=True) for name in batteries.cell_library()},
}


def _simulated_curve(params: BatteryParams, current_a: float, it_stop_ah: float, dt_s: float = 1.0):
    """Drive the engines' battery_step at a constant current from a full, settled pack (i* = i)."""
    it, i_star, integral = 0.0, current_a, 0.0
    volt = terminal_voltage_v(
        it, i_star, current_a, params.e0_v, params.k_v_per_ah, params.capacity_ah, params.a_v, params.b_per_ah,
        params.r_ohm,
    )  # fmt: skip
    its, volts = [0.0], [volt]
    while it < it_stop_ah:
        power = -current_a * volt * params.eta_charge  # i_cmd = i exactly
        it, i_star, integral, volt, _ = battery.battery_step(
            it, i_star, integral, volt, power, dt_s, *params.step_args()
        )
        its.append(it)
        volts.append(volt)
    return np.array(its), np.array(volts)


@pytest.mark.parametrize("name", sorted(POINT_SETS))
def test_the_fit_passes_through_its_points_on_the_simulated_curve(name):
    points = batteries.DatasheetPoints(**POINT_SETS[name])
    params = batteries.fit_tremblay(points).params()
    its, volts = _simulated_curve(params, points.current_a, points.nominal_capacity_ah + 0.01 * points.capacity_ah)
    for it, v in points.points:
        assert np.interp(it, its, volts) == pytest.approx(v, abs=0.020), f"{name}: point at {it} Ah"
    # and the settled curve through them exactly
    assert max(map(abs, batteries.fit_residuals_mv(points, batteries.fit_tremblay(points)))) < 1e-6


def _closed_form(it, i, e0, k, a, b, q, r):
    """The 2009 discharge curve at i* = i, written out independently of simcore.battery."""
    return e0 - r * i - k * q / (q - it) * (it + i) + a * np.exp(-b * it)


def test_the_fit_agrees_with_a_least_squares_fit_of_the_written_out_equation():
    # scipy's least squares on the written-out curve, from a start far off, lands on the same parameters.
    p = batteries.DatasheetPoints(**NCA_1C)
    b = 3.0 / p.exponential_capacity_ah
    its = np.array([it for it, _ in p.points])
    volts = np.array([v for _, v in p.points])

    def residual(x):
        return _closed_form(its, p.current_a, x[0], x[1], x[2], b, p.capacity_ah, p.r_ohm) - volts

    solution = optimize.least_squares(residual, [3.0, 0.1, 0.1], xtol=1e-14, ftol=1e-14, gtol=1e-14).x
    fit = batteries.fit_tremblay(p)
    np.testing.assert_allclose([fit.e0_v, fit.k_v_per_ah, fit.a_v], solution, rtol=1e-8)
    assert fit.b_per_ah == pytest.approx(10.0) and fit.r_ohm == 0.03 and fit.v_max_v == 4.2


def test_the_published_a123_example_by_hand():
    # MathWorks' A123 ANR26650M1 points at 1 C (2.3 A, R = 10 mΩ): B = 3/0.23 Ah; the three points
    # V = E₀ − 0.023 − K f(it) + A g(it), f = Q/(Q − it)(it + i), g = e^(−B it), solved by elimination:
    # 0.3 = K (f₁ − f₀) + A (1 − e⁻³),  0.18 = K (f₂ − f₁) + A (e⁻³ − e^(−27)).
    q, i, b = 2.3, 2.3, 3.0 / 0.23
    f = [q / (q - it) * (it + i) for it in (0.0, 0.23, 2.07)]
    g = [math.exp(-b * it) for it in (0.0, 0.23, 2.07)]
    k, a = np.linalg.solve([[f[1] - f[0], g[0] - g[1]], [f[2] - f[1], g[1] - g[2]]], [0.3, 0.18])
    e0 = 3.22 + 0.023 + k * f[2] - a * g[2]
    fit = batteries.fit_tremblay(batteries.cell_points("anr26650m1"))
    np.testing.assert_allclose([fit.e0_v, fit.k_v_per_ah, fit.a_v, fit.b_per_ah], [e0, k, a, b], rtol=1e-10)
    np.testing.assert_allclose([e0, k, a], [3.4187, 0.004020, 0.31356], atol=1e-4)


def test_points_no_curve_of_the_model_passes_are_refused():
    # A nominal zone flatter than the tail of the exponential zone: K would be negative.
    flat = {**NCA_1C, "exponential_voltage_v": 3.6, "nominal_voltage_v": 3.599}
    with pytest.raises(batteries.FitError, match="no discharge curve"):
        batteries.fit_tremblay(batteries.DatasheetPoints(**flat))
    with pytest.raises(ValidationError, match="full_voltage_v > exponential_voltage_v"):
        batteries.DatasheetPoints(**{**NCA_1C, "exponential_voltage_v": 4.3})


def test_sortie_battery_fit(tmp_path, capsys):
    path = tmp_path / "cell.json"
    path.write_text(json.dumps(NCA_1C))
    assert main(["battery", "fit", str(path)]) == 0
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    batteries.TremblayPack.model_validate(out)  # ready to paste as a battery block
    assert out["tremblay"]["b_per_ah"] == pytest.approx(10.0)
    assert "passes the points within 0.000 mV" in captured.err
    path.write_text(json.dumps({**NCA_1C, "capacity_ah": -1}))
    assert main(["battery", "fit", str(path)]) == 2
    path.write_text(json.dumps({**NCA_1C, "exponential_voltage_v": 3.6, "nominal_voltage_v": 3.599}))
    assert main(["battery", "fit", str(path)]) == 2
    assert "no discharge curve" in capsys.readouterr().err


def test_the_library_is_sourced_cells_named_in_any_case(capsys):
    assert sorted(batteries.cell_library()) == ["anr26650m1", "cgr18650da"]
    for entry in batteries.cell_library().values():
        assert entry["source"] and entry["chemistry"] in batteries.CELL_NOMINAL_V
    assert batteries.CellPack(cell="CGR18650DA", series=1).cell == "cgr18650da"
    with pytest.raises(ValidationError, match="unknown cell 'ncr18650b'; allowed: anr26650m1, cgr18650da"):
        batteries.CellPack(cell="ncr18650b", series=1)
    # two cells are two curves, not one curve scaled
    a, c = batteries.cell_params("anr26650m1"), batteries.cell_params("cgr18650da")
    assert a.b_per_ah * a.capacity_ah != pytest.approx(c.b_per_ah * c.capacity_ah, rel=0.5)
    assert main(["battery", "cells", "Anr26650M1", "--json"]) == 0
    shown = json.loads(capsys.readouterr().out)
    assert shown["name"] == "anr26650m1" and shown["datasheet_points"]["current_a"] == 2.3
    assert max(map(abs, shown["fit_residuals_mv"])) < 1e-6
    assert main(["battery", "cells"]) == 0
    listing = capsys.readouterr().out
    assert "cgr18650da" in listing and "Wh at 0.2 C" in listing
    assert main(["battery", "cells", "aa-alkaline"]) == 2


def test_a_pack_of_library_cells():
    # 6S2P Panasonic CGR18650DA: 6 × 4.2 V charge, 2 × 2.33 Ah, 6/2 × 83 mΩ
    pack = batteries.pack_params(batteries.CellPack(cell="cgr18650da", series=6, parallel=2))
    np.testing.assert_allclose([pack.v_max_v, pack.capacity_ah, pack.r_ohm], [25.2, 4.66, 0.249], rtol=1e-12)
    cell = batteries.cell_params("cgr18650da")
    np.testing.assert_allclose(pack.e0_v, 6 * cell.e0_v, rtol=1e-12)
    assert batteries.pack_energy_wh(batteries.CellPack(cell="cgr18650da", series=6, parallel=2)) == pytest.approx(
        12 * batteries.cell_usable_energy_wh("cgr18650da")
    )


def _delivered_wh(params: BatteryParams, cutoff_v: float, soc_window=(1.0, 0.0), dt_s: float = 5.0) -> float:
    """Energy delivered at 0.2 C by the engines' battery_step between two SOCs or down to the cut-off [Wh]."""
    current = 0.2 * params.capacity_ah
    it, i_star, integral = (1.0 - soc_window[0]) * params.capacity_ah, 0.0, 0.0
    volt = terminal_voltage_v(
        it, 0.0, 0.0, params.e0_v, params.k_v_per_ah, params.capacity_ah, params.a_v, params.b_per_ah, params.r_ohm
    )
    energy = 0.0
    while battery.state_of_charge(it, params.capacity_ah, params.ageing) > soc_window[1]:
        it, i_star, integral, volt, i = battery.battery_step(
            it, i_star, integral, volt, -current * volt * params.eta_charge, dt_s, *params.step_args()
        )
        if volt <= cutoff_v:
            break
        energy += volt * i * dt_s / 3600.0
    return energy


@pytest.mark.parametrize(
    ("chemistry", "energy_wh", "voltage_v", "cutoff_per_cell_v"),
    [("li-ion", 732.0, 21.6, 3.0), ("lipo", 100.0, 22.2, 3.0), ("lifepo4", 320.0, 12.8, 2.0)],
)
def test_a_generic_pack_delivers_its_nominal_energy_at_0p2c(chemistry, energy_wh, voltage_v, cutoff_per_cell_v):
    # Simulated with the engines' battery step (filter and all), full to the cut-off: within 1 %; and
    # between 70 % and 15 % SOC, the mission's window, within 5 % of 55 % of the nominal energy.
    spec = batteries.GenericPack(chemistry=chemistry, energy_wh=energy_wh, nominal_voltage_v=voltage_v)
    pack = batteries.generic_pack(spec)
    series = batteries.series_cells(chemistry, voltage_v)
    assert _delivered_wh(pack, series * cutoff_per_cell_v) == pytest.approx(energy_wh, rel=0.01)
    assert _delivered_wh(pack, 0.0, (0.7, 0.15)) == pytest.approx(0.55 * energy_wh, rel=0.05)


def test_a_generic_lifepo4_pack_has_the_flat_plateau():
    pack = batteries.generic_pack(batteries.GenericPack(chemistry="lifepo4", energy_wh=320.0, nominal_voltage_v=12.8))
    assert pack.v_max_v == pytest.approx(14.4)  # 4 × 3.6 V

    def cell_v(soc: float) -> float:
        return float(batteries.curve_voltage_v((1.0 - soc) * pack.capacity_ah, 0.2 * pack.capacity_ah, pack)) / 4

    assert 3.2 < cell_v(0.5) < 3.45  # the A123 plateau at 0.2 C
    assert cell_v(0.8) - cell_v(0.3) < 0.15  # flat between 80 % and 30 %


def test_a_pack_below_one_cell_is_refused():
    # It used to count one cell at the cell's voltage: 732 Wh at 1 V became 2,700 Wh.
    with pytest.raises(ValidationError, match=r"nominal_voltage_v \(1 V\) is below one li-ion cell's 3.6 V"):
        batteries.GenericPack(chemistry="li-ion", energy_wh=732.0, nominal_voltage_v=1.0)
    batteries.GenericPack(chemistry="lifepo4", energy_wh=10.0, nominal_voltage_v=3.2)


STUDY = {
    "capacity_ah": 3.195, "e0_v": 12.036, "k_v_per_ah": 0.03438, "a_v": 0.58448, "b_per_ah": 20.354,
    "r_ohm": 0.037, "v_max_v": 12.6,
}  # fmt: skip


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"e0_v": 1e300}, "less than or equal to 1000"),
        ({"e0_v": math.inf}, "finite number"),
        ({"k_v_per_ah": math.nan}, "finite number"),
        ({"a_v": 7.0}, "a_v .* is half of e0_v"),
        ({"k_v_per_ah": 2.0}, "polarisation at half charge"),
        ({"r_ohm": 3.0}, "1 C resistive drop"),
        ({"b_per_ah": 0.1}, "exponential zone must end within the pack"),
        ({"v_max_v": 42.0}, "more than 25 % from the full pack's rest voltage"),
        ({"kp_a_per_v": 27.1}, r"kp_a_per_v · r_ohm = 1.003: the CV controller's one-step loop gain must stay below 1"),
    ],
)
def test_absurd_tremblay_parameters_are_refused(change, message):
    batteries.TremblayParams(**STUDY)  # the study's pack passes
    with pytest.raises(ValidationError, match=message):
        batteries.TremblayParams(**{**STUDY, **change})


ATLANTIKSOLAR = records.performance_record("atlantiksolar").model_dump(mode="json")


def _cv_currents(pack: BatteryParams, surplus_w: float, dt_s: float, seconds: float) -> np.ndarray:
    """The battery current of each step of a pack charged at a constant surplus from SOC 0.95 (docs/model.md §5)."""
    it, i_star, integral, v = battery.initial_state(pack, 0.95)
    currents = []
    for _ in range(round(seconds / dt_s)):
        it, i_star, integral, v, i = battery.battery_step(it, i_star, integral, v, surplus_w, dt_s, *pack.step_args())
        currents.append(i)
    return np.array(currents)


def test_every_pack_gets_the_studys_cv_loop_gain_and_its_charger_settles():
    study = battery.load_battery()
    assert batteries.stable_cv_gains(study.r_ohm) == pytest.approx((study.kp_a_per_v, study.ki_a_per_vs), rel=1e-12)
    atlantiksolar = batteries.pack_params(records.performance_record("atlantiksolar").battery)
    packs = [batteries.cell_params(name) for name in batteries.cell_library()] + [atlantiksolar]
    for pack in packs:
        assert pack.kp_a_per_v * pack.r_ohm == pytest.approx(study.kp_a_per_v * study.r_ohm, rel=1e-12)
        assert pack.ki_a_per_vs / pack.kp_a_per_v == pytest.approx(study.ki_a_per_vs / study.kp_a_per_v, rel=1e-12)
    # The AtlantikSolar pack (83 mΩ cells) in its CV phase at a 200 W surplus: the current settles and
    # tapers at 1 s and at 0.1 s steps. With the charger the 3S study's pack has per cell (K_p = 82 A/V,
    # K_p R_b = 2.9) it swung between 0 and the commanded charge at every step.
    for dt_s in (1.0, 0.1):
        settled = _cv_currents(atlantiksolar, 200.0, dt_s, 300.0)[round(120.0 / dt_s) :]
        assert np.all(settled < 0.0) and np.all(settled > -10.0)  # always charging, under the command
        assert np.max(np.abs(np.diff(settled))) < 0.1 * dt_s  # no swing from step to step [A]
        assert np.all(np.diff(settled) > -1e-9)  # the charge current only tapers
    swinging = dataclasses.replace(atlantiksolar, kp_a_per_v=82.11, ki_a_per_vs=3.079)
    assert np.max(np.abs(np.diff(_cv_currents(swinging, 200.0, 1.0, 300.0)[120:]))) > 1.0


def test_a_tremblay_pack_without_cv_gains_takes_the_studys_loop_gain():
    pack = batteries.TremblayPack(tremblay=batteries.TremblayParams(**{**STUDY, "r_ohm": 0.074}))
    params = batteries.pack_params(pack)
    assert params.kp_a_per_v == pytest.approx(8.0) and params.ki_a_per_vs == pytest.approx(0.3)
    given = batteries.TremblayParams(**{**STUDY, "kp_a_per_v": 5.0, "ki_a_per_vs": 0.1})
    assert batteries.pack_params(batteries.TremblayPack(tremblay=given)).kp_a_per_v == 5.0
    assert batteries.pack_params(batteries.TremblayPack(tremblay=given)).ki_a_per_vs == 0.1


def test_a_curve_that_never_reaches_its_cut_off_delivers_its_capacity():
    # A vanishing polarisation constant: the curve stays above ¾ E₀ to the last ampere-hour.
    params = batteries.TremblayParams(**{**STUDY, "k_v_per_ah": 1e-30})
    energy = batteries.pack_energy_wh(batteries.TremblayPack(tremblay=params))
    assert 3.195 * 12.0 < energy < 3.195 * 12.7


def test_a_pack_above_the_best_cells_known_is_refused():
    # 732 Wh in a 6.92 kg aircraft is 106 Wh per kilogram of aircraft; 5 kWh would be 723.
    PerformanceRecord.model_validate(ATLANTIKSOLAR)
    heavy = {**ATLANTIKSOLAR, "battery": {**ATLANTIKSOLAR["battery"], "energy_wh": 5000.0}}
    with pytest.raises(ValidationError, match="723 Wh/kg, above the 500 Wh/kg of the best cells known"):
        PerformanceRecord.model_validate(heavy)
    with pytest.raises(ValidationError, match="above the 500 Wh/kg"):
        batteries.GenericPack(chemistry="li-ion", energy_wh=732.0, nominal_voltage_v=21.6, mass_kg=1.2)
    over = {**ATLANTIKSOLAR, "battery": {**ATLANTIKSOLAR["battery"], "mass_kg": 8.0}}
    with pytest.raises(ValidationError, match="more than the aircraft's mass_kg"):
        PerformanceRecord.model_validate(over)
    many_cells = {**ATLANTIKSOLAR, "battery": {"cell": "cgr18650da", "series": 400, "parallel": 400}}
    with pytest.raises(ValidationError, match="best cells known"):
        PerformanceRecord.model_validate(many_cells)
