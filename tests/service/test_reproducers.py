"""Odd input that once gave a 500 (or was queued and failed later): each is now a 4xx decided before any work.

Every case replays the exact request that went wrong and pins the status and the field named.
Where the database could matter (text it stores, ids and cursors it compares), the case runs on
both backends; a real ``sortie serve`` checks that a refused request leaves its keep-alive
connection usable.
"""

from __future__ import annotations

import base64
import json
import socket
import subprocess
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import select

from app.models import units
from app.settings import Settings
from simcore.jobs import registry
from tests.service.conftest import (
    SORTIE,
    drain,
    free_port,
    make_settings,
    start_sortie,
    stop_group,
    wait_until_serving,
)

MISSIONS, STUDIES = "/api/v1/missions", "/api/v1/studies"
JSON = {"Content-Type": "application/json"}
JOB_ID = "0123456789abcdef0123456789abcdef"


def strict_json(text: str) -> Any:
    """``text`` parsed as JSON proper: NaN and Infinity are not JSON."""

    def refuse(constant: str) -> Any:
        raise ValueError(f"{constant} is not JSON")

    return json.loads(text, parse_constant=refuse)


def refused(response: Any, status: int = 422) -> list[list[Any]]:
    """The locs of a refusal, checking its status and that its body is valid JSON."""
    assert response.status_code == status, response.text
    return [error["loc"] for error in strict_json(response.text)["detail"]]


def cursor(text: str) -> str:
    return base64.urlsafe_b64encode(text.encode()).decode()


# Raw bodies: what json.dumps would not write (NaN, an overflowing number, a lone surrogate).
MISSION_BODIES = [
    ('{"required_duration_min": NaN}', ["body", "required_duration_min"]),
    ('{"required_duration_min": Infinity}', ["body", "required_duration_min"]),
    ('{"required_duration_min": -Infinity}', ["body", "required_duration_min"]),
    ('{"required_duration_min": 1e400}', ["body", "required_duration_min"]),
    ('{"location": {"latitude_deg": NaN}}', ["body", "location", "latitude_deg"]),
    ('{"mission": {"trajectory": "waypoints", "waypoints_ne_m": [[0, 0], [NaN, 1], [1, 1]]}}', None),
    ('{"label": "\\ud800"}', ["body", "label"]),
    ('{"label": "a\\udc00b"}', ["body", "label"]),
    ('{"location": {"name": "\\ud800"}}', ["body", "location", "name"]),
    ('{"label": "a\\u0000b"}', ["body", "label"]),
    ('{"location": {"name": "bell\\u0007"}}', ["body", "location", "name"]),
    ('{"location": {"climate": "\\ud800"}}', ["body", "location", "climate"]),
    ('{"date": "9999-12-31", "start_time_lst": "23:59"}', ["body", "date"]),
    ('{"date": "1949-12-31"}', ["body", "date"]),
    ('{"monte_carlo": {"runs": "10"}}', ["body", "monte_carlo", "runs"]),
    ('{"monte_carlo": {"runs": true}}', ["body", "monte_carlo", "runs"]),
    ('{"monte_carlo": {"seed": "1"}}', ["body", "monte_carlo", "seed"]),
    ('{"mission": {"lawnmower": {"legs": false}}}', ["body", "mission", "lawnmower", "legs"]),
    ('{"mission": {"entry_waypoints_ne_m": [[0, 0], [0, 100]]}}', ["body", "mission", "entry_waypoints_ne_m"]),
    (
        '{"mission": {"trajectory": "lawnmower", "entry_waypoints_ne_m": [[0, 0]]}}',
        ["body", "mission", "entry_waypoints_ne_m"],
    ),
]


@pytest.mark.parametrize(("content", "loc"), MISSION_BODIES, ids=[content for content, _ in MISSION_BODIES])
def test_odd_mission_is_422_naming_the_field(client: TestClient, content: str, loc: list[Any] | None) -> None:
    locs = refused(client.post(MISSIONS, content=content, headers=JSON))
    if loc is None:  # somewhere inside the list of points
        assert any(found[:3] == ["body", "mission", "waypoints_ne_m"] for found in locs), locs
    else:
        assert loc in locs
    assert client.get(MISSIONS).json()["items"] == []  # nothing was queued


def test_valid_text_and_dates_at_the_bounds_are_accepted(client: TestClient) -> None:
    body = {
        "label": "Zürich ☀ 😀 line\nbreak\ttab",
        "location": {"name": "Kraków"},
        "date": "2100-12-31",
        "clouds": {"enabled": False},
        "monte_carlo": {"runs": 10.0},
    }
    accepted = client.post(MISSIONS, json=body)
    assert accepted.status_code == 202, accepted.text
    mission = client.get(f"{MISSIONS}/{accepted.json()['id']}").json()
    assert (mission["label"], mission["request"]["location"]["name"]) == (body["label"], "Kraków")
    assert mission["request"]["monte_carlo"]["runs"] == 10
    assert client.post(MISSIONS, json={"date": "1950-01-01", "monte_carlo": {"runs": 10}}).status_code == 202


