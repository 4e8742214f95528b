"""The study groups of docs/model.md §8 as work units: what they vary, split invariance, their answers."""

import json

import numpy as np
import pytest

from simcore.jobs import UnitOutput
from simcore.mission_setup import RequestError
from simcore.schemas.mission_request import CLOUD_PRESETS, MissionRequest
from simcore.schemas.study_request import StudyRequest
from simcore.studies.groups import (
    GROUP_NAMES,
    GROUPS,
    KIND,
    GroupOptions,
    UnknownGroup,
    box_statistics,
    compute,
    group_cases,
    merge,
    run_group,
    units,
)

QUICK = GroupOptions(runs=12, step_min=240, day_step=120)


def _pairs(name: str) -> set[tuple[float, float]]:
    return {(c.request.clouds.mean_cloudy_h, c.request.clouds.mean_clear_h) for c in group_cases(name, QUICK)}


def test_groups_vary_what_the_study_table_lists():
    assert _pairs("realistic-atmosphere") == {(1.0, 1.0), (1.5, 1.0), (2.0, 1.0), (1.0, 1.5), (1.0, 2.0)}
    assert _pairs("variable-atmosphere") == {(0.5, 0.5), (1.0, 1.0), (1.5, 1.5), (3.0, 3.0)}
    assert _pairs("extreme-atmosphere") == {(0.5, 0.5), (3.0, 0.5), (5.0, 0.5), (0.5, 3.0), (0.5, 5.0)}
    cloud_types = group_cases("cloud-type", QUICK)
    assert {(c.request.clouds.k_dni, c.request.clouds.k_dhi) for c in cloud_types} == set(CLOUD_PRESETS.values())
    assert {(c.request.clouds.mean_cloudy_h, c.request.clouds.mean_clear_h) for c in cloud_types} == {(1.0, 1.5)}
    for name in ("realistic-atmosphere", "variable-atmosphere", "extreme-atmosphere", "cloud-type"):
        for case in group_cases(name, QUICK):
            r = case.request
            assert r.clouds.enabled and r.date.isoformat() == "2026-07-15" and r.start_time_lst == "12:00"
            assert r.monte_carlo.runs == QUICK.runs
    designs = {(c.params["solar_coverage"], c.params["battery_capacity_ah"]) for c in group_cases("solar-area-battery")}
    assert designs == {(a, q) for a in (0.2, 0.3, 0.4, 0.5, 0.6, 0.7) for q in (3.195, 6.39)}
    for name, field in (("battery-uncertainty", "battery_rel"), ("pv-uncertainty", "pv_efficiency_rel")):
        uncertain = [c for c in group_cases(name) if not c.key.startswith("nominal:")]
        assert [c.request.design.solar_coverage for c in uncertain] == [0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
        for case in uncertain:
            assert getattr(case.request.uncertainty, field) == 0.1 and not case.request.clouds.enabled
    years = [c for c in group_cases("high-coverage") if c.kind == "year"]
    assert [(c.request.design.solar_coverage, c.request.design.battery_capacity_ah) for c in years] == [
        (0.6, 3.195),
        (0.6, 6.39),
    ]
    assert years[0].sigma_shifts == (-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0)
    # daily groups use 10,000 runs by default
    assert GroupOptions().runs == 10_000
    assert group_cases("cloud-type")[0].request.monte_carlo.runs == 10_000


def test_unknown_group_is_named_in_the_error():
    with pytest.raises(UnknownGroup, match="known: clear-sky-year"):
        group_cases("sunny-day")


@pytest.mark.slow  # several seconds (processes, a server, a study): make test, not test-fast
def test_a_group_split_across_two_processes_equals_one_process():
    # high-coverage holds both kinds of work: yearly scans (days) and Monte Carlo batches (runs).
    # Flights end at 1 h here (censored), which keeps the many-hour flights of α_S = 0.6 short.
    options = GroupOptions(
        runs=12, step_min=240, day_step=120, base=MissionRequest().with_overrides(mission={"max_duration_h": 1.0})
    )
    whole = run_group("high-coverage", options)
    split = run_group("high-coverage", options, processes=2, shard_runs=5)
    assert len(units("high-coverage", options, 5)) > 2 * len(units("high-coverage", options))
    assert whole["realistic"][0]["cases"][-1]["result"]["censored"] > 0
    assert json.dumps(split) == json.dumps(whole)


def test_units_travel_as_json_and_merge_in_any_order():
    work = units("cloud-type", QUICK, shard_runs=5)
    outputs = [compute("cloud-type", QUICK, json.loads(json.dumps(u.spec))) for u in work]
    # What a queue stores: the unit and its result as JSON, the payload as bytes.
    results = [
        UnitOutput(json.loads(json.dumps(o.unit)), json.loads(json.dumps(o.result)), o.payload)
        for o in reversed(outputs)
    ]
    assert merge("cloud-type", results, QUICK) == run_group("cloud-type", QUICK)
    with pytest.raises(ValueError, match=r"the results cover runs \[0, 10\) of 12"):
        merge("cloud-type", results[1:], QUICK)
    with pytest.raises(ValueError, match="samples are not contiguous"):
        merge("cloud-type", results[:1] + results[2:], QUICK)
    with pytest.raises(ValueError, match="does not belong"):
        merge("variable-atmosphere", results, QUICK)


def test_options_round_trip():
    options = GroupOptions(runs=7, step_min=30, day_step=3)
    assert GroupOptions.from_dict(json.loads(json.dumps(options.to_dict()))) == options


def test_box_statistics_by_hand():
    # 1…9 and 100: linear quartiles at positions 2.25, 4.5, 6.75 → 3.25, 5.5, 7.75; IQR 4.5; the
    # upper fence 7.75 + 6.75 = 14.5 leaves 100 an outlier, so the whiskers end at 1 and 9.
    stats = box_statistics(np.array([5, 3, 1, 2, 4, 6, 7, 8, 9, 100]))
    assert (stats["q1"], stats["median"], stats["q3"]) == (3.25, 5.5, 7.75)
    assert (stats["lower_whisker"], stats["upper_whisker"], stats["outliers"]) == (1.0, 9.0, 1)
    assert (stats["min"], stats["max"], stats["mean"]) == (1.0, 100.0, 14.5)


def test_battery_uncertainty_spreads_a_battery_dominated_flight_by_the_capacity_factor():
    # At α_S = 0.2 the flight is mostly on the battery, and the flight time scales about with
    # capacity: α_b ~ U(0.9, 1.1) gives changes ≈ U(−10 %, +10 %), quartiles near ∓5 %.
    answer = run_group("battery-uncertainty", GroupOptions(runs=400))
    box = answer["boxes"][0]
    assert box["solar_coverage"] == 0.2
    change = box["change_pct"]
    assert change["q1"] == pytest.approx(-5.0, abs=1.0) and change["q3"] == pytest.approx(5.0, abs=1.0)
    assert -11.0 < change["min"] < -8.0 and 8.0 < change["max"] < 11.0
    # more sun, less of the flight rides on the battery: the spread narrows toward high coverage
    iqr = [b["change_pct"]["q3"] - b["change_pct"]["q1"] for b in answer["boxes"]]
    assert iqr[-1] < 0.5 * iqr[0]


def test_survival_families_order_with_the_share_of_clear_sky():
    answer = run_group("realistic-atmosphere", GroupOptions(runs=300))
    mean = {
        (c["params"]["mean_cloudy_h"], c["params"]["mean_clear_h"]): c["result"]["flight_time_min"]["mean"]
        for c in answer["cases"]
    }
    assert mean[1.0, 2.0] > mean[1.0, 1.5] > mean[1.0, 1.0] > mean[1.5, 1.0] > mean[2.0, 1.0]
    for case in answer["cases"]:
        survival = np.array(case["result"]["survival"]["probability"])
        assert survival[0] == 1.0 and np.all(np.diff(survival) <= 0.0)


def test_groups_are_one_registry_in_the_order_of_the_model():
    assert GROUP_NAMES == tuple(GROUPS) and GROUP_NAMES[0] == "clear-sky-year" and len(GROUP_NAMES) == 9
    assert all(group.description for group in GROUPS.values())


@pytest.mark.slow  # several seconds (processes, a server, a study): make test, not test-fast
def test_every_group_answers_with_its_figures_data():
    for name in GROUP_NAMES:
        if name in ("high-coverage",):
            continue  # run above
        answer = run_group(name, QUICK)
        assert answer["group"] == name and answer["simulations"] > 0
        json.dumps(answer)  # plain data
    scan = run_group("clear-sky-year", QUICK)["year_scan"]
    assert len(scan["days"]) == 4 and scan["sigma_shifts"] == [-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0]
    histogram = run_group("cloud-type", QUICK)["cases"][0]["result"]["histogram"]
    assert set(np.diff(histogram["bin_edges_min"])) == {1.0} and sum(histogram["probability"]) == pytest.approx(1.0)
    designs = run_group("solar-area-battery", QUICK)["designs"]
    assert len(designs) == 12
    for d in designs:
        # The study's fixed start "at solar noon" is 12:00 LST on every day (docs/model.md §8).
        assert d["year"]["fixed_start"]["start_lst"] == "12:00"
        assert len(d["year"]["fixed_flight_time_min"]) == 4 and None not in d["year"]["fixed_flight_time_min"]
        # The optimised start is never worse than the fixed one.
        assert d["year"]["optimised"]["flight_time_min"] >= d["year"]["fixed_start"]["flight_time_min"]


def test_a_group_of_yearly_scans_refuses_a_windy_base_mission_naming_the_wind():
    # A yearly scan flies still air: a base mission's wind would be dropped without a word.
    windy = MissionRequest.model_validate({"wind": {"speed_ms": 5.0}})
    with pytest.raises(RequestError, match="yearly scans, which fly still air") as raised:
        KIND.check(StudyRequest(kind="group", group="high-coverage", request=windy))
    assert raised.value.loc == ("request", "wind")
    # The same base mission in still air is taken; a group of daily Monte Carlo batches flies the wind.
    KIND.check(StudyRequest(kind="group", group="high-coverage", request=MissionRequest()))
    KIND.check(StudyRequest(kind="group", group="cloud-type", request=windy))
