"""What an aircraft record may be (docs/model.md §1.1, "What a record may be"): a polar no fit chokes on,
finite numbers, the ranges of a real small UAV, a level power in the physical band of its mass and wing,
the datasheet's temperature coefficient, and which of a polar and a measured power a record flies with."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from pydantic import ValidationError

from simcore import sun
from simcore.aircraft import performance as perf
from simcore.aircraft.performance import PerformanceRecord, performance_aircraft
from simcore.atmosphere import density_kgm3
from simcore.mission_setup import RequestError, check_request, prepare, site_elevation_m
from simcore.montecarlo import simulate, simulate_runs
from simcore.records import aircraft as records
from simcore.records.battery_pack import pack_params
from simcore.schemas.mission_request import MissionRequest
from tests.glider import GLIDER

SORTIE = [sys.executable, "-m", "sortie.cli"]

BASE = GLIDER
#: The drag polar whose C_L² overflowed and sent the least-squares fit into an endless loop in LAPACK.
HUGE_POLAR = [[0.0, 0.02], [1e200, 0.03], [2e200, 0.05]]


def _record(**changes) -> PerformanceRecord:
    return PerformanceRecord.model_validate({**BASE, **changes})


def _refusal(data: dict) -> str:
    with pytest.raises(ValidationError) as info:
        PerformanceRecord.model_validate(data)
    return str(info.value)


@pytest.mark.timeout(60)
@pytest.mark.parametrize(
    ("polar", "words"),
    [
        (HUGE_POLAR, "C_L 1e+200 in row 1 is outside the physical range -2 … 3"),
        ([[0.1, 0.03], [0.5, 2.0], [0.9, 0.05]], "C_D 2 in row 1 is outside the physical range (0, 1]"),
        ([[0.1, 0.03], [0.10005, 0.031], [0.9, 0.05]], "increase from row to row by at least 0.0001"),
    ],
)
def test_a_polar_out_of_its_physical_range_is_refused_before_any_fit(polar, words):
    # The record used to pass, and its first fit (a mission, the power curve, `sortie aircraft
    # check`) never returned, holding the GIL.
    message = _refusal({**BASE, "drag": {"polar": polar}})
    assert "drag.polar" in message and words in message
    # No fit takes such a table either, whatever holds it.
    table_check = perf.check_polar
    with pytest.raises(ValueError, match=r"drag\.polar"):
        table_check(polar)


def test_a_polar_past_the_stall_is_refused_naming_cl_max():
    polar = [[0.2, 0.03], [0.8, 0.04], [1.5, 0.08]]
    message = _refusal({**BASE, "drag": {"polar": polar}})
    assert "drag.polar reaches C_L 1.5, above cl_max 1.3" in message
    assert _record(drag={"polar": polar}, cl_max=1.5).cl_max == 1.5


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"drag": {"polar": [[0.0, 0.02], [0.5, 0.03], ["Infinity", 0.05]]}}, "drag.polar.2.0"),
        ({"drag": {"polar": [[0.0, 0.02], [0.5, "NaN"], [1.0, 0.05]]}}, "drag.polar.1.1"),
        ({"pv": {"area_m2": 0.2, "module_efficiency": 0.2, "mppt_loss": {"a_w": "Infinity", "b": 0, "c_per_w": 0}}},
         "pv.mppt_loss.a_w"),
    ],
)  # fmt: skip
def test_numbers_that_are_not_finite_are_refused_anywhere_in_a_record(changes, field):
    # SQLite stored Infinity (and read it back as null), PostgreSQL refused it with a 500, and a
    # polar row of Infinity flew at P = 100 %.
    data = json.loads(json.dumps({**BASE, **changes}).replace('"Infinity"', "Infinity").replace('"NaN"', "NaN"))
    with pytest.raises(ValidationError) as info:
        PerformanceRecord.model_validate(data)
    errors = info.value.errors()
    assert [".".join(map(str, e["loc"])) for e in errors] == [field]
    assert errors[0]["type"] == "finite_number"


@pytest.mark.parametrize(
    ("changes", "words"),
    [
        ({"mass_kg": 200.0, "wing": {"area_m2": 20.0, "span_m": 20.0}}, "mass_kg"),
        ({"mass_kg": 0.08, "battery": {**BASE["battery"], "energy_wh": 10.0}},
         "mass_kg / wing.area_m2 = 0.16 kg/m2 is outside the wing loading of a real small aircraft, 0.2 … 50 kg/m2"),
        ({"mass_kg": 30.0, "cl_max": 3.0, "cruise_airspeed_ms": 25.0}, "60 kg/m2 is outside the wing loading"),
        ({"pv": {"area_m2": 0.2, "module_efficiency": 0.6}}, "pv.module_efficiency"),
    ],
)  # fmt: skip
def test_a_record_has_the_ranges_of_a_real_small_uav(changes, words):
    assert words in _refusal({**BASE, **changes})


def test_the_ideal_glider_by_hand():
    # AtlantikSolar's wing at 8.4 m/s at sea level: q = ½ 1.225 8.4² = 43.218 Pa, C_L = 6.92 · 9.80665 /
    # (43.218 · 1.725) = 0.910286; chord 1.725/5.65 = 0.305310 m, Re = 1.225 · 8.4 · 0.305310 / 1.7894e-5
    # = 175,566, 2 · 1.328/√Re = 0.0063388; AR = 18.5058, C_L²/(π AR) = 0.0142528;
    # P = q S V (0.0063388 + 0.0142528) = 43.218 · 1.725 · 8.4 · 0.0205916 = 12.895 W.
    power = perf.ideal_level_power_w(6.92, 1.725, 5.65, 8.4)
    np.testing.assert_allclose(power, 12.895, rtol=2e-4)


@pytest.mark.parametrize(
    ("changes", "words"),
    [
        # a wing with no friction and a lossless drive: less than an ideal glider needs
        ({"drag": {"cd0": 1e-4, "oswald": 1.0}, "propulsion": {"efficiency": 1.0}},
         "drag.cd0: the record's level power at 25.0 m/s"),
        # a measured point far below what the polar says, scaling the whole curve down
        ({"level_power": {"electric_w": 2.0, "airspeed_ms": 12.0}}, "level_power.electric_w: the record's level power"),
        # a polar whose drag falls with lift: below the ideal in the turns
        ({"drag": {"polar": [[0.2, 0.030], [0.6, 0.034], [1.0, 0.020]]}}, "drag.polar: the record's level power"),
        # a parachute: drag a half of its weight at cruise
        ({"drag": {"cd0": 0.9, "oswald": 0.8}},
         "a drag of 40 N, a lift-to-drag ratio of 0.49; no winged aircraft flies level below 2"),
    ],
)  # fmt: skip
def test_a_level_power_outside_the_physical_band_is_refused(changes, words):
    message = _refusal({**BASE, **changes})
    assert words in message
    assert "ideal glider" in message or "lift-to-drag" in message


def test_the_built_in_records_pass_and_keep_their_numbers():
    for name in records.builtin_names():
        if records.builtin_kind(name) != records.PERFORMANCE:
            continue
        record = records.builtin_performance(name)
        again = PerformanceRecord.model_validate(record.model_dump(mode="json"))
        assert again == record
    atlantik = records.builtin_performance("atlantiksolar")
    # the content hash of before these checks: stored jobs and results still answer the record
    assert atlantik.content_hash() == "sha256:4eaf379d9b27f993026f5e1d0c95dbff1aeb4e56a71b598888613aabcc2909c6"
    power, cl = performance_aircraft(atlantik).electric_power_w(8.4, 1.10, 9.80665)
    np.testing.assert_allclose([power, cl], [35.8, 6.92 * 9.80665 / (0.5 * 1.10 * 8.4**2 * 1.725)], rtol=1e-12)


def test_a_datasheets_temperature_coefficient_is_taken_with_its_sign_and_unit():
    # A datasheet's −0.35 %/K was refused (β_ref must be ≥ 0).
    datasheet = _record(pv={"area_m2": 0.2, "module_efficiency": 0.2, "temperature_coefficient_pct_per_k": -0.35})
    assert datasheet.pv.temperature_coefficient_per_k == 0.0035
    stored = datasheet.model_dump(mode="json")["pv"]
    assert stored["temperature_coefficient_per_k"] == 0.0035 and "temperature_coefficient_pct_per_k" not in stored
    # one cell, written either way, is one record
    as_beta = _record(pv={"area_m2": 0.2, "module_efficiency": 0.2, "temperature_coefficient_per_k": 0.0035})
    assert datasheet.content_hash() == as_beta.content_hash()
    # and it flies with β_ref = 0.0035 K-1
    request = MissionRequest.model_validate({"design": {"aircraft": datasheet.model_dump(mode="json")}})
    assert prepare(request).pv.beta_ref_per_k == 0.0035
    # old records keep their meaning: β_ref as given, 0.0041 when not given
    assert _record().pv.temperature_coefficient_per_k == 0.0041
    assert _record(pv={**BASE["pv"], "temperature_coefficient_per_k": 0.003}).pv.temperature_coefficient_per_k == 0.003


@pytest.mark.parametrize(
    ("pv", "words"),
    [
        ({"temperature_coefficient_per_k": -0.0035}, "goes in temperature_coefficient_pct_per_k"),
        ({"temperature_coefficient_pct_per_k": 0.35}, "negative for cells that lose power when hot"),
        ({"temperature_coefficient_pct_per_k": -0.35, "temperature_coefficient_per_k": 0.0035}, "not both"),
        ({"temperature_coefficient_pct_per_k": -3.0}, "greater than or equal to -2"),
    ],
)
def test_a_temperature_coefficient_of_the_wrong_sign_says_where_it_goes(pv, words):
    assert words in _refusal({**BASE, "pv": {**BASE["pv"], **pv}})


def test_a_record_with_a_polar_and_a_measured_power_says_it_flies_the_measured_one(tmp_path):
    measured = {"electric_w": 30.0, "airspeed_ms": 11.0, "air_density_kgm3": 1.1}
    both = _record(level_power=measured)
    basis = performance_aircraft(both).power_basis()
    assert basis.startswith("the measured level power 30 W at 11 m/s and 1.1 kg/m3, not the drag polar C_D0 0.02")
    assert "scaled by" in basis
    assert performance_aircraft(_record()).power_basis().startswith("the drag polar C_D0 0.02, Oswald factor 0.8")
    alone = performance_aircraft(_record(drag=None, level_power=measured)).power_basis()
    assert alone.startswith("the measured level power 30 W") and "Oswald factor 0.85" in alone
    # the power curve, the check and the result say it
    data = both.model_dump(mode="json")
    assert records.power_curve(both, [10.0, 12.0])["power_basis"] == basis
    path = tmp_path / "both.json"
    path.write_text(json.dumps(data))
    check = subprocess.run([*SORTIE, "aircraft", "check", str(path)], capture_output=True, text=True, timeout=120)
    assert check.returncode == 0, check.stderr
    assert f"power from {basis}" in check.stdout
    assert "beta_ref 0.0041 K-1 (a datasheet's -0.41 %/K), stored as pv.temperature_coefficient_per_k" in check.stdout
    result = simulate(
        MissionRequest.model_validate(
            {"design": {"aircraft": data}, "clouds": {"enabled": False}, "monte_carlo": {"runs": 2}}
        )
    )
    assert result.assumptions.aircraft_power == basis
    # a 6-DoF record's result reads as before: no such entry
    six_dof = simulate(MissionRequest().with_overrides(mission={"fidelity": "quasi_steady"}, monte_carlo={"runs": 2}))
    assert "aircraft_power" not in six_dof.model_dump(mode="json")["assumptions"]


# --- No record that passes flies longer than its energy allows -------------------------------------------

#: Irradiance no surface receives under the model's clear sky [W m-2]: the solar constant at perihelion,
#: and 30 % more for the diffuse sky, the ground's reflection and the local bias.
_IRRADIANCE_BOUND_WM2 = 1.3 * 1361.0 * 1.035
#: Coldest cell [°C]: the efficiency's temperature derating is bounded by a cell this cold.
_COLDEST_CELL_C = -60.0
#: The swept flights, 100 m above Warsaw on 15 July under a clear sky: through the night (21:00–03:00 LST,
#: no daylight at all), and through the afternoon into the night (16:00–00:00 LST).
_SWEPT_FLIGHTS = (
    {"start_time_lst": "21:00", "clouds": {"enabled": False}, "mission": {"max_duration_h": 6.0}},
    {"start_time_lst": "16:00", "clouds": {"enabled": False}, "mission": {"max_duration_h": 8.0}},
)
#: Margin of the day's length for the sun's disc, refraction and the sun model [h].
_DAYLIGHT_MARGIN_H = 0.5


def _random_record(rng: np.random.Generator, k: int) -> dict:
    """A record drawn across what the schema's types allow (absurd ones included), seeded."""

    def log(lo: float, hi: float) -> float:
        return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))

    mass = log(0.3, 60.0)
    area = mass / log(0.05, 60.0)
    span = math.sqrt(area * log(3.0, 40.0))
    cl_max = rng.uniform(0.8, 1.6)
    stall = math.sqrt(2.0 * mass * 9.80665 / (1.225 * area * cl_max))
    record = {
        "kind": "performance",
        "name": f"swept-{k}",
        "mass_kg": mass,
        "wing": {"area_m2": area, "span_m": span},
        "cruise_airspeed_ms": min(25.0, max(8.0, stall * rng.uniform(1.05, 2.0))),
        "cl_max": cl_max,
        "propulsion": {"efficiency": rng.uniform(0.2, 1.0)},
        "avionics_power_w": log(0.01, 20.0),
        "pv": {"area_m2": area * rng.uniform(0.0, 1.0), "module_efficiency": rng.uniform(0.1, 0.45)},
        "battery": {"chemistry": "li-ion", "energy_wh": mass * log(1.0, 300.0) * 0.3, "nominal_voltage_v": 11.1},
        "turn": {"bank_deg": 20.0},
    }
    shape = rng.integers(3)
    if shape == 0:
        record["drag"] = {"cd0": log(1e-5, 0.1), "oswald": rng.uniform(0.5, 1.0)}
    elif shape == 1:
        cl = np.sort(rng.uniform(-0.2, cl_max, 6))
        c0, c1, c2 = log(1e-4, 0.05), rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.06)
        record["drag"] = {"polar": [[float(c), float(max(1e-4, c0 + c1 * c + c2 * c * c))] for c in cl]}
    if shape == 2 or rng.uniform() < 0.3:
        record["level_power"] = {"electric_w": log(0.05, 200.0), "airspeed_ms": record["cruise_airspeed_ms"]}
    return record


