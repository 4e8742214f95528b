"""Service benchmark: ``sortie serve`` as shipped (two embedded workers), measured over HTTP.

Prints JSON with

* ``submit_to_result_s`` — POST of the default request (10,000 runs) until its result is
  fetched, with the flight profile already cached and the workers warm;
* ``status_reads`` — ``GET /api/v1/missions/{id}`` requests per second, latency percentiles and
  the server process's CPU time per request, from concurrent clients while both workers
  compute a large mission (``runs_done_during``: how far they got meanwhile).

The clients run on the same machine as the server and its workers, and so does anything else
running there (``load_average_1m_*``): compare runs made one after the other on one machine.

The database is a fresh SQLite file by default; ``--database postgresql://…`` runs the server
on a fresh schema of that PostgreSQL database instead (dropped afterwards).

``--api-key KEY`` runs the server with that key and sends it, so status reads go through the
owner's view of a job (without keys every read sees every job).

Usage: ``python bench/service.py [--clients 8] [--seconds 5] [--port 0] [--database URL] [--api-key KEY]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from urllib.parse import quote

import httpx
import numpy as np

REPO = Path(__file__).resolve().parents[1]
MISSIONS = "/api/v1/missions"


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _wait(http: httpx.Client, mission_id: str, timeout_s: float = 600.0, interval_s: float = 0.02) -> dict:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        status = http.get(f"{MISSIONS}/{mission_id}").json()
        if status["status"] in ("succeeded", "failed", "cancelled"):
            return status
        time.sleep(interval_s)
    raise TimeoutError(f"mission {mission_id} did not finish in {timeout_s:g} s")


def _cpu_s(pid: int) -> float:
    """CPU time (user + system) process ``pid`` has used, from /proc (Linux)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _submit(http: httpx.Client, request: dict) -> str:
    response = http.post(MISSIONS, json=request)
    response.raise_for_status()
    return response.json()["id"]


@contextmanager
def _database(url: str | None, directory: Path) -> Iterator[str]:
    """The URL of a fresh database: a SQLite file in ``directory``, or a new schema on PostgreSQL ``url``."""
    if url is None:
        yield f"sqlite:///{directory / 'sortie.db'}"
        return
    import psycopg

    schema = f"bench_{uuid.uuid4().hex[:12]}"
    with psycopg.connect(url, autocommit=True) as conn:
        conn.execute(f'CREATE SCHEMA "{schema}"')
    separator = "&" if "?" in url else "?"
    try:
        yield f"{url}{separator}options={quote(f'-csearch_path={schema}')}"
    finally:
        with psycopg.connect(url, autocommit=True) as conn:
            conn.execute(f'DROP SCHEMA "{schema}" CASCADE')


