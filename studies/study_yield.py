#!/usr/bin/env python3
"""Study (issue 23): the steady dynamic yield stress of the physical model, and what makes a
steady point cheap. Each point is a one-run sweep folder (mrpost.sweep: resumable; an
interrupted call continues where it stopped) in OUT/<case>_s<seed>/.

  study_yield.py run   --out study_yield [--sets bias,cell,rates] [--jobs 1] [--seeds 1 2]
  study_yield.py table --out study_yield [--sets ...] [--csv doc/study_yield.csv]
  study_yield.py figure [--csv doc/study_yield.csv] [--png doc/study_yield.png]

The point (issue 23, item 4): phi 0.32, H 80 kA/m (the macroscopic field held in the film:
-var magnet physical = mode local, demag sphere, far_field slab, applied H, torque no),
a 25 x 25 um cell (x and y periodic) of the paper's film (Lz 69.6 um, R 2 um), the pair and the
moments every k steps with k = mrpost.yield_stress.reuse_every (reuse strain <= 7e-5).
Every run lasts a strain of 3 (steady points need a steady window of strain >= 2 past the
transient: mrpost.yield_stress.steady_point). Sets:

  bias   the contact stiffness and time step: E 200 GPa (dt 2e-10 s, the paper's), 20 GPa
         (dt 6.6e-10 s), 2 GPa (dt 2.1e-9 s), each dt 10 % of the Rayleigh time, at 7011 1/s
  cell   the cell doubled laterally: 50 x 50 um against 25 x 25 um (E 20 GPa), at 7011 1/s
  rates  1753, 3506, 7011, 14023 1/s (E 20 GPa): the Bingham intercept tau_y
  mechanisms  at 7011 1/s, E 20 GPa: ideal pole faces at the film's faces (-var pole_faces yes),
         contact friction 0.3 against the paper's 0.03 (-var friction 0.3), lubrication
         (-var lubrication yes: pair mr/lubrication, cutoff_gap 0.5), a strain of 6
  curves the yield-stress curves of item 5: phi 0.22, 0.32, 0.40 x H 10, 20, 40, 80, 150,
         300 kA/m, each at 7011 and 14023 1/s (E 20 GPa): tau_y the Bingham line through the
         two rates (the 80 kA/m point's four rates are flat: the plateau); point dipoles
         (model label physical_point_dipole)
  full   the same points with the near field of iron spheres (-var near_field table: the
         finite-element force table of the three-domain curve) between ideal pole faces at the
         film's faces (-var pole_faces yes): model label physical. Without the faces the
         near-field fluid leaves the non-magnetic wall spheres (the wall stress falls to 0 by a
         strain of 1: doc/study_yield.md)
  full_friction  the full model at phi 0.32, 80 kA/m, 7011 1/s with contact friction 0.3
  full_ms  the full model at phi 0.32, the six fields (300 and 80 kA/m first), 7011 1/s, with the particles' curve
         scaled to iron's saturation 2.15 T (model three_domain Ms 1.71e6) against the paper's
         1.6 T, each beside its paper-curve point

`table` prints per case the steady upper-wall stress per seed with its strain and status, the
seed mean, and per set the comparisons (bias and cell against their reference, tau_y of the
rates); --csv writes the issue's columns phi,H_kA_m,tau_y_Pa,tau_y_err_Pa,strain,status,model.
"""
import argparse
import csv
import math
import os
import sys
from pathlib import Path

import numpy as np

from mrpost import sweep, yield_figure
from mrpost.constants import M_SAT
from mrpost.figures import save
from mrpost.runfolder import RunFolder
from mrpost.sweep_plan import rayleigh_time
from mrpost.yield_stress import reuse_every, steady_point, yield_stress

