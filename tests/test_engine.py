"""The Monte Carlo energy engines (docs/model.md §6–§7): fast vs reference, reproducibility, censoring."""

import itertools
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from simcore.montecarlo import RunSamples, concatenate, simulate, simulate_runs, summarize
from simcore.schemas.mission_request import MissionRequest

QS = {"fidelity": "quasi_steady"}


def _request(**blocks) -> MissionRequest:
    blocks.setdefault("mission", {})
    blocks["mission"] = {**QS, **blocks["mission"]}
    return MissionRequest().with_overrides(**blocks)


CASES = {
    "clear": _request(clouds={"enabled": False}),
    "near_clear": _request(clouds={"preset": "near_clear"}),
    "light": _request(clouds={"preset": "light"}),
    "moderate": _request(clouds={"preset": "moderate"}),
    "heavy": _request(clouds={"preset": "heavy"}),
    # 70 % coverage from a nearly full small pack early in the afternoon: the charger reaches V_max
    # (CC–CV) while the sun is high, then the declining sun drains the pack in about two hours
    "cccv": _request(
        clouds={"enabled": False},
        start_time_lst="13:15",
        irradiance={"sigma_shift": 0.0},
        design={"solar_coverage": 0.7, "battery_capacity_ah": 1.0},
        mission={"initial_soc": 0.98, "max_duration_h": 3.0},
    ),
    "uncertainty": _request(uncertainty={"battery_rel": 0.1, "pv_efficiency_rel": 0.1}),
}


@pytest.mark.slow
def test_fast_engine_at_the_reference_step_equals_the_reference():
    # Same step, same inputs, same functions: the vectorised kernel must reproduce the per-run loop.
    request = CASES["uncertainty"]
    ref = simulate_runs(request, 5, 6, engine="reference")
    fast = simulate_runs(request, 5, 6, energy_step_s=0.1, clear_step_s=None)
    np.testing.assert_allclose(fast.flight_time_min, ref.flight_time_min, rtol=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(CASES))
def test_fast_engine_agrees_with_reference_within_half_a_percent(case):
    request = CASES[case]
    runs = 1 if case == "cccv" else 2  # the CC–CV flight is long: one run of the slow reference
    ref = simulate_runs(request, 0, runs, engine="reference")
    fast = simulate_runs(request, 0, runs)
    assert not ref.censored.any()
    np.testing.assert_allclose(fast.flight_time_min, ref.flight_time_min, rtol=0.005)


def test_cccv_case_really_saturates():
    # The CC–CV case above must reach the charger's voltage limit, or it would not test CC–CV.
    from simcore.engines import fast as energy
    from simcore.engines.draws import draw_runs
    from simcore.montecarlo import setup_for

    setup = setup_for(CASES["cccv"])
    draws = draw_runs(setup, 0, 1)

    def peak_v(clear_step_s) -> float:
        state = energy.initial_state(setup, draws)
        peak = 0.0
        for t in range(0, 3600, 60):
            energy.advance(setup, draws, state, float(t), t + 60.0, clear_step_s=clear_step_s)
            peak = max(peak, float(state.voltage_v[0]))
        return peak

    peak = peak_v(energy.CLEAR_STEP_S)
    assert peak == pytest.approx(setup.battery.v_max_v, abs=0.02)
    # The long steps clear of CV do not overshoot it: no more than the 1 s steps do (their CV loop
    # itself overshoots this 1 Ah pack by 12 mV at over 2 C, past the 8.5 mV of docs/model.md §5).
    assert peak <= peak_v(None) + 0.001


@pytest.mark.parametrize(
    ("p_net", "v", "integral", "clear"),
    [
        (-20.0, 12.0, 0.0, True),  # discharging: the limiter passes the command, whatever the voltage
        (-20.0, 12.59, 3.0, True),  # … even with a charged integrator (it holds while discharging)
        (10.0, 12.0, 0.0, True),  # i_cmd = −0.79 A, PI −16 · (0.99 · 12.6 − 12) = −7.6 A: far below CV
        (10.0, 12.4, 0.0, True),  # PI −16 · (12.474 − 12.4) = −1.18 A: stronger than i_cmd −0.77 A
        (10.0, 12.45, 0.0, False),  # PI −0.38 A would limit the −0.76 A command: 1 s steps
        # A stale integrator left from a CV phase holds below V_max: K_i ∫e = 0.3 A ≤ half the 0.79 A command
        (10.0, 12.0, 0.5, True),
        (10.0, 12.0, 1.0, False),  # 0.6 A: its range limit (≤ −i_cmd) could bind in a sub-step: 1 s steps
    ],
)
def test_clear_of_cv_cases(p_net, v, integral, clear):
    # docs/model.md §6, "Long steps clear of CV": V_max 12.6 V, K_p 16 A/V, K_i 0.6 A/(V s), η 0.95, guard 1 %.
    from simcore.engines import fast as energy

    assert energy.CV_GUARD == 0.01
    assert energy._clear_of_cv.py_func(p_net, v, integral, 12.6, 0.95, 16.0, 0.6) is clear


