"""The study report: every figure of the study groups, a table of headline numbers, CSV tables.

Pure functions from the groups' answers (:func:`simcore.studies.groups.merge`) to text: the HTML
page (Plotly figures; plotly.js is inlined, so the page needs no network), and CSV tables per
group. Each figure's data is embedded as a JSON block (``<script type="application/json"
class="figure-data">``) that the page renders with ``Plotly.newPlot``, so the figures can be read
back by machines as well.
"""

from __future__ import annotations

import csv
import html
import io
import itertools
import json
from collections.abc import Iterable, Sequence
from typing import Any

import plotly.graph_objects as go
from plotly.offline import get_plotlyjs

from simcore import MODEL_VERSION
from simcore.calibration import BEST_CLEAR_SKY_DATE, BEST_CLEAR_SKY_MIN, BEST_CLEAR_SKY_START
from simcore.studies.year_scan import shift_key

#: Plotly layout template of every figure.
TEMPLATE = "plotly_white"
#: Fill opacity of the α_σ bands, from the widest (|α_σ| = 3) inwards.
BAND_OPACITY = (0.12, 0.18, 0.26)
#: Colour of the yearly curves and their bands (RGB).
CURVE_RGB = "31, 119, 180"
#: Groups whose answer is a family of Monte Carlo cases, with their titles.
FAMILIES = {
    "realistic-atmosphere": "Realistic atmosphere",
    "variable-atmosphere": "Variable atmosphere",
    "extreme-atmosphere": "Extreme atmosphere",
    "cloud-type": "Cloud type",
}
_STATS = ("min", "p05", "p25", "median", "mean", "p75", "p95", "max")
_BOX_KEYS = ("min", "lower_whisker", "q1", "median", "q3", "upper_whisker", "max", "mean", "outliers")


def _minutes_label(minutes: float) -> str:
    whole = int(minutes)
    return f"{minutes:.2f} min ({whole} min {round((minutes - whole) * 60.0):02d} s)"


def _layout(title: str, x: str, y: str, **extra: Any) -> dict[str, Any]:
    return {
        "title": {"text": title},
        "xaxis": {"title": {"text": x}},
        "yaxis": {"title": {"text": y}},
        "template": TEMPLATE,
        **extra,
    }


def heatmap_figure(scan: dict[str, Any], title: str) -> go.Figure:
    """Flight time of every (day, start) instance at the median model: x day of year, y start time."""
    grid = scan["grid"]
    by_start = [list(column) for column in zip(*grid["flight_time_min"], strict=True)]
    heatmap = go.Heatmap(
        x=grid["day_of_year"],
        y=grid["start_lst"],
        z=by_start,
        colorscale="Viridis",
        colorbar={"title": {"text": "min"}},
        hovertemplate="day %{x}, start %{y}: %{z:.1f} min<extra></extra>",
    )
    return go.Figure(heatmap, layout=_layout(title, "day of year", "start time [LST]"))


def max_flight_figure(scan: dict[str, Any], title: str) -> go.Figure:
    """The maximum clear-sky flight time per day (best start) with the α_σ bands."""
    days = scan["days"]
    x = [d["day_of_year"] for d in days]
    fig = go.Figure(layout=_layout(title, "day of year", "maximum flight time [min]"))
    shifts = {float(a) for a in scan["sigma_shifts"]}
    widths = sorted({abs(a) for a in shifts if a != 0.0 and -a in shifts}, reverse=True)
    for index, width in enumerate(widths):
        low = [d["by_sigma_shift"][shift_key(-width)] for d in days]
        high = [d["by_sigma_shift"][shift_key(width)] for d in days]
        opacity = BAND_OPACITY[min(index, len(BAND_OPACITY) - 1)]
        fig.add_trace(go.Scatter(x=x, y=low, mode="lines", line={"width": 0}, showlegend=False, hoverinfo="skip"))
        fig.add_trace(
            go.Scatter(
                x=x,
                y=high,
                mode="lines",
                line={"width": 0},
                fill="tonexty",
                fillcolor=f"rgba({CURVE_RGB}, {opacity})",
                name=f"α_σ = ±{width:g}",
            )
        )
    median = [d["max_flight_time_min"] for d in days]
    line = {"color": f"rgb({CURVE_RGB})"}
    fig.add_trace(go.Scatter(x=x, y=median, mode="lines", name="median model (α_σ = 0)", line=line))
    return fig


