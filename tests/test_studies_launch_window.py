"""Launch windows (docs/model.md §8): the window, common random numbers, the best start, any split, the command."""

import argparse
import json

import numpy as np
import pytest

from simcore.jobs import UnitLimits, registry, run_job
from simcore.mission import RequestError
from simcore.montecarlo import simulate_runs
from simcore.request import MissionRequest
from simcore.statistics import wilson_interval
from simcore.studies.launch_window import answer_sentence, window, window_starts
from simcore.studies.request import StudyRequest
from sortie.commands import study as study_command

SMALL = MissionRequest().with_overrides(monte_carlo={"runs": 30})


def launch_window(request: MissionRequest = SMALL, **options) -> StudyRequest:
    return StudyRequest(kind="launch-window", request=request, options=options)


def test_default_window_is_two_hours_either_side_every_15_min():
    study = launch_window()
    assert window(study) == ("10:00", "14:00", 15)
    starts = window_starts(study)
    assert len(starts) == 17 and starts[0] == "10:00" and starts[8] == "12:00" and starts[-1] == "14:00"
    early = launch_window(SMALL.with_overrides(start_time_lst="01:00"))
    assert window(early)[:2] == ("00:00", "03:00")
    late = launch_window(SMALL.with_overrides(start_time_lst="23:00"))
    assert window(late)[:2] == ("21:00", "23:59")


def test_options_from_and_to_by_their_names_and_in_the_identity():
    study = StudyRequest.model_validate({"kind": "launch-window", "options": {"from": "09:00", "to": "15:00"}})
    assert window(study) == ("09:00", "15:00", 15)
    assert study.options.model_dump(mode="json")["from"] == "09:00"
    # The defaults resolved enter the identity: spelling them out is the same study.
    assert launch_window().request_hash() == launch_window(**{"from": "10:00", "to": "14:00"}).request_hash()
    assert launch_window().request_hash() != launch_window(step_min=30).request_hash()


def test_to_before_from_is_refused_naming_the_field():
    with pytest.raises(RequestError) as err:
        registry()["launch-window"].check(launch_window(**{"from": "12:00", "to": "11:00"}))
    assert err.value.loc == ("options", "to")


def test_every_start_flies_the_same_runs_and_any_split_merges_to_one_answer():
    study = launch_window(**{"from": "10:00", "to": "11:00", "step_min": 30})
    answer = run_job("launch-window", study, UnitLimits(shard_runs=7))
    assert answer == run_job("launch-window", study, UnitLimits(shard_runs=1000))
    assert [row["start_lst"] for row in answer["starts"]] == ["10:00", "10:30", "11:00"]
    for row in answer["starts"]:
        # Common random numbers: the start's row is the batch of runs 0 … 29 of the same seed at that start.
        case = SMALL.with_overrides(start_time_lst=row["start_lst"])
        ft = simulate_runs(case, 0, 30).flight_time_min
        ok = int(np.count_nonzero(ft >= case.required_duration_min))
        low, high = wilson_interval(np.array([ok]), 30)
        assert row["probability"] == ok / 30 and row["ci95"] == [low[0], high[0]]
        assert row["median_flight_time_min"] == float(np.median(ft)) and row["runs"] == 30
        assert row["start_local"] == row["start_lst"]
    best = max(answer["starts"], key=lambda r: (r["probability"], r["median_flight_time_min"]))
    assert answer["best"] == best
    assert answer["answer"].startswith(f"Best start {best['start_lst']} (LST): ")


def test_a_window_spreads_over_units_no_larger_than_the_shard():
    units = registry()["launch-window"].units(launch_window(), UnitLimits(shard_runs=8))
    assert len(units) == 17 * 4 and max(u.runs for u in units) == 8
    assert {u.spec["start"] for u in units} == set(window_starts(launch_window()))


