"""`sortie simulate` and `sortie calibrate` as a user runs them.

The first test starts the command as a real subprocess (``python -m sortie.cli``: the entry point,
its exit status and its streams); the others call the same ``main`` in this process with stdin,
stdout and stderr replaced, which checks the same arguments, output and exit status without
importing numba and scipy afresh for every case.
"""

import io
import json
import subprocess
import sys
from dataclasses import dataclass

import pytest

from simcore.engines import fast
from simcore.montecarlo import simulate
from simcore.schemas.mission_request import MissionRequest
from sortie.cli import main

SORTIE = [sys.executable, "-m", "sortie.cli"]
QUICK = {"mission": {"fidelity": "quasi_steady"}, "monte_carlo": {"runs": 200, "seed": 3}}


@dataclass(frozen=True)
class Completed:
    """What a command gave back: its exit status and what it wrote to stdout and stderr."""

    returncode: int
    stdout: str
    stderr: str


@pytest.fixture
def run(monkeypatch: pytest.MonkeyPatch):
    """``sortie ARGS`` in this process, ``stdin`` as its standard input."""

    def run(*args: str, stdin: str | None = None) -> Completed:
        out, err = io.StringIO(), io.StringIO()
        with monkeypatch.context() as patch:
            patch.setattr(sys, "stdin", io.StringIO(stdin or ""))
            patch.setattr(sys, "stdout", out)
            patch.setattr(sys, "stderr", err)
            try:
                code = main(list(args))
            except SystemExit as exit_:  # argparse and the commands' own exits
                code = exit_.code if isinstance(exit_.code, int) else 1
        return Completed(code, out.getvalue(), err.getvalue())

    return run


@pytest.mark.slow  # several seconds (processes, a server, a study): make test, not test-fast
def test_json_output_equals_the_library_result():
    proc = subprocess.run(
        [*SORTIE, "simulate", "-", "--json"], input=json.dumps(QUICK), capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    expected = simulate(MissionRequest.model_validate(QUICK)).model_dump(mode="json")
    out.pop("timings_s"), expected.pop("timings_s")
    assert out == expected


def test_runs_and_seed_flags_override_the_request(tmp_path, run):
    path = tmp_path / "r.json"
    path.write_text(json.dumps(QUICK))
    proc = run("simulate", str(path), "--runs", "50", "--seed", "9", "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["runs"] == 50 and out["request"]["monte_carlo"]["seed"] == 9


def test_threads_flag_gives_the_same_answer_and_is_checked(run, monkeypatch):
    monkeypatch.setattr(fast, "_threads", None)  # the flag sets this process's threads: undone after
    one = run("simulate", "-", "--json", "--threads", "1", stdin=json.dumps(QUICK))
    two = run("simulate", "-", "--json", "--threads", "2", stdin=json.dumps(QUICK))
    assert one.returncode == 0 and two.returncode == 0, one.stderr + two.stderr
    first, second = json.loads(one.stdout), json.loads(two.stdout)
    first.pop("timings_s"), second.pop("timings_s")
    assert first == second
    bad = run("simulate", "-", "--threads", "0", stdin=json.dumps(QUICK))
    assert bad.returncode == 2 and "--threads must be >= 1, got 0" in bad.stderr


def test_summary_is_readable(run):
    proc = run("simulate", "-", stdin=json.dumps(QUICK))
    assert proc.returncode == 0, proc.stderr
    assert "P(still flying at 40 min) =" in proc.stdout
    assert "median" in proc.stdout and "t [min]" in proc.stdout


def test_summary_names_a_forecast_sky_and_only_the_design_values_set(run):
    # Design values left null come from the aircraft record (the summary used to crash on them),
    # and a forecast-driven sky is not the preset's stationary t₀ / t₁.
    hours = [
        {"time": f"2026-12-22T{h:02d}:00", "cloud_cover_pct": c} for h, c in ((11, 20), (12, 30), (13, 40), (14, 50))
    ]
    request = {
        **QUICK,
        "location": {"name": "Madrid", "latitude_deg": 40.4168, "longitude_deg": -3.7038, "timezone": "Europe/Madrid"},
        "date": "2026-12-22",
        "start_time_local": "12:30",
        "design": {"solar_coverage": None, "battery_capacity_ah": None},
        "clouds": {"forecast": {"hourly": hours}},
    }
    proc = run("simulate", "-", stdin=json.dumps(request))
    assert proc.returncode == 0, proc.stderr
    assert "forecast clouds (4 h from 2026-12-22T11:00, cover 20–50 %, episodes 2.5 h)" in proc.stdout
    assert "design: cularis; diamond at" in proc.stdout
    assert "cloudy 1 h / clear 1.5 h" not in proc.stdout


def test_progress_bar_on_stderr(run):
    proc = run("simulate", "-", "--progress", stdin=json.dumps(QUICK))
    assert proc.returncode == 0
    assert "200/200 runs" in proc.stderr


@pytest.mark.parametrize(
    ("request_json", "needle"),
    [
        ({"location": {"latitude_deg": 123}}, "location.latitude_deg: Input should be less than or equal to 89"),
        ({"design": {"solar_coverage": -0.1}}, "design.solar_coverage: Input should be greater than or equal to 0"),
        ({"monte_carlo": {"runs": 0}}, "monte_carlo.runs: Input should be greater than or equal to 1"),
        ({"clouds": {"mean_clear_h": 0.1}}, "mean_clear_h must be >= min_dwell_min + step_min"),
        ({"date": "2026-13-01"}, "date:"),
        ({"colour": "red"}, "colour: Extra inputs are not permitted"),
        (
            {"mission": {"trajectory": "waypoints", "waypoints_ne_m": [[0, 0], [10, 0], [10, 10]]}},
            "mission.waypoints_ne_m",
        ),
    ],
)
def test_invalid_request_exits_2_naming_the_field(request_json, needle, run):
    proc = run("simulate", "-", "--json", stdin=json.dumps(request_json))
    assert proc.returncode == 2
    assert needle in proc.stderr
    assert proc.stdout == ""  # nothing computed, nothing printed


def test_unreadable_and_malformed_requests_exit_2(tmp_path, run):
    assert run("simulate", str(tmp_path / "missing.json")).returncode == 2
    proc = run("simulate", "-", stdin="{not json")
    assert proc.returncode == 2 and "not valid JSON" in proc.stderr


def test_calibrate_dry_run_reports_both_anchors(run):
    proc = run("calibrate", "--dry-run")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert abs(out["battery_only_min"] - out["battery_only_target_min"]) < 1e-3
    assert abs(out["best_clear_sky_min"] - out["best_clear_sky_target_min"]) < 1e-3
    assert out["written"] is False


def test_coupled_reference_refuses_clouds_naming_the_field(run):
    proc = run("simulate", "--coupled", "--runs", "1")
    assert proc.returncode == 2
    assert "clouds.enabled: the coupled reference runs on clear sky only" in proc.stderr
