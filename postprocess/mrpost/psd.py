"""Particle size distribution of a dump frame and statistics per size class.

Pure functions on per-particle numpy arrays (radii, moments, chain membership), and
:func:`frame_psd` for a :class:`~mrpost.io.Frame`.

Percentiles are of the diameter d = 2 r, number-weighted (``d10``, ``d50``, ``d90``) or
volume-weighted (``dv10``, ``dv50``, ``dv90``): the smallest d at which the cumulative
weight reaches the fraction q (the inverse of the empirical distribution function, numpy's
``inverted_cdf``).  Means: number mean ``d_mean`` = <d>, Sauter ``d32`` = <d^3>/<d^2>,
De Brouckere ``d43`` = <d^4>/<d^3>.  For a lognormal (ln d normal, median d_g, geometric
standard deviation s_g, s = ln s_g): <d^k> = d_g^k exp(k^2 s^2 / 2), so d_mean = d_g e^(s^2/2),
d32 = d_g e^(5 s^2/2), d43 = d_g e^(7 s^2/2), and the volume median is d_g e^(3 s^2)
(Hatch-Choate).  :func:`lognormal_fit` is the maximum-likelihood fit of an untruncated
lognormal (mean and standard deviation of ln d); for a distribution truncated to a range it
is the fit of the truncated sample, narrower than the parent.

Size classes: ``edges`` in radius (m), class k holds edges[k] <= r < edges[k+1] (the last
class includes its upper edge).  Default: ``n_classes`` classes of equal numbers of
particles (edges at number quantiles of r).
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np


def _radii(radius) -> np.ndarray:
    r = np.asarray(radius, float).ravel()
    if r.size == 0:
        raise ValueError("no particles")
    if not np.all(np.isfinite(r)) or np.any(r <= 0):
        raise ValueError("radii must be finite and > 0")
    return r


def weighted_percentile(x, q, weights=None) -> np.ndarray:
    """Smallest x at which the cumulative weight fraction reaches q (q in [0, 1], array ok)."""
    x = np.asarray(x, float).ravel()
    w = np.ones_like(x) if weights is None else np.asarray(weights, float).ravel()
    order = np.argsort(x, kind="stable")
    xs, cw = x[order], np.cumsum(w[order])
    q = np.asarray(q, float)
    # tiny relative tolerance: q = k/N must hit the k-th value despite rounding of cw
    k = np.searchsorted(cw, q * cw[-1] * (1 - 1e-12), side="left")
    return xs[np.clip(k, 0, len(xs) - 1)]


def lognormal_fit(radius) -> dict:
    """Maximum-likelihood lognormal of the radii: median radius, geometric sigma, and their
    standard errors (median: median s / sqrt(N); gsd: gsd s / sqrt(2 N))."""
    r = _radii(radius)
    lr = np.log(r)
    mu, s = float(lr.mean()), float(lr.std())
    n = len(r)
    med, gsd = math.exp(mu), math.exp(s)
    return {"median": med, "gsd": gsd, "se_median": med * s / math.sqrt(n),
            "se_gsd": gsd * s / math.sqrt(2 * n), "n": n}


def size_summary(radius, volume: Optional[float] = None) -> dict:
    """Counts, range, percentiles, means and the lognormal fit of the radii (module
    docstring; lengths in the radii's unit, diameters for d*); ``phi`` if ``volume``."""
    r = _radii(radius)
    d = 2.0 * r
    v = d ** 3
    qs = (0.1, 0.5, 0.9)
    dn = weighted_percentile(d, qs)
    dv = weighted_percentile(d, qs, v)
    fit = lognormal_fit(r)
    out = {"n": int(len(r)), "r_min": float(r.min()), "r_max": float(r.max()),
           "d10": float(dn[0]), "d50": float(dn[1]), "d90": float(dn[2]),
           "dv10": float(dv[0]), "dv50": float(dv[1]), "dv90": float(dv[2]),
           "d_mean": float(d.mean()), "d32": float(v.sum() / (d * d).sum()),
           "d43": float((v * d).sum() / v.sum()),
           "span": float((dv[2] - dv[0]) / dv[1]),
           "fit_median_d": 2.0 * fit["median"], "fit_gsd": fit["gsd"]}
    if volume is not None:
        out["phi"] = float(4.0 / 3.0 * math.pi * np.sum(r ** 3) / volume)
    return out


def histogram(radius, bins=20, weights: str = "number"):
    """(edges, fractions): histogram of the radii, as number or volume fractions (sum 1).
    ``bins``: a count (log-spaced from the smallest to the largest radius) or edges."""
    r = _radii(radius)
    if np.ndim(bins) == 0:
        lo, hi = r.min(), r.max()
        bins = np.geomspace(lo, hi, int(bins) + 1) if hi > lo else \
            np.array([lo * 0.999, hi * 1.001])
    if weights not in ("number", "volume"):
        raise ValueError(f"weights must be number or volume, got {weights!r}")
    w = None if weights == "number" else r ** 3
    h, edges = np.histogram(r, bins=bins, weights=w)
    return edges, h / (len(r) if w is None else w.sum())


def class_edges(radius, n_classes: int = 4) -> np.ndarray:
    """Edges of ``n_classes`` classes of (nearly) equal numbers of particles."""
    r = _radii(radius)
    if n_classes < 1:
        raise ValueError(f"n_classes must be >= 1, got {n_classes}")
    e = np.quantile(r, np.linspace(0.0, 1.0, n_classes + 1))
    return np.unique(e)


def classify(radius, edges) -> np.ndarray:
    """Class index per particle for radius edges (last class closed); -1 outside."""
    r = _radii(radius)
    edges = np.asarray(edges, float)
    k = np.searchsorted(edges, r, side="right") - 1
    k[r == edges[-1]] = len(edges) - 2
    k[(r < edges[0]) | (r > edges[-1])] = -1
    return k


def chain_membership(chain, min_size: int = 2) -> np.ndarray:
    """Boolean "in a chain" from a boolean array, or from cluster ids (a particle is in a
    chain when its cluster has at least ``min_size`` members)."""
    c = np.asarray(chain)
    if c.dtype == bool:
        return c
    _, inv, cnt = np.unique(c, return_inverse=True, return_counts=True)
    return cnt[inv] >= min_size


def class_stats(radius, edges=None, n_classes: int = 4, moment=None, chain=None,
                min_size: int = 2, spanning=None, contacts=None) -> list:
    """One dict per size class: radius range, count, number and volume fractions, mean
    radius; with ``moment`` ((N, 3) or (N,) magnitudes): mean |m| and mean |m|/V (the
    magnetization); with ``chain`` (boolean or cluster ids): fraction of the class in
    chains and, for cluster ids, the mean size of the clusters its particles are in;
    with ``spanning`` (boolean per particle: its cluster spans the gap): the fraction of
    the class in spanning clusters; with ``contacts`` (touching neighbours per particle):
    the class's mean contact number."""
    r = _radii(radius)
    edges = class_edges(r, n_classes) if edges is None else np.asarray(edges, float)
    k = classify(r, edges)
    V = 4.0 / 3.0 * math.pi * r ** 3
    mag = None
    if moment is not None:
        m = np.asarray(moment, float)
        mag = np.linalg.norm(m, axis=1) if m.ndim == 2 else np.abs(m)
        if len(mag) != len(r):
            raise ValueError(f"moment has {len(mag)} rows for {len(r)} radii")
    inch = csize = None
    if chain is not None:
        if len(chain) != len(r):
            raise ValueError(f"chain has {len(chain)} entries for {len(r)} radii")
        inch = chain_membership(chain, min_size)
        if np.asarray(chain).dtype != bool:
            _, inv, cnt = np.unique(np.asarray(chain), return_inverse=True, return_counts=True)
            csize = cnt[inv]
    per = {}
    for key, a in (("frac_spanning", spanning), ("mean_contacts", contacts)):
        if a is not None:
            a = np.asarray(a, float)
            if len(a) != len(r):
                raise ValueError(f"{key}: {len(a)} entries for {len(r)} radii")
            per[key] = a
    out = []
    for c in range(len(edges) - 1):
        sel = k == c
        row = {"class": c, "r_lo": float(edges[c]), "r_hi": float(edges[c + 1]),
               "n": int(sel.sum()), "number_fraction": float(sel.mean()),
               "volume_fraction": float(V[sel].sum() / V.sum()),
               "r_mean": float(r[sel].mean()) if sel.any() else float("nan")}
        if mag is not None:
            row["moment_mean"] = float(mag[sel].mean()) if sel.any() else float("nan")
            row["magnetization_mean"] = float((mag[sel] / V[sel]).mean()) if sel.any() \
                else float("nan")
        if inch is not None:
            row["frac_in_chains"] = float(inch[sel].mean()) if sel.any() else float("nan")
        if csize is not None:
            row["mean_cluster_size"] = float(csize[sel].mean()) if sel.any() else float("nan")
        for key, a in per.items():
            row[key] = float(a[sel].mean()) if sel.any() else float("nan")
        out.append(row)
    return out


def frame_psd(frame, particle_types: Sequence[int] = (1,), edges=None, n_classes: int = 4,
              chain=None, moment_fix: Optional[str] = None,
              volume: Optional[float] = None) -> dict:
    """Size summary and class statistics of the MR particles of a dump frame.

    ``chain``: None (no chain statistics), True (clusters of touching particles from
    :func:`mrpost.chains.analyse_frame`), that function's result for this frame (a
    :class:`~mrpost.chains.ClusterAnalysis`), or a boolean / cluster-id array over the
    particles of ``particle_types`` (in frame order). With clusters (True or an analysis)
    the classes also get the fraction in spanning clusters and the mean contact number.  Moments are taken from the frame's
    moment columns when present (``moment_fix`` to choose).  ``volume``: the volume the
    fraction ``phi`` refers to (the decks' Lx Ly Lz), if wanted."""
    pmask = np.isin(frame.types, list(particle_types))
    r = frame.radius[pmask]
    try:
        m = frame.moments(moment_fix)[pmask]
    except KeyError:
        m = None
    from .chains import ClusterAnalysis, analyse_frame
    span = contacts = None
    if chain is True:
        chain = analyse_frame(frame, particle_types=particle_types)
    if isinstance(chain, ClusterAnalysis):
        if len(chain.labels) != len(r):
            raise ValueError(f"the cluster analysis has {len(chain.labels)} particles, the "
                             f"frame {len(r)} of types {list(particle_types)}")
        span, contacts = chain.spanning_members(), chain.contacts_per_particle()
        chain = chain.labels
    return {"timestep": int(frame.timestep), "summary": size_summary(r, volume),
            "classes": class_stats(r, edges, n_classes, m, chain, spanning=span,
                                   contacts=contacts)}
