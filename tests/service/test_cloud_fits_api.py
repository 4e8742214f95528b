"""``POST /api/v1/cloud-fits``: a measured series in, the fitted cloud parameters out."""

from __future__ import annotations

import datetime as dt
import subprocess
from pathlib import Path
from typing import Any

import pandas as pd
import pytest
from fastapi.testclient import TestClient

from simcore.clouds.fit import PARAMETERS, Site
from simcore.clouds.synthetic import simulated_series
from simcore.mission_setup import cloud_params
from simcore.schemas.mission_request import Clouds, MissionRequest
from tests.service.conftest import SORTIE

FITS = "/api/v1/cloud-fits"
SITE = Site(52.2297, 21.0122, "Etc/GMT-1", 106.0)


@pytest.fixture
def database_url(tmp_path: Path) -> str:
    return f"sqlite:///{tmp_path / 'sortie.db'}"


def test_fit_answers_parameters_ready_for_a_mission(client: TestClient) -> None:
    series = simulated_series(cloud_params(Clouds()), SITE, dt.date(2026, 6, 1), 45, seed=3)
    csv = series[["time", "ghi_wm2"]].to_csv(index=False, float_format="%.1f")
    body = {"latitude_deg": 52.2297, "longitude_deg": 21.0122, "timezone": "Etc/GMT-1", "csv": csv, "bootstrap": 20}
    response = client.post(FITS, json=body)
    assert response.status_code == 200, response.text
    fit = response.json()
    assert set(PARAMETERS) <= set(fit) and set(fit["ci95"]) == set(PARAMETERS)
    assert fit["mean_cloudy_h"] == pytest.approx(1.0, rel=0.2)
    MissionRequest.model_validate({"clouds": fit["clouds"]})  # pastes into a request as it is


def test_fits_beyond_the_allowance_are_503_with_retry_after(client: TestClient) -> None:
    # SORTIE_MAX_CONCURRENT_FITS (1): while one fit holds the process's slot, another is refused
    # before any work, with Retry-After; once the slot is free the same body is fitted.
    from app.api.routes.cloud_fits import FIT_RETRY_AFTER_S

    series = simulated_series(cloud_params(Clouds()), SITE, dt.date(2026, 6, 1), 20, seed=4)
    csv = series[["time", "ghi_wm2"]].to_csv(index=False, float_format="%.1f")
    body = {"latitude_deg": 52.2297, "longitude_deg": 21.0122, "timezone": "Etc/GMT-1", "csv": csv, "bootstrap": 10}
    assert client.post(FITS, json=body).status_code == 200
    slots = client.app.state.cloud_fit_slots
    assert slots.acquire(blocking=False)  # a fit in progress
    try:
        busy = client.post(FITS, json=body)
    finally:
        slots.release()
    assert busy.status_code == 503, busy.text
    assert busy.headers["Retry-After"] == str(FIT_RETRY_AFTER_S)
    assert "retry" in busy.json()["detail"]
    assert client.post(FITS, json=body).status_code == 200


@pytest.mark.parametrize(
    ("change", "loc"),
    [
        ({"csv": "time,colour\n2026-01-01,red\n"}, ["body", "csv"]),
        ({"latitude_deg": 95}, ["body", "latitude_deg"]),
        ({"timezone": "Mars/Olympus"}, ["body", "timezone"]),
    ],
)
def test_bad_fit_requests_are_422_naming_the_field(client: TestClient, change: dict, loc: list[str]) -> None:
    body = {"latitude_deg": 52.0, "longitude_deg": 21.0, "csv": "time,ghi_wm2\n2026-01-01T00:00,0\n", **change}
    if "timezone" in change:
        body["csv"] = "time,ghi_wm2\n" + "".join(f"2026-01-01T{h:02d}:00,0\n" for h in range(10))
    response = client.post(FITS, json=body)
    assert response.status_code == 422, response.text
    assert loc in [error["loc"] for error in response.json()["detail"]]


#: Twelve days of 10-min GHI measured at SITE, its times naive in UTC + 1 h, across the spring-forward night.
SPRING = simulated_series(cloud_params(Clouds()), SITE, dt.date(2026, 3, 22), 12, seed=5)


def spring_csv(frame: Any = None) -> str:
    return (SPRING if frame is None else frame)[["time", "ghi_wm2"]].to_csv(index=False, float_format="%.1f")


def duplicated_row() -> str:
    return spring_csv(pd.concat([SPRING.iloc[:50], SPRING.iloc[49:]]))


SERIES_FAULTS = [
    # (id, changes to the body, loc, message)
    ("a-repeated-row", {"csv": duplicated_row()}, "csv", "time: row 51 (2026-03-22 08:10:00) repeats the time of"),
    ("a-path-for-a-zone", {"timezone": "../../../etc/passwd"}, "timezone", "unknown IANA time zone '../../../etc"),
    ("nul-in-the-zone", {"timezone": "Europe/Warsaw\x00"}, "timezone", "unknown IANA time zone 'Europe/Warsaw\\x00'"),
    (
        "naive-times-across-the-gap",
        {"timezone": "Europe/Warsaw"},
        "csv",
        "time: row 1021 (2026-03-29 02:00:00) does not exist in Europe/Warsaw: its clocks skip it",
    ),
    (
        "the-wrong-zone",
        {"timezone": "Etc/GMT+3"},
        "csv",
        "time: the measured day runs 4.0 h later than the sun's at this site in Etc/GMT+3",
    ),
]


@pytest.mark.parametrize(
    ("change", "field", "message"), [f[1:] for f in SERIES_FAULTS], ids=[f[0] for f in SERIES_FAULTS]
)
@pytest.mark.slow
def test_a_series_the_fit_cannot_read_is_422_saying_where(
    client: TestClient, change: dict, field: str, message: str, tmp_path: Path
) -> None:
    body = {"latitude_deg": 52.2297, "longitude_deg": 21.0122, "timezone": "Etc/GMT-1", "csv": spring_csv()}
    body.update(change, bootstrap=10)
    response = client.post(FITS, json=body)
    assert response.status_code == 422, response.text[:500]
    (error,) = response.json()["detail"]
    assert error["loc"] == ["body", field] and message in error["msg"], error
    if "\x00" in body["timezone"]:
        return  # no command line holds NUL
    # The CLI says the same, without a traceback.
    series = tmp_path / "series.csv"
    series.write_text(body["csv"])
    args = ["clouds", "fit", str(series), "--lat", "52.2297", "--lon", "21.0122", "--tz", body["timezone"]]
    proc = subprocess.run([*SORTIE, *args, "--bootstrap", "10"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert error["msg"] in proc.stderr


def test_the_series_in_its_own_zone_is_still_fitted(client: TestClient) -> None:
    body = {"latitude_deg": 52.2297, "longitude_deg": 21.0122, "timezone": "Etc/GMT-1", "csv": spring_csv()}
    response = client.post(FITS, json={**body, "bootstrap": 10})
    assert response.status_code == 200, response.text
    fit = response.json()
    assert all(isinstance(fit[name], float) for name in PARAMETERS)
    assert all(isinstance(bound, float) for bounds in fit["ci95"].values() for bound in bounds)
