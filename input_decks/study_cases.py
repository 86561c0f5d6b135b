#!/usr/bin/python3
"""Study: the steady wall stress of named model variants of the shear cell, paired by
packing seed, against a reference variant.

Each case is a set of in.shear_cell -var settings; each (case, seed) is a one-run
sweep.py folder OUT/<case>_s<seed>/ (resumable: a run with `done` is not redone), --jobs
at a time, each a serial LIGGGHTS run, field on at one wall speed.  The table gives the
steady stress per seed (sweep.steady_stress), the mean over seeds, the paired difference
to the reference case (mean over seeds of tau(case, seed) - tau(ref, seed), with the
standard error of that mean, which contains the run-to-run scatter) and the loop time
relative to the reference.

  study_cases.py --out /tmp/study/local --seeds 1 2 3 4 --var every=50 --var demag=sphere \\
      --case ext=mode=external --case loc=mode=local,solver=anderson,tolerance=1e-4,mag_every=50 \\
      --ref loc
  study_cases.py ... --table        # only print the table
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import sweep  # noqa: E402


def folder_result(d):
    """Steady stress, wall and loop time of the one-run sweep folder d (None: not run)."""
    runs = [p for p in d.glob("on_V*") if p.is_dir()] if d.exists() else []
    if not runs:
        return None
    r = runs[0]
    note = ""
    marker = r / "done"
    if not marker.exists():
        # A run whose LIGGGHTS finished all its steps ("=== done: N steps" printed after
        # `run`) but failed afterwards is kept and flagged: this happened when the deck
        # file was edited while the run was reading it (the lines after `run` changed).
        log = (r / "log.liggghts").read_text(errors="replace") if (r / "log.liggghts").exists() else ""
        if (r / "failed").exists() and any(ln.startswith("=== done: ") for ln in log.splitlines()):
            marker, note = r / "failed", "all steps done, failed after the run"
        else:
            return None
    res = sweep.steady_stress(r / "stress.txt")
    try:        # mrpost's estimate (MSER-5 + Flyvbjerg-Petersen blocking), beside
        sys.path.insert(0, str(HERE.parent / "postprocess"))
        from mrpost import io as mio, stats as mstats
        tab = mio.read_ave_time(str(r / "stress.txt"))
        st = mstats.steady_state(tab["tau_up"], t=tab["time"])
        res["mp_tau"], res["mp_err"], res["mp_conv"] = st.mean, st.err, st.converged
    except Exception as e:  # noqa: BLE001
        print("mrpost:", e, file=sys.stderr)
        res["mp_tau"] = res["mp_err"] = float("nan")
        res["mp_conv"] = False
    res["note"] = note
    res["wall_s"] = json.loads(marker.read_text()).get("wall_s", float("nan"))
    m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps",
                  (r / "log.liggghts").read_text(errors="replace"))
    res["loop_s"] = float(m.group(1)) if m else float("nan")
    res["steps"] = int(m.group(3)) if m else 0
    res["every_line"] = next((ln for ln in (r / "log.liggghts").read_text(errors="replace").splitlines()
                              if ln.startswith("pair_style") and "every" in ln
                              and "$" not in ln), "")
    return res


def run_case(out, name, seed, case_vars, a):
    cmd = [sys.executable, str(HERE / "sweep.py"), "--out", str(out / f"{name}_s{seed}"),
           "--V", a.V, "--fields", "on", "--jobs", "1", "--report", "120",
           f"--var=seed={seed}", f"--var=t_run={a.t_run}", f"--var=dt={a.dt}"]
    cmd += [f"--var={kv}" for kv in a.var] + [f"--var={kv}" for kv in case_vars]
    if a.binary:
        cmd += ["--binary", a.binary]
    with open(out / f"{name}_s{seed}.sweep.txt", "a") as log:
        print("start", f"{name}_s{seed}", " ".join(cmd), flush=True)
        rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT)
    print("end  ", f"{name}_s{seed}", "rc", rc, flush=True)
    return rc


def run_all(out, cases, seeds, a, order=None):
    """cases: {name: [var=value, ...]}; runs the missing (case, seed) pairs."""
    todo = [(n, s) for n in (order or cases) for s in seeds]
    with ThreadPoolExecutor(max_workers=a.jobs) as ex:
        rcs = list(ex.map(lambda q: run_case(out, q[0], q[1], cases[q[0]], a), todo))
    if any(rcs):
        print("some cases failed:", rcs)


def paired(R, name, ref, seeds):
    """Mean and standard error over seeds of tau(name) - tau(ref)."""
    d = [R[(name, s)]["tau"] - R[(ref, s)]["tau"] for s in seeds]
    mu = sum(d) / len(d)
    se = math.sqrt(sum((x - mu) ** 2 for x in d) / (len(d) - 1) / len(d)) if len(d) > 1 \
        else float("nan")
    return mu, se


def table(out, names, seeds, ref, labels=None, speed_base=None):
    """speed_base: the case the loop times are divided by (default the reference)."""
    labels = labels or {}
    base = speed_base or ref
    R = {(n, s): folder_result(out / f"{n}_s{s}") for n in set(names) | {base} for s in seeds}
    print("| case | " + " | ".join(f"tau seed {s} (Pa)" for s in seeds)
          + " | mean (Pa) | paired diff to ref ± s.e. (Pa) | rel. | loop s per seed "
          f"| loop / loop({labels.get(base, base)}) |")
    print("|---" * (6 + len(seeds)) + "|")
    for n in names:
        rs = [R[(n, s)] for s in seeds]
        lab = labels.get(n, n) + (" (ref)" if n == ref else "")
        if any(r is None for r in rs):
            print(f"| {lab} | " + " | ".join("not run" if r is None else f"{r['tau']:.0f}"
                                            for r in rs) + " | | | | | |")
            continue
        mean = sum(r["tau"] for r in rs) / len(rs)
        refs = [R[(ref, s)] for s in seeds]
        pd = rl = ratio = "-"
        if n != ref and all(refs):
            mu, se = paired(R, n, ref, seeds)
            m_ref = sum(r["tau"] for r in refs) / len(refs)
            pd = f"{mu:+.0f} ± {se:.0f}"
            rl = f"{100 * mu / m_ref:+.1f} ± {100 * se / m_ref:.1f} %"
        bases = [R.get((base, s)) for s in seeds]
        if all(bases):
            ratio = " / ".join(f"{r['loop_s'] / q['loop_s']:.2f}" for r, q in zip(rs, bases))
        loops = " / ".join(f"{r['loop_s']:.0f}" for r in rs)
        print(f"| {lab} | " + " | ".join(f"{r['tau']:.0f} ± {r['tau_err']:.0f}" for r in rs)
              + f" | {mean:.0f} | {pd} | {rl} | {loops} | {ratio} |")
    print("\npair_style lines used:")
    for (n, s), r in sorted(R.items(), key=lambda q: (str(q[0][0]), q[0][1])):
        if r:
            print(f"  {n}_s{s}: {r['every_line']}" + (f"   [{r['note']}]" if r["note"] else ""))


def common_args(ap):
    ap.add_argument("--out", required=True)
    ap.add_argument("--V", default="0.488")
    ap.add_argument("--t_run", default="50e-6")
    ap.add_argument("--dt", default="2e-10")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--var", action="append", default=[], metavar="NAME=VALUE",
                    help="in.shear_cell -var for every case")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--binary", default=os.environ.get("MR_LIGGGHTS"))
    ap.add_argument("--table", action="store_true")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    common_args(ap)
    ap.add_argument("--case", action="append", required=True, metavar="NAME=VAR=VAL,VAR=VAL",
                    help="a named case and its -var settings")
    ap.add_argument("--ref", required=True, help="name of the reference case")
    a = ap.parse_args(argv)
    cases = {}
    for c in a.case:
        name, sep, rest = c.partition("=")
        if not sep or not name:
            ap.error(f"--case {c!r}: expected NAME=VAR=VAL[,VAR=VAL]")
        cases[name] = [kv for kv in rest.split(",") if kv]
        bad = [kv for kv in cases[name] if "=" not in kv]
        if bad:
            ap.error(f"--case {name}: settings must be VAR=VAL, got {bad}")
    if a.ref not in cases:
        ap.error(f"--ref {a.ref!r} is not one of the cases {list(cases)}")
    out = Path(a.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    if not a.table:
        run_all(out, cases, a.seeds, a)
    table(out, list(cases), a.seeds, a.ref)
    return 0


if __name__ == "__main__":
    sys.exit(main())