LZ = 69.6e-6
PHI, H = 0.32, 80e3
STRAIN = 3.0
RATE = 7011.49425287356           # V 0.488 m/s over the paper's film
RATES = (RATE / 4, RATE / 2, RATE, 2 * RATE)
E_BIAS = (200e9, 20e9, 2e9)
E_CHEAP = 20e9
CELLS = {"25": ("25e-6", "25e-6"), "50": ("50e-6", "50e-6")}
PHIS = (0.22, 0.32, 0.40)
FIELDS = (10e3, 20e3, 40e3, 80e3, 150e3, 300e3)
CURVE_RATES = (RATE, 2 * RATE)
CURVE_ORDER = (0.32, 0.22, 0.40)  # the reference phi first: a stopped study has its curve
FULL_FIELDS = (80e3, 10e3, 300e3, 40e3, 150e3, 20e3)  # the span first
PHYSICAL = dict(magnet="physical", ybound="periodic")
MS_MODEL = "three_domain Ms 1.71e6"   # iron's 2.15 T (doc/fix_mr_magnetize.md) for the paper's 1.6
MS_FIELDS = (300e3, 80e3, 10e3, 40e3, 150e3, 20e3)  # the span first


def dt_of(E):
    """10 % of the Rayleigh time of the 2 um spheres (the paper's 2e-10 s at 200 GPa)."""
    return float(f"{0.1 * rayleigh_time(2e-6, E=E):.2g}") if E != 200e9 else 2e-10


def case(E=E_CHEAP, cell="25", gdot=RATE, phi=PHI, field=H, near=False):
    """(name, gdot, deck vars) of one run; the reference point (phi 0.32, 80 kA/m) keeps its
    short name, other points name their phi and H; near: the full model, the near field of
    iron and the pole faces (_nfp)."""
    dt = dt_of(E)
    k = reuse_every(gdot, dt)
    Lx, Ly = CELLS[cell]
    name = f"E{E / 1e9:g}_c{cell}_g{gdot:.0f}"
    if (phi, field) != (PHI, H):
        name = f"p{phi:g}_H{field / 1e3:g}_" + name
    if near:
        name += "_nfp"
    v = dict(PHYSICAL, phi=phi, H=f"{field:g}", E=f"{E:g}", dt=f"{dt:g}", Lx=Lx, Ly=Ly,
             every=k, mag_every=k, t_run=f"{STRAIN / gdot:.6g}",
             nout=max(500, int(round(0.005 / (gdot * dt) / 100)) * 100))
    if near:
        v.update(near_field="table", pole_faces="yes")
    return name, gdot, v


def fail(msg):
    """The one-line error of a bad argument, exit code 2."""
    print(f"study_yield.py: error: {msg}", file=sys.stderr)
    raise SystemExit(2)


def plan(sets, phis=None):
    """{set: [(name, gdot, vars)]}; each set's first case is its reference; phis: only these
    volume fractions in the curves' sets."""
    bad = [q for q in phis or () if not any(abs(p - q) < 1e-9 for p in PHIS)]
    if bad:
        fail(f"--phis {' '.join(f'{q:g}' for q in bad)}: not a volume fraction of the study "
             f"({', '.join(f'{p:g}' for p in PHIS)})")
    order = [p for p in CURVE_ORDER if phis is None or any(abs(p - q) < 1e-9 for q in phis)]
    out = {}
    for s in sets:
        if s == "bias":
            out[s] = [case(E=E) for E in E_BIAS]
        elif s == "cell":
            out[s] = [case(cell="25"), case(cell="50")]
        elif s == "rates":
            out[s] = [case(gdot=g) for g in RATES]
        elif s == "mechanisms":   # item 4: each against the reference point, paired by seed
            ref = case()
            poles = (ref[0] + "_poles", ref[1], dict(ref[2], pole_faces="yes"))
            fric = (ref[0] + "_mu0.3", ref[1], dict(ref[2], friction="0.3"))
            lub = (ref[0] + "_lub", ref[1], dict(ref[2], lubrication="yes"))
            longer = (ref[0] + "_strain6", ref[1],
                      dict(ref[2], t_run=f"{2 * STRAIN / ref[1]:.6g}"))
            out[s] = [ref, poles, fric, lub, longer]
        elif s == "curves":   # item 5: per (phi, H) the two rates, phi outermost
            out[s] = [case(gdot=g, phi=p, field=f) for p in order for f in FIELDS
                      for g in CURVE_RATES]
        elif s == "full_friction":   # the full model at the reference point, friction 0.3
            ref = case(near=True)
            out[s] = [ref, (ref[0] + "_mu0.3", ref[1], dict(ref[2], friction="0.3"))]
        elif s == "full_ms":  # the full model with iron's saturation, each beside the paper's
            out[s] = []
            for f in MS_FIELDS:
                ref = case(field=f, near=True)
                out[s] += [ref, (ref[0] + "_ms", ref[1], dict(ref[2], model=MS_MODEL))]
        elif s == "full":     # the full model: the reference phi's fields first, one rate
            out[s] = [case(gdot=g, phi=p, field=f, near=True) for g in CURVE_RATES
                      for p in order for f in FULL_FIELDS]
        else:
            fail(f"--sets {s}: unknown set (bias, cell, rates, mechanisms, curves, full, "
                 "full_friction, full_ms)")
    return out


