#!/usr/bin/python3
"""Sweeps per step of fix mr/magnetize mode local, Jacobi against Anderson and Krylov
(field evaluations), on the 28 % suspension of benchmarks/mrbench.py (the counts do not
depend on the machine's load).

    MR_LIGGGHTS=build/liggghts-mr /usr/bin/python3 benchmarks/local_solver.py [--steps 20]

Prints, per case, the sweeps (f_mag[1]) and the residual (f_mag[2]) every 5 steps and the
loop time."""
import argparse
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import mrbench as mb  # noqa: E402

CASES = [
    "model linear 5 solver jacobi max_iter 300 tolerance 1e-10",
    "model linear 5 solver anderson max_iter 300 tolerance 1e-10",
    "solver jacobi max_iter 200",
    "solver anderson max_iter 200",
    # the physical model (demag sphere): Jacobi against solver krylov (doc/far_field.md)
    "demag sphere solver jacobi max_iter 200",
    "demag sphere solver krylov max_iter 200",
    "model linear 1000 demag sphere solver jacobi max_iter 300 tolerance 1e-10",
    "model linear 1000 demag sphere solver krylov max_iter 300 tolerance 1e-10",
]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--workdir", default="/tmp/mr-bench-local")
    a = ap.parse_args()
    wd = Path(a.workdir)
    wd.mkdir(parents=True, exist_ok=True)
    pos, rad, typ = mb.make_config(seed=1)
    mb.write_liggghts_data(wd / "data.sus", pos, rad, typ)
    for k, extra in enumerate(CASES):
        deck = mb.liggghts_deck("../data.sus", a.steps, magnetism="local", mag_extra=extra,
                                thermo=5, extra="thermo_style custom step f_mag[1] f_mag[2] f_mag[6]")
        deck = deck.replace("thermo_style custom step atoms ke v_tau_up cpu\n", "")
        wall, out, log = mb.run(mb.LIGGGHTS, deck, wd / f"case{k}")
        rows = re.findall(r"^\s+(\d+)\s+(\S+)\s+(\S+)\s+(\S+)\s*$", out, re.M)
        loop = re.search(r"Loop time of (\S+)", out)
        print(f"{extra}: loop {loop.group(1) if loop else '?'} s")
        for step, sweeps, res, bad in rows:
            print(f"   step {step:>4}: sweeps {float(sweeps):5.0f}  residual {float(res):.3g}")


if __name__ == "__main__":
    main()
