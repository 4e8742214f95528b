"""The job-kind registry: every kind the service runs, the families the API lists, the documented example."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
import types
from pathlib import Path

import pytest

from simcore.jobs import KIND_MODULES, MergeContext, Registry, UnitLimits, UnknownKind, registry, run_job
from simcore.schemas.mission_request import MissionRequest
from simcore.studies import StudyRequest

REPO = Path(__file__).resolve().parents[1]


def test_every_kind_is_registered_once_with_its_family() -> None:
    kinds = registry()
    studies = ("best-start", "year-scan", "group", "launch-window", "min-design", "dataset", "sensitivity")
    assert list(kinds) == ["mission", *studies]
    assert kinds.of_family("mission") == ("mission",)
    assert kinds.of_family("study") == studies
    with pytest.raises(UnknownKind, match="unknown job kind 'monthly'; known: mission"):
        kinds["monthly"]
    assert "monthly" not in kinds
    with pytest.raises(ValueError, match="registered twice"):
        Registry([kinds["mission"], kinds["mission"]])
    assert len(KIND_MODULES) == len(kinds)


def test_a_job_computed_here_equals_the_sum_of_its_units() -> None:
    # A mission of 7 runs in units of 3: the units cover the batch once, and merged they are the batch.
    request = MissionRequest().with_overrides(clouds={"enabled": True}, monte_carlo={"runs": 7})
    kind = registry()["mission"]
    units = kind.units(request, UnitLimits(shard_runs=3))
    assert [(u.spec["first_run"], u.spec["stop_run"], u.runs) for u in units] == [(0, 3, 3), (3, 6, 3), (6, 7, 1)]
    seen: list[tuple[int, int]] = []
    result = run_job(
        "mission", request, UnitLimits(shard_runs=3), progress=lambda done, total: seen.append((done, total))
    )
    whole = kind.merge(
        request, [kind.compute(request, u.spec) for u in kind.units(request, UnitLimits(7))], MergeContext(0, 0)
    )
    assert {k: v for k, v in result.items() if k != "timings_s"} == {
        k: v for k, v in whole.result.items() if k != "timings_s"
    }
    assert seen[-1] == (7, 7) and all(done <= total for done, total in seen)


def _example_module() -> types.ModuleType:
    text = (REPO / "docs" / "jobs.md").read_text()
    (code,) = [block for block in re.findall(r"```python\n(.*?)```", text, re.S) if "class DailyEnergy" in block]
    module = types.ModuleType("daily_energy")
    exec(compile(code, "docs/jobs.md", "exec"), module.__dict__)
    return module


def test_the_documented_example_kind_computes_and_merges() -> None:
    kind = _example_module().KIND
    study = StudyRequest(
        kind="year-scan",  # a registered study kind for the schema; the example kind computes it
        request=MissionRequest().with_overrides(clouds={"enabled": False}, monte_carlo={"runs": 2}),
    )
    kind.check(study.model_copy(update={"group": None}))
    units = kind.units(study, UnitLimits(shard_runs=100))
    outputs = [kind.compute(study, unit.spec) for unit in units]
    merged = kind.merge(study, outputs, MergeContext(0.0, 0.0))
    assert merged.result["kind"] == "daily-energy"
    medians = {row["start_lst"]: row["median_min"] for row in merged.result["starts"]}
    assert set(medians) == {"09:00", "12:00", "15:00"}
    # Clear sky in July: the flight from noon is the longest of the three.
    assert medians["12:00"] > max(medians["09:00"], medians["15:00"])


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def test_the_queue_knows_no_kind() -> None:
    # The queue moves opaque jobs: nothing in it imports what a kind computes.
    for path in sorted((REPO / "app" / "queue").glob("*.py")):
        imported = _imports(path)
        assert not {name for name in imported if name.startswith(("simcore.studies", "simcore.montecarlo"))}, path
        assert "simcore.jobs.mission" not in imported, path


@pytest.mark.slow
def test_workers_import_no_plotting_and_no_web_stack() -> None:
    web = ("plotly", "fastapi", "starlette", "jinja2", "uvicorn", "matplotlib")
    code = (
        "import sys, worker.loop, simcore.jobs; simcore.jobs.registry(); "
        f"print(sorted(m for m in sys.modules if m.split('.')[0] in {web!r} or m.endswith('.figures')))"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_property_based_tests_draw_the_same_examples_every_run() -> None:
    from hypothesis import settings

    assert settings.default.derandomize and settings.default.database is None
