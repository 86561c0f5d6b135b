"""The dynamic yield stress (mrpost.yield_stress): steady points need the estimator's `done`
and a steady window of strain >= 2; tau_y is the Bingham intercept of the steady rates."""
import numpy as np
import pytest

from mrpost.stats import steady_state
from mrpost.yield_stress import MIN_STEADY_STRAIN, SteadyPoint, steady_point, yield_stress


def stationary(n, mean, sd, seed, transient=0):
    rng = np.random.default_rng(seed)
    y = mean + rng.normal(0, sd, n)
    y[:transient] += np.linspace(5 * sd * 10, 0, transient)
    return y


def test_steady_point_needs_strain_two_past_the_transient():
    t = np.arange(1, 401) * 1e-6
    y = stationary(400, 1000.0, 50.0, 1, transient=40)
    st = steady_state(y, t=t)
    assert st.steady and st.n_transient > 0
    kept = t[-1] - st.t_transient
    # just enough and just too little strain over the same window
    ok = steady_point(st, t[-1], 1.01 * MIN_STEADY_STRAIN / kept)
    short = steady_point(st, t[-1], 0.99 * MIN_STEADY_STRAIN / kept)
    assert ok.status == "steady" and ok.ok and ok.strain >= MIN_STEADY_STRAIN
    assert short.status == "short strain" and not short.ok
    assert abs(ok.tau - 1000.0) < 4 * ok.err


def test_drifting_run_is_not_steady():
    t = np.arange(1, 401) * 1e-6
    y = stationary(400, 1000.0, 20.0, 2) + np.linspace(0, 800, 400)
    p = steady_point(steady_state(y, t=t), t[-1], 1e7)
    assert p.status == "unconverged" and not p.ok
    assert steady_point(None, 0.0, 1e3).status == "short"


def test_bingham_intercept_recovered_and_rejected_at_the_stated_rate():
    """200 noisy Bingham curves (4 rates, 2 % errors): tau_y within 3 sigma of the truth in
    >= 98 % of them, and the chi^2 test rejects a true line at about P_BINGHAM (1 %)."""
    g = np.array([1000.0, 2000.0, 4000.0, 8000.0])
    tau_y, eta = 5000.0, 0.3
    err = 0.02 * (tau_y + eta * g)
    rng = np.random.default_rng(7)
    within = rejected = 0
    for _ in range(200):
        pts = [SteadyPoint(gi, tau_y + eta * gi + rng.normal(0, ei), ei, 3.0, "steady")
               for gi, ei in zip(g, err)]
        y = yield_stress(pts)
        assert y.rates == 4 and y.status in ("bingham", "not bingham-like")
        within += abs(y.tau_y - tau_y) < 3 * y.err
        rejected += y.status != "bingham"
    assert within >= 196 and rejected <= 6, (within, rejected)
    assert y.err < 0.05 * tau_y and abs(y.eta_pl - eta) < 4 * y.fit.eta0_err


def test_non_bingham_curve_is_flagged_and_unsteady_points_dropped():
    g = np.array([1000.0, 2000.0, 4000.0, 8000.0, 16000.0])
    tau = 100.0 * np.sqrt(g)            # shear thinning, no plateau: not a line
    pts = [SteadyPoint(gi, ti, 0.005 * ti, 3.0, "steady") for gi, ti in zip(g, tau)]
    assert yield_stress(pts).status == "not bingham-like"
    # the unsteady ones do not count: two steady rates make the exact line
    pts[2:] = [SteadyPoint(p.gamma_dot, p.tau, p.err, 1.0, "short strain") for p in pts[2:]]
    y = yield_stress(pts)
    assert y.status == "two rates" and y.rates == 2
    slope = (tau[1] - tau[0]) / (g[1] - g[0])
    assert y.tau_y == pytest.approx(tau[0] - slope * g[0], rel=1e-12)


