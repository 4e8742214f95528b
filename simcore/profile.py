"""Flight profiles: the time histories that feed the energy balance, and their on-disk cache.

docs/model.md §3. A :class:`FlightProfile` holds two segments sampled every ``dt_s`` (0.1 s): the
*initial* segment, flown once from the start point to the middle of the first loop leg, and the
*loop*, flown repeatedly from there. Each holds t, φ, θ, ψ, V, the propulsion power P_P, the
altitude above sea level and the north displacement x_n from the start point (for the latitude
update of docs/model.md §4.4), and the east displacement for maps. The flown sequence is the initial
segment once, then the loop repeated (:meth:`FlightProfile.expand`).

Two fidelities produce profiles: ``"quasi_steady"`` (trimmed legs and coordinated turns,
:mod:`simcore.aircraft.quasi_steady`) and ``"six_dof"`` (the decoupled 6-DoF + autopilot
simulation, :mod:`simcore.aircraft.flight`).

A profile depends only on its inputs: the aircraft's flight data, the trajectory, the airspeed,
the altitude above sea level, the latitude (gravity), the atmosphere (ISA, docs/model.md §4.3), the
fidelity and the code that computes it. :func:`flight_profile` caches profiles under a SHA-256 of
exactly those inputs, in memory and as ``.npz`` files in ``$SORTIE_PROFILE_CACHE`` (default
``~/.cache/sortie/profiles``, or under ``$XDG_CACHE_HOME``). Files are written to a temporary name
and renamed into place, so concurrent workers never read a partial file.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import tempfile
import warnings as _warnings
from collections import OrderedDict
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

from simcore.aircraft.flight import closed_loop, continuous_flight, decoupled_flight
from simcore.aircraft.model import Aircraft, load_aircraft
from simcore.aircraft.quasi_steady import quasi_steady_segments
from simcore.request import MissionRequest
from simcore.trajectory import Trajectory, trajectory_for

#: Sample interval of every profile [s] (the energy balance's reference step, docs/model.md §6).
PROFILE_DT_S = 0.1
#: Fidelities that :func:`flight_profile` can build.
FIDELITIES = ("quasi_steady", "six_dof")
#: The atmosphere and gravity models a profile is computed with (part of the cache key).
ATMOSPHERE_MODEL = "ISA troposphere (docs/model.md §4.3), WGS-84 normal gravity (docs/model.md §4.4)"
#: Channels of a profile segment besides the time.
CHANNELS = ("phi_rad", "theta_rad", "psi_rad", "airspeed_ms", "prop_power_w", "altitude_msl_m", "north_m", "east_m")
#: Profiles kept in memory per process.
_MEMO_SIZE = 32
#: Sources whose content is the "code version" of a profile: the packages and modules that compute it.
_SOURCE_PACKAGES = ("aircraft", "autopilot")
_SOURCE_MODULES = ("atmosphere.py", "gravity.py", "profile.py", "trajectory.py")


@dataclass(frozen=True, eq=False)
class ProfileSegment:
    """One segment of a profile: equal-length float64 arrays sampled every ``dt_s``.

    Attributes
    ----------
    t_s : numpy.ndarray
        Time from the start of the segment [s].
    phi_rad, theta_rad, psi_rad : numpy.ndarray
        Euler angles (bank, pitch, heading from north in [0, 2π)) [rad].
    airspeed_ms : numpy.ndarray
        True airspeed [m s-1].
    prop_power_w : numpy.ndarray
        Electrical propulsion power P_P [W].
    altitude_msl_m : numpy.ndarray
        Altitude above mean sea level [m].
    north_m : numpy.ndarray
        North displacement from the start point x_n [m].
    east_m : numpy.ndarray
        East displacement from the start point [m] (for maps).
    """

    t_s: np.ndarray
    phi_rad: np.ndarray
    theta_rad: np.ndarray
    psi_rad: np.ndarray
    airspeed_ms: np.ndarray
    prop_power_w: np.ndarray
    altitude_msl_m: np.ndarray
    north_m: np.ndarray
    east_m: np.ndarray

    def __post_init__(self) -> None:
        size = None
        for field in dataclasses.fields(self):
            array = np.array(getattr(self, field.name), dtype=np.float64)
            if array.ndim != 1 or (size is not None and array.size != size):
                raise ValueError("profile segment arrays must be 1-D and of equal length")
            size = array.size
            array.setflags(write=False)
            object.__setattr__(self, field.name, array)
        if not size:
            raise ValueError("a profile segment needs at least one sample")

    @classmethod
    def from_columns(cls, dt_s: float, columns: dict[str, np.ndarray]) -> ProfileSegment:
        """A segment from its channel arrays; the time axis is ``k dt_s``."""
        size = np.asarray(columns["phi_rad"]).size
        return cls(t_s=np.arange(size) * dt_s, **{name: columns[name] for name in CHANNELS})

    @property
    def n_samples(self) -> int:
        return int(self.t_s.size)

    def columns(self) -> dict[str, np.ndarray]:
        """The arrays by name, time included."""
        return {field.name: getattr(self, field.name) for field in dataclasses.fields(self)}

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ProfileSegment):
            return NotImplemented
        return all(np.array_equal(a, b) for a, b in zip(self.columns().values(), other.columns().values(), strict=True))

    __hash__ = None  # type: ignore[assignment]  # mutable-looking arrays: equality by value, no hashing


@dataclass(frozen=True, eq=False)
class FlightProfile:
    """The flight as the energy balance sees it (docs/model.md §3): an initial segment, then a loop repeated.

    Attributes
    ----------
    dt_s : float
        Sample interval [s].
    fidelity : str
        ``"quasi_steady"`` or ``"six_dof"``.
    cache_key : str
        SHA-256 of the inputs the profile was computed from.
    initial, loop : ProfileSegment
        The two segments.
    warnings : tuple of str
        Conditions met while computing it (propeller clamps, a loop that did not settle).
    """

    dt_s: float
    fidelity: str
    cache_key: str
    initial: ProfileSegment
    loop: ProfileSegment
    warnings: tuple[str, ...] = ()

    @property
    def initial_duration_s(self) -> float:
        """Duration of the initial segment [s]."""
        return self.initial.n_samples * self.dt_s

    @property
    def loop_period_s(self) -> float:
        """Duration of one loop [s]."""
        return self.loop.n_samples * self.dt_s

    def expand(self, n_samples: int) -> dict[str, np.ndarray]:
        """The first ``n_samples`` samples of the flown sequence (see :meth:`window`)."""
        return self.window(0, int(n_samples))

    def window(self, first: int, stop: int) -> dict[str, np.ndarray]:
        """Samples ``first … stop − 1`` of the flown sequence: initial once, then the loop repeated.

        ``t_s`` runs continuously from 0; every other channel is copied from its segment, so
        ``north_m`` continues where the previous lap ended.
        """
        index = np.arange(int(first), int(stop))
        n_init = self.initial.n_samples
        in_loop = index >= n_init
        loop_index = (index - n_init) % self.loop.n_samples
        out = {"t_s": index * self.dt_s}
        for name in CHANNELS:
            out[name] = np.where(
                in_loop,
                getattr(self.loop, name)[loop_index],
                getattr(self.initial, name)[np.minimum(index, n_init - 1)],
            )
        return out

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, FlightProfile):
            return NotImplemented
        return (
            self.dt_s == other.dt_s
            and self.fidelity == other.fidelity
            and self.cache_key == other.cache_key
            and self.initial == other.initial
            and self.loop == other.loop
            and self.warnings == other.warnings
        )

    __hash__ = None  # type: ignore[assignment]


@cache
def code_version() -> str:
    """SHA-256 of the source of the modules that compute profiles (a change invalidates cached profiles)."""
    root = Path(__file__).resolve().parent
    paths = [p for package in _SOURCE_PACKAGES for p in sorted((root / package).glob("*.py"))]
    paths += [root / name for name in _SOURCE_MODULES]
    digest = hashlib.sha256()
    for path in paths:
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def profile_key(
    aircraft: Aircraft,
    trajectory: Trajectory,
    airspeed_ms: float,
    altitude_msl_m: float,
    latitude_deg: float,
    fidelity: str,
    dt_s: float = PROFILE_DT_S,
) -> str:
    """SHA-256 (hex) of exactly the inputs of a profile."""
    payload = {
        "aircraft": aircraft.flight_fingerprint(),
        "trajectory": trajectory.fingerprint(),
        "airspeed_ms": float(airspeed_ms).hex(),
        "altitude_msl_m": float(altitude_msl_m).hex(),
        "latitude_deg": float(latitude_deg).hex(),
        "atmosphere": ATMOSPHERE_MODEL,
        "fidelity": fidelity,
        "dt_s": float(dt_s).hex(),
        "code": code_version(),
    }
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()


def quasi_steady_profile(
    aircraft: Aircraft,
    trajectory: Trajectory,
    airspeed_ms: float,
    altitude_msl_m: float,
    latitude_deg: float,
) -> FlightProfile:
    """The quasi-steady profile: trimmed straight legs and coordinated turns (docs/model.md §1, §3).

    See :mod:`simcore.aircraft.quasi_steady`. ``altitude_msl_m`` is the altitude above sea level of
    the trajectory's start point (site elevation + its altitude above ground).
    """
    initial, loop, notes = quasi_steady_segments(
        aircraft, trajectory, airspeed_ms, altitude_msl_m, latitude_deg, PROFILE_DT_S
    )
    segments = []
    for columns in (initial, loop):
        columns = {**columns, "airspeed_ms": np.full(columns["phi_rad"].size, float(airspeed_ms))}
        segments.append(ProfileSegment.from_columns(PROFILE_DT_S, columns))
    return FlightProfile(
        dt_s=PROFILE_DT_S,
        fidelity="quasi_steady",
        cache_key=profile_key(aircraft, trajectory, airspeed_ms, altitude_msl_m, latitude_deg, "quasi_steady"),
        initial=segments[0],
        loop=segments[1],
        warnings=tuple(notes),
    )


def _from_start(
    history: dict[str, np.ndarray], trajectory: Trajectory, names: tuple[str, ...]
) -> dict[str, np.ndarray]:
    """The channels ``names`` of a 6-DoF history, positions made displacements from the start point."""
    out = {name: history[name] for name in names}
    out["north_m"] = history["north_m"] - trajectory.start_ne_m[0]
    out["east_m"] = history["east_m"] - trajectory.start_ne_m[1]
    return out


def six_dof_profile(
    aircraft: Aircraft,
    trajectory: Trajectory,
    airspeed_ms: float,
    altitude_msl_m: float,
    latitude_deg: float,
) -> FlightProfile:
    """The decoupled 6-DoF + autopilot profile (docs/model.md §1–§3).

    The initial segment and the laps of the loop are flown at 1 ms until the loop is periodic
    (:func:`simcore.aircraft.flight.decoupled_flight` defines the measure); both are sampled at
    the profile step. ``altitude_msl_m`` is the altitude above sea level of the start point.
    """
    setup = closed_loop(aircraft, trajectory, airspeed_ms, altitude_msl_m, latitude_deg)
    flown = decoupled_flight(setup, PROFILE_DT_S)
    segments = [
        ProfileSegment.from_columns(PROFILE_DT_S, _from_start(columns, trajectory, CHANNELS))
        for columns in (flown.initial, flown.loop)
    ]
    return FlightProfile(
        dt_s=PROFILE_DT_S,
        fidelity="six_dof",
        cache_key=profile_key(aircraft, trajectory, airspeed_ms, altitude_msl_m, latitude_deg, "six_dof"),
        initial=segments[0],
        loop=segments[1],
        warnings=flown.warnings,
    )


def cache_dir() -> Path:
    """Directory of the on-disk profile cache: ``$SORTIE_PROFILE_CACHE`` or ``<user cache>/sortie/profiles``."""
    configured = os.environ.get("SORTIE_PROFILE_CACHE")
    if configured:
        return Path(configured).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "sortie" / "profiles"


def _save(profile: FlightProfile, path: Path) -> None:
    arrays = {}
    for segment_name in ("initial", "loop"):
        for name, values in getattr(profile, segment_name).columns().items():
            arrays[f"{segment_name}.{name}"] = values
    meta = {"dt_s": profile.dt_s, "fidelity": profile.fidelity, "key": profile.cache_key, "warnings": profile.warnings}
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(dir=path.parent, prefix=path.stem, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, meta=np.array(json.dumps(meta)), **arrays)
        os.replace(tmp_name, path)
    except BaseException:
        Path(tmp_name).unlink(missing_ok=True)
        raise


def _load(path: Path, key: str) -> FlightProfile | None:
    """The cached profile at ``path``, or None if it is absent, unreadable or for another key."""
    try:
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            if meta["key"] != key:
                return None
            segments = {
                seg: ProfileSegment(**{f.name: data[f"{seg}.{f.name}"] for f in dataclasses.fields(ProfileSegment)})
                for seg in ("initial", "loop")
            }
    except (OSError, ValueError, KeyError):
        return None
    return FlightProfile(
        dt_s=float(meta["dt_s"]),
        fidelity=str(meta["fidelity"]),
        cache_key=key,
        initial=segments["initial"],
        loop=segments["loop"],
        warnings=tuple(meta["warnings"]),
    )


_memo: OrderedDict[str, FlightProfile] = OrderedDict()


def build_profile(
    aircraft: Aircraft,
    trajectory: Trajectory,
    airspeed_ms: float,
    altitude_msl_m: float,
    latitude_deg: float,
    fidelity: str,
) -> FlightProfile:
    """The profile of these inputs: from memory, from the disk cache, or computed and cached."""
    if fidelity not in FIDELITIES:
        raise ValueError(f"unknown fidelity {fidelity!r}; allowed: {', '.join(FIDELITIES)}")
    key = profile_key(aircraft, trajectory, airspeed_ms, altitude_msl_m, latitude_deg, fidelity)
    if key in _memo:
        _memo.move_to_end(key)
        return _memo[key]
    path = cache_dir() / f"{fidelity}-{key}.npz"
    profile = _load(path, key)
    if profile is None:
        inputs = (aircraft, trajectory, airspeed_ms, altitude_msl_m, latitude_deg)
        profile = quasi_steady_profile(*inputs) if fidelity == "quasi_steady" else six_dof_profile(*inputs)
        try:
            _save(profile, path)
        except OSError as err:
            _warnings.warn(f"flight profile not cached at {path}: {err}", RuntimeWarning, stacklevel=2)
    _memo[key] = profile
    while len(_memo) > _MEMO_SIZE:
        _memo.popitem(last=False)
    return profile


def _request_inputs(request: MissionRequest) -> tuple[Aircraft, Trajectory, float, float, float]:
    """(aircraft, trajectory, airspeed, altitude MSL = elevation + AGL, latitude) of a request."""
    aircraft = load_aircraft(request.design.aircraft)
    mission = request.mission
    trajectory = trajectory_for(mission, aircraft.turn.bank_rad, aircraft.turn.roll_rate_rad_s)
    altitude_msl = request.location.elevation_m + mission.altitude_agl_m
    return aircraft, trajectory, mission.airspeed_ms, altitude_msl, request.location.latitude_deg


def flight_profile(request: MissionRequest) -> FlightProfile:
    """The flight profile of a mission request, by ``request.mission.fidelity`` (docs/model.md §3).

    The altitude above sea level is the site elevation plus the mission's altitude above ground;
    gravity is taken at the site's latitude.
    """
    return build_profile(*_request_inputs(request), request.mission.fidelity)


def continuous_samples(request: MissionRequest, n_samples: int) -> dict[str, np.ndarray]:
    """The first ``n_samples`` of the flight flown without decoupling, as :meth:`FlightProfile.expand` gives them.

    The validation reference of docs/model.md §3: with ``six_dof`` fidelity the 6-DoF + autopilot flies
    the whole mission continuously (no periodic loop substituted), sampled every profile step;
    the quasi-steady flight is periodic by construction, so it is its profile expanded.
    """
    if request.mission.fidelity == "quasi_steady":
        return flight_profile(request).expand(n_samples)
    inputs = _request_inputs(request)
    names = ("t_s", *CHANNELS)
    history = continuous_flight(closed_loop(*inputs), n_samples * PROFILE_DT_S, PROFILE_DT_S, names)
    return _from_start(history, inputs[1], names)
