"""Missions in wind through the REST API: computed by the workers as in-process, refused with the field named."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from app.settings import Settings
from simcore.montecarlo import simulate
from simcore.schemas.mission_request import MissionRequest
from tests.service.conftest import drain
from tests.test_wind_forecast import RESPONSE

MISSIONS = "/api/v1/missions"
WINDY = {
    "mission": {"fidelity": "quasi_steady"},
    "monte_carlo": {"runs": 12},
    "wind": {"speed_ms": 4.0, "direction_deg": 250.0, "turbulence": "light",
             "uncertainty": {"speed_sigma_ms": 1.0, "direction_sigma_deg": 15.0}},
}  # fmt: skip


@pytest.fixture
def database_url(tmp_path: Path) -> str:
    return f"sqlite:///{tmp_path / 'sortie.db'}"


@pytest.mark.slow
def test_a_windy_mission_on_the_workers_is_the_in_process_one(client: TestClient, settings: Settings) -> None:
    response = client.post(MISSIONS, json=WINDY)
    assert response.status_code == 202, response.text
    drain(settings)
    result = client.get(f"{response.headers['location']}/result").json()
    expected = simulate(MissionRequest.model_validate(WINDY)).model_dump(mode="json")
    for key in ("success", "flight_time_min", "wind", "pattern", "decision_reasons"):
        assert result[key] == expected[key], key
    assert result["wind"]["turbulence"]["level"] == "light"


def test_a_wind_above_the_limit_shows_its_no_go_in_the_mission_status(client: TestClient, settings: Settings) -> None:
    body = {**WINDY, "wind": {"speed_ms": 9.0, "reference_height_m": 100.0}, "monte_carlo": {"runs": 4}}
    response = client.post(MISSIONS, json=body)
    drain(settings)
    status = client.get(response.headers["location"]).json()
    assert status["decision"] == "no-go" and "limit of 8 m/s" in status["decision_reason"]


@pytest.mark.parametrize(
    ("wind", "loc"),
    [
        ({"speed_ms": 3.0, "forecast": {"open_meteo": RESPONSE}}, ["body", "wind"]),
        ({"direction_deg": -10.0}, ["body", "wind", "direction_deg"]),
        ({"turbulence": "gale"}, ["body", "wind", "turbulence"]),
    ],
)
def test_bad_wind_is_422_naming_the_field(client: TestClient, wind: dict, loc: list[str]) -> None:
    response = client.post(MISSIONS, json={"wind": wind})
    assert response.status_code == 422
    assert any(error["loc"][: len(loc)] == loc for error in response.json()["detail"]), response.text


def test_a_wind_forecast_ending_before_the_required_duration_is_422(client: TestClient) -> None:
    short = copy.deepcopy(RESPONSE)
    short["hourly"] = {name: values[:2] for name, values in short["hourly"].items()}
    response = client.post(MISSIONS, json={"wind": {"forecast": {"open_meteo": short}}, "required_duration_min": 90})
    assert response.status_code == 422
    locs = [error["loc"] for error in response.json()["detail"]]
    assert ["body", "wind", "forecast", "open_meteo", "hourly"] in locs, locs
