"""Monte Carlo batches of missions and their statistics (docs/model.md §7) — the orchestrating entry point.

``simulate(request)`` answers a request; ``simulate_runs`` computes any contiguous range of run
indices (a worker's shard), and ``summarize`` turns the samples into a
:class:`~simcore.schemas.mission_result.MissionResult`. Because every run draws from streams keyed by
(seed, run index), summarising the concatenated shards of any split gives the same result as one
call over all runs.
"""

from __future__ import annotations

import dataclasses
import io
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import numpy as np

from simcore import MODEL_VERSION
from simcore.adaptive import BLOCK_RUNS, runs_needed, unit_record
from simcore.aircraft.performance import PerformanceAircraft
from simcore.clearsky import SOLAR_CONSTANT_WM2
from simcore.clouds.process import cloud_grid_size
from simcore.decision import decision_fields
from simcore.engines import fast as energy
from simcore.engines import reference, soc_trace
from simcore.engines.draws import draw_runs
from simcore.margin import mission_margin
from simcore.mission_setup import MissionSetup, prepare
from simcore.schemas.mission_request import MissionRequest
from simcore.schemas.mission_result import Assumptions, Band, BatteryEvents, Energy, MissionResult, RunBand, Success
from simcore.statistics import flight_time_stats, histogram, survival_curve, wilson_interval
from simcore.sun import TOTAL_SOLAR_IRRADIANCE_WM2
from simcore.wind.summary import still_air_pattern, wind_assessment

#: Runs simulated together (bounds memory: the cloud grids of a block are held at once).
RUN_BLOCK = 20_000
#: Cloud-grid samples of a block at most (runs × samples): a block of a longer flight has fewer runs,
#: so that a 96 h flight holds no more than a 24 h one (runs are keyed by index: the block changes nothing).
CLOUD_CELLS_PER_BLOCK = RUN_BLOCK * 150

Engine = Literal["fast", "reference"]


class Cancelled(Exception):
    """Raised by :func:`simulate_runs` when ``should_stop`` asks for it between chunks."""


@dataclass(frozen=True)
class SocSamples:
    """What runs ``start …`` of a batch contribute to the SOC fan and events (:mod:`simcore.engines.soc_trace`)."""

    counts: np.ndarray  # (minutes, N_SOC_BINS): histogram of the SOC of the flying runs per minute
    min_soc: np.ndarray  # per run [-]
    min_soc_t_min: np.ndarray  # per run [min]
    full_charge_t_min: np.ndarray  # per run [min], NaN: never


_SOC_ARRAYS = {"soc_counts": "<u4", "min_soc": "<f8", "min_soc_t_min": "<f8", "full_charge_t_min": "<f8"}


@dataclass(frozen=True)
class LedgerSamples:
    """Per run: its flight's energy [Wh] and its margins of perpetual flight [h] (NaN: none), docs/model.md §7."""

    pv_wh: np.ndarray
    pv_clear_sky_wh: np.ndarray
    consumed_wh: np.ndarray
    excess_time_h: np.ndarray
    charge_margin_h: np.ndarray

    @classmethod
    def of(cls, ledger: np.ndarray) -> LedgerSamples:
        """From the fast engine's ledger table (runs, LEDGER_COLUMNS)."""
        return cls(*(np.ascontiguousarray(ledger[:, energy.LEDGER_COLUMNS.index(name)]) for name in _LEDGER_ARRAYS))

    def cut(self, runs: int) -> LedgerSamples:
        """The first ``runs`` runs."""
        return LedgerSamples(*(getattr(self, name)[:runs] for name in _LEDGER_ARRAYS))


_LEDGER_ARRAYS = tuple(field.name for field in dataclasses.fields(LedgerSamples))


