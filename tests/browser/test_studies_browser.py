"""The studies pages in a real browser against a real ``sortie serve``: start from the form, follow, draw."""

from __future__ import annotations

import re
from typing import Any

import pytest

from tests.browser.test_dashboard_browser import plot_data

pytestmark = [pytest.mark.browser, pytest.mark.xdist_group("browser")]


def test_a_study_started_from_the_form_draws_its_figures(server: Any, new_page: Any) -> None:
    page = new_page(server)
    page.goto("/studies")
    assert page.get_attribute("nav a[href='/studies']", "aria-current") == "page"
    page.select_option("#study-kind", "group")
    page.select_option("#study-group", "cloud-type")
    page.fill("#study-runs", "20")
    page.click("#study-submit")
    page.wait_for_url(re.compile(r"/studies/[A-Za-z0-9_-]+$"))
    study_id = page.url.rsplit("/", 1)[1]
    page.wait_for_selector("#study[data-drawn=true]", timeout=60_000)

    study = server.http.get(f"/api/v1/studies/{study_id}").json()
    assert study["status"] == "succeeded" and study["group"] == "cloud-type"
    assert study["request"]["options"]["runs"] == 20
    assert study["progress"]["units_done"] == study["progress"]["units_total"]
    result = server.http.get(f"/api/v1/studies/{study_id}/result").json()

    survival = plot_data(page, "#figure-cloud-type-survival")
    histogram = plot_data(page, "#figure-cloud-type-histogram")
    labels = [case["label"] for case in result["cases"]]
    assert [trace["name"] for trace in survival] == labels == [trace["name"] for trace in histogram]
    # The drawn curves are the stored answer's, point for point.
    for trace, case in zip(survival, result["cases"], strict=True):
        assert trace["y"] == case["result"]["survival"]["probability"]
    for trace, case in zip(histogram, result["cases"], strict=True):
        assert trace["y"] == case["result"]["histogram"]["probability"] and sum(trace["y"]) > 0.99


def test_year_scan_page_draws_the_heatmap_and_the_bands(server: Any, new_page: Any) -> None:
    body = {"kind": "year-scan", "options": {"step_min": 120, "day_step": 60, "sigma_shifts": [-1.0, 0.0, 1.0]}}
    response = server.http.post("/api/v1/studies", json=body)
    assert response.status_code in (200, 202), response.text
    page = new_page(server)
    page.goto(response.json()["links"]["page"])
    page.wait_for_selector("#study[data-drawn=true]", timeout=60_000)
    result = server.http.get(response.json()["links"]["result"]).json()

    (heatmap,) = plot_data(page, "#figure-year-heatmap")
    assert heatmap["type"] == "heatmap"
    assert heatmap["x"] == result["grid"]["day_of_year"] and len(heatmap["x"]) == 7
    assert heatmap["y"] == result["grid"]["start_lst"]
    assert any(value is not None for row in heatmap["z"] for value in row)
    curves = plot_data(page, "#figure-year-max")
    # Lower and upper edge of the α_σ = ±1 band, then the median curve.
    assert [trace.get("name") for trace in curves][1:] == ["α_σ = ±1", "median model (α_σ = 0)"]
    assert curves[-1]["y"] == [day["max_flight_time_min"] for day in result["days"]]
