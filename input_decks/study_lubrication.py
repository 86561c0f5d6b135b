#!/usr/bin/python3
"""Study (issue 12): the off-state relative viscosity of the shear cell with pair_style
mr/lubrication, from the wall and from the bulk stress, against Einstein, Krieger-Dougherty
and Eilers; and the cost of lubrication, field off and on, side by side.

  study_lubrication.py run  --out study_lub [--sets phi,nolub,rate,gap,paper] [--jobs 2]
  study_lubrication.py table --out study_lub [--plot doc/study_lubrication.png]
  study_lubrication.py cost  --out study_lub_cost [--steps 3000] [--repeat 3]
  study_lubrication.py flow  --out study_lub_flow [--jobs 2]

`run`: each case is a one-run sweep.py folder OUT/<case>/ (resumable; sweep.py does the
running, the MSER cut and the block averages), --jobs cases at a time. Sets:
  phi    phi = 0.10 0.20 0.28 0.32, seeds 1 2 3, lubrication yes              (SCALED)
  nolub  phi = 0.28, seeds 1 2 3, lubrication no (Faxen drag + contacts only)  (SCALED)
  rate   phi = 0.28, seeds 1 2 3, V/2 and 2V (St 0.1 and 0.4), lubrication yes (SCALED)
  gap    phi = 0.28, seeds 1 2 3, lubrication yes with cutoff_gap 0.2 (SCALED)
  long   phi = 0.28, seed 1, cutoff_gap 0.5 and 0.2, 60 us = 8 strain units (SCALED)
  paper  phi = 0.28, seeds 1 2 3, the paper's water cell: eta 1e-3 Pa s, V 0.488 m/s,
         t_run 50 us, lubrication yes
SCALED = eta 0.02 Pa s and V 9.3 m/s (gamma_dot 1.34e5 1/s): the paper's Stokes number
St = rho a^2 gamma_dot / eta = 0.21 at 19x the strain per step (2.7 strain units in 20 us
instead of 0.35 in the paper's 50 us). All runs: y periodic, field off, dt 2e-10 s,
samples every nout = 1000 steps. (phi 0.35 and 0.40 are out of reach of the deck's random
sequential addition packing, which stalls at about 0.33 in this cell.)

`table`: per case the steady means (sweep.steady_stress) of v_tau_up, v_tau_bulk, v_tau_pv,
v_tau_sl; eta_r,wall = (tau_up + tau_fl)/tau_fl, eta_r,bulk = tau_bulk/tau_fl; per (set, phi,
V) the mean over seeds and the seed scatter std/sqrt(n); against Einstein 1 + 2.5 phi,
Krieger-Dougherty (1 - phi/phi_m)^(-2.5 phi_m), phi_m = 0.58 and 0.64, and Eilers
[1 + 1.25 phi/(1 - phi/0.64)]^2. Markdown to stdout; --plot writes the figure.

`flow`: the flow curve on and off with lubrication: the paper's water cell (eta 1e-3 Pa s,
phi 0.28, seed 1, y periodic) at V = 0.07, 0.21, 0.49 m/s, 10 us runs (short: one seed),
one sweep.py folder; then `mrpost flowcurve` of the wall stress (with --carrier) and of the
bulk stress (--column tau_bulk): Bingham fits, off-state viscosity, tau* per rate.

`cost`: benchmarks/lubrication_cost.py with this binary: the paper's cell (the deck's
defaults), field off/on x lubrication no/yes, --steps steps each, --repeat interleaved
repeats, the fastest kept; LIGGGHTS' timer breakdown and the ratios.
"""
import argparse
import json
import math
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import sweep  # noqa: E402  (read_table, steady_stress, run_name, default_binary)

SCALED = dict(eta="0.02", ybound="periodic", lubrication="yes", t_run="20e-6", nout="1000")
V_SCALED = 9.3
SEEDS = (1, 2, 3)
PHIS = (0.10, 0.20, 0.28, 0.32)


def plan(sets):
    """{case name: (V, vars)}"""
    out = {}
    for s in sets:
        for seed in SEEDS:
            if s == "phi":
                for phi in PHIS:
                    out[f"phi{phi:.2f}_s{seed}"] = (V_SCALED, dict(SCALED, phi=phi, seed=seed))
            elif s == "nolub":
                out[f"nolub0.28_s{seed}"] = (V_SCALED, dict(SCALED, phi=0.28, seed=seed,
                                                           lubrication="no"))
            elif s == "rate":
                for f in (0.5, 2.0):
                    out[f"rate{f:g}_0.28_s{seed}"] = (V_SCALED * f,
                                                      dict(SCALED, phi=0.28, seed=seed))
            elif s == "gap":
                out[f"gap0.2_0.28_s{seed}"] = (V_SCALED, dict(SCALED, phi=0.28, seed=seed,
                                                             lub_gap="0.2"))
            elif s == "long":
                if seed == 1:  # one seed: 8 strain units, to see where the rise ends
                    for g in ("0.5", "0.2"):
                        out[f"long{g}_0.28_s{seed}"] = (V_SCALED, dict(
                            SCALED, phi=0.28, seed=seed, lub_gap=g, t_run="60e-6"))
            elif s == "paper":
                out[f"paper0.28_s{seed}"] = (0.488, dict(ybound="periodic", lubrication="yes",
                                                         phi=0.28, seed=seed, t_run="50e-6",
                                                         nout="1000"))
            else:
                raise SystemExit(f"unknown set {s!r} (phi, nolub, rate, gap, long, paper)")
    return out