@dataclass(frozen=True)
class RunSamples:
    """Flight times of runs ``start … start + len − 1`` of a batch, with their SOC record when computed."""

    start: int
    flight_time_min: np.ndarray
    censored: np.ndarray
    soc: SocSamples | None = None
    ledger: LedgerSamples | None = None

    def __len__(self) -> int:
        return int(self.flight_time_min.size)

    def to_bytes(self) -> bytes:
        """The samples as a compressed NumPy ``.npz`` archive (little-endian float64 minutes, one byte
        per flag; the SOC histograms as uint32 counts). Archives without the SOC arrays still load."""
        buffer = io.BytesIO()
        arrays = {}
        if self.soc is not None:
            values = (self.soc.counts, self.soc.min_soc, self.soc.min_soc_t_min, self.soc.full_charge_t_min)
            pairs = zip(_SOC_ARRAYS.items(), values, strict=True)
            arrays = {k: np.ascontiguousarray(v, dtype=d) for (k, d), v in pairs}
        if self.ledger is not None:
            arrays |= {name: np.ascontiguousarray(getattr(self.ledger, name), dtype="<f8") for name in _LEDGER_ARRAYS}
        np.savez_compressed(
            buffer,
            start=np.int64(self.start),
            flight_time_min=np.ascontiguousarray(self.flight_time_min, dtype="<f8"),
            censored=np.ascontiguousarray(self.censored, dtype=np.bool_),
            **arrays,
        )
        return buffer.getvalue()

    @classmethod
    def from_bytes(cls, data: bytes) -> RunSamples:
        """The samples :meth:`to_bytes` wrote (or an older archive without the SOC record or the ledger)."""
        with np.load(io.BytesIO(data), allow_pickle=False) as archive:
            ledger = None
            if all(name in archive.files for name in _LEDGER_ARRAYS):
                ledger = LedgerSamples(*(archive[name].astype(np.float64) for name in _LEDGER_ARRAYS))
            soc = None
            if all(name in archive.files for name in _SOC_ARRAYS):
                soc = SocSamples(
                    counts=archive["soc_counts"].astype(np.uint32).reshape(-1, soc_trace.N_SOC_BINS),
                    min_soc=archive["min_soc"].astype(np.float64),
                    min_soc_t_min=archive["min_soc_t_min"].astype(np.float64),
                    full_charge_t_min=archive["full_charge_t_min"].astype(np.float64),
                )
            return cls(
                start=int(archive["start"]),
                flight_time_min=archive["flight_time_min"].astype(np.float64),
                censored=archive["censored"].astype(np.bool_),
                soc=soc,
                ledger=ledger,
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
    soc = None
    if all(p.soc is not None for p in ordered):
        soc = SocSamples(
            counts=soc_trace.merged([p.soc.counts for p in ordered]),
            min_soc=np.concatenate([p.soc.min_soc for p in ordered]),
            min_soc_t_min=np.concatenate([p.soc.min_soc_t_min for p in ordered]),
            full_charge_t_min=np.concatenate([p.soc.full_charge_t_min for p in ordered]),
        )
    ledger = None
    if all(p.ledger is not None for p in ordered):
        ledger = LedgerSamples(*(np.concatenate([getattr(p.ledger, name) for p in ordered]) for name in _LEDGER_ARRAYS))
    return RunSamples(
        start=ordered[0].start,
        flight_time_min=np.concatenate([p.flight_time_min for p in ordered]),
        censored=np.concatenate([p.censored for p in ordered]),
        soc=soc,
        ledger=ledger,
    )


def first_runs(parts: Sequence[RunSamples], runs: int) -> RunSamples:
    """Runs ``0 … runs − 1`` of a batch from its shards (shards past them are left out).

    The SOC fan is not kept: a shard's SOC histograms cannot be cut at a run inside it, and
    keeping it only where the cut falls between shards would make the answer depend on the split.
    An adaptive batch (the one caller) therefore answers without ``soc`` and ``events``; the
    per-run ledger is cut like the flight times.
    """
    whole = concatenate([part for part in parts if part.start < runs])
    if whole.start != 0 or len(whole) < runs:
        raise ValueError(f"the shards cover runs [{whole.start}, {whole.start + len(whole)}), not [0, {runs})")
    ledger = None if whole.ledger is None else whole.ledger.cut(runs)
    return RunSamples(0, whole.flight_time_min[:runs], whole.censored[:runs], ledger=ledger)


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
    night_step_s: float | None = energy.NIGHT_STEP_S,
    clear_step_s: float | None = energy.CLEAR_STEP_S,
    hold_step_s: float | None = energy.HOLD_STEP_S,
    resolve_kinks: bool = True,
    cv_steps: bool = True,
) -> RunSamples:
    """Simulate runs ``start … stop − 1`` of the request's batch.

    The step arguments are the fast engine's (:func:`simcore.engines.fast.advance`).

    ``progress(done)`` is called with the number of runs of this call finished so far;
    ``should_stop()`` is polled between chunks and raises :class:`Cancelled` when it returns True.
    """
    if not 0 <= start <= stop:
        raise ValueError(f"invalid run range [{start}, {stop})")
    setup = setup_for(request)
    flight_s = np.empty(stop - start)
    censored = np.zeros(stop - start, dtype=bool)
    record = engine == "fast"
    counts = np.zeros((0, soc_trace.N_SOC_BINS), dtype=np.uint32)
    min_soc, min_soc_t_s, full_t_s = (np.empty(stop - start) for _ in range(3))
    ledger = energy.initial_ledger(stop - start)
    done = 0
    block = run_block(setup) if engine == "fast" else 1  # the reference engine goes run by run
    for block_start in range(start, stop, block):
        n = min(block, stop - block_start)
        draws = draw_runs(setup, block_start, n)
        out = slice(block_start - start, block_start - start + n)
        if engine == "reference":
            flight_s[out], censored[out] = reference.simulate_run(setup, draws, 0)
        else:
            state = energy.initial_state(setup, draws)
            block_counts = soc_trace.start_counts(n, setup.initial_soc)
            t = 0.0
            while t < setup.max_duration_s and state.flying.any():
                if should_stop is not None and should_stop():
                    raise Cancelled
                t_next = min(t + energy.CHUNK_S, setup.max_duration_s)
                first_minute = energy.advance(
                    setup, draws, state, t, t_next, energy_step_s, night_step_s, clear_step_s, hold_step_s,
                    resolve_kinks, cv_steps,
                )  # fmt: skip
                block_counts = soc_trace.add_minutes(block_counts, first_minute, state.soc_bins)
                t = t_next
                if progress is not None:
                    progress(done + int(np.count_nonzero(~state.flying)))
            still_flying = state.flying
            flight_s[out] = np.where(still_flying, setup.max_duration_s, state.flight_time_s)
            censored[out] = still_flying
            counts = soc_trace.merged([counts, block_counts]).astype(np.uint32)
            min_soc[out], min_soc_t_s[out], full_t_s[out] = state.min_soc, state.min_soc_t_s, state.full_charge_t_s
            ledger[out] = state.ledger
        done += n
        if progress is not None:
            progress(done)
        if should_stop is not None and should_stop():
            raise Cancelled
    soc = kept = None
    if record:
        soc = SocSamples(soc_trace.trimmed(counts), min_soc, min_soc_t_s / 60.0, full_t_s / 60.0)
        kept = LedgerSamples.of(ledger)
    return RunSamples(start=start, flight_time_min=flight_s / 60.0, censored=censored, soc=soc, ledger=kept)


