"""What scripts rely on (both backends): Retry-After, immutable results with ETags, ?wait=, links, filters, names."""

from __future__ import annotations

import threading
import time

from fastapi.testclient import TestClient

from app.settings import Settings
from tests.service.conftest import drain, small_request

MISSIONS = "/api/v1/missions"


def body(runs: int = 6, **fields: object) -> dict:
    return small_request(runs=runs, **fields).model_dump(mode="json")


def test_live_jobs_say_when_to_ask_again_and_results_are_immutable(client: TestClient, settings: Settings) -> None:
    accepted = client.post(MISSIONS, json=body())
    assert accepted.status_code == 202 and accepted.headers["Retry-After"] == "1"
    links = accepted.json()["links"]
    assert links["page"] == f"/missions/{accepted.json()['id']}"
    queued = client.get(links["self"])
    assert queued.headers["Retry-After"] == "1" and queued.json()["links"] == links
    drain(settings)
    done = client.get(links["self"])
    assert "Retry-After" not in done.headers
    result = client.get(links["result"])
    etag = result.headers["ETag"]
    assert etag == f'"{accepted.json()["id"]}"' and "immutable" in result.headers["Cache-Control"]
    again = client.get(links["result"], headers={"If-None-Match": etag})
    assert again.status_code == 304 and again.content == b""
    assert client.get(links["result"], headers={"If-None-Match": '"other"'}).status_code == 200

    study = client.post(
        "/api/v1/studies", json={"kind": "best-start", "request": body(runs=2), "options": {"step_min": 240}}
    )
    assert study.status_code == 202 and study.headers["Retry-After"] == "1"
    assert client.get(study.json()["links"]["self"]).headers["Retry-After"] == "1"
    drain(settings)
    answer = client.get(study.json()["links"]["result"])
    assert answer.headers["ETag"] == f'"{study.json()["id"]}"' and "immutable" in answer.headers["Cache-Control"]
    assert (
        client.get(study.json()["links"]["result"], headers={"If-None-Match": answer.headers["ETag"]}).status_code
        == 304
    )


def test_wait_answers_once_the_mission_finishes_or_at_the_deadline(client: TestClient, settings: Settings) -> None:
    mission_id = client.post(MISSIONS, json=body()).json()["id"]
    started = time.monotonic()
    waited = client.get(f"{MISSIONS}/{mission_id}", params={"wait": 0.6})
    assert waited.json()["status"] == "queued" and time.monotonic() - started >= 0.6
    worker = threading.Timer(0.3, drain, args=(settings,))
    worker.start()
    started = time.monotonic()
    finished = client.get(f"{MISSIONS}/{mission_id}", params={"wait": 30})
    worker.join()
    assert finished.json()["status"] == "succeeded" and time.monotonic() - started < 20
    assert client.get(f"{MISSIONS}/{mission_id}", params={"wait": 61}).status_code == 422


def test_missions_are_listed_by_label_and_by_request_hash(client: TestClient) -> None:
    first = client.post(MISSIONS, json=body(label="site A")).json()["id"]
    second = client.post(MISSIONS, json=body(runs=7, label="site B")).json()["id"]
    by_label = client.get(MISSIONS, params={"label": "site B"}).json()["items"]
    assert [m["id"] for m in by_label] == [second]
    hash_of_first = client.get(f"{MISSIONS}/{first}").json()["request_hash"]
    by_hash = client.get(MISSIONS, params={"request_hash": hash_of_first}).json()["items"]
    assert [m["id"] for m in by_hash] == [first]
    assert client.get(MISSIONS, params={"label": "nowhere"}).json()["items"] == []


def test_operations_are_named_for_what_they_do(client: TestClient) -> None:
    paths = client.get("/openapi.json").json()["paths"]
    ids = {(method, path): op["operationId"] for path, item in paths.items() for method, op in item.items()}
    assert ids[("post", "/api/v1/missions")] == "missions.submit"
    assert ids[("get", "/api/v1/missions/{mission_id}")] == "missions.get"
    assert ids[("get", "/api/v1/missions")] == "missions.list"
    assert ids[("get", "/api/v1/missions/{mission_id}/result")] == "missions.result"
    assert ids[("delete", "/api/v1/studies/{study_id}")] == "studies.cancel"
    assert len(set(ids.values())) == len(ids)
