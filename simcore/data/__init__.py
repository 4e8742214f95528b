"""Built-in data records (climates, aircraft) shipped as commented TOML files.

Each record kind lives in its own sub-folder: ``climates/warsaw.toml``, ``aircraft/cularis.toml``.
"""

from __future__ import annotations

import tomllib
from functools import cache
from pathlib import Path
from typing import Any

DATA_DIR = Path(__file__).resolve().parent


def record_path(kind: str, name: str) -> Path:
    """Path of the data file for record ``name`` of ``kind`` ("climates", "aircraft")."""
    return DATA_DIR / kind / f"{name}.toml"


def available(kind: str) -> list[str]:
    """Names of the records of one kind, sorted."""
    return sorted(p.stem for p in (DATA_DIR / kind).glob("*.toml"))


@cache
def _load_cached(path: Path, mtime_ns: int) -> dict[str, Any]:
    with path.open("rb") as fh:
        return tomllib.load(fh)


def load_record(kind: str, name: str) -> dict[str, Any]:
    """Parsed TOML of one record; raises ``KeyError`` naming the known records if absent."""
    path = record_path(kind, name)
    if not path.is_file():
        raise KeyError(f"unknown {kind} record {name!r}; known: {', '.join(available(kind))}")
    return _load_cached(path, path.stat().st_mtime_ns)