def survival_figure(cases: Sequence[dict[str, Any]], title: str) -> go.Figure:
    """A survival-curve family S(t) = P(flight time ≥ t), one line per case."""
    fig = go.Figure(layout=_layout(title, "t [min]", "P(still flying at t)", yaxis_range=[0.0, 1.02]))
    for case in cases:
        s = case["result"]["survival"]
        fig.add_trace(go.Scatter(x=s["t_min"], y=s["probability"], mode="lines", name=case["label"]))
    return fig


def histogram_figure(cases: Sequence[dict[str, Any]], title: str) -> go.Figure:
    """Flight-time distributions in 1-min bins, one bar series per case."""
    layout = _layout(title, "flight time [min]", "probability per 1-min bin", barmode="overlay")
    fig = go.Figure(layout=layout)
    for case in cases:
        h = case["result"]["histogram"]
        edges = h["bin_edges_min"]
        centres = [0.5 * (a + b) for a, b in itertools.pairwise(edges)]
        fig.add_trace(go.Bar(x=centres, y=h["probability"], width=1.0, name=case["label"], opacity=0.6))
    return fig


def box_figure(boxes: Sequence[dict[str, Any]], title: str) -> go.Figure:
    """Box plots of the flight-time change [%] against solar coverage (precomputed Tukey statistics)."""
    stats = [b["change_pct"] for b in boxes]
    box = go.Box(
        x=[f"{b['solar_coverage']:g}" for b in boxes],
        q1=[s["q1"] for s in stats],
        median=[s["median"] for s in stats],
        q3=[s["q3"] for s in stats],
        lowerfence=[s["lower_whisker"] for s in stats],
        upperfence=[s["upper_whisker"] for s in stats],
        mean=[s["mean"] for s in stats],
        name="flight-time change",
    )
    return go.Figure(box, layout=_layout(title, "solar coverage α_S", "change of flight time [%]"))


def design_maxima_figure(designs: Sequence[dict[str, Any]], title: str) -> go.Figure:
    """Maximum clear-sky flight time across the year against solar coverage, per battery."""
    fig = go.Figure(layout=_layout(title, "solar coverage α_S", "maximum clear-sky flight time [min]"))
    for capacity in sorted({d["battery_capacity_ah"] for d in designs}):
        rows = sorted((d for d in designs if d["battery_capacity_ah"] == capacity), key=lambda d: d["solar_coverage"])
        x = [d["solar_coverage"] for d in rows]
        optimised = [d["year"]["optimised"]["flight_time_min"] for d in rows]
        fixed = [d["year"]["fixed_start"]["flight_time_min"] for d in rows]
        fixed_lst = rows[0]["year"]["fixed_start"]["start_lst"] if rows else ""
        label = f"Q = {capacity:g} Ah"
        fig.add_trace(go.Scatter(x=x, y=optimised, mode="lines+markers", name=f"{label}, optimised start"))
        fig.add_trace(
            go.Scatter(
                x=x, y=fixed, mode="lines+markers", line={"dash": "dash"}, name=f"{label}, start {fixed_lst} LST"
            )
        )
    return fig