def test_long_steps_clear_of_cv_agree_with_one_second_steps():
    # A discharge-dominated flight and a CC–CV one: the long steps change the flight time by less
    # than 0.2 % (they do change it: the step is taken), and the CV peak stays at V_max.
    from simcore.engines import fast as energy

    for case in ("moderate", "cccv"):
        long = simulate_runs(CASES[case], 0, 8)
        short = simulate_runs(CASES[case], 0, 8, clear_step_s=None)
        assert not short.censored.any()
        np.testing.assert_allclose(long.flight_time_min, short.flight_time_min, rtol=2e-3)
        assert not np.array_equal(long.flight_time_min, short.flight_time_min)
    assert energy.CLEAR_STEP_S > energy.ENERGY_STEP_S


@pytest.mark.parametrize("split", [[0, 1000], [0, 1, 500, 999, 1000], [0, 333, 666, 1000]])
def test_any_split_gives_bit_identical_samples(split):
    request = _request(uncertainty={"battery_rel": 0.1, "pv_efficiency_rel": 0.1}, monte_carlo={"runs": 1000})
    whole = simulate_runs(request, 0, 1000)
    parts = [simulate_runs(request, a, b) for a, b in itertools.pairwise(split)]
    merged = concatenate(parts)
    np.testing.assert_array_equal(merged.flight_time_min, whole.flight_time_min)
    np.testing.assert_array_equal(merged.censored, whole.censored)


_KERNEL_PROCESS = """
import sys
import numpy as np
from simcore import montecarlo
from simcore.engines import fast as energy
from simcore.schemas.mission_request import MissionRequest

request, out, primed = MissionRequest.model_validate_json(sys.argv[1]), sys.argv[2], sys.argv[3] == "primed"
kernel = energy._advance
if primed:
    def strided(x):
        # The same values in a non-contiguous view: numba compiles other specialisations for it.
        is_vector = isinstance(x, np.ndarray) and x.ndim == 1 and x.dtype == float and x.size
        return np.repeat(x, 2)[::2] if is_vector else x

    energy._advance = lambda *args: kernel(*map(strided, args))
    montecarlo.simulate_runs(request, 0, 20)
    energy._advance = kernel
np.save(out, montecarlo.simulate_runs(request, 0, request.monte_carlo.runs).flight_time_min)
"""


@pytest.mark.slow
def test_results_do_not_depend_on_what_the_kernel_cache_holds(tmp_path):
    # Two worker-like processes share one fresh numba cache: one that first calls the kernel with
    # other array layouts (compiling, and caching, other specialisations of it and its callees), then
    # a plain one that finds them there. Both must give the bits of this process, whose kernels came
    # from the suite's own cache. Under fastmath (fused multiply-adds, reassociation) LLVM's choices
    # differ per specialisation and such processes differed in their last bits: results depended on
    # history.
    request = MissionRequest().with_overrides(monte_carlo={"runs": 2000, "seed": 1})
    here = simulate_runs(request, 0, request.monte_carlo.runs).flight_time_min
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    for i, mode in enumerate(("primed", "plain")):
        out = tmp_path / f"{i}.npy"
        subprocess.run(
            [sys.executable, "-c", _KERNEL_PROCESS, request.model_dump_json(), str(out), mode],
            check=True,
            cwd=Path(__file__).resolve().parents[1],
            env=env,
            timeout=600,
        )
        np.testing.assert_array_equal(np.load(out), here, err_msg=mode)


def test_same_seed_same_result_other_seed_other_result():
    a = simulate(_request(monte_carlo={"runs": 300, "seed": 4}))
    b = simulate(_request(monte_carlo={"runs": 300, "seed": 4}))
    c = simulate(_request(monte_carlo={"runs": 300, "seed": 5}))
    assert a.model_dump(exclude={"timings_s"}) == b.model_dump(exclude={"timings_s"})
    assert a.flight_time_min != c.flight_time_min


def test_censored_runs_are_flagged_at_the_maximum_duration():
    # A big array from a full battery at noon outlasts half an hour.
    request = _request(
        clouds={"enabled": False},
        design={"solar_coverage": 0.9, "battery_capacity_ah": 6.39},
        mission={"initial_soc": 1.0, "max_duration_h": 0.5},
        monte_carlo={"runs": 20},
    )
    result = simulate(request)
    assert result.censored == 20
    assert result.flight_time_min.max == pytest.approx(30.0)
    assert result.survival.t_min[-1] == pytest.approx(30.0)
    assert result.survival.probability[-1] == 1.0


