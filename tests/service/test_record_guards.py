"""Absurd aircraft records and patterns are 422s naming the field, and none freezes the service (both backends).

A drag polar with C_L = 1e200 sent the least-squares fit into an endless loop in LAPACK that held
the GIL: `/healthz` stopped answering, SIGTERM was ignored, and the power curve, a mission naming
the record and `sortie aircraft check` hung alike. A polar row of Infinity was stored (SQLite wrote
Infinity and read back null; PostgreSQL answered 500) and flew at P = 100 %. A lawn-mower of 100
legs of 20 km was accepted (202).
"""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import time
from pathlib import Path
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient

from app.db import create_db_engine, upgrade
from app.models import ANONYMOUS
from app.settings import Settings
from app.stores import AIRCRAFT, RecordStore
from tests.glider import GLIDER
from tests.service.conftest import (
    REPO,
    SORTIE,
    free_port,
    make_settings,
    service_env,
    start_sortie,
    stop_group,
    wait_until_serving,
)

RECORD: dict[str, Any] = {**GLIDER, "name": "hawk-2"}
HUGE_POLAR = {**RECORD, "name": "huge-polar", "drag": {"polar": [[0.0, 0.02], [1e200, 0.03], [2e200, 0.05]]}}
HUGE_LAWNMOWER = {"mission": {"trajectory": "lawnmower", "lawnmower": {"legs": 100, "leg_m": 20000}}}
#: How long any one answer may take here [s]: a regression fails on it instead of hanging.
ANSWER_S = 15.0


class StoredEarlier:
    """A record as a release before today's checks stored it: its content, hashed as the store hashes records."""

    def __init__(self, content: dict[str, Any]) -> None:
        self.name = content["name"]
        self._content = content

    def content_hash(self) -> str:
        text = json.dumps(self._content, sort_keys=True, separators=(",", ":"))
        return "sha256:" + hashlib.sha256(text.encode()).hexdigest()

    def model_dump(self, mode: str = "json") -> dict[str, Any]:
        return self._content


def _store_earlier(settings: Settings, content: dict[str, Any]) -> None:
    engine = create_db_engine(settings)
    upgrade(engine)
    RecordStore(engine, settings).add(AIRCRAFT, StoredEarlier(content), ANONYMOUS)  # type: ignore[arg-type]
    engine.dispose()


def _locs(response: httpx.Response) -> list[str]:
    return [".".join(str(part) for part in error["loc"]) for error in response.json()["detail"]]


def _names_the_polar_of_the_aircraft(response: httpx.Response) -> bool:
    """A 422 whose one error in the record's branch of ``design.aircraft`` (a name or a record) is its polar."""
    record_errors = [loc for loc in _locs(response) if not loc.endswith(".str")]
    return (
        response.status_code == 422
        and len(record_errors) == 1
        and record_errors[0].startswith("body.design.aircraft.")
        and record_errors[0].endswith(".drag.polar")
    )