def test_answer_sentence_states_the_best_start_and_the_ends_of_the_window():
    rows = [
        {"start_lst": "10:00", "start_local": "10:00", "probability": 0.412, "ci95": [0.39, 0.43]},
        {"start_lst": "11:30", "start_local": "11:30", "probability": 0.476, "ci95": [0.454, 0.498]},
        {"start_lst": "12:00", "start_local": "12:00", "probability": 0.44, "ci95": [0.42, 0.46]},
    ]
    assert answer_sentence(rows, rows[1], "LST", 40.0) == (
        "Best start 11:30 (LST): 47.6 % [45.4–49.8 %] to fly 40 min; 10:00: 41.2 %, 12:00: 44.0 %"
    )
    assert (
        answer_sentence(rows[:1], rows[0], "LST", 40.0) == "Best start 10:00 (LST): 41.2 % [39.0–43.0 %] to fly 40 min"
    )
    # On the operator's clock (an hour ahead of LST in summer), the LST beside the best start.
    local = [{**row, "start_local": f"{int(row['start_lst'][:2]) + 1}:{row['start_lst'][3:]}"} for row in rows]
    assert answer_sentence(local, local[1], "local", 40.0) == (
        "Best start 12:30 local (11:30 LST): 47.6 % [45.4–49.8 %] to fly 40 min; 11:00: 41.2 %, 13:00: 44.0 %"
    )


def test_command_json_is_the_answer_of_the_study(capsys, tmp_path):
    path = tmp_path / "request.json"
    path.write_text(json.dumps({"monte_carlo": {"runs": 30}}))
    parser = argparse.ArgumentParser(prog="sortie")
    study_command.register(parser.add_subparsers(dest="command", required=True))
    argv = ["study", "launch-window", str(path), "--from", "9:30", "--to", "10:30", "--step-min", "30"]
    args = parser.parse_args([*argv, "--json"])
    assert args.handler(args) == 0
    out = json.loads(capsys.readouterr().out)
    expected = launch_window(**{"from": "09:30", "to": "10:30", "step_min": 30})
    assert out == run_job("launch-window", expected, UnitLimits(shard_runs=20_000))
    args = parser.parse_args(argv)
    assert args.handler(args) == 0
    assert out["answer"] in capsys.readouterr().out
    with pytest.raises(SystemExit):
        parser.parse_args(["study", "launch-window", "--from", "25:00"])


def test_with_a_required_probability_every_start_has_its_decision():
    from simcore.decision import decide

    request = SMALL.with_overrides(required_probability=0.3)
    answer = run_job("launch-window", launch_window(request, step_min=60), UnitLimits(shard_runs=1000))
    for row in answer["starts"]:
        assert (row["decision"], row["decision_reason"]) == decide(row["ci95"], 0.3, 40.0)
    assert answer["decision"] == answer["best"]["decision"] and answer["required_probability"] == 0.3
    plain = run_job("launch-window", launch_window(step_min=60), UnitLimits(shard_runs=1000))
    assert plain["decision"] is None and all(row["decision"] is None for row in plain["starts"])


def test_figure_is_p_with_its_band_against_the_start_and_the_required_line():
    from simcore.studies.figures import study_figures

    request = SMALL.with_overrides(required_probability=0.3)
    answer = run_job("launch-window", launch_window(request, step_min=60), UnitLimits(shard_runs=1000))
    ((figure_id, figure),) = ((f["id"], f["figure"]) for f in study_figures(answer))
    assert figure_id == "launch-window"
    upper, lower, p = figure["data"]
    starts = [row["start_local"] for row in answer["starts"]]
    assert p["x"] == starts and p["y"] == [row["probability"] for row in answer["starts"]]
    assert lower["y"] == [row["ci95"][0] for row in answer["starts"]]
    assert upper["y"] == [row["ci95"][1] for row in answer["starts"]]
    assert figure["layout"]["yaxis"]["tickformat"].endswith("%")
    required, best = figure["layout"]["shapes"]
    assert required["y0"] == required["y1"] == 0.3
    assert best["x0"] == answer["best"]["start_local"]