def run_block(setup: MissionSetup) -> int:
    """Runs the fast engine simulates together: :data:`RUN_BLOCK`, fewer where the cloud grid is long."""
    if setup.clouds is None:
        return RUN_BLOCK
    return max(1, min(RUN_BLOCK, CLOUD_CELLS_PER_BLOCK // cloud_grid_size(setup.max_duration_s, setup.clouds)))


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
    wind, pattern, reasons = None, None, []
    if setup.wind is None:
        pattern = still_air_pattern(setup.profile.loop_period_s, setup.profile.initial_duration_s, ft)
    else:
        wind, pattern, reasons = wind_assessment(setup.wind, setup.seed, ft, required)
    stats = flight_time_stats(ft)
    censored = int(np.count_nonzero(samples.censored))
    energy_block = None if samples.ledger is None else energy_summary(samples.ledger)
    soc_counts = None if samples.soc is None else samples.soc.counts
    return MissionResult(
        runs=n,
        censored=censored,
        flight_time_min=stats,
        success=Success(required_duration_min=required, probability=ok / n, ci95=ci95),
        **decision_fields(ci95, request.required_probability, required, reasons),
        survival=survival_curve(ft, request.mission.max_duration_h * 60.0),
        histogram=histogram(ft),
        soc=None if samples.soc is None else soc_trace.soc_fan(samples.soc.counts),
        events=_events(samples),
        wind=wind,
        pattern=pattern,
        energy=energy_block,
        margin=mission_margin(setup, stats, soc_counts, energy_block, censored),
        assumptions=assumptions(setup),
        request=request.model_dump(mode="json"),
        request_hash=request.request_hash(),
        model_version=MODEL_VERSION,
        start_time_lst=setup.start_clock.lst_hhmm,
        start_time_local=setup.start_clock.local_hhmm,
        start_date_local=setup.start_clock.local_date.isoformat(),
        utc_offset=setup.start_clock.utc_offset,
        standard_meridian_deg=setup.start_clock.standard_meridian_deg,
        engine=engine,
        warnings=[*(flight_warnings(setup) if warnings is None else warnings), *setup.notes],
        timings_s=dict(timings_s or {}),
    )


def flight_warnings(setup: MissionSetup) -> list[str]:
    """What the flight profiles met: the profile's, or in wind those of the take-off hour's central wind nodes."""
    if setup.wind is None:
        return list(setup.profile.warnings)
    wind = setup.wind
    central = wind.blend(wind.run_winds(setup.seed, 0, 1, errors=False))
    return list(dict.fromkeys(note for node in central.nodes for note in wind.profile_for(node).warnings))


def _events(samples: RunSamples) -> BatteryEvents | None:
    """The battery events of the SOC record, with the margins of the ledger (docs/model.md §7)."""
    if samples.soc is None:
        return None
    soc = samples.soc
    events = soc_trace.battery_events(soc.min_soc, soc.min_soc_t_min, soc.full_charge_t_min)
    if samples.ledger is None:
        return events
    return events.model_copy(
        update={
            "excess_time_h": run_band(samples.ledger.excess_time_h),
            "charge_margin_h": run_band(samples.ledger.charge_margin_h),
        }
    )


def _band(values: np.ndarray) -> dict[str, float]:
    p05, median, p95 = np.percentile(values, [5.0, 50.0, 95.0])
    return {"median": float(median), "p05": float(p05), "p95": float(p95)}


def run_band(values: np.ndarray) -> RunBand | None:
    """Median and 5–95 % band of the runs with a value (not NaN); None when none has one."""
    given = values[~np.isnan(values)]
    return None if given.size == 0 else RunBand(**_band(given), runs=int(given.size))


def energy_summary(ledger: LedgerSamples) -> Energy:
    """The result's ``energy``: median and band of each run's PV and consumed energy (docs/model.md §7)."""
    return Energy(
        pv_wh=Band(**_band(ledger.pv_wh)),
        pv_clear_sky_wh=Band(**_band(ledger.pv_clear_sky_wh)),
        consumed_wh=Band(**_band(ledger.consumed_wh)),
    )


def assumptions(setup: MissionSetup) -> Assumptions:
    """What the answer assumed: the sun, its solar constant, the clear sky and the temperature's source."""
    spa = setup.sun_position == "spa"
    return Assumptions(
        sun_position=setup.sun_position,
        solar_constant_wm2=TOTAL_SOLAR_IRRADIANCE_WM2 if spa else SOLAR_CONSTANT_WM2,
        clear_sky=setup.irradiance.clear_sky,
        temperature_source=setup.temperature_source,
        aircraft_power=setup.aircraft.power_basis() if isinstance(setup.aircraft, PerformanceAircraft) else None,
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
    return simulate_with_samples(request, progress, engine)[0]


def simulate_with_samples(
    request: MissionRequest,
    progress: Callable[[int], None] | None = None,
    engine: Engine = "fast",
) -> tuple[MissionResult, RunSamples]:
    """:func:`simulate`'s answer and the per-run samples it summarises."""
    t0 = time.perf_counter()
    setup_for(request)
    t1 = time.perf_counter()
    if request.monte_carlo.target_halfwidth is None:
        samples = simulate_runs(request, 0, request.monte_carlo.runs, progress=progress, engine=engine)
    else:
        samples = _settled_runs(request, progress, engine)
    t2 = time.perf_counter()
    return summarize(request, samples, {"profile": t1 - t0, "simulate": t2 - t1}, engine=engine), samples