def sweep_plan(out, name, gdot, v, seed, binary):
    kw = dict(binary=binary) if binary else {}
    return sweep.SweepPlan(out=out / f"{name}_s{seed}", gdot=[gdot], fields=["on"],
                           vars=dict(v, seed=seed, Lz=LZ), report=300, **kw)


def run(a):
    out = Path(a.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    todo, seen = [], set()
    for seed in a.seeds:                     # seeds outermost: a stopped study has whole seeds
        for cases in plan(a.sets, a.phis).values():
            for name, gdot, v in cases:
                if (name, seed) not in seen:
                    seen.add((name, seed))
                    todo.append(sweep_plan(out, name, gdot, v, seed, a.binary))
    rcs = sweep.run_sweeps(todo, a.jobs, [p.out.parent / (p.out.name + ".sweep.txt") for p in todo])
    return 1 if any(rcs) else 0


def point(out, name, gdot, seed):
    """(SteadyPoint, loop seconds) of one run, or None when not run yet."""
    runs = [p for p in (out / f"{name}_s{seed}").glob("on_*") if p.is_dir()]
    if not runs:
        return None
    r = RunFolder(runs[0])
    if not r.done and not r.failed:
        return None
    tab = r.table()
    st = r.steady("tau_up", table=tab)
    p = steady_point(st, float(tab["time"][-1]) if len(tab["time"]) else 0.0, gdot,
                     finished=r.done, failed=r.failed)
    loop = float(r.marker("done").get("wall_s", float("nan"))) if r.done else float("nan")
    return p, loop


def yield_row(phi, field, pts, model, verbose=False):
    """The csv row of one (phi, H) from its steady points (all seeds and rates)."""
    y = yield_stress(pts)
    if verbose:
        print(f"\ntau_y = {y.tau_y:.0f} ± {y.err:.0f} Pa ({y.status}, {y.rates} rates, "
              f"eta_pl {y.eta_pl:.3g} Pa s)")
    else:
        print(f"| {phi:g} | {field / 1e3:g} | {y.tau_y:.0f} ± {y.err:.0f} | {y.status} | "
              f"{y.rates} |")
    strain = min((p.strain for p in pts), default=0.0)
    return dict(phi=phi, H_kA_m=field / 1e3, tau_y_Pa=y.tau_y, tau_y_err_Pa=y.err,
                strain=round(strain, 3), status=y.status, model=model)


def table(a):
    out = Path(a.out).resolve()
    rows = []
    for s, cases in plan(a.sets, a.phis).items():
        print(f"\n### set {s}\n")
        print("| case | k | " + " | ".join(f"seed {x}: tau_up (Pa), strain, status"
                                          for x in a.seeds) + " | mean (Pa) | wall s |")
        print("|---" * (4 + len(a.seeds)) + "|")
        means = {}
        for name, gdot, v in cases:
            res = [point(out, name, gdot, x) for x in a.seeds]
            cells = ["not run" if r is None else
                     f"{r[0].tau:.0f} ± {r[0].err:.0f}, {r[0].strain:.2f}, {r[0].status}"
                     for r in res]
            ok = [r[0] for r in res if r is not None and r[0].ok]
            mean = np.mean([p.tau for p in ok]) if ok else float("nan")
            sem = (np.std([p.tau for p in ok], ddof=1) / math.sqrt(len(ok))
                   if len(ok) > 1 else float("nan"))
            means[name] = (mean, sem, ok, any(r is not None for r in res))
            walls = " / ".join(f"{r[1]:.0f}" for r in res if r is not None)
            print(f"| {name} | {v['every']} | " + " | ".join(cells)
                  + f" | {mean:.0f} ± {sem:.0f} | {walls} |")
        ref = cases[0][0]
        if s in ("bias", "cell", "mechanisms", "full_friction", "full_ms"):
            pairs = ([(cases[k][0], cases[k + 1][0]) for k in range(0, len(cases), 2)]
                     if s == "full_ms" else [(ref, n) for n, _, _ in cases[1:]])
            for ref, name in pairs:
                m, e = means[name][:2]
                m0, e0 = means[ref][:2]
                print(f"\n{name} against {ref}: {100 * (m / m0 - 1):+.1f} ± "
                      f"{100 * math.hypot(e / m0, e0 * m / m0 ** 2):.1f} %")
        if s in ("rates", "curves", "full"):
            groups = {}
            for name, _, v in cases:
                groups.setdefault((float(v["phi"]), float(v["H"])), []).append(name)
            if s != "rates":
                print("\n| phi | H (kA/m) | tau_y (Pa) | status | rates |\n|---|---|---|---|---|")
            for (phi, field), names in groups.items():
                if not any(means[n][3] for n in names):
                    continue                            # not run yet: no row
                rows.append(yield_row(phi, field, [p for n in names for p in means[n][2]],
                                      "physical" if s == "full" else "physical_point_dipole",
                                      verbose=s == "rates"))
    if a.csv and rows:   # one row per (phi, H): the first set's (rates before curves)
        rows = list({(r["phi"], r["H_kA_m"], r["model"]): r for r in reversed(rows)}.values())[::-1]
        with open(a.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        print(f"\nwrote {a.csv}")
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=("run", "table", "plan", "figure"))
    ap.add_argument("--out", default="study_yield")
    ap.add_argument("--sets", default="bias,cell,rates", type=lambda s: s.split(","))
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--phis", type=float, nargs="+", default=None,
                    help="curves, full: only these volume fractions (default: all)")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--binary", default=os.environ.get("MR_LIGGGHTS"))
    ap.add_argument("--csv", default=None)
    ap.add_argument("--png", default="doc/study_yield.png", help="figure: the output base")
    a = ap.parse_args(argv)
    if a.what == "plan":
        for s, cases in plan(a.sets, a.phis).items():
            for name, gdot, v in cases:
                print(s, name, f"gdot {gdot:.0f}", " ".join(f"{k}={x}" for k, x in v.items()))
        return 0
    if a.what == "figure":   # the curves of --csv against the published laws
        rows = yield_figure.read_rows(a.csv or "doc/study_yield.csv")
        print(yield_figure.ratio_table(rows))
        fig = yield_figure.plot_yield_curves(rows, M_SAT, "liggghts-mr (doc/study_yield.csv) "
                                             "against the LORD fluids and Ginder-Davis")
        print("wrote", ", ".join(save(fig, os.path.splitext(a.png)[0], formats=("png",))))
        return 0
    return run(a) if a.what == "run" else table(a)


if __name__ == "__main__":
    sys.exit(main())
