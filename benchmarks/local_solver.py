#!/usr/bin/env python3
"""Sweeps per step of fix mr/magnetize mode local, Jacobi against Anderson and Krylov
(field evaluations), on the 28 % suspension of benchmarks/mrbench.py, run by the project's
deck in.shear_cell (the counts do not depend on the machine's load).

    MR_LIGGGHTS=build/liggghts-mr .venv/bin/python benchmarks/local_solver.py [--steps 20]

Prints, per case, the sweeps (f_mag[1]) and the residual (f_mag[2]) every 5 steps and the
loop time."""
import argparse
import re
import sys
from pathlib import Path

import mrbench as mb

CASES = [   # in.shear_cell -var settings of the local solve
    dict(model="linear 5", solver="jacobi", max_iter=300, tolerance=1e-10),
    dict(model="linear 5", solver="anderson", max_iter=300, tolerance=1e-10),
    dict(solver="jacobi", max_iter=200),
    dict(solver="anderson", max_iter=200),
    # the physical model (demag sphere): Jacobi against solver krylov (doc/far_field.md)
    dict(demag="sphere", solver="jacobi", max_iter=200),
    dict(demag="sphere", solver="krylov", max_iter=200),
    dict(model="linear 1000", demag="sphere", solver="jacobi", max_iter=300, tolerance=1e-10),
    dict(model="linear 1000", demag="sphere", solver="krylov", max_iter=300, tolerance=1e-10),
]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--workdir", default="/tmp/mr-bench-local")
    a = ap.parse_args()
    wd = Path(a.workdir)
    wd.mkdir(parents=True, exist_ok=True)
    thermo = wd / "thermo.in"
    thermo.write_text("thermo_style custom step f_mag[1] f_mag[2] f_mag[6]\n")
    for k, case in enumerate(CASES):
        v = mb.shear_cell(a.steps, magnetism="local", nthermo=5, extra=thermo, **case)
        wall, out, log = mb.run(mb.LIGGGHTS, mb.DECK, wd / f"case{k}", variables=v)
        rows = re.findall(r"^\s+(\d+)\s+(\S+)\s+(\S+)\s+(\S+)\s*$", out, re.M)
        label = " ".join(f"{key} {val}" for key, val in case.items())
        print(f"{label}: loop {mb.parse_log(log)['loop']:.3f} s")
        for step, sweeps, res, bad in rows:
            print(f"   step {step:>4}: sweeps {float(sweeps):5.0f}  residual {float(res):.3g}")


if __name__ == "__main__":
    main()
