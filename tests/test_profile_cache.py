"""The profile cache on disk keeps at most N files, least recently used out first (docs/model.md §3)."""

from __future__ import annotations

import os
import time

import pytest

from simcore import profile as prof
from simcore import profile_cache
from simcore.aircraft.model import load_aircraft
from simcore.patterns import diamond

ALTITUDE, LATITUDE = 206.0, 52.2297


@pytest.fixture(scope="module")
def aircraft():
    return load_aircraft()


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(profile_cache.CACHE_DIR_ENV, str(tmp_path / "profiles"))
    monkeypatch.delenv(profile_cache.MAX_FILES_ENV, raising=False)
    profile_cache._memo.clear()
    yield tmp_path / "profiles"
    profile_cache._memo.clear()


def _inputs(aircraft, airspeed_ms: float) -> prof.ProfileInputs:
    return prof.ProfileInputs(aircraft, diamond(), airspeed_ms, ALTITUDE, LATITUDE, "quasi_steady")


def _age(path, seconds_ago: float) -> None:
    """Set a file's modification time ``seconds_ago`` into the past (file times are the cache's recency)."""
    then = time.time() - seconds_ago
    os.utime(path, (then, then))


def test_max_files_comes_from_the_environment(monkeypatch):
    monkeypatch.delenv(profile_cache.MAX_FILES_ENV, raising=False)
    assert profile_cache.max_cache_files() == profile_cache.DEFAULT_MAX_FILES == 256
    monkeypatch.setenv(profile_cache.MAX_FILES_ENV, "3")
    assert profile_cache.max_cache_files() == 3
    for bad in ("0", "-1", "many", "2.5"):
        monkeypatch.setenv(profile_cache.MAX_FILES_ENV, bad)
        with pytest.raises(ValueError, match="SORTIE_PROFILE_CACHE_MAX_FILES must be a whole number >= 1"):
            profile_cache.max_cache_files()


def test_writing_beyond_the_bound_removes_the_least_recently_used(cache, aircraft, monkeypatch):
    monkeypatch.setenv(profile_cache.MAX_FILES_ENV, "2")
    paths = []
    for k, airspeed in enumerate((12.4, 13.0)):
        profile_cache.build_profile(_inputs(aircraft, airspeed))
        paths.append(profile_cache.profile_path(_inputs(aircraft, airspeed)))
        _age(paths[-1], 100.0 * (2 - k))  # the first written is the oldest
    assert sorted(cache.glob("*.npz")) == sorted(paths)
    profile_cache.build_profile(_inputs(aircraft, 13.5))
    newest = profile_cache.profile_path(_inputs(aircraft, 13.5))
    assert sorted(cache.glob("*.npz")) == sorted([paths[1], newest])


def test_loading_a_profile_makes_it_recent(cache, aircraft, monkeypatch):
    monkeypatch.setenv(profile_cache.MAX_FILES_ENV, "2")
    first, second = _inputs(aircraft, 12.4), _inputs(aircraft, 13.0)
    for inputs in (first, second):
        profile_cache.build_profile(inputs)
    _age(profile_cache.profile_path(first), 200.0)
    _age(profile_cache.profile_path(second), 100.0)
    profile_cache._memo.clear()
    loaded = profile_cache.build_profile(first)  # from disk: its file is touched
    assert loaded.cache_key == prof.profile_key(first)
    assert profile_cache.profile_path(first).stat().st_mtime > time.time() - 50.0
    profile_cache.build_profile(_inputs(aircraft, 13.5))
    kept = {p.name for p in cache.glob("*.npz")}
    assert kept == {profile_cache.profile_path(i).name for i in (first, _inputs(aircraft, 13.5))}


def test_eviction_leaves_other_files_alone(tmp_path):
    names = [f"six_dof-{'a' * 64}.npz", f"quasi_steady-{'b' * 64}.npz", f"quasi_steady-{'c' * 64}.npz"]
    for k, name in enumerate(names):
        (tmp_path / name).write_bytes(b"x")
        _age(tmp_path / name, 300.0 - 100.0 * k)
    (tmp_path / "notes.npz").write_bytes(b"not a profile")
    _age(tmp_path / "notes.npz", 1000.0)
    removed = profile_cache.evict(tmp_path, 1)
    assert [p.name for p in removed] == names[:2]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([names[2], "notes.npz"])
    assert profile_cache.evict(tmp_path, 1) == []
