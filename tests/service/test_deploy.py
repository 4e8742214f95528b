"""docker-compose.yml and the Dockerfile run real ``sortie`` commands with valid configuration.

There is no container engine in the test environment, so the files are checked statically:
every command parses with the CLI's own parser, the configuration they pass validates, the
worker service can be scaled, and the health checks probe routes the API serves.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest
import yaml
from fastapi.testclient import TestClient

from app.main import create_app
from app.settings import Settings
from sortie.cli import build_parser
from tests.service.conftest import REPO, make_settings

COMPOSE = yaml.safe_load((REPO / "docker-compose.yml").read_text())
SERVICES: dict[str, dict[str, Any]] = COMPOSE["services"]
OURS = sorted(name for name, service in SERVICES.items() if service.get("build"))


def parse_sortie(argv: list[str]) -> Any:
    assert argv[0] == "sortie", argv
    try:
        return build_parser().parse_args(argv[1:])
    except SystemExit as err:
        raise AssertionError(f"not a sortie command line: {argv}") from err


def substitute_defaults(value: str) -> str:
    """Compose interpolation with every variable unset: ``${X:-default}`` → default; ``${X:?…}`` → "key"."""
    value = re.sub(r"\$\{[A-Z_]+:-([^}]*)\}", r"\1", value)
    return re.sub(r"\$\{[A-Z_]+:\?[^}]*\}", "key", value)


def test_the_api_and_the_worker_run_from_our_image() -> None:
    assert OURS == ["api", "worker"]
    assert all(SERVICES[name]["build"] == "." for name in OURS)


@pytest.mark.parametrize("name", OURS)
def test_each_command_is_a_sortie_entry_point(name: str) -> None:
    args = parse_sortie(SERVICES[name]["command"])
    assert args.command == {"api": "serve", "worker": "worker"}[name]


def test_dockerfile_default_command_is_a_sortie_entry_point() -> None:
    lines = (REPO / "Dockerfile").read_text().splitlines()
    (cmd,) = [line for line in lines if line.startswith("CMD ")]
    assert not [line for line in lines if line.startswith("ENTRYPOINT")]
    assert parse_sortie(json.loads(cmd.removeprefix("CMD "))).command == "serve"


@pytest.mark.parametrize("name", OURS)
def test_service_configuration_validates(name: str) -> None:
    environment = {key: substitute_defaults(str(value)) for key, value in SERVICES[name]["environment"].items()}
    fields = {
        key.removeprefix("SORTIE_").lower(): value for key, value in environment.items() if key.startswith("SORTIE_")
    }
    known = {field: value for field, value in fields.items() if field in Settings.model_fields}
    settings = Settings(_env_file=None, **known)
    assert settings.database_url == "postgresql+psycopg://sortie:sortie@db:5432/sortie"
    assert SERVICES[name]["depends_on"]["db"]["condition"] == "service_healthy"


def test_api_binds_publicly_only_with_api_keys() -> None:
    api = SERVICES["api"]
    args = parse_sortie(api["command"])
    assert args.host == "0.0.0.0" and not args.insecure
    assert api["environment"]["SORTIE_API_KEYS"].startswith("${SORTIE_API_KEYS:?")  # compose refuses to start without


def test_worker_scales_with_the_scale_flag() -> None:
    worker = SERVICES["worker"]
    assert "container_name" not in worker and "ports" not in worker  # names and host ports would collide
    assert parse_sortie(worker["command"]).command == "worker"


def test_database_is_postgresql_16_with_a_volume_and_a_health_check() -> None:
    db = SERVICES["db"]
    assert db["image"] == "postgres:16"
    assert any(volume.endswith(":/var/lib/postgresql/data") for volume in db["volumes"])
    assert "pg_isready" in " ".join(db["healthcheck"]["test"])
    assert set(COMPOSE["volumes"]) >= {volume.split(":")[0] for volume in db["volumes"]}


def test_api_health_check_probes_a_route_the_api_serves(tmp_path: Path) -> None:
    probe = " ".join(SERVICES["api"]["healthcheck"]["test"])
    (path,) = re.findall(r"http://127\.0\.0\.1:8000(/[a-z]+)", probe)
    with TestClient(create_app(make_settings(f"sqlite:///{tmp_path / 'sortie.db'}"))) as client:
        assert client.get(path).status_code == 200
