"""Data sets, sensitivity studies and surrogates: factors, cases, split invariance, Sobol indices, held-out error."""

from __future__ import annotations

import io
import json
import math

import numpy as np
import pytest

from simcore.jobs import UnitLimits, registry, run_job
from simcore.mission_setup import ENERGY_SYSTEM_FIELDS, RequestError, flight_key, prepare, profile_inputs
from simcore.montecarlo import simulate
from simcore.profile import profile_key
from simcore.schemas.mission_request import MissionRequest
from simcore.schemas.study_request import SensitivityOutput, StudyRequest
from simcore.studies import surrogate
from simcore.studies.dataset import HASH_COLUMN, OUTPUT_NAMES, OUTPUTS, to_csv, to_parquet
from simcore.studies.factors import case_request, factor_fields
from simcore.studies.sensitivity import Sensitivity, factor_words, sobol_indices

#: A short, cheap base mission: clear sky, flights cut at 1 h.
QUICK = MissionRequest().with_overrides(monte_carlo={"runs": 40}, mission={"max_duration_h": 1.0})
DESIGN = {"design.solar_coverage": {"low": 0.1, "high": 0.9}, "design.battery_capacity_ah": {"low": 2.0, "high": 8.0}}


def study_hash(study: StudyRequest) -> str:
    """The study's request hash, as its kind computes it (what dedupe compares)."""
    return registry()[study.kind].request_hash(study)


def study(kind: str = "dataset", request: MissionRequest = QUICK, **options) -> StudyRequest:
    return StudyRequest(kind=kind, request=request, options={"factors": DESIGN, "cases": 8, **options})


@pytest.mark.parametrize(
    ("path", "factor", "message"),
    [
        ("design.foo", {"low": 0, "high": 1}, "design has no field 'foo'"),
        ("location.name", {"low": 0, "high": 1}, "not a numeric or clock-time"),
        ("design.solar_coverage.x", {"low": 0, "high": 1}, "is a value, not a block"),
        ("monte_carlo.runs", {"low": 10, "high": 20}, "every case flies the base mission's runs and seed"),
        ("start_time_lst", {"low": 1, "high": 2}, "takes clock times HH:MM"),
        ("design.solar_coverage", {"low": 0.5, "high": 1.5}, "at design.solar_coverage = 1.5"),
        ("mission.min_soc", {"low": 0.1, "high": 0.8}, r"min_soc \(0.8\) must be < initial_soc"),
        ("mission.diamond.leg_m", {"low": 5, "high": 250}, "at mission.diamond.leg_m = 5"),
    ],
)
def test_a_bad_factor_is_refused_naming_it(path: str, factor: dict, message: str) -> None:
    bad = StudyRequest(kind="dataset", request=QUICK, options={"factors": {path: factor}, "cases": 4})
    with pytest.raises(RequestError, match=message) as raised:
        registry()["dataset"].check(bad)
    assert raised.value.loc == ("options", "factors", path)


def test_a_failing_corner_names_the_factor_it_is_about() -> None:
    factors = {**DESIGN, "mission.initial_soc": {"low": 0.1, "high": 0.9}}
    bad = StudyRequest(kind="dataset", request=QUICK, options={"factors": factors, "cases": 4})
    with pytest.raises(RequestError, match=r"at design.solar_coverage = 0.1, .*mission.initial_soc = 0.1") as raised:
        registry()["dataset"].check(bad)
    assert raised.value.loc == ("options", "factors", "mission.initial_soc")
    # The factors' order is part of the study (it assigns the design's dimensions).
    swapped = StudyRequest(
        kind="dataset", request=QUICK, options={"factors": dict(reversed(DESIGN.items())), "cases": 8}
    )
    assert study_hash(swapped) != study_hash(study())