def test_study_request_refuses_odd_numbers_too(client: TestClient) -> None:
    bodies = [
        ('{"kind": "year-scan", "options": {"sigma_shifts": [NaN]}}', ["body", "options", "sigma_shifts", 0]),
        ('{"kind": "year-scan", "options": {"step_min": "15"}}', ["body", "options", "step_min"]),
        ('{"kind": "group", "group": "cloud-type", "options": {"runs": true}}', ["body", "options", "runs"]),
        ('{"kind": "year-scan", "options": {"day_step": 1e400}}', ["body", "options", "day_step"]),
        ('{"kind": "year-scan", "request": {"date": "9999-01-01"}}', ["body", "request", "date"]),
        ('{"kind": "best-start", "request": {"label": "\\ud800"}}', ["body", "request", "label"]),
        ('{"kind": "\\ud800"}', ["body", "kind"]),
    ]
    for content, loc in bodies:
        assert loc in refused(client.post(STUDIES, content=content, headers=JSON)), content
    assert client.get(STUDIES).json()["items"] == []


GROUP_CONFLICTS = [
    # (group, base clouds, field named, what the message says the group set)
    ("extreme-atmosphere", {"min_dwell_min": 21}, "min_dwell_min", "mean_cloudy_h = 0.5 h"),
    ("extreme-atmosphere", {"step_min": 25, "ramp_min": 25}, "step_min", "mean_cloudy_h = 0.5 h"),
    ("variable-atmosphere", {"step_min": 25, "ramp_min": 25}, "step_min", "mean_cloudy_h = 0.5 h"),
    (
        "cloud-type",
        {"min_dwell_min": 51, "mean_cloudy_h": 2, "mean_clear_h": 2},
        "min_dwell_min",
        "mean_cloudy_h = 1 h",
    ),
    (
        "realistic-atmosphere",
        {"min_dwell_min": 51, "mean_cloudy_h": 2, "mean_clear_h": 2},
        "min_dwell_min",
        "mean_cloudy_h = 1 h",
    ),
    (
        "high-coverage",
        {"min_dwell_min": 51, "mean_cloudy_h": 2, "mean_clear_h": 2},
        "min_dwell_min",
        "mean_cloudy_h = 1 h",
    ),
]


@pytest.mark.parametrize(("group", "clouds", "field", "forced"), GROUP_CONFLICTS)
def test_group_that_cannot_take_the_base_mission_is_422_naming_the_field(
    client: TestClient, group: str, clouds: dict[str, Any], field: str, forced: str
) -> None:
    body = {"kind": "group", "group": group, "request": {"clouds": clouds}, "options": {"runs": 20}}
    response = client.post(STUDIES, json=body)
    assert ["body", "request", "clouds", field] in refused(response)
    message = response.json()["detail"][0]["msg"]
    assert f"the group {group} sets {forced}; with {field} = {clouds[field]:g} min" in message
    assert "must be >= min_dwell_min + step_min" in message
    assert client.get(STUDIES).json()["items"] == []  # refused before anything was queued


def test_ids_that_are_not_job_ids_are_404_without_the_database(client: TestClient) -> None:
    def no_database(job_id: str) -> None:
        raise AssertionError(f"the database was asked for {job_id!r}")

    client.app.state.queue.get = no_database
    for prefix in (MISSIONS, STUDIES):
        for job_id in ("%00", "nope", JOB_ID.upper(), JOB_ID + "0", "%ED%A0%80", "..%2F..%2Fetc"):
            for suffix in ("", "/result") + (("/samples.csv",) if prefix == MISSIONS else ()):
                response = client.get(f"{prefix}/{job_id}{suffix}")
                assert response.status_code == 404, (job_id, suffix, response.text)
                strict_json(response.text)
            assert client.delete(f"{prefix}/{job_id}").status_code == 404


@pytest.mark.parametrize(
    "value",
    [
        "OTk5OS0xMi0zMVQyMzo1OTo1OS0xNDowMHx4",  # 9999-12-31T23:59:59-14:00|x
        cursor(f"9999-12-31T23:59:59-14:00|{JOB_ID}"),  # the date overflows once moved to UTC
        cursor(f"0001-01-01T00:00:00+14:00|{JOB_ID}"),  # ... or underflows
        cursor("2026-07-15T12:00:00+00:00|\x00"),
        cursor(f"2026-07-15T12:00:00+00:00|{JOB_ID}\x00"),
        cursor(f"2026-07-15T12:00:00\x00+00:00|{JOB_ID}"),
        "\x00",
    ],
)
def test_cursor_that_this_api_did_not_write_is_422(client: TestClient, value: str) -> None:
    for path in (MISSIONS, STUDIES):
        assert refused(client.get(path, params={"cursor": value})) == [["query", "cursor"]]


