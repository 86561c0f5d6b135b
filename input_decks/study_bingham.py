#!/usr/bin/python3
"""Bingham fit of a sweep CSV (sweep.py): tau = tau0 + eta0 * gamma_dot for the
field-on rows (weighted least squares, weights 1/tau_err^2; parameter errors from
the covariance, scaled by sqrt(chi2/dof) when that exceeds 1), and the off-state
effective viscosity tau/gamma_dot (weighted mean) with the carrier's eta_f beside.
Prints Markdown.

  study_bingham.py SWEEP.csv [--eta 1e-3]
"""
import argparse
import csv
import math
import sys

import numpy as np


def wls_line(x, y, s):
    """(a, b, cov, chi2, dof) of y = a + b x with errors s."""
    s = np.where(s > 0, s, np.nan)
    ok = np.isfinite(s)
    x, y, s = x[ok], y[ok], s[ok]
    w = 1.0 / s ** 2
    A = np.column_stack([np.ones_like(x), x])
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    a, b = cov @ (A.T @ (w * y))
    chi2 = float(np.sum(w * (y - a - b * x) ** 2))
    return a, b, cov, chi2, len(x) - 2


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("csv")
    ap.add_argument("--eta", type=float, default=1e-3)
    a = ap.parse_args(argv)
    rows = [r for r in csv.DictReader(open(a.csv)) if r["status"] == "done"]
    print("| field | gamma_dot (1/s) | tau (Pa) | err (Pa) | blocks | transient (us) | eta_f*gamma_dot (Pa) |")
    print("|---|---|---|---|---|---|---|")
    for r in sorted(rows, key=lambda r: (r["field"], float(r["gamma_dot"]))):
        g = float(r["gamma_dot"])
        print(f"| {r['field']} | {g:.4g} | {float(r['tau']):.4g} | {float(r['tau_err']):.2g} | "
              f"{r['n_blocks']} | {float(r['t_transient']) * 1e6:.2f} | {a.eta * g:.3g} |")
    on = [r for r in rows if r["field"] == "on"]
    if len(on) >= 3:
        x = np.array([float(r["gamma_dot"]) for r in on])
        y = np.array([float(r["tau"]) for r in on])
        s = np.array([float(r["tau_err"]) for r in on])
        A, B, cov, chi2, dof = wls_line(x, y, s)
        scale = max(1.0, math.sqrt(chi2 / dof)) if dof > 0 else 1.0
        eA, eB = math.sqrt(cov[0, 0]) * scale, math.sqrt(cov[1, 1]) * scale
        print(f"\nBingham fit (field on, {len(on)} rates): tau0 = {A:.4g} +- {eA:.2g} Pa, "
              f"eta0 = {B:.4g} +- {eB:.2g} Pa s, chi2/dof = {chi2:.3g}/{dof}")
    off = [r for r in rows if r["field"] == "off"]
    if off:
        eff = np.array([float(r["tau"]) / float(r["gamma_dot"]) for r in off])
        err = np.array([float(r["tau_err"]) / float(r["gamma_dot"]) for r in off])
        if np.all(err == 0):
            print(f"\nField off: wall contact stress tau = {eff.max():.3g} Pa s * gamma_dot at "
                  f"every rate (all {len(off)} runs, zero error); carrier eta_f = {a.eta:g} Pa s")
        else:
            w = np.zeros_like(err)
            np.divide(1.0, err ** 2, out=w, where=err > 0)
            m = np.sum(w * eff) / np.sum(w) if np.sum(w) > 0 else float(np.mean(eff))
            e = 1 / math.sqrt(np.sum(w)) if np.sum(w) > 0 else float("nan")
            print(f"\nField off: wall contact viscosity tau/gamma_dot = {m:.3g} +- {e:.2g} Pa s "
                  f"(weighted mean of {len(off)} rates); carrier eta_f = {a.eta:g} Pa s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
