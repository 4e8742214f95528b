"""Figures of the studies' answers, as Plotly JSON for the dashboard."""

from __future__ import annotations

import json
from typing import Any

import plotly.graph_objects as go

from simcore.studies import report


def _best_start_figure(answer: dict[str, Any]) -> go.Figure:
    """Flight time (median over the runs) and success probability of every start of a best-start scan."""
    starts = [s["start_lst"] for s in answer["scan"]]
    fig = go.Figure(
        layout={
            "title": {"text": f"Start times of {answer['date']}"},
            "xaxis": {"title": {"text": "start time [LST]"}},
            "yaxis": {"title": {"text": "flight time [min]"}},
            "yaxis2": {"title": {"text": "P(success)"}, "overlaying": "y", "side": "right", "range": [0.0, 1.02]},
            "template": report.TEMPLATE,
        }
    )
    fig.add_trace(go.Scatter(x=starts, y=[s["flight_time_min"] for s in answer["scan"]], name="flight time"))
    fig.add_trace(
        go.Scatter(
            x=starts,
            y=[s["success_probability"] for s in answer["scan"]],
            name="P(success)",
            yaxis="y2",
            line={"dash": "dash"},
        )
    )
    return fig


def study_figures(answer: dict[str, Any]) -> list[dict[str, Any]]:
    """``[{"id", "figure"}]``: every figure of a study's answer as Plotly JSON (the report's figure builders)."""
    if answer["kind"] == "group":
        figures = report.group_figures(answer)
    elif answer["kind"] == "year-scan":
        figures = [
            ("year-heatmap", report.heatmap_figure(answer, "Clear-sky flight time by day and start (median model)")),
            ("year-max", report.max_flight_figure(answer, "Maximum clear-sky flight time per day")),
        ]
    else:
        figures = [("best-start", _best_start_figure(answer))]
    return [{"id": name, "figure": json.loads(figure.to_json())} for name, figure in figures]
