#!/usr/bin/python3
"""Study: the chain-shear scene (in.chain: 10 spheres chained in the paper's field across a
40 um film, then the lower wall at 0.122 m/s) against the dipole cutoff.

Each (cutoff, seed) is one serial run in OUT/c<c>_s<seed>/ (a run with its `done` marker is
not redone), --jobs at a time; the seed sets the chain's initial jitter. Reported per run,
over the shear phase after its transient (MSER-5 cut of the upper-wall force, as
sweep.steady_stress does for the stress): the mean upper-wall shear force Fx_up and the chain
tilt from z, each with the standard error of 10 contiguous block means, the force against
the largest cutoff with the same seed, and the wall time of the run.

  study_chain.py --out /tmp/study/chain [--cutoffs 6 12 16 24] [--seeds 1 2] [--jobs 2]
  study_chain.py --out /tmp/study/chain --table
"""
import argparse
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import sweep  # noqa: E402


def run_one(out, c, seed, a):
    d = out / f"c{c:g}_s{seed}"
    d.mkdir(parents=True, exist_ok=True)
    if (d / "done").exists():
        return 0
    cmd = [a.binary, "-in", str(HERE / "in.chain"), "-log", "log.liggghts", "-screen", "none",
           "-var", "V", a.V, "-var", "t_form", a.t_form, "-var", "t_shear", a.t_shear,
           "-var", "nout", "500", "-var", "ndump", "100000", "-var", "cutoff", f"{c:g}",
           "-var", "seed", str(seed), "-var", "mrdir", str(HERE)]
    t0 = time.time()
    rc = subprocess.call(cmd, cwd=d, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    if rc == 0:
        (d / "done").write_text(f"{time.time() - t0:.1f}\n")
    print(f"cutoff {c:g} R, seed {seed}: rc {rc}", flush=True)
    return rc


def result(out, c, seed, t_form):
    d = out / f"c{c:g}_s{seed}"
    if not (d / "done").exists():
        return None
    tab = sweep.read_table(d / "chain.txt")
    t = tab["v_time"]
    shear = t > t_form
    fx, tilt = tab["v_Fx_up"][shear], tab["v_tilt"][shear]
    cut = sweep.mser_cut(fx)
    F, Fe, _ = sweep.block_average(fx[cut:])
    T, Te, _ = sweep.block_average(tilt[cut:])
    return dict(F=F, Fe=Fe, T=T, Te=Te, t_cut=float(t[shear][cut]),
                wall=float((d / "done").read_text()))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--cutoffs", type=float, nargs="+", default=[6, 12, 16, 24])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1])
    ap.add_argument("--V", default="0.122")
    ap.add_argument("--t_form", default="10e-6")
    ap.add_argument("--t_shear", default="100e-6")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--binary", default=sweep.default_binary())
    ap.add_argument("--table", action="store_true")
    a = ap.parse_args(argv)
    a.binary = sweep.resolve_binary(a.binary)
    out = Path(a.out).resolve()
    if not a.table:
        todo = [(c, q) for q in a.seeds for c in a.cutoffs]
        with ThreadPoolExecutor(max_workers=a.jobs) as ex:
            list(ex.map(lambda cq: run_one(out, cq[0], cq[1], a), todo))
    print("| cutoff | seed | Fx upper wall (N) | against the largest cutoff, same seed "
          "| tilt from z (deg) | transient cut at (us) | wall s |")
    print("|---|---|---|---|---|---|---|")
    for q in a.seeds:
        ref = result(out, max(a.cutoffs), q, float(a.t_form))
        for c in a.cutoffs:
            r = result(out, c, q, float(a.t_form))
            if r is None:
                print(f"| {c:g} R | {q} | not run | | | | |")
                continue
            rel = f"{100 * (r['F'] / ref['F'] - 1):+.1f} %" if ref else "-"
            print(f"| {c:g} R | {q} | {r['F']:.3e} ± {r['Fe']:.1e} | {rel} | "
                  f"{r['T']:.2f} ± {r['Te']:.2f} | {1e6 * r['t_cut']:.1f} | {r['wall']:.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
