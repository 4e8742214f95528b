"""`sortie reproduce`: every group, the HTML report with every figure holding data, JSON and CSV per group."""

import argparse
import csv
import json
import re

import numpy as np
import pytest

from simcore.studies.groups import GROUP_NAMES
from sortie.commands import reproduce

FIGURE = re.compile(r'<script type="application/json" class="figure-data" data-target="([^"]+)">(.*?)</script>', re.S)
EXPECTED_FIGURES = {
    "year-heatmap",
    "year-max",
    "realistic-atmosphere-survival",
    "variable-atmosphere-survival",
    "extreme-atmosphere-survival",
    "cloud-type-survival",
    "cloud-type-histogram",
    "solar-area-battery-max",
    "solar-area-battery-survival",
    "battery-uncertainty-box",
    "pv-uncertainty-box",
    "high-coverage-max-Q3.195",
    "high-coverage-max-Q6.39",
    "high-coverage-heatmap-Q3.195",
    "high-coverage-heatmap-Q6.39",
    "high-coverage-survival-Q3.195",
    "high-coverage-survival-Q6.39",
}


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    parser = argparse.ArgumentParser(prog="sortie")
    reproduce.register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["reproduce", "--out", str(out), "--runs", "12", "--step-min", "240", "--day-step", "120"])
    assert args.handler(args) == 0
    return out


def _figures(report) -> dict[str, dict]:
    page = (report / "report.html").read_text()
    return {fid: json.loads(body) for fid, body in FIGURE.findall(page)}


@pytest.mark.slow  # several seconds (processes, a server, a study): make test, not test-fast
def test_report_has_every_figure_with_data(report):
    figures = _figures(report)
    assert set(figures) == EXPECTED_FIGURES
    for fid, fig in figures.items():
        assert fig["data"], fid
        for trace in fig["data"]:
            values = trace.get("z") or trace.get("y") or trace.get("q1")
            flat = [v for v in np.ravel(np.array(values, dtype=object)) if v is not None]
            assert flat and all(np.isfinite(float(v)) for v in flat), fid
    # the heat-map is start time × day: days 1, 121, 241, 361 and the 4-hour starts between sunrise
    # and sunset of any of them (sunrise 04:05 LST on 1 May: 08:00, 12:00, 16:00)
    heatmap = figures["year-heatmap"]["data"][0]
    assert heatmap["x"] == [1, 121, 241, 361] and heatmap["y"] == ["08:00", "12:00", "16:00"]
    assert np.array(heatmap["z"], dtype=object).shape == (3, 4)
    for trace in figures["realistic-atmosphere-survival"]["data"]:
        assert trace["y"][0] == 1.0 and min(trace["y"]) >= 0.0
    # the α_σ bands: three bands (two traces each) and the median curve inside the widest one
    bands = figures["year-max"]["data"]
    assert len(bands) == 7
    low, high, median = bands[0]["y"], bands[1]["y"], bands[-1]["y"]
    assert all(lo < m < hi for lo, m, hi in zip(low, median, high, strict=True))
    assert len(figures["battery-uncertainty-box"]["data"][0]["q1"]) == 6


@pytest.mark.slow
def test_report_needs_no_network_and_has_the_headline_table(report):
    page = (report / "report.html").read_text()
    # no script or stylesheet is fetched: plotly.js is inlined
    assert not re.search(r"<script[^>]*\bsrc=", page) and not re.search(r"<link[^>]*\bhref=", page)
    assert "Plotly.newPlot" in page and len(page) > 3_000_000
    assert "best clear-sky flight of the year" in page
    summary = json.loads((report / "report.json").read_text())
    assert set(summary["timings_s"]) == {*GROUP_NAMES, "total"}
    assert summary["simulations"] > 0 and summary["headline"]


@pytest.mark.slow  # several seconds (processes, a server, a study): make test, not test-fast
def test_json_and_csv_per_group(report, capsys):
    for name in GROUP_NAMES:
        answer = json.loads((report / f"{name}.json").read_text())
        assert answer["group"] == name
    with (report / "clear-sky-year-days.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [int(r["day_of_year"]) for r in rows] == [1, 121, 241, 361]
    assert all(float(r["max_flight_time_min_sigma_shift_-3"]) < float(r["max_flight_time_min"]) for r in rows)
    with (report / "battery-uncertainty-boxes.csv").open() as fh:
        assert len(list(csv.DictReader(fh))) == 6
    assert (report / "high-coverage-year-Q6.39-grid.csv").exists()
    assert (report / "solar-area-battery-year.csv").exists()