def group_figures(result: dict[str, Any]) -> list[tuple[str, go.Figure]]:
    """(figure id, figure) of every figure of one group's answer."""
    name = result["group"]
    if name == "clear-sky-year":
        scan = result["year_scan"]
        return [
            ("year-heatmap", heatmap_figure(scan, "Clear-sky flight time by day and start (median model)")),
            ("year-max", max_flight_figure(scan, "Maximum clear-sky flight time per day")),
        ]
    if name in FAMILIES:
        out = [(f"{name}-survival", survival_figure(result["cases"], f"{FAMILIES[name]}: survival"))]
        if name == "cloud-type":
            histogram = histogram_figure(result["cases"], "Flight-time distribution per cloud type")
            out.append((f"{name}-histogram", histogram))
        return out
    if name == "solar-area-battery":
        designs = result["designs"]
        daily = [{"label": d["label"], "result": d["daily"]} for d in designs]
        return [
            (f"{name}-max", design_maxima_figure(designs, "Maximum clear-sky flight time across the year")),
            (f"{name}-survival", survival_figure(daily, "Daily Monte Carlo per design: survival")),
        ]
    if name in ("battery-uncertainty", "pv-uncertainty"):
        what = "battery" if name == "battery-uncertainty" else "PV efficiency"
        return [(f"{name}-box", box_figure(result["boxes"], f"Flight-time change under {what} uncertainty"))]
    out = []
    for year in result["years"]:
        tag = f"Q{year['battery_capacity_ah']:g}"
        scan = year["year_scan"]
        out.append((f"{name}-max-{tag}", max_flight_figure(scan, f"{year['label']}: maximum clear-sky flight time")))
        out.append((f"{name}-heatmap-{tag}", heatmap_figure(scan, f"{year['label']}: clear-sky flight time")))
    for family in result["realistic"]:
        tag = f"Q{family['battery_capacity_ah']:g}"
        title = f"Realistic atmosphere at α_S = {family['solar_coverage']:g}, {family['label']}: survival"
        out.append((f"{name}-survival-{tag}", survival_figure(family["cases"], title)))
    return out


def _year_headline(group: str, label: str, scan: dict[str, Any]) -> list[tuple[str, str, str]]:
    best = scan["best"]
    if best is None:
        return []
    value = f"{_minutes_label(best['flight_time_min'])} on {best['date']} at {best['start_lst']} LST"
    return [(group, f"{label}: best clear-sky flight of the year (median model)", value)]


def headline(results: dict[str, dict[str, Any]]) -> list[tuple[str, str, str]]:
    """(group, quantity, value) rows of the headline table."""
    rows: list[tuple[str, str, str]] = []
    if "clear-sky-year" in results:
        scan = results["clear-sky-year"]["year_scan"]
        rows += _year_headline("clear-sky-year", "default design", scan)
        study = f"{_minutes_label(BEST_CLEAR_SKY_MIN)} on {BEST_CLEAR_SKY_DATE[5:]} at {BEST_CLEAR_SKY_START} LST"
        rows.append(("clear-sky-year", "the study's best clear-sky flight (calibration anchor)", study))
        for threshold in ("30", "40", "45"):
            if threshold in scan["fraction_ge"]:
                share = f"{100.0 * scan['fraction_ge'][threshold]:.1f} %"
                rows.append(("clear-sky-year", f"share of (day, start) instances flying ≥ {threshold} min", share))
    for name in FAMILIES:
        for case in results.get(name, {}).get("cases", []):
            r = case["result"]
            s = r["success"]
            low, high = (100.0 * p for p in s["ci95"])
            value = (
                f"{100.0 * s['probability']:.1f} % [{low:.1f}, {high:.1f}]; {r['flight_time_min']['median']:.1f} min"
            )
            rows.append((name, f"{case['label']}: P(≥ {s['required_duration_min']:g} min) [95 % CI]; median", value))
    for design in results.get("solar-area-battery", {}).get("designs", []):
        best, fixed = design["year"]["optimised"], design["year"]["fixed_start"]
        value = (
            f"{best['flight_time_min']:.1f} min ({best['date']} {best['start_lst']}); "
            f"start {fixed['start_lst']} LST {fixed['flight_time_min']:.1f} min ({fixed['date']})"
        )
        rows.append(("solar-area-battery", f"{design['label']}: yearly maximum clear-sky flight", value))
    for name in ("battery-uncertainty", "pv-uncertainty"):
        for box in results.get(name, {}).get("boxes", []):
            c = box["change_pct"]
            value = f"{c['median']:+.2f} % [{c['q1']:+.2f}, {c['q3']:+.2f}] of {box['nominal_flight_time_min']:.1f} min"
            rows.append((name, f"α_S = {box['solar_coverage']:g}: flight-time change, median [IQR]", value))
    for year in results.get("high-coverage", {}).get("years", []):
        rows += _year_headline("high-coverage", year["label"], year["year_scan"])
    return rows