def test_cases_fly_their_factor_values_and_a_row_reruns_exactly() -> None:
    clock = {"start_time_lst": {"low": "09:00", "high": "15:00"}, "mission.lawnmower.legs": {"low": 2, "high": 9}}
    dataset = StudyRequest(kind="dataset", request=QUICK, options={"factors": {**DESIGN, **clock}, "cases": 6})
    result = run_job("dataset", dataset, UnitLimits(shard_runs=100))
    columns = result["columns"]
    assert list(columns) == ["case", *DESIGN, *clock, *OUTPUT_NAMES, HASH_COLUMN]
    # Every case flies by day, so the sky gave each some PV energy (the result's `energy`).
    pv = np.array(columns["pv_energy_median_wh"])
    assert np.all(np.isfinite(pv)) and np.all(pv > 0)
    # Clock times are whole minutes in range, integer fields whole numbers: what the request takes.
    minutes = np.array(columns["start_time_lst"])
    assert np.all(minutes == np.rint(minutes)) and minutes.min() >= 540 and minutes.max() <= 900
    assert all(float(v).is_integer() and 2 <= v <= 9 for v in columns["mission.lawnmower.legs"])
    fields = factor_fields(dataset)
    i = 3
    case = case_request(QUICK, fields, [columns[f.path][i] for f in fields])
    assert case.start_time_lst == f"{int(minutes[i]) // 60:02d}:{int(minutes[i]) % 60:02d}"
    assert case.request_hash() == columns[HASH_COLUMN][i]
    # `sortie simulate` of the row's request gives the row's numbers.
    again = simulate(case)
    for name, output in OUTPUTS:
        assert output(again) == columns[name][i], name


@pytest.mark.slow  # several seconds (processes, a server, a study): make test, not test-fast
def test_a_data_set_is_the_same_however_its_units_are_split() -> None:
    whole = run_job("dataset", study(), UnitLimits(shard_runs=1000))
    assert len(registry()["dataset"].units(study(), UnitLimits(shard_runs=1000))) == 1
    # Cases split into run ranges of 15 (three units each), computed by two spawned processes.
    split_units = registry()["dataset"].units(study(), UnitLimits(shard_runs=15))
    assert len(split_units) == 8 * 3 and {u.spec["stop_run"] - u.spec["first_run"] for u in split_units} == {15, 10}
    split = run_job("dataset", study(), UnitLimits(shard_runs=15), processes=2)
    assert json.dumps(split, sort_keys=True) == json.dumps(whole, sort_keys=True)
    # Two cases per unit, the same again.
    assert run_job("dataset", study(), UnitLimits(shard_runs=80)) == whole


def test_designs_are_seeded_sobol_or_latin_hypercube() -> None:
    kind = registry()["dataset"]
    sobol = kind.points(study(cases=16))
    assert sobol.shape == (16, 2) and np.all((sobol >= 0) & (sobol < 1))
    assert np.array_equal(sobol, kind.points(study(cases=16)))
    assert not np.array_equal(sobol, kind.points(study(cases=16, design_seed=7)))
    lhs = kind.points(study(cases=16, design="lhs"))
    # A Latin hypercube has one point in each of the 16 slices of every axis.
    for column in lhs.T:
        assert sorted(np.floor(column * 16).astype(int)) == list(range(16))
    # The identity holds the options it reads: the design seed defaults to the mission's seed.
    assert study_hash(study(cases=16)) == study_hash(study(cases=16, design_seed=QUICK.monte_carlo.seed))
    assert study_hash(study(cases=16)) != study_hash(study(cases=16, design="lhs"))


def test_distributions_carry_the_unit_interval_onto_the_range() -> None:
    u = np.linspace(0.0005, 0.9995, 1000)
    options = {
        "design.solar_coverage": {"low": 0.2, "high": 0.6, "distribution": "triangular", "peak": 0.3},
        "design.battery_capacity_ah": {"low": 2.0, "high": 6.0, "distribution": "normal", "sd": 0.5},
    }
    dataset = StudyRequest(kind="dataset", request=QUICK, options={"factors": options, "cases": 4})
    from simcore.studies.factors import design_values

    values = design_values(dataset, np.column_stack([u, u]))
    tri, norm = values[:, 0], values[:, 1]
    assert (
        tri.min() >= 0.2
        and tri.max() <= 0.6
        and np.median(tri) == pytest.approx(0.6 - math.sqrt(0.4 * 0.3 / 2), abs=2e-3)
    )
    assert norm.min() >= 2.0 and norm.max() <= 6.0 and np.median(norm) == pytest.approx(4.0, abs=1e-3)
    # 68 % of a normal within one sd of its mean (the truncation at ±4 sd is negligible).
    assert np.mean(np.abs(norm - 4.0) < 0.5) == pytest.approx(0.6827, abs=0.002)


