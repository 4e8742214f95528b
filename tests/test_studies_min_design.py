"""Inverse design (min-design): the least design value reaching the required probability, and its curve."""

import argparse
import json

import pytest

from simcore.jobs import UnitLimits, registry, run_job
from simcore.mission import RequestError
from simcore.request import MissionRequest
from simcore.studies.min_design import success_of
from simcore.studies.request import StudyRequest
from sortie.commands import study as study_command

BASE = MissionRequest().with_overrides(monte_carlo={"runs": 60}, required_probability=0.5)


def min_design(request: MissionRequest = BASE, **options) -> StudyRequest:
    return StudyRequest(kind="min-design", request=request, options=options)


def test_least_coverage_lies_between_the_bracketing_grid_values_within_the_resolution():
    study = min_design(design_grid=[0.2, 0.3, 0.4, 0.5], bisection_steps=4)
    answer = run_job("min-design", study, UnitLimits(shard_runs=2000))
    least = answer["solar_coverage"]
    assert answer["parameter"] == "solar_coverage" and answer["resolution"] == pytest.approx(0.3 / 16)
    curve = answer["curve"]
    assert [row["solar_coverage"] for row in curve] == [0.2, 0.3, 0.4, 0.5]
    below = [row["solar_coverage"] for row in curve if row["probability"] < 0.5]
    above = [row["solar_coverage"] for row in curve if row["probability"] >= 0.5]
    assert max(below) < least <= min(above)
    # Common random numbers: the answer reaches the probability, a resolution less does not.
    assert success_of(BASE, "solar_coverage", least)["probability"] >= 0.5
    assert success_of(BASE, "solar_coverage", least - answer["resolution"])["probability"] < 0.5
    assert answer["answer"] == f"solar_coverage ≥ {least:.4g} flies 40 min with P ≥ 50.0 %"


def test_unreachable_probability_is_null_and_a_grid_start_already_enough_is_the_grid_start():
    study = min_design(design_grid=[0.0, 0.1], bisection_steps=1)
    assert run_job("min-design", study, UnitLimits(shard_runs=2000))["solar_coverage"] is None
    study = min_design(parameter="battery_capacity_ah", design_grid=[8.0, 10.0], bisection_steps=1)
    assert run_job("min-design", study, UnitLimits(shard_runs=2000))["battery_capacity_ah"] == 8.0


def test_a_required_probability_and_valid_grid_values_are_needed():
    kind = registry()["min-design"]
    with pytest.raises(RequestError) as err:
        kind.check(min_design(MissionRequest()))
    assert err.value.loc == ("request", "required_probability")
    with pytest.raises(RequestError) as err:
        kind.check(min_design(design_grid=[0.5, 1.5]))
    assert err.value.loc == ("options", "design_grid")


def test_command_json_names_the_parameter(capsys, tmp_path):
    path = tmp_path / "request.json"
    path.write_text(json.dumps({"monte_carlo": {"runs": 40}}))
    parser = argparse.ArgumentParser(prog="sortie")
    study_command.register(parser.add_subparsers(dest="command", required=True))
    argv = ["study", "min-design", str(path), "--parameter", "battery_capacity_ah", "--required-probability", "0.5"]
    args = parser.parse_args([*argv, "--bisection-steps", "2", "--json"])
    assert args.handler(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"battery_capacity_ah", "curve", "parameter", "resolution"}
    request = MissionRequest().with_overrides(monte_carlo={"runs": 40}, required_probability=0.5)
    expected = min_design(request, parameter="battery_capacity_ah", bisection_steps=2)
    assert out == run_job("min-design", expected, UnitLimits(shard_runs=20_000))