def test_one_rate_is_an_upper_bound_and_none_is_not_steady():
    pts = [SteadyPoint(7000.0, 900.0, 30.0, 2.5, "steady"),
           SteadyPoint(7000.0, 960.0, 60.0, 2.5, "steady")]
    y = yield_stress(pts)
    # two seeds: their mean, with the larger of the propagated error and their scatter's s.e.
    assert y.status == "one rate" and y.tau_y == pytest.approx(930.0)
    assert y.err == pytest.approx(max(np.hypot(30.0, 60.0) / 2, 30.0))
    far = [SteadyPoint(7000.0, 900.0, 10.0, 2.5, "steady"),
           SteadyPoint(7000.0, 1100.0, 10.0, 2.5, "steady")]
    assert yield_stress(far).err == pytest.approx(100.0)   # the seeds' scatter dominates
    y0 = yield_stress([SteadyPoint(7000.0, 900.0, 30.0, 0.5, "short strain")])
    assert y0.status == "not steady" and np.isnan(y0.tau_y)


def test_flat_rates_give_the_plateau_mean_not_the_intercept():
    """No slope resolved (|eta_pl| <= 2 sigma): tau_y is the weighted mean of the rates, whose
    error is smaller than the two-rate intercept's; a resolved slope keeps the line."""
    flat = [SteadyPoint(7000.0, 1000.0, 40.0, 2.5, "steady"),
            SteadyPoint(14000.0, 1040.0, 30.0, 2.5, "steady")]
    y = yield_stress(flat)
    w = np.array([1 / 40.0 ** 2, 1 / 30.0 ** 2])
    mean = (w[0] * 1000.0 + w[1] * 1040.0) / w.sum()
    assert y.status == "plateau" and y.tau_y == pytest.approx(mean, rel=1e-12)
    chi2 = w[0] * (1000.0 - mean) ** 2 + w[1] * (1040.0 - mean) ** 2   # 0.64: no Birge
    assert chi2 < 1 and y.err == pytest.approx(1 / np.sqrt(w.sum()), rel=1e-12)
    assert y.err < 40.0 < y.fit.tau0_err                  # the intercept's is larger
    # scattered beyond their errors: Birge-scaled
    wide = [SteadyPoint(g, t, 10.0, 2.5, "steady")
            for g, t in ((7000.0, 1000.0), (14000.0, 1100.0), (21000.0, 1000.0))]
    yw = yield_stress(wide)
    m = 3100.0 / 3
    chi2 = ((1000.0 - m) ** 2 * 2 + (1100.0 - m) ** 2) / 100.0
    assert yw.status == "plateau" and yw.tau_y == pytest.approx(m, rel=1e-12)
    assert yw.err == pytest.approx(10.0 / np.sqrt(3) * np.sqrt(chi2 / 2), rel=1e-12)
    sloped = [SteadyPoint(7000.0, 1000.0, 10.0, 2.5, "steady"),
              SteadyPoint(14000.0, 1400.0, 10.0, 2.5, "steady")]
    assert yield_stress(sloped).status == "two rates"


def test_stress_falling_with_the_rate_is_thinning_at_the_lowest_rate():
    """A resolved negative slope: no intercept (it would lie above every measured stress);
    tau_y is the lowest rate's stress with its error, status thinning. Unresolved: plateau."""
    falling = [SteadyPoint(14000.0, 1150.0, 140.0, 2.8, "steady"),
               SteadyPoint(7000.0, 2530.0, 70.0, 2.6, "steady")]
    y = yield_stress(falling)
    assert y.status == "thinning" and y.rates == 2 and y.eta_pl < 0
    assert y.tau_y == 2530.0 and y.err == 70.0
    assert y.fit.tau0 > 2530.0                     # what the extrapolation would have said
    flat = [SteadyPoint(7000.0, 1000.0, 40.0, 2.5, "steady"),
            SteadyPoint(14000.0, 980.0, 40.0, 2.5, "steady")]
    assert yield_stress(flat).status == "plateau"