def test_ishigami_indices_through_the_study_estimator() -> None:
    # Ishigami (a = 7, b = 0.1) on [−π, π]³: S = (0.3139, 0.4424, 0), S_T = (0.5576, 0.4424, 0.2437)
    # (Saltelli et al. 2008, Global Sensitivity Analysis: The Primer, §4.9).
    paths = ("mission.airspeed_ms", "mission.altitude_agl_m", "mission.diamond.leg_m")
    factors = {p: {"low": -math.pi, "high": math.pi} for p in paths}
    analysis = StudyRequest(kind="sensitivity", request=QUICK, options={"factors": factors, "cases": 4096})
    kind = registry()["sensitivity"]
    x = kind.case_values(analysis)
    assert x.shape == (4096 * 5, 3)
    y = np.sin(x[:, 0]) + 7.0 * np.sin(x[:, 1]) ** 2 + 0.1 * x[:, 2] ** 4 * np.sin(x[:, 0])
    found = sobol_indices(list(paths), y, 1)
    expected = {paths[0]: (0.3139, 0.5576), paths[1]: (0.4424, 0.4424), paths[2]: (0.0, 0.2437)}
    for path, (first, total) in expected.items():
        index = found["indices"][path]
        assert index["first_order"] == pytest.approx(first, abs=0.03)
        assert index["total"] == pytest.approx(total, abs=0.03)
        low, high = index["ci95"]["total"]
        assert low < total < high
    assert found["ranking"] == [paths[0], paths[1], paths[2]]


@pytest.mark.slow  # several seconds (processes, a server, a study): make test, not test-fast
def test_a_factor_the_mission_ignores_gets_no_variance() -> None:
    # The lawnmower's spacing is not flown by the diamond pattern: its indices are 0; coverage matters.
    factors = {
        "design.solar_coverage": {"low": 0.1, "high": 0.5},
        "mission.lawnmower.spacing_m": {"low": 50, "high": 200},
    }
    request = MissionRequest().with_overrides(monte_carlo={"runs": 60}, mission={"max_duration_h": 2.0})
    analysis = StudyRequest(kind="sensitivity", request=request, options={"factors": factors, "cases": 16})
    result = run_job("sensitivity", analysis, UnitLimits(shard_runs=2000))
    ignored = result["indices"]["mission.lawnmower.spacing_m"]
    assert ignored["total"] == 0.0 and abs(ignored["first_order"]) < 0.05
    assert result["ranking"][0] == "design.solar_coverage"
    assert result["indices"]["design.solar_coverage"]["total"] > 0.9
    assert result["answer"].startswith("solar coverage explains")
    assert result["cases"] == 16 * 4 and len(result["columns"]["case"]) == 64


def test_sensitivity_options_are_checked() -> None:
    kind = registry()["sensitivity"]
    with pytest.raises(RequestError, match="power of 2") as raised:
        kind.check(study("sensitivity", cases=100))
    assert raised.value.loc == ("options", "cases")
    with pytest.raises(RequestError, match="more than 20000"):
        kind.check(study("sensitivity", cases=8192))
    with pytest.raises(RequestError, match="Field required"):
        kind.check(StudyRequest(kind="sensitivity", request=QUICK))
    assert set(SensitivityOutput.__args__) <= set(OUTPUT_NAMES)
    assert factor_words("design.battery_capacity_ah") == "battery capacity"
    assert isinstance(kind, Sensitivity)


def test_a_constant_output_has_no_indices() -> None:
    assert sobol_indices(["a", "b"], np.ones(40), 1) is None


def test_tables_download_as_parquet_and_csv() -> None:
    import pyarrow.parquet as pq

    result = run_job("dataset", study(cases=4), UnitLimits(shard_runs=1000))
    table = pq.read_table(io.BytesIO(to_parquet(result)))
    assert table.column_names == list(result["columns"])
    assert table.column("success_probability").to_pylist() == result["columns"]["success_probability"]
    assert table.schema.metadata[b"sortie.request_hash"] == result["request_hash"].encode()
    lines = to_csv(result).splitlines()
    assert lines[0].split(",") == list(result["columns"]) and len(lines) == 5
    first = dict(zip(lines[0].split(","), lines[1].split(","), strict=True))
    assert float(first["design.solar_coverage"]) == result["columns"]["design.solar_coverage"][0]


