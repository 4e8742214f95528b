"""Battery packs of aircraft records (simcore/batteries.py): the datasheet fit, the cell library."""

import json
import math

import numpy as np
import pytest
from pydantic import ValidationError

from simcore import batteries
from simcore.battery import terminal_voltage_v
from sortie.cli import main

POINTS = {
    "full_voltage_v": 4.2,
    "exponential_voltage_v": 3.9,
    "exponential_capacity_ah": 0.3,
    "nominal_voltage_v": 3.5,
    "nominal_capacity_ah": 2.8,
    "capacity_ah": 3.2,
    "r_ohm": 0.03,
    "current_a": 0.64,
}


def test_fit_by_hand():
    # Tremblay & Dessaint (2009) §3: A = 4.2 − 3.9 = 0.3 V; B = 3/0.3 = 10 Ah⁻¹;
    # K = (4.2 − 3.5 + 0.3 (e^−28 − 1)) (3.2 − 2.8)/2.8 = 0.4 · 0.4/2.8 = 0.0571429 V/Ah (e^−28 ≈ 7e-13);
    # E₀ = 4.2 + 0.0571429 + 0.03 · 0.64 − 0.3 = 3.9763429 V.
    p = batteries.fit_tremblay(batteries.DatasheetPoints(**POINTS))
    np.testing.assert_allclose([p.a_v, p.b_per_ah], [0.3, 10.0], rtol=1e-12)
    np.testing.assert_allclose(p.k_v_per_ah, 0.4 * 0.4 / 2.8 + 0.3 * math.exp(-28) * 0.4 / 2.8, rtol=1e-12)
    np.testing.assert_allclose(p.e0_v, 3.9763429, atol=1e-6)
    assert p.v_max_v == 4.2 and p.capacity_ah == 3.2
    # at the end of the exponential zone the fitted curve is near V_exp (the fit's approximations: ~0.05 V)
    v = terminal_voltage_v(0.3, 0.64, 0.64, p.e0_v, p.k_v_per_ah, p.capacity_ah, p.a_v, p.b_per_ah, p.r_ohm)
    assert v == pytest.approx(3.9, abs=0.06)


def test_fit_rejects_points_out_of_order():
    with pytest.raises(ValidationError, match="full_voltage_v > exponential_voltage_v"):
        batteries.DatasheetPoints(**{**POINTS, "exponential_voltage_v": 4.3})


def test_sortie_battery_fit(tmp_path, capsys):
    path = tmp_path / "cell.json"
    path.write_text(json.dumps(POINTS))
    assert main(["battery", "fit", str(path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["tremblay"]["a_v"] == pytest.approx(0.3)
    path.write_text(json.dumps({**POINTS, "capacity_ah": -1}))
    assert main(["battery", "fit", str(path)]) == 2


def test_a_pack_of_library_cells():
    # 6S2P Molicel P42A: 6 × 4.2 V charge, 2 × 4.0 Ah, 6/2 × 15 mΩ
    pack = batteries.pack_params(batteries.CellPack(cell="p42a", series=6, parallel=2))
    np.testing.assert_allclose([pack.v_max_v, pack.capacity_ah, pack.r_ohm], [25.2, 8.0, 0.045], rtol=1e-12)
    assert sorted(batteries.cell_library()) == ["inr18650-35e", "inr18650-mj1", "ncr18650b", "p42a", "vtc6"]
    with pytest.raises(ValidationError, match="unknown cell"):
        batteries.CellPack(cell="aa-alkaline", series=1)


def test_a_generic_lifepo4_pack_has_the_flat_plateau():
    # 4S LiFePO₄, 320 Wh at 12.8 V: 25 Ah, 14.4 V charge limit, ~3.3 V per cell at half charge
    pack = batteries.generic_pack(batteries.GenericPack(chemistry="lifepo4", energy_wh=320.0, nominal_voltage_v=12.8))
    np.testing.assert_allclose([pack.capacity_ah, pack.v_max_v], [25.0, 14.4], rtol=1e-12)

    def cell_v(soc: float) -> float:
        it = (1.0 - soc) * pack.capacity_ah
        args = (pack.e0_v, pack.k_v_per_ah, pack.capacity_ah, pack.a_v, pack.b_per_ah, pack.r_ohm)
        return terminal_voltage_v(it, 5.0, 5.0, *args) / 4

    assert 3.2 < cell_v(0.5) < 3.35
    assert cell_v(0.8) - cell_v(0.3) < 0.15  # flat between 80 % and 30 %