def test_a_cursor_this_api_wrote_still_pages(client: TestClient) -> None:
    ids = [client.post(MISSIONS, json={"monte_carlo": {"runs": 10, "seed": seed}}).json()["id"] for seed in (1, 2, 3)]
    first = client.get(MISSIONS, params={"limit": 2}).json()
    rest = client.get(MISSIONS, params={"limit": 2, "cursor": first["next_cursor"]}).json()
    assert sorted(m["id"] for m in first["items"] + rest["items"]) == sorted(ids)


@pytest.mark.slow  # several seconds (processes, a server, a study): make test, not test-fast
def test_invalid_dates_exit_2_from_the_cli() -> None:
    for body in ('{"date": "9999-12-31", "start_time_lst": "23:59"}', '{"required_duration_min": NaN}'):
        proc = subprocess.run(
            [*SORTIE, "simulate", "-", "--json"], input=body, capture_output=True, text=True, timeout=300
        )
        assert proc.returncode == 2, proc.stderr
        assert "Traceback" not in proc.stderr and proc.stdout == ""


def test_a_failed_computation_tells_clients_its_type_not_its_message(
    client: TestClient, settings: Settings, monkeypatch: pytest.MonkeyPatch
) -> None:
    def broken(*_args: Any, **_kwargs: Any) -> None:
        raise ValueError("cannot open /srv/secret/table.csv: token=abc123")

    monkeypatch.setattr(type(registry()["mission"]), "compute", broken)
    mission_id = client.post(MISSIONS, json={"clouds": {"enabled": False}, "monte_carlo": {"runs": 4}}).json()["id"]
    drain(settings)
    mission = client.get(f"{MISSIONS}/{mission_id}").json()
    assert mission["status"] == "failed"
    assert mission["error"] == f"the computation failed (ValueError); see the service log, job {mission_id}"
    conflict = client.get(f"{MISSIONS}/{mission_id}/result")
    assert conflict.status_code == 409 and "secret" not in conflict.text and "ValueError" in conflict.text
    # The operator keeps the whole message.
    with client.app.state.queue.engine.connect() as conn:
        (last_error,) = conn.execute(select(units.c.last_error).where(units.c.job_id == mission_id)).one()
    assert last_error == "ValueError: cannot open /srv/secret/table.csv: token=abc123"


def _http(sock: socket.socket, method: str, path: str, body: str = "") -> tuple[int, dict[str, str], bytes]:
    """One HTTP/1.1 request on an open connection, and its response (Content-Length bodies only)."""
    data = body.encode("utf-8", "surrogatepass")
    head = f"{method} {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
    sock.sendall(f"{head}Content-Length: {len(data)}\r\n\r\n".encode() + data)
    buffer = b""
    while b"\r\n\r\n" not in buffer:
        chunk = sock.recv(65536)
        assert chunk, "the server closed the connection"
        buffer += chunk
    raw_head, rest = buffer.split(b"\r\n\r\n", 1)
    status_line, *lines = raw_head.decode("latin-1").split("\r\n")
    headers = {name.lower(): value.strip() for name, value in (line.split(":", 1) for line in lines)}
    while len(rest) < int(headers.get("content-length", 0)):
        chunk = sock.recv(65536)
        assert chunk, "the server closed the connection"
        rest += chunk
    return int(status_line.split()[1]), headers, rest


@pytest.mark.slow  # several seconds (processes, a server, a study): make test, not test-fast
def test_refusals_keep_the_connection_alive(tmp_path: Path) -> None:
    settings = make_settings(f"sqlite:///{tmp_path / 'sortie.db'}", migrate_on_start=True)
    port = free_port()
    server = start_sortie(["serve", "--port", str(port), "--workers", "0"], settings, tmp_path / "serve.log")
    try:
        wait_until_serving(f"http://127.0.0.1:{port}", server)
        with socket.create_connection(("127.0.0.1", port), timeout=30) as sock:
            for content, _loc in MISSION_BODIES:
                status, headers, body = _http(sock, "POST", MISSIONS, content)
                assert status == 422 and headers.get("connection") != "close", content
                strict_json(body.decode())
            for path in (f"{MISSIONS}/%00", f"{MISSIONS}?cursor=OTk5OS0xMi0zMVQyMzo1OTo1OS0xNDowMHx4"):
                status, headers, _ = _http(sock, "GET", path)
                assert status in (404, 422) and headers.get("connection") != "close", path
            status, _, body = _http(sock, "GET", MISSIONS)  # the same connection still answers
            assert status == 200 and json.loads(body)["items"] == []
    finally:
        stop_group(server)