@pytest.mark.slow
def test_the_surrogate_of_the_default_two_factor_design_space() -> None:
    # The default mission over coverage 0.1–0.9 × pack 2–8 Ah, 256 cases of 200 runs, flights cut at 3 h.
    request = MissionRequest().with_overrides(monte_carlo={"runs": 200}, mission={"max_duration_h": 3.0})
    dataset = StudyRequest(kind="dataset", request=request, options={"factors": DESIGN, "cases": 256})
    result = run_job("dataset", dataset, UnitLimits(shard_runs=20_000))
    fitted = surrogate.fit(result)
    error = fitted.held_out_error
    assert fitted.held_out_cases == 51 and fitted.train_cases == 205
    # Stated bounds on the held-out cases: P(success) within 12 points RMS, median flight within 3 min RMS.
    assert error["success_probability"]["rmse"] < 0.12
    assert error["flight_time_median_min"]["rmse"] < 3.0 and error["flight_time_median_min"]["r2"] > 0.99
    # The same table gives the same surrogate (every API process holds the same one).
    point = fitted.point({"design.solar_coverage": 0.5, "design.battery_capacity_ah": 5.0})
    assert surrogate.fit(result).predict([point]) == fitted.predict([point])
    # Its answer near a case is close to that case's Monte Carlo.
    columns = result["columns"]
    coverage, capacity = (np.array(columns[path]) for path in DESIGN)
    i = int(np.argmin(np.hypot(coverage - 0.5, (capacity - 5.0) / 6.0)))
    near = fitted.predict([[columns[p][i] for p in DESIGN]])
    assert near["flight_time_median_min"]["mean"][0] == pytest.approx(columns["flight_time_median_min"][i], abs=5.0)
    with pytest.raises(RequestError, match="outside the sampled range") as raised:
        fitted.point({"design.solar_coverage": 0.95, "design.battery_capacity_ah": 5.0}, ("points", 0))
    assert raised.value.loc == ("points", 0, "design.solar_coverage")
    with pytest.raises(RequestError, match="Field required"):
        fitted.point({"design.solar_coverage": 0.5})
    with pytest.raises(surrogate.SurrogateError, match="at least 50 cases"):
        surrogate.fit(run_job("dataset", study(cases=8), UnitLimits(shard_runs=1000)))


@pytest.mark.parametrize("path", ENERGY_SYSTEM_FIELDS, ids=".".join)
def test_energy_system_fields_leave_the_flight_alone(path: tuple[str, ...]) -> None:
    # Designs flown on one profile share a resolved flight: changing an energy-system field changes
    # neither the flight key, nor the profile, nor the run-independent environment.
    changes = {
        ("design", "solar_coverage"): {"design": {"solar_coverage": 0.55}},
        ("design", "battery_capacity_ah"): {"design": {"battery_capacity_ah": 5.0}},
        ("design", "pv_efficiency_ref"): {"design": {"pv_efficiency_ref": 0.2}},
        ("design", "subsystem_power_w"): {"design": {"subsystem_power_w": 3.0}},
        ("mission", "initial_soc"): {"mission": {"initial_soc": 0.9}},
        ("mission", "min_soc"): {"mission": {"min_soc": 0.2}},
        ("required_duration_min",): {"required_duration_min": 30.0},
        ("required_probability",): {"required_probability": 0.8},
        ("uncertainty",): {"uncertainty": {"battery_rel": 0.1}},
        ("monte_carlo",): {"monte_carlo": {"runs": 77, "seed": 5}},
    }
    changed = QUICK.with_overrides(**changes[path])
    assert changed.request_hash() != QUICK.request_hash()
    assert flight_key(changed) == flight_key(QUICK)
    assert profile_key(profile_inputs(changed)) == profile_key(profile_inputs(QUICK))
    from simcore.engines.fast import wing_environment

    a, b = prepare(QUICK), prepare(changed)
    envs = (vars(wing_environment(setup, 0, 600)).values() for setup in (a, b))
    for env_a, env_b in zip(*envs, strict=True):
        assert np.array_equal(env_a, env_b)


