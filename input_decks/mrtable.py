#!/usr/bin/python3
"""Bookkeeping the shear-cell deck asks for when it resumes (called with `shell`).

    mrtable.py adopt-forced DIR NOUT
                                    choose the restart the resumed run continues from and
                                    write DIR/resume.in (`variable resume_step string S`, 0:
                                    nothing to continue from, start again). Only states on a
                                    table row (a multiple of NOUT) are used, so every row of
                                    the resumed table is a full NOUT-step average:
                                    - periodic checkpoints restart.N (-var checkpoint);
                                    - the restart LIGGGHTS writes on SIGTERM/SIGINT,
                                      restart_forced_liggghts_N.data, when N is a row step
                                      (it becomes restart.N);
                                    - the deck's window restarts window_restart.a/.b
                                      (written every NOUT steps, alternating) -- the one of
                                      the last full window when SIGTERM came mid-window.
                                    A SIGTERM restart between rows is set aside
                                    (restart_forced.N.unused): its partial window is re-run
                                    from the window's start.
    mrtable.py merge [DIR]          fold stress.segS.txt (the tables of resumed segments)
                                    into stress.txt: no row lost or repeated
    mrtable.py last-step [DIR]      print the step the run would continue from (0 if none)

adopt-forced and last-step need only the standard library; merge needs mrpost.
"""
import re
import struct
import sys
from pathlib import Path

FORCED = re.compile(r"^restart_forced_liggghts_(\d+)\.data$")
CHECKPOINT = re.compile(r"^restart\.(\d+)$")
WINDOW = ("window_restart.a", "window_restart.b")
RESUME_FILE = "resume.in"


def restart_step(path):
    """The time step stored in a LIGGGHTS 3.8 binary restart file (its header: a sequence
    of (int flag, value) with VERSION 0 and UNITS 4 strings, SMALLINT 1, TAGINT 2 and
    BIGINT 3 sizes, NTIMESTEP 5 a bigint), or None when it cannot be read."""
    try:
        data = Path(path).read_bytes()[:4096]
        pos, bigint = 0, 8
        while pos + 4 <= len(data):
            flag, = struct.unpack_from("<i", data, pos)
            pos += 4
            if flag in (0, 4):
                n, = struct.unpack_from("<i", data, pos)
                pos += 4 + n
            elif flag in (1, 2, 3):
                v, = struct.unpack_from("<i", data, pos)
                pos += 4
                if flag == 3:
                    bigint = v
            elif flag == 5:
                return struct.unpack_from("<q" if bigint == 8 else "<i", data, pos)[0]
            else:
                return None
    except (OSError, struct.error):
        return None
    return None


def candidates(folder, nout):
    """[(step, path)] of the restarts on table rows the run can continue from."""
    out = []
    for f in folder.iterdir():
        m = CHECKPOINT.match(f.name) or FORCED.match(f.name)
        if m and int(m.group(1)) % nout == 0:
            out.append((int(m.group(1)), f))
        elif f.name in WINDOW:
            s = restart_step(f)
            if s is not None and s % nout == 0:
                out.append((s, f))
    return out


def resume_step(folder, nout):
    """The step the deck will continue from (0: none), without touching any file."""
    return max((s for s, _ in candidates(Path(folder), int(nout))), default=0)


def adopt_forced(folder, nout):
    folder = Path(folder)
    for f in sorted(folder.iterdir()):
        m = FORCED.match(f.name)
        if m and int(m.group(1)) % nout:
            f.replace(folder / f"restart_forced.{m.group(1)}.unused")
            print(f"mrtable: the SIGTERM restart (step {m.group(1)}) is inside a table window "
                  f"(every {nout} steps): set aside, the window is run again from its start")
    cands = candidates(folder, nout)
    step = max((s for s, _ in cands), default=0)
    if step:
        src = next(p for s, p in sorted(cands, key=lambda q: q[1].name) if s == step)
        target = folder / f"restart.{step}"
        if src != target:
            if src.name in WINDOW:      # keep the window pair intact for the next segment
                target.write_bytes(src.read_bytes())
            else:
                src.replace(target)
        print(f"mrtable: continuing from restart.{step} ({src.name})")
    else:
        # nothing on a row: start again; drop what a previous attempt left
        for f in folder.iterdir():
            if re.match(r"^(stress|dump)\.seg\d+\.", f.name):
                f.unlink()
        print("mrtable: no restart on a table row: the run starts again from step 0")
    (folder / RESUME_FILE).write_text(f"variable resume_step string {step}\n")
    return step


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
        if not list(folder.glob("stress.seg*.txt")):
            print(f"mrtable: merged 0 resumed segment(s) into {folder / 'stress.txt'}")
            return 0
        try:
            from mrpost.io import merge_table_segments
        except ImportError:
            print("mrtable: ERROR: mrpost is not importable by this python (-var python): the "
                  "resumed segments stay beside stress.txt (mrpost reads them merged)")
            return 1
        n = merge_table_segments(folder / "stress.txt") if (folder / "stress.txt").exists() else 0
        print(f"mrtable: merged {n} resumed segment(s) into {folder / 'stress.txt'}")
    else:
        print(resume_step(folder, int(float(argv[2])) if len(argv) > 2 else 1))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
