"""Monte Carlo batches of missions and their statistics (docs/model.md §7) — the orchestrating entry point.

``simulate(request)`` answers a request; ``simulate_runs`` computes any contiguous range of run
indices (a worker's shard), and ``summarize`` turns the samples into a
:class:`~simcore.result.MissionResult`. Because every run draws from streams keyed by
(seed, run index), summarising the concatenated shards of any split gives the same result as one
call over all runs.
"""

from __future__ import annotations

import io
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import numpy as np

from simcore import MODEL_VERSION, energy, reference
from simcore.adaptive import BLOCK_RUNS, runs_needed, unit_record
from simcore.decision import decision_fields
from simcore.draws import draw_runs
from simcore.mission import MissionSetup, prepare
from simcore.request import MissionRequest
from simcore.result import MissionResult, Success
from simcore.statistics import flight_time_stats, histogram, survival_curve, wilson_interval

#: Runs simulated together (bounds memory: the cloud grids of a block are held at once).
RUN_BLOCK = 20_000

Engine = Literal["fast", "reference"]


class Cancelled(Exception):
    """Raised by :func:`simulate_runs` when ``should_stop`` asks for it between chunks."""


@dataclass(frozen=True)
class RunSamples:
    """Flight times of runs ``start … start + len − 1`` of a batch."""

    start: int
    flight_time_min: np.ndarray
    censored: np.ndarray

    def __len__(self) -> int:
        return int(self.flight_time_min.size)

    def to_bytes(self) -> bytes:
        """The samples as a NumPy ``.npz`` archive (little-endian float64 minutes, one byte per flag)."""
        buffer = io.BytesIO()
        np.savez(
            buffer,
            start=np.int64(self.start),
            flight_time_min=np.ascontiguousarray(self.flight_time_min, dtype="<f8"),
            censored=np.ascontiguousarray(self.censored, dtype=np.bool_),
        )
        return buffer.getvalue()

    @classmethod
    def from_bytes(cls, data: bytes) -> RunSamples:
        """The samples :meth:`to_bytes` wrote."""
        with np.load(io.BytesIO(data), allow_pickle=False) as archive:
            return cls(
                start=int(archive["start"]),
                flight_time_min=archive["flight_time_min"].astype(np.float64),
                censored=archive["censored"].astype(np.bool_),
            )


def concatenate(parts: Sequence[RunSamples]) -> RunSamples:
    """Join shards ordered by ``start``; they must be contiguous."""
    ordered = sorted(parts, key=lambda s: s.start)
    if not ordered:
        raise ValueError("no samples to concatenate")
    expected = ordered[0].start
    for part in ordered:
        if part.start != expected:
            raise ValueError(f"samples are not contiguous: expected run {expected}, got {part.start}")
        expected += len(part)
    return RunSamples(
        start=ordered[0].start,
        flight_time_min=np.concatenate([p.flight_time_min for p in ordered]),
        censored=np.concatenate([p.censored for p in ordered]),
    )


def first_runs(parts: Sequence[RunSamples], runs: int) -> RunSamples:
    """Runs ``0 … runs − 1`` of a batch from its shards (shards past them are left out)."""
    whole = concatenate([part for part in parts if part.start < runs])
    if whole.start != 0 or len(whole) < runs:
        raise ValueError(f"the shards cover runs [{whole.start}, {whole.start + len(whole)}), not [0, {runs})")
    return RunSamples(0, whole.flight_time_min[:runs], whole.censored[:runs])


@lru_cache(maxsize=32)
def _prepared(canonical_json: str) -> MissionSetup:
    return prepare(MissionRequest.model_validate_json(canonical_json))


def setup_for(request: MissionRequest) -> MissionSetup:
    """The resolved setup of a request, memoised on its canonical form (profiles and records load once)."""
    return _prepared(request.canonical_json())