def _daylight_h(request: MissionRequest, flight_h: float) -> float:
    """Hours of the flight with the sun up, each day's light widened by :data:`_DAYLIGHT_MARGIN_H` [h]."""
    start = request.start_clock()
    loc = request.location
    doy = start.lst_date.timetuple().tm_yday
    rise, set_ = (float(x) for x in sun.sunrise_sunset_lst_h(doy, loc.latitude_deg, loc.longitude_deg,
                                                             start.standard_meridian_deg))  # fmt: skip
    t0, t1 = start.lst_h, start.lst_h + flight_h
    return sum(
        max(0.0, min(t1, day + set_ + _DAYLIGHT_MARGIN_H) - max(t0, day + rise - _DAYLIGHT_MARGIN_H))
        for day in (-24.0, 0.0, 24.0, 48.0)
    )


def _flight_energy_bound_h(record: PerformanceRecord, request: MissionRequest, flight_h: float) -> float:
    """The longest flight the pack, the most PV the array could collect and an ideal glider's power allow [h].

    T ≤ (E_pack + P_PV,max T_sun) / P_min: E_pack the charge above empty at take-off at the pack's
    highest voltage; P_PV,max the array at twice the solar constant with its coldest cell and no
    converter loss, T_sun the flight's hours of daylight; P_min the least level power of an ideal glider
    of this mass and wing (at sea level, at any airspeed) plus the avionics.
    """
    pack = pack_params(record.battery)
    e_pack_wh = pack.capacity_ah * request.mission.initial_soc * max(pack.e0_v + pack.a_v, pack.v_max_v)
    pv = record.pv
    derating = 1.0 + pv.temperature_coefficient_per_k * (25.0 - _COLDEST_CELL_C)
    p_pv_w = pv.area_m2 * pv.module_efficiency * pv.camber_factor * derating * _IRRADIANCE_BOUND_WM2
    # The ideal glider at the flight's airspeed V and density ρ: at sea level its C_L is that of V √(ρ/ρ₀),
    # and its power √(ρ₀/ρ) times more aloft (the record's band holds at that C_L at sea level).
    rho = float(density_kgm3(site_elevation_m(request.location) + request.mission.altitude_agl_m))
    ratio = math.sqrt(rho / perf.SEA_LEVEL_DENSITY_KGM3)
    wing = record.wing
    ideal = perf.ideal_level_power_w(record.mass_kg, wing.area_m2, wing.span_m, request.mission.airspeed_ms * ratio)
    p_min_w = float(ideal) / ratio + record.avionics_power_w
    return (e_pack_wh + p_pv_w * _daylight_h(request, flight_h)) / p_min_w


