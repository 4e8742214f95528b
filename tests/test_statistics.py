"""Batch statistics of docs/model.md §7: survival function, Wilson band, success probability, histogram."""

import numpy as np
import pytest
from scipy import stats

from simcore.statistics import flight_time_stats, histogram, survival_curve, wilson_interval


def test_wilson_interval_matches_scipy():
    for k, n in [(0, 10), (3, 10), (50, 100), (9990, 10000), (10000, 10000)]:
        low, high = wilson_interval(np.array([k]), n)
        ci = stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
        np.testing.assert_allclose([low[0], high[0]], [ci.low, ci.high], atol=1e-12)


@pytest.fixture
def samples():
    rng = np.random.default_rng(0)
    return rng.normal(42.0, 4.0, 5000).clip(20.0, None)


def test_survival_is_monotone_starts_at_one_ends_at_zero(samples):
    s = survival_curve(samples, 24 * 60.0)
    p = np.array(s.probability)
    assert p[0] == 1.0
    assert p[-1] == 0.0
    assert np.all(np.diff(p) <= 0.0)
    np.testing.assert_allclose(np.diff(s.t_min), 0.1, atol=1e-9)
    low, high = np.array(s.ci95_low), np.array(s.ci95_high)
    assert np.all(low <= p + 1e-15) and np.all(p <= high + 1e-15)


def test_survival_counts_flights_at_least_t():
    # Four flights: S(t) = P(T ≥ t) by hand.
    s = survival_curve(np.array([10.0, 10.0, 10.25, 12.0]), 60.0)
    t = np.array(s.t_min)
    p = dict(zip(np.round(t, 1), s.probability, strict=True))
    assert p[10.0] == 1.0  # all four ≥ 10.0
    assert p[10.1] == 0.5  # 10.25 and 12.0
    assert p[10.3] == 0.25  # only 12.0
    assert p[12.0] == 0.25
    assert p[12.1] == 0.0
    assert t[-1] == pytest.approx(12.1)


def test_survival_stops_at_maximum_duration_with_censored_runs():
    s = survival_curve(np.array([30.0, 60.0, 60.0]), 60.0)
    assert s.t_min[-1] == pytest.approx(60.0)
    assert s.probability[-1] == pytest.approx(2 / 3)


def test_quantiles_and_histogram(samples):
    st = flight_time_stats(samples)
    assert st.min <= st.p05 <= st.p25 <= st.median <= st.p75 <= st.p95 <= st.max
    assert st.median == pytest.approx(np.median(samples))
    h = histogram(samples)
    edges = np.array(h.bin_edges_min)
    np.testing.assert_allclose(np.diff(edges), 1.0)
    assert edges[0] <= samples.min() and edges[-1] > samples.max()
    assert sum(h.probability) == pytest.approx(1.0)
    # bin [42, 43) holds exactly the samples with floor 42
    k = int(np.searchsorted(edges, 42.0))
    assert h.probability[k] == pytest.approx(np.mean(np.floor(samples) == 42.0))