def run_case(out, name, V, vars_, binary):
    cmd = [sys.executable, str(HERE / "sweep.py"), "--out", str(out / name), "--V", f"{V:g}",
           "--fields", "off", "--jobs", "1", "--report", "300", "--binary", binary]
    cmd += [f"--var={k}={v}" for k, v in vars_.items()]
    print("start", name, flush=True)
    with open(out / f"{name}.sweep.txt", "a") as log:
        rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT)
    print("end  ", name, "rc", rc, flush=True)
    return rc


def einstein(phi):
    return 1 + 2.5 * phi


def krieger(phi, pm):
    return (1 - phi / pm) ** (-2.5 * pm)


def eilers(phi, pm=0.64):
    return (1 + 1.25 * phi / (1 - phi / pm)) ** 2


def case_result(out, name, V):
    rdir = out / name / sweep.run_name("off", V)
    if not (rdir / "done").exists():
        return None
    tab = sweep.read_table(rdir / "stress.txt")
    r = {c: sweep.steady_stress(tab, column=f"v_{c}") for c in
         ("tau_up", "tau_bulk", "tau_pv", "tau_sl")}
    tau_fl = float(np.mean(tab["v_tau_fl"]))
    meta = json.loads((rdir / "params.json").read_text())
    log = (rdir / "log.liggghts").read_text(errors="replace")
    m = re.search(r"MR particles \(phi ([0-9.eE+-]+)\)", log)
    return dict(name=name, phi=float(m.group(1)) if m else float("nan"), V=V,
                tau_fl=tau_fl, eta_wall=(r["tau_up"]["tau"] + tau_fl) / tau_fl,
                eta_wall_err=r["tau_up"]["tau_err"] / tau_fl,
                eta_bulk=r["tau_bulk"]["tau"] / tau_fl,
                eta_bulk_err=r["tau_bulk"]["tau_err"] / tau_fl,
                pv=r["tau_pv"]["tau"] / tau_fl, sl=r["tau_sl"]["tau"] / tau_fl,
                t_cut=r["tau_bulk"]["t_transient"], vars=meta["vars"])


def group_key(name):
    return re.sub(r"_s\d+$", "", name)


def table(out, sets, plot=None):
    cases = plan(sets)
    rows = [r for r in (case_result(out, n, V) for n, (V, _) in cases.items()) if r]
    groups = {}
    for r in rows:
        groups.setdefault(group_key(r["name"]), []).append(r)
    print("| case | phi | gamma_dot (1/s) | seeds | eta_r wall | eta_r bulk | of which pairs+kin "
          "| stresslet | Einstein | KD 0.58 | KD 0.64 | Eilers |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    summary = []
    for key, rs in groups.items():
        phi = float(np.mean([r["phi"] for r in rs]))
        n = len(rs)

        def ms(k):
            v = np.array([r[k] for r in rs])
            return v.mean(), (v.std(ddof=1) / math.sqrt(n) if n > 1 else float("nan"))
        w, we = ms("eta_wall")
        b, be = ms("eta_bulk")
        pv, _ = ms("pv")
        sl, _ = ms("sl")
        gd = rs[0]["V"] / float(rs[0]["vars"].get("Lz", 69.6e-6))
        print(f"| {key} | {phi:.3f} | {gd:.3g} | {n} | {w:.3f} ± {we:.3f} | {b:.3f} ± {be:.3f} "
              f"| {pv:.3f} | {sl:.3f} | {einstein(phi):.3f} | {krieger(phi, 0.58):.3f} | "
              f"{krieger(phi, 0.64):.3f} | {eilers(phi):.3f} |")
        summary.append(dict(key=key, phi=phi, wall=w, wall_err=we, bulk=b, bulk_err=be))
    if plot and summary:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4.2))
        p = np.linspace(0, 0.45, 200)
        ax.plot(p, einstein(p), "k:", label="Einstein 1 + 2.5φ")
        ax.plot(p, krieger(p, 0.58), "C1--", label="Krieger–Dougherty φm 0.58")
        ax.plot(p, krieger(p, 0.64), "C2--", label="Krieger–Dougherty φm 0.64")
        ax.plot(p, eilers(p), "C4-.", label="Eilers φm 0.64")
        for s, mk, lab in (("phi", "o", "lubrication, bulk"),
                           ("nolub", "s", "no lubrication, bulk"),
                           ("paper", "D", "lubrication, paper's water cell, bulk")):
            pts = [x for x in summary if x["key"].startswith(s)]
            if pts:
                ax.errorbar([x["phi"] for x in pts], [x["bulk"] for x in pts],
                            yerr=[x["bulk_err"] for x in pts], fmt=mk, color="C0" if s == "phi"
                            else "C3", label=lab, capsize=3)
        pts = [x for x in summary if x["key"].startswith("phi")]
        if pts:
            ax.errorbar([x["phi"] for x in pts], [x["wall"] for x in pts],
                        yerr=[x["wall_err"] for x in pts], fmt="^", color="C5",
                        label="lubrication, wall", capsize=3, mfc="none")
        ax.set_xlabel("φ")
        ax.set_ylabel("η_r")
        ax.set_ylim(0.9, 6)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(plot, dpi=130)
        print(f"\nfigure: {plot}")


