"""One logging set-up: readable lines by default, JSON lines with SORTIE_LOG_FORMAT=json, job fields on both."""

from __future__ import annotations

import json
import logging
from collections.abc import Iterator
from pathlib import Path

import pytest

from app.db import create_db_engine, upgrade
from app.logs import configure_logging
from app.queue import JobQueue
from tests.service.conftest import make_settings, small_request, start_sortie, stop_group, wait_for


@pytest.fixture
def restored_logging() -> Iterator[None]:
    root = logging.getLogger()
    handlers, level = list(root.handlers), root.level
    yield
    for handler in list(root.handlers):
        root.removeHandler(handler)
    for handler in handlers:
        root.addHandler(handler)
    root.setLevel(level)


def test_text_lines_carry_the_job_fields(capsys: pytest.CaptureFixture[str], restored_logging: None) -> None:
    configure_logging("text", "INFO")
    logging.getLogger("worker.loop").info("unit done", extra={"job": "abc", "unit": 3, "attempt": 2})
    logging.getLogger("worker.loop").debug("not at INFO")
    (line,) = capsys.readouterr().err.splitlines()
    assert line.endswith("worker.loop: unit done [job=abc unit=3 attempt=2]")


def test_json_lines_are_one_object_per_record(capsys: pytest.CaptureFixture[str], restored_logging: None) -> None:
    configure_logging("json", "DEBUG")
    log = logging.getLogger("app.queue.leases")
    log.debug("plain")
    try:
        raise RuntimeError("boom")
    except RuntimeError:
        log.exception("merge failed", extra={"job": "j1", "kind": "mission"})
    first, second = (json.loads(line) for line in capsys.readouterr().err.splitlines())
    assert (first["level"], first["logger"], first["message"]) == ("DEBUG", "app.queue.leases", "plain")
    assert "job" not in first
    assert (second["job"], second["kind"], second["level"]) == ("j1", "mission", "ERROR")
    assert "RuntimeError: boom" in second["exception"]


@pytest.mark.slow  # several seconds (processes, a server, a study): make test, not test-fast
def test_a_worker_process_logs_json_lines_with_its_job_unit_and_attempt(tmp_path: Path) -> None:
    settings = make_settings(f"sqlite:///{tmp_path / 'sortie.db'}", log_format="json", shard_runs=4)
    engine = create_db_engine(settings)
    upgrade(engine)
    queue = JobQueue(engine, settings)
    job = queue.submit("mission", small_request(runs=6)).job
    log_path = tmp_path / "worker.log"
    worker = start_sortie(["worker"], settings, log_path)
    try:
        wait_for(lambda: queue.get(job.id).status.value == "succeeded", 60, "the mission to succeed")
    finally:
        stop_group(worker)
    records = [json.loads(line) for line in log_path.read_text().splitlines() if line.startswith("{")]
    done = [r for r in records if r["message"] == f"mission {job.id} succeeded"]
    assert len(done) == 1
    assert (done[0]["job"], done[0]["kind"], done[0]["attempt"]) == (job.id, "mission", 1)
    assert done[0]["unit"] in (0, 1) and done[0]["worker"].count(":") == 2
    assert any(r["message"].startswith("worker ") and r["message"].endswith(" stopped") for r in records)
    engine.dispose()