def _status_reads(base_url: str, mission_id: str, clients: int, seconds: float, headers: dict[str, str]) -> dict:
    latencies: list[list[float]] = [[] for _ in range(clients)]
    errors = [0] * clients
    start = threading.Barrier(clients + 1)
    stop_at = [0.0]

    def client(index: int) -> None:
        with httpx.Client(base_url=base_url, timeout=10.0, headers=headers) as http:
            start.wait()
            while time.monotonic() < stop_at[0]:
                t0 = time.perf_counter()
                ok = http.get(f"{MISSIONS}/{mission_id}").status_code == 200
                latencies[index].append(time.perf_counter() - t0)
                errors[index] += not ok

    threads = [threading.Thread(target=client, args=(i,)) for i in range(clients)]
    for thread in threads:
        thread.start()
    stop_at[0] = time.monotonic() + seconds
    began = time.monotonic()
    start.wait()
    for thread in threads:
        thread.join()
    elapsed = time.monotonic() - began
    all_ms = np.concatenate([np.asarray(values) for values in latencies]) * 1000.0
    return {
        "clients": clients,
        "duration_s": round(elapsed, 3),
        "requests": int(all_ms.size),
        "errors": int(sum(errors)),
        "requests_per_s": round(all_ms.size / elapsed, 1),
        "p50_ms": round(float(np.percentile(all_ms, 50)), 2),
        "p99_ms": round(float(np.percentile(all_ms, 99)), 2),
        "max_ms": round(float(all_ms.max()), 2),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clients", type=int, default=8, help="concurrent status readers")
    parser.add_argument("--seconds", type=float, default=5.0, help="duration of the status-read measurement")
    parser.add_argument("--port", type=int, default=0, help="port for the server (0: any free port)")
    parser.add_argument(
        "--database", help="postgresql://USER@HOST:PORT/DB to run on (a fresh schema); default a fresh SQLite file"
    )
    parser.add_argument(
        "--api-key", help="run the server with this one API key and send it (reads then see the key's own jobs)"
    )
    args = parser.parse_args()
    headers = {"Authorization": f"Bearer {args.api_key}"} if args.api_key else {}

    load_before = round(os.getloadavg()[0], 2)
    port = args.port or _free_port()
    base_url = f"http://127.0.0.1:{port}"
    with tempfile.TemporaryDirectory() as tmp, _database(args.database, Path(tmp)) as database_url:
        env = {**os.environ, "SORTIE_DATABASE_URL": database_url, "SORTIE_WORKERS": "2"}
        if args.api_key:
            env["SORTIE_API_KEYS"] = args.api_key
        log = (Path(tmp) / "serve.log").open("wb")
        server = subprocess.Popen(
            [sys.executable, "-m", "sortie.cli", "serve", "--port", str(port)],
            cwd=REPO,
            env=env,
            stdout=log,
            stderr=subprocess.STDOUT,
        )
        try:
            with httpx.Client(base_url=base_url, timeout=30.0, headers=headers) as http:
                started = time.monotonic()
                while True:
                    try:
                        if http.get("/readyz").status_code == 200:
                            break
                    except httpx.HTTPError:
                        pass
                    if server.poll() is not None or time.monotonic() - started > 120:
                        raise RuntimeError("the server did not become ready; see its log")
                    time.sleep(0.2)
                startup_s = time.monotonic() - started

                # Same flight profile as the default case (only the seed differs): caches the profile
                # and lets both workers compile and load everything before the timed run.
                t0 = time.perf_counter()
                _wait(http, _submit(http, {"monte_carlo": {"seed": 2}}))
                _wait(http, _submit(http, {"monte_carlo": {"seed": 3}}))
                warmup_s = time.perf_counter() - t0

                t0 = time.perf_counter()
                mission_id = _submit(http, {})
                final = _wait(http, mission_id)
                result = http.get(f"{MISSIONS}/{mission_id}/result").json()
                submit_to_result_s = time.perf_counter() - t0
                assert final["status"] == "succeeded", final

                busy_id = _submit(http, {"monte_carlo": {"runs": 200_000, "seed": 4}})
                time.sleep(0.5)
                before = http.get(f"{MISSIONS}/{busy_id}").json()
                server_cpu_s = _cpu_s(server.pid)
                reads = _status_reads(base_url, busy_id, args.clients, args.seconds, headers)
                server_cpu_s = _cpu_s(server.pid) - server_cpu_s
                after = http.get(f"{MISSIONS}/{busy_id}").json()
                http.delete(f"{MISSIONS}/{busy_id}")
        finally:
            server.send_signal(signal.SIGTERM)
            server.wait(60)
    reads["server_cpu_ms_per_request"] = round(server_cpu_s * 1000.0 / max(reads["requests"], 1), 3)
    reads["workers_computing"] = after["status"] == "running" and before["status"] == "running"
    reads["runs_done_during"] = after["progress"]["runs_done"] - before["progress"]["runs_done"]
    print(
        json.dumps(
            {
                "machine": {
                    "cpus": os.cpu_count(),
                    "python": platform.python_version(),
                    "system": platform.system(),
                    # Other work on the machine competes with the server, its workers and this client.
                    "load_average_1m_before": load_before,
                    "load_average_1m_after": round(os.getloadavg()[0], 2),
                },
                "server": {
                    "database": "postgresql" if args.database else "sqlite",
                    "api_key": bool(args.api_key),
                    "workers": 2,
                    "shard_runs": 2000,
                    "startup_s": round(startup_s, 2),
                },
                "warmup_s": round(warmup_s, 3),
                "default_request": {
                    "runs": result["runs"],
                    "submit_to_result_s": round(submit_to_result_s, 3),
                    "timings_s": result["timings_s"],
                },
                "status_reads": reads,
            },
            indent=2,
        )
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