def simulate_runs(
    request: MissionRequest,
    start: int,
    stop: int,
    *,
    progress: Callable[[int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    engine: Engine = "fast",
    energy_step_s: float = energy.ENERGY_STEP_S,
) -> RunSamples:
    """Simulate runs ``start … stop − 1`` of the request's batch.

    ``progress(done)`` is called with the number of runs of this call finished so far;
    ``should_stop()`` is polled between chunks and raises :class:`Cancelled` when it returns True.
    """
    if not 0 <= start <= stop:
        raise ValueError(f"invalid run range [{start}, {stop})")
    setup = setup_for(request)
    flight_s = np.empty(stop - start)
    censored = np.zeros(stop - start, dtype=bool)
    done = 0
    block = RUN_BLOCK if engine == "fast" else 1  # the reference engine goes run by run
    for block_start in range(start, stop, block):
        n = min(block, stop - block_start)
        draws = draw_runs(setup, block_start, n)
        out = slice(block_start - start, block_start - start + n)
        if engine == "reference":
            flight_s[out], censored[out] = reference.simulate_run(setup, draws, 0)
        else:
            state = energy.initial_state(setup, draws)
            t = 0.0
            while t < setup.max_duration_s and state.flying.any():
                if should_stop is not None and should_stop():
                    raise Cancelled
                t_next = min(t + energy.CHUNK_S, setup.max_duration_s)
                energy.advance(setup, draws, state, t, t_next, energy_step_s)
                t = t_next
                if progress is not None:
                    progress(done + int(np.count_nonzero(~state.flying)))
            still_flying = state.flying
            flight_s[out] = np.where(still_flying, setup.max_duration_s, state.flight_time_s)
            censored[out] = still_flying
        done += n
        if progress is not None:
            progress(done)
        if should_stop is not None and should_stop():
            raise Cancelled
    return RunSamples(start=start, flight_time_min=flight_s / 60.0, censored=censored)


def summarize(
    request: MissionRequest,
    samples: RunSamples,
    timings_s: dict[str, float] | None = None,
    engine: str = "fast",
    warnings: Sequence[str] | None = None,
) -> MissionResult:
    """The MissionResult of docs/model.md §7 from the samples of the whole batch.

    ``warnings`` are those of the flight the samples were computed on; by default the request's
    flight profile's (propeller clamps and the like).
    """
    ft = samples.flight_time_min
    # With a target half-width, runs is a cap the batch may stop short of (simcore.adaptive).
    cap = request.monte_carlo.runs
    adaptive = request.monte_carlo.target_halfwidth is not None
    if samples.start != 0 or not (len(samples) == cap or (adaptive and len(samples) <= cap)):
        raise ValueError(f"samples cover runs [{samples.start}, {samples.start + len(samples)}), "
                         f"the batch has {request.monte_carlo.runs}")  # fmt: skip
    n = ft.size
    required = request.required_duration_min
    ok = int(np.count_nonzero(ft >= required))
    low, high = wilson_interval(np.array([ok]), n)
    setup = setup_for(request)
    ci95 = (float(low[0]), float(high[0]))
    return MissionResult(
        runs=n,
        censored=int(np.count_nonzero(samples.censored)),
        flight_time_min=flight_time_stats(ft),
        success=Success(required_duration_min=required, probability=ok / n, ci95=ci95),
        **decision_fields(ci95, request.required_probability, required),
        survival=survival_curve(ft, request.mission.max_duration_h * 60.0),
        histogram=histogram(ft),
        request=request.model_dump(mode="json"),
        request_hash=request.request_hash(),
        model_version=MODEL_VERSION,
        start_time_lst=setup.start_clock.lst_hhmm,
        start_time_local=setup.start_clock.local_hhmm,
        start_date_local=setup.start_clock.local_date.isoformat(),
        utc_offset=setup.start_clock.utc_offset,
        standard_meridian_deg=setup.start_clock.standard_meridian_deg,
        engine=engine,
        warnings=[*(setup.profile.warnings if warnings is None else warnings), *setup.notes],
        timings_s=dict(timings_s or {}),
    )


def _settled_runs(request: MissionRequest, progress: Callable[[int], None] | None, engine: Engine) -> RunSamples:
    """The runs an adaptive batch takes (:mod:`simcore.adaptive`), simulated block by block until settled."""
    parts: list[RunSamples] = []
    records = []
    cap = request.monte_carlo.runs
    for start in range(0, cap, BLOCK_RUNS):
        report = None if progress is None else (lambda n, done=start: progress(done + n))
        part = simulate_runs(request, start, min(start + BLOCK_RUNS, cap), progress=report, engine=engine)
        parts.append(part)
        records.append(unit_record(start, part.flight_time_min >= request.required_duration_min))
        needed = runs_needed(request, [records])
        if needed is not None:
            return first_runs(parts, needed)
    raise AssertionError("a batch is settled at its cap")


def simulate(
    request: MissionRequest,
    progress: Callable[[int], None] | None = None,
    engine: Engine = "fast",
) -> MissionResult:
    """Answer a request: every run of its batch (or, with a target half-width, those it takes), summarised."""
    t0 = time.perf_counter()
    setup_for(request)
    t1 = time.perf_counter()
    if request.monte_carlo.target_halfwidth is None:
        samples = simulate_runs(request, 0, request.monte_carlo.runs, progress=progress, engine=engine)
    else:
        samples = _settled_runs(request, progress, engine)
    t2 = time.perf_counter()
    return summarize(request, samples, {"profile": t1 - t0, "simulate": t2 - t1}, engine=engine)
