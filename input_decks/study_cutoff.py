#!/usr/bin/python3
"""Study: error of the steady wall stress against the dipole cutoff
(`pair_style mr/dipole cutoff_factor c`) at the paper's settings: 28 %, V = 0.488 m/s
(7011 1/s), field on, in.shear_cell defaults otherwise, magnetic forces every k steps
(default 50, the setting of doc/benchmarks_every.md).

Each case (c, seed) is a one-run sweep.py folder OUT/c<c>_s<seed>/ (resumable: a case with
`done` is not rerun), --jobs at a time, each a serial LIGGGHTS run.  The table gives the
steady stress per seed (sweep.steady_stress), the seed mean, its difference to the largest
cutoff (the reference) and the loop time against the 6 R case of the same seed.

  study_cutoff.py --out /tmp/study/cutoff [--cutoffs 4 6 8 12 16] [--seeds 1 2] [--jobs 2]
  study_cutoff.py --out /tmp/study/cutoff --table        # only print the table
"""
import argparse
import math
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from study_every import folder_result  # noqa: E402


def case_name(c, seed):
    return f"c{c:g}_s{seed}"


def run_case(out, c, seed, a):
    cmd = [sys.executable, str(HERE / "sweep.py"), "--out", str(out / case_name(c, seed)),
           "--V", a.V, "--fields", "on", "--jobs", "1", "--report", "120",
           f"--var=cutoff={c:g}", f"--var=every={a.every}", f"--var=seed={seed}",
           f"--var=t_run={a.t_run}", f"--var=dt={a.dt}"]
    if a.binary:
        cmd += ["--binary", a.binary]
    with open(out / f"{case_name(c, seed)}.sweep.txt", "a") as log:
        print("start", case_name(c, seed), " ".join(cmd), flush=True)
        rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT)
    print("end  ", case_name(c, seed), "rc", rc, flush=True)
    return rc


def table(out, cutoffs, seeds):
    R = {(c, s): folder_result(out / case_name(c, s)) for c in cutoffs for s in seeds}
    ref_c = max(cutoffs)
    print("| cutoff | " + " | ".join(f"tau seed {s} (Pa)" for s in seeds)
          + " | mean (Pa) | mean - ref (Pa) | paired diff ± s.e. (Pa) | rel. | loop s per seed "
          "| loop / loop(6 R) |")
    print("|---" * (7 + len(seeds)) + "|")
    means = {}
    for c in cutoffs:
        rs = [R[(c, s)] for s in seeds]
        if any(r is None for r in rs):
            print(f"| {c:g} R | " + " | ".join("not run" if r is None else f"{r['tau']:.0f}"
                                              for r in rs) + " | | | | | | |")
            continue
        means[c] = sum(r["tau"] for r in rs) / len(rs)
    for c in cutoffs:
        if c not in means:
            continue
        rs = [R[(c, s)] for s in seeds]
        d = f"{means[c] - means[ref_c]:+.0f}" if ref_c in means and c != ref_c else "(ref)"
        pd, rl = "-", "-"
        if ref_c in means and c != ref_c and len(seeds) > 1:
            # same packing seed, same start: the difference per seed, its mean and s.e.
            diffs = [R[(c, q)]["tau"] - R[(ref_c, q)]["tau"] for q in seeds]
            mu = sum(diffs) / len(diffs)
            se = math.sqrt(sum((x - mu) ** 2 for x in diffs) / (len(diffs) - 1) / len(diffs))
            pd, rl = f"{mu:+.0f} ± {se:.0f}", f"{100 * mu / means[ref_c]:+.1f} ± {100 * se / means[ref_c]:.1f} %"
        loops = " / ".join(f"{r['loop_s']:.0f}" for r in rs)
        r6 = [R.get((6.0, s)) for s in seeds]
        ratio = (" / ".join(f"{r['loop_s'] / q['loop_s']:.2f}" for r, q in zip(rs, r6))
                 if all(r6) else "-")
        print(f"| {c:g} R | " + " | ".join(f"{r['tau']:.0f} ± {r['tau_err']:.0f}" for r in rs)
              + f" | {means[c]:.0f} | {d} | {pd} | {rl} | {loops} | {ratio} |")
    print("\npair_style lines used:")
    for (c, s), r in sorted(R.items()):
        if r:
            print(f"  {case_name(c, s)}: {r['every_line']}" + (f"   [{r['note']}]" if r["note"] else ""))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="study_cutoff")
    ap.add_argument("--V", default="0.488")
    ap.add_argument("--t_run", default="50e-6")
    ap.add_argument("--dt", default="2e-10")
    ap.add_argument("--every", type=int, default=50)
    ap.add_argument("--cutoffs", type=float, nargs="+", default=[4, 6, 8, 12, 16])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--binary", default=os.environ.get("MR_LIGGGHTS"))
    ap.add_argument("--table", action="store_true")
    a = ap.parse_args(argv)
    out = Path(a.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    if not a.table:
        cases = sorted([(c, s) for c in a.cutoffs for s in a.seeds], key=lambda q: -q[0])
        with ThreadPoolExecutor(max_workers=a.jobs) as ex:     # largest cutoff first
            rcs = list(ex.map(lambda q: run_case(out, q[0], q[1], a), cases))
        if any(rcs):
            print("some cases failed:", rcs)
    table(out, a.cutoffs, a.seeds)
    return 0


if __name__ == "__main__":
    sys.exit(main())
