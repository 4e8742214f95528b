"""Fixtures of the browser tests: a real ``sortie serve`` on a temporary SQLite file, and Chromium.

The browser is Debian's Chromium (``/usr/bin/chromium``, or ``SORTIE_CHROMIUM``) driven headless
by Playwright; Playwright never downloads a browser of its own. Without Chromium (or Playwright)
the browser tests skip, except under ``CI=true`` where they fail. Every test leaves a screenshot
of its page under ``test-artifacts/browser/``.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "test-artifacts" / "browser"
CHROMIUM = Path(os.environ.get("SORTIE_CHROMIUM", "/usr/bin/chromium"))
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
VIEWPORT = {"width": 1280, "height": 900}

#: Service settings that keep the tests quick: prompt claims and heartbeats, small shards so
#: progress moves in visible steps.
FAST_ENV = {
    "SORTIE_POLL_INTERVAL_S": "0.1",
    "SORTIE_HEARTBEAT_S": "0.5",
    "SORTIE_SHARD_RUNS": "1000",
    "SORTIE_BACKOFF_BASE_S": "0",
}

#: The API key of the server started with keys.
API_KEY = "browser-test-key"


def _unavailable(reason: str) -> None:
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(f"browser tests cannot run: {reason}")
    pytest.skip(reason)


def require_browser() -> None:
    """Skip (fail under CI=true) unless Playwright and Chromium are installed."""
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        _unavailable("Playwright is not installed")
    if not (CHROMIUM.is_file() and os.access(CHROMIUM, os.X_OK)):
        _unavailable(f"Chromium not found at {CHROMIUM} (apt-get install chromium)")


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class Server:
    """A ``sortie serve`` subprocess on its own SQLite file."""

    def __init__(self, directory: Path, workers: int, env: dict[str, str]) -> None:
        self.api_key = env.get("SORTIE_API_KEYS", "")
        self.port = _free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.log_path = directory / "serve.log"
        environment = {
            **os.environ,
            **FAST_ENV,
            "SORTIE_DATABASE_URL": f"sqlite:///{directory / 'sortie.db'}",
            "SORTIE_API_KEYS": "",
            **env,
        }
        self._log = self.log_path.open("wb")
        command = [sys.executable, "-m", "sortie.cli", "serve", "--port", str(self.port), "--workers", str(workers)]
        # A session of its own, so teardown can stop the server together with its worker processes.
        self.process = subprocess.Popen(
            command, cwd=ROOT, env=environment, stdout=self._log, stderr=subprocess.STDOUT, start_new_session=True
        )
        # A keyed server's reads need the key too: the test's own requests carry it.
        headers = {"Authorization": f"Bearer {self.api_key}"} if self.api_key else {}
        self.http = httpx.Client(base_url=self.url, timeout=10.0, headers=headers)

    def wait_until(self, path: str, timeout_s: float = 90.0) -> None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                pytest.fail(f"sortie serve exited with {self.process.returncode}:\n{self.log_tail()}")
            try:
                if self.http.get(path).status_code == 200:
                    return
            except httpx.TransportError:
                pass
            time.sleep(0.2)
        pytest.fail(f"sortie serve did not answer 200 on {path} within {timeout_s:g} s:\n{self.log_tail()}")

    def log_tail(self, lines: int = 40) -> str:
        self._log.flush()
        return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-lines:])

    def stop(self) -> None:
        self.http.close()
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGTERM)
            try:
                self.process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait(timeout=10)
        self._log.close()

    def submit(self, request: dict[str, Any], key: str | None = None) -> str:
        headers = {"Authorization": f"Bearer {key}"} if key else {}
        response = self.http.post("/api/v1/missions", json=request, headers=headers)
        assert response.status_code in (200, 202), response.text
        return response.json()["id"]

    def mission(self, mission_id: str) -> dict[str, Any]:
        response = self.http.get(f"/api/v1/missions/{mission_id}")
        assert response.status_code == 200, response.text
        return response.json()

    def wait_for_status(self, mission_id: str, wanted: set[str], timeout_s: float = 60.0) -> dict[str, Any]:
        deadline = time.monotonic() + timeout_s
        while True:
            mission = self.mission(mission_id)
            if mission["status"] in wanted:
                return mission
            if time.monotonic() > deadline:
                pytest.fail(f"mission {mission_id} still {mission['status']} after {timeout_s:g} s")
            time.sleep(0.1)

    def result(self, mission_id: str) -> dict[str, Any]:
        self.wait_for_status(mission_id, {"succeeded"})
        response = self.http.get(f"/api/v1/missions/{mission_id}/result")
        assert response.status_code == 200, response.text
        return response.json()


@pytest.fixture(scope="session")
def browser() -> Iterator[Any]:
    require_browser()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS, headless=True)
        yield chromium
        chromium.close()


@pytest.fixture(scope="session")
def server(browser: Any, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    """``sortie serve --workers 1`` without API keys, shared by the session's browser tests."""
    instance = Server(tmp_path_factory.mktemp("serve"), workers=1, env={})
    try:
        instance.wait_until("/readyz")
        yield instance
    finally:
        instance.stop()


@pytest.fixture(scope="session")
def keyed_server(browser: Any, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    """A server with ``SORTIE_API_KEYS`` set and no workers (submissions only queue)."""
    instance = Server(tmp_path_factory.mktemp("serve-keyed"), workers=0, env={"SORTIE_API_KEYS": API_KEY})
    try:
        instance.wait_until("/healthz")
        yield instance
    finally:
        instance.stop()


@pytest.fixture
def new_page(browser: Any, request: pytest.FixtureRequest) -> Iterator[Callable[[Server], Any]]:
    """Opens a page on a server in a fresh browser context; screenshots it afterwards.

    On a server with an API key the key is saved in the browser first, as a user would paste it,
    unless ``with_key=False``. Uncaught script errors on the page fail the test.
    """
    opened: list[tuple[Any, Any, list[str]]] = []

    def open_page(on: Server, with_key: bool = True) -> Any:
        context = browser.new_context(viewport=VIEWPORT, base_url=on.url)
        if on.api_key and with_key:
            context.add_init_script(f"window.localStorage.setItem('sortie.apiKey', {json.dumps(on.api_key)})")
        page = context.new_page()
        errors: list[str] = []
        page.on("pageerror", lambda error: errors.append(str(error)))
        opened.append((context, page, errors))
        return page

    yield open_page
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    problems = []
    for number, (context, page, errors) in enumerate(opened):
        suffix = f"-{number}" if number else ""
        page.screenshot(path=str(ARTIFACTS / f"{request.node.name}{suffix}.png"), full_page=True)
        context.close()
        problems.extend(errors)
    assert not problems, f"script errors on the page: {problems}"