@pytest.mark.timeout(900)
@pytest.mark.slow
def test_no_record_that_passes_flies_longer_than_its_energy_allows():
    # Records drawn across the schema's types, absurd ones among them: each that passes flies two
    # runs into the night. Before the plausibility checks, 0.05 W of measured level power or a
    # C_D0 of 1e-5 flew a 3 kg glider through the night on a few watt-hours.
    rng = np.random.default_rng(20261222)
    flown, refused = 0, 0
    for k in range(64):
        data = _random_record(rng, k)
        try:
            record = PerformanceRecord.model_validate(data)
        except ValidationError:
            refused += 1
            continue
        aircraft = record.model_dump(mode="json")
        request = MissionRequest.model_validate(
            {**_SWEPT_FLIGHTS[k % 2], "design": {"aircraft": aircraft}, "monte_carlo": {"runs": 2}}
        )
        try:
            check_request(request)
        except RequestError:
            continue
        samples = simulate_runs(request, 0, 2)
        flight_h = float(np.max(samples.flight_time_min)) / 60.0  # a censored run counts at the maximum duration
        bound_h = _flight_energy_bound_h(record, request, flight_h)
        assert flight_h <= bound_h, (data, flight_h, bound_h)
        flown += 1
    assert flown >= 8 and refused >= 8, (flown, refused)