def _figure_json(fig: go.Figure) -> str:
    # "</" may not appear inside a <script> element
    return fig.to_json().replace("</", "<\\/")


def _table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2rem auto; max-width: 1100px; color: #222; }
table { border-collapse: collapse; margin: 1rem 0; font-size: 0.9rem; }
th, td { border: 1px solid #ccc; padding: 0.3rem 0.6rem; text-align: left; vertical-align: top; }
th { background: #f3f3f3; }
.figure { height: 480px; margin: 1rem 0 2rem; }
"""

_RENDER = """
document.querySelectorAll("script.figure-data").forEach(function (block) {
  var spec = JSON.parse(block.textContent);
  Plotly.newPlot(block.dataset.target, spec.data, spec.layout, {responsive: true});
});
"""


def _section(result: dict[str, Any]) -> str:
    blocks = "".join(
        f'<div class="figure" id="{fid}"></div>'
        f'<script type="application/json" class="figure-data" data-target="{fid}">{_figure_json(fig)}</script>'
        for fid, fig in group_figures(result)
    )
    name = html.escape(result["group"])
    about = f"{html.escape(result['description'])} — {result['simulations']:,} simulations."
    return f'<section id="group-{name}"><h2>{name}</h2><p>{about}</p>{blocks}</section>'


def report_html(results: dict[str, dict[str, Any]], timings_s: dict[str, float], options: dict[str, Any]) -> str:
    """The report page: options, headline numbers, time per group, then every figure by group."""
    shown = html.escape(json.dumps({k: v for k, v in options.items() if k != "base"}))
    timings = [(name, f"{seconds:.1f} s") for name, seconds in timings_s.items()]
    parts = [
        "<!DOCTYPE html>",
        "<html lang='en'><head><meta charset='utf-8'><title>Sortie study report</title>",
        f"<style>{_STYLE}</style><script>{get_plotlyjs()}</script></head><body>",
        f"<h1>Sortie study report</h1><p>Model {html.escape(MODEL_VERSION)}; options <code>{shown}</code>.</p>",
        "<h2>Headline numbers</h2>",
        _table(("group", "quantity", "value"), headline(results)),
        "<h2>Time per group</h2>",
        _table(("group", "time"), timings),
        *(_section(result) for result in results.values()),
        f"<script>{_RENDER}</script></body></html>",
    ]
    return "\n".join(parts) + "\n"


def _csv(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(["" if v is None else v for v in row] for row in rows)
    return buffer.getvalue()


def _scan_tables(prefix: str, scan: dict[str, Any]) -> dict[str, str]:
    shifts = [shift_key(a) for a in scan["sigma_shifts"]]
    header = ["day_of_year", "date", "sunrise_lst", "sunset_lst", "best_start_lst", "max_flight_time_min"]
    header += [f"max_flight_time_min_sigma_shift_{a}" for a in shifts]
    rows = (
        [d["day_of_year"], d["date"], d["sunrise_lst"], d["sunset_lst"], d["best_start_lst"], d["max_flight_time_min"]]
        + [d["by_sigma_shift"][a] for a in shifts]
        for d in scan["days"]
    )
    grid = scan["grid"]
    cells = zip(grid["day_of_year"], grid["date"], grid["flight_time_min"], strict=True)
    return {
        f"{prefix}-days.csv": _csv(header, rows),
        f"{prefix}-grid.csv": _csv(["day_of_year", "date", *grid["start_lst"]], ([n, d, *row] for n, d, row in cells)),
    }


def _family_tables(prefix: str, cases: Sequence[dict[str, Any]]) -> dict[str, str]:
    params = sorted({k for c in cases for k in c["params"]})
    header = ["case", "label", *params, "runs", "censored", *[f"flight_time_min_{s}" for s in _STATS]]
    header += ["required_duration_min", "success_probability", "success_ci95_low", "success_ci95_high"]
    rows = []
    for c in cases:
        r = c["result"]
        s = r["success"]
        rows.append(
            [c["key"], c["label"], *[c["params"].get(p) for p in params], r["runs"], r["censored"]]
            + [r["flight_time_min"][k] for k in _STATS]
            + [s["required_duration_min"], s["probability"], *s["ci95"]]
        )
    curves = [c["result"]["survival"]["probability"] for c in cases]
    grid = max((c["result"]["survival"]["t_min"] for c in cases), key=len, default=[])
    survival = ([t, *[p[i] if i < len(p) else None for p in curves]] for i, t in enumerate(grid))
    return {
        f"{prefix}-summary.csv": _csv(header, rows),
        f"{prefix}-survival.csv": _csv(["t_min", *[c["key"] for c in cases]], survival),
    }


def _histogram_table(cases: Sequence[dict[str, Any]]) -> str:
    by_case = []
    for c in cases:
        h = c["result"]["histogram"]
        by_case.append(dict(zip(h["bin_edges_min"][:-1], h["probability"], strict=True)))
    starts = sorted({e for h in by_case for e in h})
    rows = ([e, e + 1.0, *[h.get(e, 0.0) for h in by_case]] for e in starts)
    return _csv(["bin_start_min", "bin_end_min", *[c["key"] for c in cases]], rows)


def _design_year_table(designs: Sequence[dict[str, Any]]) -> str:
    header = ["solar_coverage", "battery_capacity_ah"]
    header += [
        f"{kind}_{what}" for kind in ("optimised", "fixed") for what in ("max_flight_time_min", "date", "start_lst")
    ]
    rows = []
    for d in designs:
        row = [d["solar_coverage"], d["battery_capacity_ah"]]
        for kind in ("optimised", "fixed_start"):
            best = d["year"][kind]
            row += [best["flight_time_min"], best["date"], best["start_lst"]]
        rows.append(row)
    return _csv(header, rows)


def _box_table(boxes: Sequence[dict[str, Any]]) -> str:
    header = ["solar_coverage", "nominal_flight_time_min"]
    header += [f"change_{unit}_{k}" for unit in ("pct", "min") for k in _BOX_KEYS]
    rows = (
        [b["solar_coverage"], b["nominal_flight_time_min"]]
        + [b[f"change_{unit}"][k] for unit in ("pct", "min") for k in _BOX_KEYS]
        for b in boxes
    )
    return _csv(header, rows)


def group_tables(result: dict[str, Any]) -> dict[str, str]:
    """CSV tables of one group's answer: file name → text."""
    name = result["group"]
    if name == "clear-sky-year":
        return _scan_tables(name, result["year_scan"])
    if name in FAMILIES:
        tables = _family_tables(name, result["cases"])
        if name == "cloud-type":
            tables[f"{name}-histogram.csv"] = _histogram_table(result["cases"])
        return tables
    if name == "solar-area-battery":
        designs = result["designs"]
        daily = [
            {
                "key": d["label"],
                "label": d["label"],
                "params": {"solar_coverage": d["solar_coverage"], "battery_capacity_ah": d["battery_capacity_ah"]},
                "result": d["daily"],
            }
            for d in designs
        ]
        return {f"{name}-year.csv": _design_year_table(designs), **_family_tables(f"{name}-daily", daily)}
    if name in ("battery-uncertainty", "pv-uncertainty"):
        return {f"{name}-boxes.csv": _box_table(result["boxes"])}
    tables: dict[str, str] = {}
    for year in result["years"]:
        tables.update(_scan_tables(f"{name}-year-Q{year['battery_capacity_ah']:g}", year["year_scan"]))
    for family in result["realistic"]:
        tables.update(_family_tables(f"{name}-realistic-Q{family['battery_capacity_ah']:g}", family["cases"]))
    return tables
