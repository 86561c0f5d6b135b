"""The dynamic yield stress of an MR fluid at one (phi, H), as rheologists measure it
(doc/study_yield.md): the intercept tau_y of the Bingham line tau = tau_y + eta_pl gamma_dot
through the steady stresses at the rates where the fluid is Bingham-like (low Mason number);
where the line has no slope resolved, the low-Mason-number plateau: the rates' weighted mean.

A rate's stress counts only when it is steady: mrpost.stats.steady_state finds no transient
past the first half, a blocking plateau and no trend (the contract's status `done`), and the
kept part spans a strain of at least :data:`MIN_STEADY_STRAIN` (2: a chain structure that
breaks and reforms every ~0.5 strain has been sampled several times). The line is the
project's one fit (mrpost.rheology.bingham_fit, Birge-scaled errors); it is accepted as
Bingham-like when its chi^2 is plausible (p >= :data:`P_BINGHAM`); otherwise the status says
so and tau_y is the intercept all the same. A resolved negative slope (the stress falls with the
rate: the structure of the lower rate breaks more at the higher) has no Bingham intercept: its
extrapolation to rate 0 would exceed every measured stress; tau_y is then the lowest rate's
stress, the low-Mason end (status `thinning`).
"""
import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from . import contract
from .rheology import BinghamFit, bingham_fit

#: the strain a steady window must span (issue 23: "strain >= 2 past the transient")
MIN_STEADY_STRAIN = 2.0
#: a Bingham line whose chi^2 p-value is below this is not Bingham-like
P_BINGHAM = 0.01
#: a slope within this many of its standard errors of 0 is no slope: the low-Mason-number
#: plateau, whose tau_y is the rates' weighted mean (not the line's noisier intercept)
PLATEAU_SIGMA = 2.0
#: the largest shear strain over which the magnetic forces are reused (pair `every` k): k = 50
#: at 7011 1/s and dt 2e-10 s, the largest k tested (studies/study_every.py)
STRAIN_PER_REUSE = 7.0e-5


def reuse_every(gamma_dot: float, dt: float, strain_per_reuse: float = STRAIN_PER_REUSE,
                kmax: int = 50) -> int:
    """The pair's `every` k for a rate and time step: the largest k <= kmax whose reuse
    strain k gamma_dot dt stays <= strain_per_reuse (at least 1)."""
    return max(1, min(kmax, int(math.floor(strain_per_reuse / (gamma_dot * dt) + 1e-9))))


@dataclass
class SteadyPoint:
    """One rate's steady stress: tau +- err (Pa) at gamma_dot (1/s); strain: the strain the
    steady window spans; status: 'steady', or why it is not ('short strain', the contract's
    'unconverged' / 'short' / 'pending' / 'failed')."""
    gamma_dot: float
    tau: float
    err: float
    strain: float
    status: str

    @property
    def ok(self) -> bool:
        return self.status == "steady"


def steady_point(result, t_end: float, gamma_dot: float, finished: bool = True,
                 failed: bool = False) -> SteadyPoint:
    """The SteadyPoint of a run: result = mrpost.stats.steady_state of its stress column
    (None: too few rows), t_end the time of its last row (s), gamma_dot its nominal rate."""
    status = contract.status_of(result, finished, failed)
    if result is None:
        return SteadyPoint(gamma_dot, float("nan"), float("nan"), 0.0, status)
    strain = max(0.0, (t_end - result.t_transient) * gamma_dot)
    if status == "done":
        status = "steady" if strain >= MIN_STEADY_STRAIN else "short strain"
    return SteadyPoint(gamma_dot, float(result.mean), float(result.err), strain, status)


@dataclass
class YieldStress:
    """tau_y +- err (Pa); status: 'plateau' (the steady rates' line has no slope resolved,
    |eta_pl| <= PLATEAU_SIGMA of its error: their weighted mean), 'bingham' (the line through >= 3 steady rates is
    Bingham-like), 'two rates' (the exact line through 2: no test of the form), 'not
    bingham-like' (chi^2 p < P_BINGHAM), 'one rate' (the steady stress itself: an upper
    bound, the viscous part included), 'not steady' (no steady rate); fit: the line."""
    tau_y: float
    err: float
    status: str
    rates: int
    eta_pl: float = float("nan")
    fit: Optional[BinghamFit] = None


def rate_means(points: Sequence[SteadyPoint]) -> list:
    """One SteadyPoint per rate from the `ok` points (runs of several seeds): the mean stress,
    with the larger of the seeds' standard error (the packings' scatter, which a run's own
    error bar does not hold) and the runs' errors propagated; strain: the smallest."""
    out = []
    use = [p for p in points if p.ok and np.isfinite(p.tau)]
    for g in sorted({p.gamma_dot for p in use}):
        ps = [p for p in use if p.gamma_dot == g]
        tau = np.array([p.tau for p in ps])
        prop = math.sqrt(sum(p.err ** 2 for p in ps)) / len(ps)
        sem = float(np.std(tau, ddof=1) / math.sqrt(len(ps))) if len(ps) > 1 else 0.0
        out.append(SteadyPoint(g, float(tau.mean()), max(prop, sem),
                               min(p.strain for p in ps), "steady"))
    return out


def plateau_mean(use: Sequence[SteadyPoint]):
    """The weighted mean of the rates' stresses and its error, Birge-scaled (by
    sqrt(chi^2/dof) when that exceeds 1: the rates scatter more than their error bars)."""
    tau = np.array([p.tau for p in use])
    w = 1.0 / np.array([p.err for p in use]) ** 2
    mean = float(np.sum(w * tau) / np.sum(w))
    err = math.sqrt(1.0 / float(np.sum(w)))
    chi2 = float(np.sum(w * (tau - mean) ** 2))
    if len(use) > 1:
        err *= max(1.0, math.sqrt(chi2 / (len(use) - 1)))
    return mean, err


def yield_stress(points: Sequence[SteadyPoint]) -> YieldStress:
    """The dynamic yield stress from the steady points of one (phi, H) (only `ok` ones; the
    seeds of a rate averaged first: rate_means)."""
    use = rate_means(points)
    rates = len(use)
    if rates == 0:
        return YieldStress(float("nan"), float("nan"), "not steady", 0)
    if rates == 1:
        return YieldStress(use[0].tau, use[0].err, "one rate", 1)
    fit = bingham_fit([p.gamma_dot for p in use], [p.tau for p in use],
                      [p.err for p in use], scale="birge")
    if abs(fit.eta0) <= PLATEAU_SIGMA * fit.eta0_err:   # no slope resolved: the plateau
        tau, err = plateau_mean(use)
        return YieldStress(tau, err, "plateau", rates, fit.eta0, fit)
    if fit.eta0 < 0.0:   # the stress falls with the rate: no Bingham line to extrapolate
        low = use[0]     # (sorted by rate) the low-Mason end, the plateau's lower bound
        return YieldStress(low.tau, low.err, "thinning", rates, fit.eta0, fit)
    if fit.exact:
        status = "two rates"
    else:
        status = "bingham" if fit.p_value >= P_BINGHAM else "not bingham-like"
    return YieldStress(fit.tau0, fit.tau0_err, status, rates, fit.eta0, fit)