def cost(out, steps, repeat, binary):
    """benchmarks/lubrication_cost.py (the one cost measurement) for this binary."""
    sys.path.insert(0, str(HERE.parent / "benchmarks"))
    import lubrication_cost as lc
    builds, fields = [("this", binary)], ["off", "on"]
    best = lc.measure(builds, fields, steps, repeat, out)
    print(f"\nfastest of {repeat} interleaved repeats, {steps} steps each, serial\n")
    print(lc.table(best, builds, fields))


FLOW_V = (0.07, 0.21, 0.49)


def flow(out, jobs, binary, t_run="10e-6"):
    """The flow curve on/off with lubrication (the paper's water cell, phi 0.28, seed 1, y
    periodic, short runs): one sweep.py call, then mrpost's Bingham fits and tau* from the
    wall stress (+ the carrier's, --carrier) and from the bulk stress (which includes it)."""
    cmd = [sys.executable, str(HERE / "sweep.py"), "--out", str(out), "--fields", "on,off",
           "--V", *[f"{v:g}" for v in FLOW_V], "--jobs", str(jobs), "--report", "120",
           "--binary", binary, "--var=lubrication=yes", "--var=ybound=periodic",
           "--var=phi=0.28", "--var=seed=1", f"--var=t_run={t_run}", "--var=nout=200"]
    subprocess.call(cmd)
    from mrpost import cli, contract, rheology
    for extra in (["--carrier"], ["--column", "tau_bulk"]):
        print(f"\n$ mrpost flowcurve {out} {' '.join(extra)}", flush=True)
        cli.main(["-q", "flowcurve", str(out), *extra])
    # every point, whatever its status (flowcurve fits only the `done` ones): wall + carrier
    # and bulk, the Bingham fit over all three rates, tau* per rate
    print("\n| field | gamma_dot (1/s) | tau_up + tau_fl (Pa) | status | tau_bulk (Pa) | status |")
    print("|---|---|---|---|---|---|")
    pts = {}
    for field in ("on", "off"):
        for V in FLOW_V:
            path = out / sweep.run_name(field, V) / "stress.txt"
            tab = sweep.read_table(path)
            fl, gd = float(np.mean(tab["v_tau_fl"])), float(np.mean(tab["v_gdot"]))
            w, b = (sweep.steady_stress(path, c) for c in ("tau_up", "tau_bulk"))
            pts[(field, V)] = (gd, w.mean + fl, w.err, b.mean, b.err)
            print(f"| {field} | {gd:.4g} | {w.mean + fl:.4g} ± {w.err:.2g} | "
                  f"{contract.status_of(w)} | {b.mean:.4g} ± {b.err:.2g} | "
                  f"{contract.status_of(b)} |")
    for k, name in ((1, "wall + carrier"), (3, "bulk")):
        for field in ("on", "off"):
            p = [pts[(field, V)] for V in FLOW_V]
            f = rheology.bingham_fit([q[0] for q in p], [q[k] for q in p], [q[k + 1] for q in p])
            print(f"{name}, field {field}: Bingham over {len(p)} rates (any status): tau0 = "
                  f"{f.tau0:.4g} ± {f.tau0_err:.2g} Pa, eta0 = {f.eta0:.4g} ± {f.eta0_err:.2g} "
                  f"Pa s, chi2 = {f.chi2:.3g}")
        print(f"{name}: tau* = " + ", ".join(
            f"{pts[('on', V)][k] / pts[('off', V)][k]:.4g} at {pts[('on', V)][0]:.4g} 1/s"
            for V in FLOW_V))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=("run", "table", "cost", "flow"))
    ap.add_argument("--out", default="study_lub")
    ap.add_argument("--sets", default="phi,nolub,rate,gap,paper")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--plot")
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--binary", default=sweep.default_binary())
    a = ap.parse_args(argv)
    out = Path(a.out).resolve()
    sets = a.sets.split(",")
    if a.what == "run":
        out.mkdir(parents=True, exist_ok=True)
        cases = plan(sets)
        with ThreadPoolExecutor(a.jobs) as ex:
            rcs = list(ex.map(lambda kv: run_case(out, kv[0], kv[1][0], kv[1][1], a.binary),
                              cases.items()))
        print("failed:", [n for n, rc in zip(cases, rcs) if rc]) if any(rcs) else None
        table(out, sets, a.plot)
    elif a.what == "table":
        table(out, sets, a.plot)
    elif a.what == "flow":
        flow(out, a.jobs, a.binary)
    else:
        cost(out, a.steps, a.repeat, a.binary)


if __name__ == "__main__":
    main()