def test_shared_flights_give_the_results_of_a_fresh_resolution() -> None:
    # A batch whose flight (and its environment and draws) was resolved by another design equals
    # the same batch resolved afresh, bit for bit.
    from simcore import mission_setup
    from simcore.engines import draws, fast

    cloudy = MissionRequest().with_overrides(monte_carlo={"runs": 30}, mission={"max_duration_h": 1.5})
    simulate(cloudy.with_overrides(design={"solar_coverage": 0.6}))
    shared = simulate(cloudy.with_overrides(design={"solar_coverage": 0.4}))
    mission_setup._flights.clear()
    fast._environments.clear()
    draws._memo.clear()
    from simcore.montecarlo import _prepared

    _prepared.cache_clear()
    fresh = simulate(cloudy.with_overrides(design={"solar_coverage": 0.4}))
    assert shared.model_dump(exclude={"timings_s"}) == fresh.model_dump(exclude={"timings_s"})


def test_factor_arguments_read_numbers_times_and_distributions() -> None:
    from sortie.commands.dataset import factor_arg

    assert factor_arg("start_time_local=8:00:16:30") == ("start_time_local", {"low": "08:00", "high": "16:30"})
    assert factor_arg("mission.airspeed_ms=11:14:triangular") == (
        "mission.airspeed_ms",
        {"low": 11.0, "high": 14.0, "distribution": "triangular"},
    )
    assert factor_arg("start_time_lst=09:00:15:00:normal")[1]["distribution"] == "normal"
    assert factor_arg("design.solar_coverage=.1:0.9") == ("design.solar_coverage", {"low": 0.1, "high": 0.9})


def test_the_dataset_and_sensitivity_commands(tmp_path, capsys, monkeypatch) -> None:
    import pyarrow.parquet as pq

    from tests.test_studies_cli import sortie

    base = json.dumps(QUICK.model_dump(mode="json"))
    out = tmp_path / "cases.parquet"
    args = ("--factor", "design.solar_coverage=0.1:0.9", "--factor", "start_time_lst=09:00:15:00:triangular")
    code = sortie(
        "study", "dataset", "-", *args, "--cases", "6", "--out", str(out), stdin=base, monkeypatch=monkeypatch
    )
    assert code == 0
    summary = capsys.readouterr().out
    assert summary.startswith("6 cases of 2 factors (sobol), 40 runs each") and f"table written to {out}" in summary
    dataset = StudyRequest(
        kind="dataset",
        request=QUICK,
        options={
            "factors": {
                "design.solar_coverage": {"low": 0.1, "high": 0.9},
                "start_time_lst": {"low": "09:00", "high": "15:00", "distribution": "triangular"},
            },
            "cases": 6,
        },
    )
    expected = run_job("dataset", dataset, UnitLimits(shard_runs=1000))
    assert pq.read_table(out).to_pydict() == expected["columns"]
    csv_out = tmp_path / "cases.csv"
    assert (
        sortie(
            "study", "dataset", "-", *args, "--cases", "6", "--out", str(csv_out), stdin=base, monkeypatch=monkeypatch
        )
        == 0
    )
    assert csv_out.read_text() == to_csv(expected)
    capsys.readouterr()

    code = sortie(
        "study", "sensitivity", "-", "--factor", "design.foo=0:1", "--cases", "4", stdin=base, monkeypatch=monkeypatch
    )
    assert code == 2 and "options.factors.design.foo: design has no field 'foo'" in capsys.readouterr().err
    code = sortie(
        "study",
        "sensitivity",
        "-",
        "--factor",
        "design.solar_coverage=0.1:0.9",
        "--cases",
        "4",
        "--json",
        stdin=base,
        monkeypatch=monkeypatch,
    )
    assert code == 0
    answer = json.loads(capsys.readouterr().out)
    assert answer["kind"] == "sensitivity" and answer["ranking"] == ["design.solar_coverage"]
    assert set(answer["indices"]["design.solar_coverage"]) == {"first_order", "total", "ci95"}
    with pytest.raises(SystemExit):
        sortie("study", "dataset", "--factor", "design.solar_coverage=0.1", monkeypatch=monkeypatch)
    with pytest.raises(SystemExit):
        sortie("study", "dataset", "--factor", "design.solar_coverage=0.1:0.9", "--out", "cases.xlsx")
