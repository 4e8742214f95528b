"""The cloud forecast in the dashboard: paste an Open-Meteo response or edit an hourly table, see the cover."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest

from tests.browser.test_dashboard_browser import mission_id_of, plot_data

RECORDED = Path(__file__).parents[1] / "data" / "open_meteo_warsaw_2026-07-15.json"

pytestmark = [pytest.mark.browser, pytest.mark.xdist_group("browser")]


def test_pasted_open_meteo_response_runs_and_draws_the_cover(server: Any, new_page: Any) -> None:
    page = new_page(server)
    page.goto("/")
    page.fill("#f-date", "2026-07-15")  # the recorded forecast's day (the form defaults to tomorrow)
    page.dispatch_event("#f-date", "change")
    page.fill("#f-clouds-forecast", RECORDED.read_text())
    page.fill("#f-monte_carlo-runs", "200")
    page.click("#submit-mission")
    page.wait_for_url(re.compile(r"/missions/[A-Za-z0-9_-]+$"))
    result = server.result(mission_id_of(page))
    assert result["request"]["clouds"]["forecast"]["open_meteo"] == json.loads(RECORDED.read_text())
    page.wait_for_selector("#mission[data-plotted=true]", timeout=30_000)
    traces = {trace["name"]: trace for trace in plot_data(page, "#survival-plot")}
    cover = traces["Forecast cloud cover"]
    # Take-off 12:00 LST is 13:00 CEST: the first step is the recorded 13:00 hour.
    assert cover["x"][0] == 0 and cover["y"][0] == json.loads(RECORDED.read_text())["hourly"]["cloud_cover"][13]
    assert cover["yaxis"] == "y2"


def test_hourly_table_writes_the_forecast(server: Any, new_page: Any) -> None:
    page = new_page(server)
    page.goto("/")
    page.fill("#f-clouds-forecast", RECORDED.read_text())
    page.click("#forecast-edit-table")
    assert page.locator("#forecast-table tbody tr").count() == 48
    cell = page.locator("#forecast-table tbody tr").nth(13).locator("input").nth(1)
    cell.fill("90")
    cell.dispatch_event("change")
    forecast = json.loads(page.input_value("#f-clouds-forecast"))
    assert forecast["utc_offset_seconds"] == 7200 and forecast["episode_h"] == 2.5
    assert forecast["hourly"][13] == {**forecast["hourly"][13], "time": "2026-07-15T13:00", "cloud_cover_pct": 90}
    page.click("#forecast-add-hour")
    assert json.loads(page.input_value("#f-clouds-forecast"))["hourly"][-1]["time"] == "2026-07-17T00:00"


def test_mission_page_lists_the_forecast_in_one_row(server: Any, new_page: Any) -> None:
    page = new_page(server)
    page.goto("/")
    page.fill("#f-date", "2026-07-15")  # the recorded forecast's day (the form defaults to tomorrow)
    page.dispatch_event("#f-date", "change")
    page.fill("#f-clouds-forecast", RECORDED.read_text())
    page.fill("#f-monte_carlo-runs", "50")
    page.click("#submit-mission")
    page.wait_for_url(re.compile(r"/missions/[A-Za-z0-9_-]+$"))
    page.wait_for_selector("#parameters tr[data-path='clouds.forecast']", timeout=30_000)
    assert page.locator("#parameters tr[data-path^='clouds.forecast.']").count() == 0
    assert "48 hours (Open-Meteo)" in page.text_content("#parameters tr[data-path='clouds.forecast'] td")
