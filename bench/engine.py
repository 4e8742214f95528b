"""Benchmark of the Monte Carlo engine; prints one JSON object.

Figures: the default request's 10,000-run simulate time with the profile cached (wall clock, and the
process's CPU time, which other load on the machine sways less), the same request
driven by an hourly cloud forecast (docs/model.md §4.2.1) and its cost relative to the stationary
one, the whole `sortie simulate` process, the per-run speed-up of the fast engine over the 0.1 s reference
engine measured in this same run, their flight-time agreement, sample-steps per second, and the
energy kernel's own CPU time on one thread per second of a run's flight (``kernel_ns_per_run_second_1_thread``).

The long case (``long_*``): 10,000 runs (best of ``--repeat``) of a 28 h flight from 15:00 through
the night into the next afternoon (70 % coverage, a 90 Ah pack at SOC 0.9, moderate clouds; 90 Ah is about the
most the 500 Wh/kg bound of ``check_pack_capacity`` lets the 2.1 kg glider carry), with the fast engine's
flight-time difference from the same kernel at the reference's 0.1 s step and without the night
step (equal to the reference engine to 1e-9, ``tests/test_engine.py``; the per-run Python
reference would take minutes a run), the same difference without the long steps clear of CV
(``long_flight_time_rel_diff_max_no_clear_step``), the speed-up of the night step over 1 s
throughout, and the speed-up of the long steps clear of CV over 1 s steps in daylight.
The CV case (``cv_*``, docs/model.md §6, "Hold steps of a settled pack"): 10,000 runs of a 28 h loiter
of the AtlantikSolar record on a clear day from 10:00 at SOC 0.6, whose pack fills by noon and sits at
the charger's CV limit for hours: its time, the same without the hold steps and without the CV steps
(``cv_cv_steps_speedup_1k``: 1 s steps through the CV taper; 1,000 runs each), and the
largest flight-time and SOC differences from the 0.1 s kernel (SOC_min 0.47 for the flight times, so
that the runs land before dawn; the SOC every 600 s), the same with the block means alone (``*_block_means``:
steps across a kink of the limiter not resolved, docs/model.md §6, "Steps across a kink") and what
resolving them costs (``*_kinks_resolved_cost_1k``, 1,000 runs, time with over time without).
The wind case (``wind_*``, docs/model.md §4.6.8): the forecast-cloud request also driven by a 25-hour
Open-Meteo wind forecast (3 → 8 m/s at 10 m, veering from 240° to 300°, gusts, turbulence from the
wind) against the same request in still air, in this same run; the first request for its winds in a
fresh process and an empty profile cache (which flies the wind nodes' profiles) against the next
(which finds them); and the same wind with each run's errors (1.5 m/s, 20°, AR(1) over the hours).
Usage: ``python bench/engine.py [--reference-runs 20] [--repeat 3] [--long-reference-runs 10] [--no-long]
[--no-cv] [--no-wind] [--threads N]`` (``--threads``: the kernel's threads, default every core).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from simcore.engines import fast as energy
from simcore.engines.draws import draw_runs
from simcore.montecarlo import setup_for, simulate, simulate_runs
from simcore.schemas.mission_request import MissionRequest

#: The long case: through the night from the afternoon, landing from noon to evening of the next day.
LONG_REQUEST = {
    "start_time_lst": "15:00",
    "design": {"solar_coverage": 0.7, "battery_capacity_ah": 90.0},
    "mission": {"max_duration_h": 28.0, "initial_soc": 0.9},
}

#: The CV case: an AtlantikSolar loiter on a clear day, at the charger's CV limit from noon.
CV_REQUEST = {
    "start_time_lst": "10:00",
    "clouds": {"enabled": False},
    "design": {"aircraft": "atlantiksolar"},
    "mission": {"initial_soc": 0.6, "max_duration_h": 28.0},
}


def _machine() -> dict:
    return {
        "cpus": os.cpu_count(),
        "processor": platform.processor() or platform.machine(),
        "python": sys.version.split()[0],
    }


def _timed_s(request: MissionRequest, runs: int, **steps) -> float:
    """Wall-clock seconds of one ``simulate_runs`` of runs ``0 … runs − 1`` with these step settings."""
    t0 = time.perf_counter()
    simulate_runs(request, 0, runs, **steps)
    return time.perf_counter() - t0


def kernel_ns_per_run_second(request: MissionRequest, runs: int, repeat: int) -> float:
    """The energy kernel's own CPU time on one thread per second of flight of a run [ns], best of ``repeat``.

    The kernel (``fast._advance``) is timed by the thread's CPU clock around each call, so the
    chunk inputs, the draws and the result are left out; a run's flight counts up to its landing.
    """
    threads = energy.kernel_threads()
    energy.set_threads(1)
    kernel = energy._advance
    spent = [0.0]

    def timed(*args, **kwargs):
        t0 = time.thread_time()
        kernel(*args, **kwargs)
        spent[0] += time.thread_time() - t0

    best = float("inf")
    energy._advance = timed
    try:
        for _ in range(repeat):
            spent[0] = 0.0
            samples = simulate_runs(request, 0, runs)
            best = min(best, spent[0] * 1e9 / float(np.sum(samples.flight_time_min) * 60.0))
    finally:
        energy._advance = kernel
        energy.set_threads(threads)
    return best


def _flight_rel_diff(samples, fine, landed: np.ndarray, signed: bool = False) -> np.ndarray:
    """The flight times of the ``landed`` runs of ``samples`` relative to those of ``fine``, less 1 (absolute
    unless ``signed``)."""
    diff = (samples.flight_time_min - fine.flight_time_min)[landed] / fine.flight_time_min[landed]
    return diff if signed else np.abs(diff)


def long_case(reference_runs: int, repeat: int) -> dict:
    """Figures of the 28 h case (module docstring)."""
    request = MissionRequest.model_validate(LONG_REQUEST)
    setup_for(request)
    simulate_runs(request, 0, 4)
    long_s, long_all_s, result = _best_of(request, repeat)
    n = 1000
    night_s = _timed_s(request, n)
    day_step_s = _timed_s(request, n, night_step_s=None)
    no_clear_s = _timed_s(request, n, clear_step_s=None)
    fine = simulate_runs(request, 0, reference_runs, energy_step_s=0.1, night_step_s=None, clear_step_s=None)
    landed = ~fine.censored
    rel, rel_no_clear, rel_block_means = (
        _flight_rel_diff(simulate_runs(request, 0, reference_runs, **steps), fine, landed)
        for steps in ({}, {"clear_step_s": None}, {"resolve_kinks": False})
    )
    block_means_s = _timed_s(request, n, resolve_kinks=False)
    return {
        "long_request": "15 July 15:00 LST, 28 h, moderate clouds, 70 % coverage, 90 Ah at SOC 0.9",
        "long_simulate_10k_s": round(long_s, 3),
        "long_simulate_10k_all_s": [round(t, 3) for t in long_all_s],
        "long_simulate_10k_cpu_s": round(_best_cpu_s(request, repeat), 3),
        "long_median_flight_time_min": result.flight_time_min.median,
        "long_censored": result.censored,
        "long_night_step_speedup_1k": round(day_step_s / night_s, 2),
        "long_clear_step_s": energy.CLEAR_STEP_S,
        "long_clear_step_speedup_1k": round(no_clear_s / night_s, 2),
        "long_reference_runs": reference_runs,
        "long_flight_time_rel_diff_max": float(rel.max()) if rel.size else None,
        "long_flight_time_rel_diff_mean": float(rel.mean()) if rel.size else None,
        "long_flight_time_rel_diff_max_no_clear_step": float(rel_no_clear.max()) if rel.size else None,
        "long_flight_time_rel_diff_max_block_means": float(rel_block_means.max()) if rel.size else None,
        "long_kinks_resolved_cost_1k": round(night_s / block_means_s, 2),
    }


def cv_case(reference_runs: int, repeat: int) -> dict:
    """Figures of the CV case (module docstring)."""
    request = MissionRequest.model_validate(CV_REQUEST)
    setup_for(request)
    simulate_runs(request, 0, 4)
    cv_s, cv_all_s, result = _best_of(request, repeat)
    n = 1000
    hold_s = _timed_s(request, n)
    no_hold_s = _timed_s(request, n, hold_step_s=None)
    no_cv_s = _timed_s(request, n, cv_steps=False)
    fine_steps = {"energy_step_s": 0.1, "night_step_s": None, "clear_step_s": None, "hold_step_s": None}
    landing = MissionRequest.model_validate({**CV_REQUEST, "mission": {**CV_REQUEST["mission"], "min_soc": 0.47}})
    fine = simulate_runs(landing, 0, reference_runs, **fine_steps)
    fast = simulate_runs(landing, 0, reference_runs)
    block_means = simulate_runs(landing, 0, reference_runs, resolve_kinks=False)
    landed = ~fine.censored & ~fast.censored & ~block_means.censored
    rel, rel_block_means = (_flight_rel_diff(samples, fine, landed) for samples in (fast, block_means))
    bias = _flight_rel_diff(fast, fine, landed, signed=True)
    soc_fast, soc_fine, soc_block_means = (
        _soc_every_chunk(request, reference_runs, **steps) for steps in ({}, fine_steps, {"resolve_kinks": False})
    )
    block_means_s = _timed_s(request, n, resolve_kinks=False)
    return {
        "cv_request": "15 July 10:00 LST, 28 h, clear sky, AtlantikSolar record at SOC 0.6",
        "cv_simulate_10k_s": round(cv_s, 3),
        "cv_simulate_10k_all_s": [round(t, 3) for t in cv_all_s],
        "cv_simulate_10k_cpu_s": round(_best_cpu_s(request, repeat), 3),
        "cv_median_flight_time_min": result.flight_time_min.median,
        "cv_hold_step_s": energy.HOLD_STEP_S,
        "cv_hold_step_speedup_1k": round(no_hold_s / hold_s, 2),
        "cv_cv_steps_speedup_1k": round(no_cv_s / hold_s, 2),
        "cv_reference_runs": reference_runs,
        "cv_flight_time_rel_diff_max": float(rel.max()) if rel.size else None,
        "cv_flight_time_rel_diff_signed_mean": float(bias.mean()) if rel.size else None,
        "cv_soc_rel_diff_max": float(np.max(np.abs(soc_fast - soc_fine) / soc_fine)),
        "cv_flight_time_rel_diff_max_block_means": float(rel_block_means.max()) if rel.size else None,
        "cv_soc_rel_diff_max_block_means": float(np.max(np.abs(soc_block_means - soc_fine) / soc_fine)),
        "cv_kinks_resolved_cost_1k": round(hold_s / block_means_s, 2),
    }


def _soc_every_chunk(request: MissionRequest, runs: int, **steps) -> np.ndarray:
    """(chunks, runs): the SOC of runs ``0 … runs − 1`` at the end of every chunk."""
    setup = setup_for(request)
    draws = draw_runs(setup, 0, runs)
    state = energy.initial_state(setup, draws)
    trace = []
    for t in np.arange(0.0, setup.max_duration_s, energy.CHUNK_S):
        energy.advance(setup, draws, state, float(t), float(t) + energy.CHUNK_S, **steps)
        trace.append(state.soc.copy())
    return np.array(trace)


def forecast_request(request: MissionRequest) -> MissionRequest:
    """``request`` with a 25-hour forecast from take-off: cover 20 … 80 % by layer, and temperatures."""
    hours = []
    for i in range(25):
        cover = 50.0 + 30.0 * np.sin(i / 3.0)
        hours.append(
            {
                "time": f"2026-07-{15 + (12 + i) // 24:02d}T{(12 + i) % 24:02d}:00",
                "cloud_cover_pct": round(cover),
                "cloud_cover_low_pct": round(cover / 2),
                "cloud_cover_mid_pct": 20,
                "cloud_cover_high_pct": 40,
                "temperature_c": 20.0 + 4.0 * np.cos(i / 4.0),
            }
        )
    return request.with_overrides(clouds={"forecast": {"hourly": hours, "episode_h": 2.5}})


def wind_request(request: MissionRequest, uncertain: bool = False) -> MissionRequest:
    """``request`` with a 25-hour Open-Meteo wind forecast from take-off (module docstring), in km/h."""
    times = [f"2026-07-{15 + (13 + i) // 24:02d}T{(13 + i) % 24:02d}:00" for i in range(25)]
    speed = [3.6 * (3.0 + 5.0 * i / 24) for i in range(25)]
    direction = [240.0 + 60.0 * i / 24 for i in range(25)]
    response = {
        "utc_offset_seconds": 7200,
        "hourly_units": {
            "time": "iso8601",
            **{f"wind_speed_{h}m": "km/h" for h in (10, 80, 120)},
            **{f"wind_direction_{h}m": "°" for h in (10, 80, 120)},
            "wind_gusts_10m": "km/h",
        },
        "hourly": {
            "time": times,
            "wind_speed_10m": speed,
            "wind_speed_80m": [1.35 * v for v in speed],
            "wind_speed_120m": [1.42 * v for v in speed],
            "wind_direction_10m": direction,
            "wind_direction_80m": [d + 5.0 for d in direction],
            "wind_direction_120m": [d + 8.0 for d in direction],
            "wind_gusts_10m": [1.5 * v for v in speed],
        },
    }
    errors = {"speed_sigma_ms": 1.5, "direction_sigma_deg": 20.0} if uncertain else {}
    return request.with_overrides(
        wind={"forecast": {"open_meteo": response}, "turbulence": "from_wind", "uncertainty": errors}
    )


def wind_case(still: MissionRequest, repeat: int) -> dict:
    """Figures of the wind case (module docstring)."""
    from simcore import montecarlo, profile_cache

    windy = wind_request(still)
    cache_env = os.environ.get(profile_cache.CACHE_DIR_ENV)
    with tempfile.TemporaryDirectory() as empty:
        # A fresh process and an empty profile cache: the first request flies its wind nodes.
        montecarlo._prepared.cache_clear()
        profile_cache._memo.clear()
        os.environ[profile_cache.CACHE_DIR_ENV] = empty
        t0 = time.perf_counter()
        first = simulate(windy)
        first_s = time.perf_counter() - t0
        montecarlo._prepared.cache_clear()
        profile_cache._memo.clear()
        t0 = time.perf_counter()
        simulate(windy)
        next_s = time.perf_counter() - t0
        still_s, still_all_s, _ = _best_of(still, repeat)
        wind_s, wind_all_s, result = _best_of(windy, repeat)
        uncertain = wind_request(still, uncertain=True)
        simulate(uncertain.with_overrides(monte_carlo={"runs": 200}))  # its further nodes, once
        uncertain_s, uncertain_all_s, uncertain_result = _best_of(uncertain, repeat)
    if cache_env is None:
        del os.environ[profile_cache.CACHE_DIR_ENV]
    else:
        os.environ[profile_cache.CACHE_DIR_ENV] = cache_env
    return {
        "wind_request": "the forecast-cloud request, a 25 h wind forecast (3 → 8 m/s at 10 m), from_wind turbulence",
        "wind_first_request_s": round(first_s, 2),
        "wind_next_request_s": round(next_s, 3),
        "wind_profiles": first.wind.profiles,
        "wind_still_air_10k_s": round(still_s, 4),
        "wind_still_air_10k_all_s": [round(t, 4) for t in still_all_s],
        "wind_simulate_10k_s": round(wind_s, 4),
        "wind_simulate_10k_all_s": [round(t, 4) for t in wind_all_s],
        "wind_over_still_air": round(wind_s / still_s, 3),
        "wind_success_probability": result.success.probability,
        "wind_uncertain_simulate_10k_s": round(uncertain_s, 4),
        "wind_uncertain_simulate_10k_all_s": [round(t, 4) for t in uncertain_all_s],
        "wind_uncertain_over_still_air": round(uncertain_s / still_s, 3),
        "wind_uncertain_profiles": uncertain_result.wind.profiles,
    }


def _best_of(request: MissionRequest, repeat: int) -> tuple[float, list[float], object]:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = simulate(request)
        times.append(time.perf_counter() - t0)
    return min(times), times, result


def _best_cpu_s(request: MissionRequest, repeat: int) -> float:
    """Least CPU time of the process (all its threads) over ``repeat`` batches: less swayed by other load."""
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        simulate(request)
        times.append(time.process_time() - t0)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--reference-runs", type=int, default=20)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--long-reference-runs", type=int, default=10)
    parser.add_argument("--no-long", action="store_true", help="skip the 28 h case")
    parser.add_argument("--no-cv", action="store_true", help="skip the CV case")
    parser.add_argument("--no-wind", action="store_true", help="skip the wind case")
    parser.add_argument("--threads", type=int, help="threads of the energy kernel (default: every core)")
    args = parser.parse_args()
    threads = energy.set_threads(args.threads)

    request = MissionRequest()
    t0 = time.perf_counter()
    setup_for(request)  # profile built or loaded from the disk cache
    profile_s = time.perf_counter() - t0
    simulate(request.with_overrides(monte_carlo={"runs": 16}))  # compile / load the numba kernels

    forecast = forecast_request(request)
    setup_for(forecast)
    fast, fast_s, result = _best_of(request, args.repeat)
    forecast_s, forecast_all_s, forecast_result = _best_of(forecast, args.repeat)
    runs = request.monte_carlo.runs
    steps = float(np.sum(result.flight_time_min.mean * 60.0 * runs / energy.ENERGY_STEP_S))

    t0 = time.perf_counter()
    subprocess.run(
        [str(Path(sys.executable).with_name("sortie")), "simulate", "--quiet"],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    process_s = time.perf_counter() - t0

    setup = setup_for(request)
    t0 = time.perf_counter()
    draw_runs(setup, 0, runs)
    draws_s = time.perf_counter() - t0

    n_ref = args.reference_runs
    t0 = time.perf_counter()
    ref = simulate_runs(request, 0, n_ref, engine="reference")
    reference_s = time.perf_counter() - t0
    fast_same = simulate_runs(request, 0, n_ref)
    rel = np.abs(fast_same.flight_time_min - ref.flight_time_min) / ref.flight_time_min
    block_means = simulate_runs(request, 0, n_ref, resolve_kinks=False)
    rel_block_means = np.abs(block_means.flight_time_min - ref.flight_time_min) / ref.flight_time_min

    print(
        json.dumps(
            {
                "machine": _machine(),
                "threads": threads,
                "load_average": [round(x, 2) for x in os.getloadavg()],
                "request": "default (15 July 12:00 LST, moderate clouds, 30 % coverage)",
                "runs": runs,
                "energy_step_s": energy.ENERGY_STEP_S,
                "profile_s": round(profile_s, 4),
                "simulate_10k_s": round(fast, 4),
                "simulate_10k_all_s": [round(x, 4) for x in fast_s],
                "simulate_10k_cpu_s": round(_best_cpu_s(request, args.repeat), 4),
                "simulate_10k_forecast_s": round(forecast_s, 4),
                "simulate_10k_forecast_all_s": [round(x, 4) for x in forecast_all_s],
                "forecast_over_stationary": round(forecast_s / fast, 3),
                "forecast_success_probability": forecast_result.success.probability,
                "draws_10k_s": round(draws_s, 4),
                "sortie_simulate_process_s": round(process_s, 3),
                "reference_runs": n_ref,
                "reference_s_per_run": round(reference_s / n_ref, 4),
                "fast_s_per_run": fast / runs,
                "speedup_per_run": round((reference_s / n_ref) / (fast / runs), 1),
                "flight_time_rel_diff_max": float(rel.max()),
                "flight_time_rel_diff_mean": float(rel.mean()),
                "flight_time_rel_diff_max_block_means": float(rel_block_means.max()),
                "sample_steps_per_s": round(steps / fast),
                "kernel_ns_per_run_second_1_thread": round(kernel_ns_per_run_second(request, runs, args.repeat), 1),
                "median_flight_time_min": result.flight_time_min.median,
                "success_probability": result.success.probability,
                **({} if args.no_long else long_case(args.long_reference_runs, args.repeat)),
                **({} if args.no_cv else cv_case(args.long_reference_runs, args.repeat)),
                **({} if args.no_wind else wind_case(forecast, args.repeat)),
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