def test_more_solar_area_and_a_bigger_battery_fly_longer():
    base = {"clouds": {"enabled": False}, "irradiance": {"sigma_shift": 0.0}, "monte_carlo": {"runs": 1}}
    t = {}
    for coverage in (0.0, 0.3, 0.5):
        for capacity in (3.195, 6.39):
            r = _request(**base, design={"solar_coverage": coverage, "battery_capacity_ah": capacity})
            t[coverage, capacity] = simulate(r).flight_time_min.median
    assert t[0.0, 3.195] < t[0.3, 3.195] < t[0.5, 3.195]
    assert t[0.0, 3.195] < t[0.0, 6.39]
    # With no sun the flight time scales with capacity (B, K, R_b ÷ α keep the curve shape): ≈ 2×
    assert t[0.0, 6.39] / t[0.0, 3.195] == pytest.approx(2.0, rel=0.03)


def test_clouds_shorten_flights_and_heavier_clouds_more():
    medians = {}
    for preset in ("near_clear", "moderate", "heavy"):
        medians[preset] = simulate(_request(clouds={"preset": preset}, monte_carlo={"runs": 2000})).flight_time_min.mean
    clear = simulate(_request(clouds={"enabled": False}, monte_carlo={"runs": 2000})).flight_time_min.mean
    assert clear > medians["near_clear"] > medians["moderate"] > medians["heavy"]


def test_result_fields_are_consistent():
    request = _request(monte_carlo={"runs": 2000}, required_duration_min=38.0)
    result = simulate(request)
    assert result.runs == 2000
    p = np.array(result.survival.probability)
    t = np.array(result.survival.t_min)
    assert p[0] == 1.0 and np.all(np.diff(p) <= 0)
    # success probability is the survival function at the required duration
    assert result.success.probability == pytest.approx(p[np.argmin(np.abs(t - 38.0))], abs=1e-12)
    lo, hi = result.success.ci95
    assert lo < result.success.probability < hi
    assert result.request_hash == request.request_hash()
    assert result.request["monte_carlo"]["runs"] == 2000


def test_summarize_rejects_partial_samples():
    request = _request(monte_carlo={"runs": 10})
    part = RunSamples(start=0, flight_time_min=np.ones(5), censored=np.zeros(5, bool))
    with pytest.raises(ValueError, match="samples cover runs"):
        summarize(request, part)


_THREADS_PROCESS = """
import json, sys
import numba
import numpy as np
from simcore.engines import fast as energy
from simcore.montecarlo import concatenate, simulate_runs
from simcore.schemas.mission_request import MissionRequest

request = MissionRequest.model_validate_json(sys.argv[1])
out = {}
for threads in (1, 2):
    energy.set_threads(threads)
    whole = simulate_runs(request, 0, 600)
    assert numba.get_num_threads() == threads
    parts = concatenate([simulate_runs(request, a, b) for a, b in ((0, 1), (1, 250), (250, 600))])
    for name, samples in ((f"{threads}", whole), (f"{threads}-shards", parts)):
        out[name] = {
            "flight": samples.flight_time_min.tolist(),
            "counts": samples.soc.counts.tolist(),
            "min_soc": samples.soc.min_soc.tolist(),
            "pv_wh": samples.ledger.pv_wh.tolist(),
            "excess": np.nan_to_num(samples.ledger.excess_time_h, nan=-1.0).tolist(),
        }
energy.set_threads(None)
out["env"] = energy.kernel_threads()
print(json.dumps(out))
"""


@pytest.mark.slow
def test_results_are_bit_identical_on_one_thread_two_threads_and_any_split():
    # docs/model.md §6, "Threads": each run is computed by one thread alone. numba is started with
    # two threads whatever the machine, and SORTIE_THREADS=1 is the default set_threads(None) reads.
    import json

    request = _request(
        uncertainty={"battery_rel": 0.1, "pv_efficiency_rel": 0.1},
        design={"solar_coverage": 0.7},
        monte_carlo={"runs": 600},
    )
    env = {**os.environ, "NUMBA_NUM_THREADS": "2", "SORTIE_THREADS": "1"}
    done = subprocess.run(
        [sys.executable, "-c", _THREADS_PROCESS, request.model_dump_json()],
        env=env, capture_output=True, text=True, check=True, cwd=Path(__file__).resolve().parents[1],
    )  # fmt: skip
    out = json.loads(done.stdout.strip().splitlines()[-1])
    assert out["env"] == 1
    for name in ("1-shards", "2", "2-shards"):
        assert out[name] == out["1"], name
    assert len(set(out["1"]["flight"])) > 100  # the runs differ: a split that mixed them up would show


def test_the_thread_setting_is_checked(monkeypatch):
    from simcore.engines import fast as energy

    with pytest.raises(ValueError, match=">= 1"):
        energy.set_threads(0)
    monkeypatch.setattr(energy, "_threads", None)  # whatever an earlier test of this process set
    monkeypatch.setenv(energy.THREADS_ENV, "two")
    with pytest.raises(ValueError, match="SORTIE_THREADS must be a whole number >= 1, got 'two'"):
        energy.kernel_threads()
    monkeypatch.setenv(energy.THREADS_ENV, "1")
    assert energy.kernel_threads() == 1