@pytest.mark.slow  # several seconds (processes, a server, a study): make test, not test-fast
@pytest.mark.timeout(180)
def test_absurd_records_and_patterns_are_422_and_the_server_keeps_answering(database_url: str, tmp_path: Path):
    settings = make_settings(database_url, workers=0)
    _store_earlier(settings, HUGE_POLAR)
    port = free_port()
    base_url = f"http://127.0.0.1:{port}"
    server = start_sortie(["serve", "--port", str(port), "--workers", "0"], settings, tmp_path / "serve.log")
    try:
        wait_until_serving(base_url, server, timeout_s=120.0)
        with httpx.Client(base_url=base_url, timeout=ANSWER_S) as http:
            added = http.post("/api/v1/aircraft", json={**HUGE_POLAR, "name": "huge-polar-2"})
            assert added.status_code == 422, added.text
            assert _locs(added) == ["body.drag.polar"] and "outside the physical range -2 … 3" in added.text
            inline = http.post("/api/v1/missions", json={"design": {"aircraft": HUGE_POLAR}})
            assert _names_the_polar_of_the_aircraft(inline), inline.text
            # the record an earlier release stored: named, its curve asked, it computes nothing
            curve = http.get("/api/v1/aircraft/huge-polar/power-curve")
            assert curve.status_code == 422, curve.text
            assert _locs(curve) == ["path.name.drag.polar"] and "the stored record fails" in curve.text
            named = http.post("/api/v1/missions", json={"design": {"aircraft": "huge-polar"}})
            assert _names_the_polar_of_the_aircraft(named), named.text
            # Infinity and NaN, which JSON has no way to write, are refused, not stored
            for text in ("Infinity", "NaN"):
                body = json.dumps({**RECORD, "name": "odd", "drag": {"polar": [[0.0, 0.02], [0.5, 0.03], [1.0, 0.05]]}})
                body = body.replace("[1.0, 0.05]", f"[{text}, 0.05]")
                odd = http.post("/api/v1/aircraft", content=body, headers={"content-type": "application/json"})
                assert odd.status_code == 422 and _locs(odd) == ["body.drag.polar.2.0"], odd.text
            assert http.get("/api/v1/aircraft/odd").status_code == 404
            lawnmower = http.post("/api/v1/missions", json=HUGE_LAWNMOWER)
            assert lawnmower.status_code == 422 and _locs(lawnmower) == ["body.mission.lawnmower.leg_m"]
            assert "longer than the 1 h a six_dof lap may last" in lawnmower.text
            # all the while the server answered at once
            t0 = time.monotonic()
            assert http.get("/healthz").status_code == 200
            assert time.monotonic() - t0 < 1.0
        # and it stops when asked
        os.killpg(server.pid, signal.SIGTERM)
        assert server.wait(timeout=30) is not None
    finally:
        stop_group(server)


@pytest.mark.timeout(120)
@pytest.mark.slow
def test_sortie_aircraft_check_refuses_the_huge_polar_as_a_file_and_by_name(database_url: str, tmp_path: Path):
    settings = make_settings(database_url)
    _store_earlier(settings, HUGE_POLAR)
    path = tmp_path / "huge.json"
    path.write_text(json.dumps(HUGE_POLAR))
    for target in (str(path), "huge-polar"):
        check = subprocess.run(
            [*SORTIE, "aircraft", "check", target],
            cwd=REPO,
            env=service_env(settings),
            capture_output=True,
            text=True,
            timeout=90,
        )
        assert check.returncode == 2, (target, check.returncode, check.stderr)
        assert "drag.polar" in check.stderr and "outside the physical range -2 … 3" in check.stderr


def test_a_record_with_a_polar_and_a_measured_power_says_so_in_its_power_curve(client: TestClient) -> None:
    both = {**RECORD, "name": "both", "level_power": {"electric_w": 30.0, "airspeed_ms": 11.0}}
    assert client.post("/api/v1/aircraft", json=both).status_code == 201
    curve = client.get("/api/v1/aircraft/both/power-curve").json()
    assert curve["power_basis"].startswith("the measured level power 30 W at 11 m/s and 1.225 kg/m3, not the drag")
    assert client.get("/api/v1/aircraft/hawk-2/power-curve").status_code == 404
    assert (
        client.get("/api/v1/aircraft/atlantiksolar/power-curve")
        .json()["power_basis"]
        .startswith("the measured level power 35.8 W")
    )
    assert client.get("/api/v1/aircraft/cularis/power-curve").json()["power_basis"].startswith("the trimmed 6-DoF")


def test_a_datasheet_temperature_coefficient_is_stored_as_beta(client: TestClient) -> None:
    datasheet = {**RECORD, "name": "datasheet", "pv": {**RECORD["pv"], "temperature_coefficient_pct_per_k": -0.35}}
    added = client.post("/api/v1/aircraft", json=datasheet)
    assert added.status_code == 201, added.text
    stored = client.get("/api/v1/aircraft/datasheet").json()["pv"]
    assert stored["temperature_coefficient_per_k"] == 0.0035 and "temperature_coefficient_pct_per_k" not in stored
    # the same cell written as β_ref is the very same record
    as_beta = {**datasheet, "pv": {**RECORD["pv"], "temperature_coefficient_per_k": 0.0035}}
    again = client.post("/api/v1/aircraft", json=as_beta)
    assert again.status_code == 200 and again.json()["content_hash"] == added.json()["content_hash"]
