"""Blocking on AR(1) against the analytic standard error; MSER-5 transient detection."""

import numpy as np
import pytest

from mrpost.stats import blocking, moving_average, mser, steady_state, tail_mean, trend
from mrpost_synth import ar1, ar1_sem


def test_blocking_ar1_matches_analytic():
    """phi = 0.9, N = 2^16: sigma_mean = sigma_x sqrt((1+phi)/(1-phi)/N). The estimator's own
    scatter is ~6 %; tolerance: every seed within 25 %, the mean of 10 seeds within 6 %."""
    N, phi, sx = 2**16, 0.9, 2.0
    exact = ar1_sem(N, phi, sx)
    ratios = []
    for seed in range(10):
        b = blocking(ar1(N, phi, sx, seed=seed))
        assert b.converged
        ratios.append(b.sem / exact)
        # correlated data: far above the naive (uncorrelated) standard error
        assert b.sem > 3 * sx / np.sqrt(N)
    ratios = np.array(ratios)
    assert np.all(np.abs(ratios - 1) < 0.25), ratios
    assert abs(ratios.mean() - 1) < 0.06, ratios.mean()


def test_blocking_white_noise():
    x = np.random.default_rng(5).normal(3.0, 1.5, 20000)
    b = blocking(x)
    assert b.sem == pytest.approx(1.5 / np.sqrt(20000), rel=0.1)
    assert b.block_size <= 4
    assert b.mean == pytest.approx(x.mean())


def test_blocking_short_series_flags():
    b = blocking(ar1(64, 0.99, 1.0, seed=1))
    assert not b.converged or b.n_blocks >= 8


def test_mser_detects_injected_transient():
    n, n_tr = 20000, 3000
    for seed in range(3):
        y = ar1(n, 0.9, 1.0, seed=seed)
        y[:n_tr] += 3.0  # step transient of 3 sigma
        m = mser(y)
        assert m.ok
        assert n_tr - 50 <= m.truncation <= n_tr + 400, m.truncation
        r = steady_state(y)
        assert abs(r.mean) < 4 * r.err
        assert r.n_transient == m.truncation


def test_mser_no_transient_cuts_little():
    y = ar1(20000, 0.9, 1.0, seed=11)
    assert mser(y).truncation < 1000


def test_mser_exponential_relaxation():
    """Exponential approach exp(-t/400) of amplitude 10 sigma: the cut lies where the
    remaining bias is comparable to the noise (between 1 and 6 relaxation times)."""
    n = 20000
    y = ar1(n, 0.5, 1.0, seed=4) + 10.0 * np.exp(-np.arange(n) / 400.0)
    m = mser(y)
    assert 400 <= m.truncation <= 2400


def test_no_steady_state_flagged():
    y = np.linspace(0, 10, 5000) + np.random.default_rng(0).normal(0, 0.1, 5000)
    assert not mser(y).ok


def test_moving_averages():
    y = np.arange(10.0)
    ma = moving_average(y, 4)
    assert np.all(np.isnan(ma[:3]))
    np.testing.assert_allclose(ma[3:], np.arange(1.5, 8.0))
    assert tail_mean(y, 4) == pytest.approx(7.5)
    r = steady_state(ar1(3000, 0.5, 1.0, seed=2) + 5.0)
    assert set(r.paper) == {100, 250, 500}


def test_rising_series_is_not_steady():
    """A steadily rising series (issue 11 #3): with the transient cut given (so MSER cannot
    object) the trend test on the kept part says no, for every seed; with MSER it says no too."""
    n = 2000
    ramp = 4.0 * np.arange(n) / n  # 4 sigma over the run, AR(1) noise phi = 0.5
    for seed in range(20):
        y = ar1(n, 0.5, 1.0, seed=seed) + ramp
        r = steady_state(y, transient=0)
        assert r.transient_ok and r.trend.significant and not r.steady, (seed, r.trend)
        assert r.trend.slope == pytest.approx(4.0 / n, rel=0.35)
        assert not steady_state(y).steady


def test_stationary_series_is_steady():
    """Stationary AR(1) (phi = 0.9, the correlated case): the trend test at alpha = 0.01 fires
    on at most 4 of 100 seeds (expected 1; P(> 4) ~ 0.003), and most series are steady."""
    fired = steady = 0
    for seed in range(100):
        r = steady_state(ar1(2000, 0.9, 1.0, seed=100 + seed))
        fired += r.trend.significant
        steady += r.steady
    assert fired <= 4, fired
    assert steady >= 90, steady


def test_trend_slope_and_too_few_blocks():
    x = np.arange(64, dtype=float)
    tr = trend(2.0 + 0.5 * x + np.random.default_rng(0).normal(0, 0.1, 64), block_size=4)
    assert tr.slope == pytest.approx(0.5, rel=1e-2) and tr.significant and tr.n_blocks == 16
    tr = trend(np.ones(3), block_size=1)
    assert tr.n_blocks == 3 and not tr.significant and np.isnan(tr.p_value)


def test_seed_mean_is_mean_and_scatter_over_sqrt_n():
    from mrpost.stats import seed_mean
    m, e = seed_mean([1.0, 2.0, 4.0])
    assert m == pytest.approx(7.0 / 3.0, rel=1e-14, abs=0)
    assert e == pytest.approx(np.std([1.0, 2.0, 4.0], ddof=1) / np.sqrt(3.0), rel=1e-14, abs=0)
    m, e = seed_mean([5.0])
    assert m == 5.0 and np.isnan(e)
    assert all(np.isnan(seed_mean([])))
