#!/usr/bin/python3
"""Study: the effect of each model choice on the steady wall stress at one shear
rate, field on and off (issue 3).  Each variant is a sweep.py folder (resumable)
with one V; the table is printed as Markdown from the sweep CSVs.

  study_models.py --out study_models [--cell reduced|paper] [--t_run 20e-6] [--jobs 2]
                  [--variants base,hooke,...] [--fields on,off]
  study_models.py --out study_models --table      # only print the table

Variants (one change each from base = hertz, y walls, magnetic walls, vorticity
half, demag none, torque yes, external, dt 2e-10 s):
  hooke, yperiodic, walls_nonmag, vort_paper, demag_sphere, torque_off, local,
  dt_4e-10 (20 % of the Rayleigh time), dt_2.5e-11 (the paper's step).
The 'reduced' cell is 25 x 25 um with the paper's film (Lz 69.6 um, 28 %).
"""
import argparse
import csv
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import sweep  # noqa: E402

VARIANTS = {
    "base": {},
    "hooke": {"contact": "hooke"},
    "yperiodic": {"ybound": "periodic"},
    "walls_nonmag": {"magwalls": "no"},
    "vort_paper": {"vorticity": "paper"},
    "demag_sphere": {"demag": "sphere"},
    "torque_off": {"torque": "no"},
    "local": {"mode": "local"},
    "dt_4e-10": {"dt": "4e-10"},
    "dt_2.5e-11": {"dt": "2.5e-11"},
}
CELLS = {"reduced": {"Lx": "25e-6", "Ly": "25e-6"}, "paper": {}}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="study_models")
    ap.add_argument("--cell", default="reduced", choices=sorted(CELLS))
    ap.add_argument("--V", default="0.488")
    ap.add_argument("--t_run", default="20e-6")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--fields", default="on,off")
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--table", action="store_true")
    a = ap.parse_args(argv)
    out = Path(a.out)
    names = [v for v in a.variants.split(",") if v]
    for name in names:
        if name not in VARIANTS:
            ap.error(f"unknown variant {name!r} (known: {', '.join(VARIANTS)})")
    if not a.table:
        for name in names:
            vars_ = dict(CELLS[a.cell], t_run=a.t_run, **VARIANTS[name])
            if "dt" in vars_:        # keep ~ the same number of samples
                vars_["nout"] = str(max(1, round(1000 * 2e-10 / float(vars_["dt"]))))
            args = ["--out", str(out / name), "--V", a.V, "--fields", a.fields,
                    "--jobs", str(a.jobs), "--report", "60"]
            args += [f"--var={k}={v}" for k, v in vars_.items()]
            print(f"=== variant {name}: {VARIANTS[name] or 'base'}", flush=True)
            if sweep.main(args) != 0:
                return 1
    print(f"\n| variant | change | field | tau (Pa) | err (Pa) | blocks | transient (us) | status |")
    print("|---|---|---|---|---|---|---|---|")
    for name in names:
        p = out / name / "sweep.csv"
        if not p.exists():
            print(f"| {name} | {VARIANTS[name]} | - | not run | | | | |")
            continue
        for row in csv.DictReader(open(p)):
            tt = f"{float(row['t_transient']) * 1e6:.2f}" if row["t_transient"] else ""
            print(f"| {name} | {VARIANTS[name] or 'base'} | {row['field']} | {row['tau']} | "
                  f"{row['tau_err']} | {row['n_blocks']} | {tt} | {row['status']} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
