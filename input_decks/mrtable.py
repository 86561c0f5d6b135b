#!/usr/bin/python3
"""Bookkeeping the shear-cell deck asks for when it resumes (called with `shell`).

    mrtable.py adopt-forced DIR NOUT
                                    LIGGGHTS writes restart_forced_liggghts_N.data on
                                    SIGTERM/SIGINT. If N is a multiple of the table interval
                                    NOUT (or there is no other restart) it becomes restart.N,
                                    so `read_restart restart.*` continues from it; otherwise
                                    it is set aside (restart_forced.N.unused) and the run
                                    continues from the last periodic checkpoint, which keeps
                                    every table row a full NOUT-step average
    mrtable.py merge [DIR]          fold stress.segS.txt (the tables of resumed segments)
                                    into stress.txt: no row lost or repeated
    mrtable.py last-step [DIR]      print the step of the newest restart.N (0 if none)
"""
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "postprocess"))
from mrpost.io import merge_table_segments  # noqa: E402

FORCED = re.compile(r"^restart_forced_liggghts_(\d+)\.data$")
CHECKPOINT = re.compile(r"^restart\.(\d+)$")


def adopt_forced(folder, nout):
    for f in sorted(folder.iterdir()):
        m = FORCED.match(f.name)
        if not m:
            continue
        step = int(m.group(1))
        if step % nout == 0 or last_step(folder) == 0:
            f.replace(folder / f"restart.{step}")
            print(f"mrtable: continuing from the restart written at SIGTERM, step {step}")
        else:
            f.replace(folder / f"restart_forced.{step}.unused")
            print(f"mrtable: the SIGTERM restart (step {step}) is not on a table row "
                  f"(every {nout} steps); continuing from restart.{last_step(folder)}")


def last_step(folder):
    steps = [int(m.group(1)) for f in folder.iterdir() if (m := CHECKPOINT.match(f.name))]
    return max(steps, default=0)


def main(argv):
    if not argv or argv[0] not in ("adopt-forced", "merge", "last-step"):
        print(__doc__, file=sys.stderr)
        return 2
    folder = Path(argv[1] if len(argv) > 1 else ".")
    if argv[0] == "adopt-forced":
        if len(argv) < 3:
            print(__doc__, file=sys.stderr)
            return 2
        adopt_forced(folder, int(float(argv[2])))
    elif argv[0] == "merge":
        n = merge_table_segments(folder / "stress.txt") if (folder / "stress.txt").exists() else 0
        print(f"mrtable: merged {n} resumed segment(s) into {folder / 'stress.txt'}")
    else:
        print(last_step(folder))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
