#!/usr/bin/python3
"""Flow-curve sweep of the shear cell: steady wall stress over V, field on and off.

One command runs every (field, V) pair of the sweep with in.shear_cell, several at
a time (--jobs; each run may itself be an mpirun -np k, --np), shows progress,
and writes one CSV of the steady stress with its error bar.  Each run has its
own folder OUT/<run>/ holding params.json, the run's stress.txt and log, and a
`done` marker written only when the run ended cleanly; a second call resumes:
finished runs are not redone, unfinished ones continue from their newest restart
(periodic ones with --var checkpoint=N, a multiple of nout; or the one LIGGGHTS
writes when the sweep is interrupted, since the sweep stops its runs with SIGTERM),
and start again from scratch only when there is none.
The CSV is rebuilt from the run folders every time, one row per planned run.

  sweep.py --out sweep_paper                 # 8 shear rates 1e3..1e5 1/s, on and off
  sweep.py --out s --gdot 1e3 1e4 1e5 --fields off --jobs 2 --var t_run=5e-6
  sweep.py --out s --slurm sweep.sbatch      # write a Slurm job-array script instead
  sweep.py --out s --collect                 # only rebuild OUT/sweep.csv

Steady stress: tau = upper-wall column v_tau_up of stress.txt (block means over
nout steps).  The transient is cut by MSER-5 (the truncation point that
minimises the standard error of the rest, White 1997), the rest is split into
n_blocks contiguous blocks (default up to 10, each >= 2 samples) and
tau_err = std(block means)/sqrt(n_blocks).  t_transient is the simulated time
at the cut.  status: done | failed | pending | short (too few samples).

CSV columns: run,field,V,Lz,gamma_dot,tau,tau_err,n_blocks,t_transient,status
Stdlib + numpy only.  Python: /usr/bin/python3.
"""
import argparse
import csv
import json
import math
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "postprocess"))
from mrpost.io import read_ave_time  # noqa: E402
from mrpost.stats import mser  # noqa: E402

ROOT = HERE.parent
CSV_COLUMNS = ["run", "field", "V", "Lz", "gamma_dot", "tau", "tau_err", "n_blocks",
               "t_transient", "status"]


# ----------------------------------------------------------------- analysis
def read_table(path):
    """A fix ave/time file: dict column -> numpy array (first column 'TimeStep'); the
    segments of a resumed run are merged in (mrpost.io.read_ave_time)."""
    return read_ave_time(path).as_dict(short=False)


def mser_cut(x, batch=5):
    """MSER-m truncation index into x (mrpost.stats.mser: the d, a multiple of batch,
    minimising the variance of the batch means of x[d:] over (n - d)^2, searched over the
    first half of the series)."""
    return mser(np.asarray(x, dtype=float), batch=batch).truncation


def block_average(x, max_blocks=10, min_len=2):
    """(mean, standard error, number of blocks) of x from contiguous block means."""
    x = np.asarray(x, dtype=float)
    nb = min(max_blocks, len(x) // min_len)
    if nb < 2:
        return (float(np.mean(x)) if len(x) else float("nan")), float("nan"), nb
    L = len(x) // nb
    means = x[len(x) - nb * L:].reshape(nb, L).mean(axis=1)
    return float(means.mean()), float(means.std(ddof=1) / math.sqrt(nb)), nb


def steady_stress(table, column="v_tau_up", max_blocks=10):
    """dict(tau, tau_err, n_blocks, t_transient, cut) of a stress table (dict or path)."""
    if not isinstance(table, dict):
        table = read_table(table)
    x = table[column]
    t = table["v_time"] if "v_time" in table else table["TimeStep"]
    if len(x) < 4:
        return dict(tau=float("nan"), tau_err=float("nan"), n_blocks=0,
                    t_transient=float("nan"), cut=0, n=len(x))
    cut = mser_cut(x)
    mean, err, nb = block_average(x[cut:], max_blocks=max_blocks)
    return dict(tau=mean, tau_err=err, n_blocks=nb, t_transient=float(t[cut]), cut=cut,
                n=len(x))


# ----------------------------------------------------------------- the plan
def resolve_binary(b):
    """A binary given as a path is made absolute (each run starts in its own folder); a
    bare name is left to be found on PATH."""
    return str(Path(b).resolve()) if os.sep in b else b


def default_binary():
    return resolve_binary(os.environ.get("MR_LIGGGHTS", str(ROOT / "build" / "liggghts-mr")))


def run_name(field, V):
    return f"{field}_V{V:.6g}"


def plan_runs(args):
    Lz = float(args.vars.get("Lz", "69.6e-6"))
    if args.V:
        Vs = [float(v) for v in args.V]
    else:
        g = [float(x) for x in args.gdot] if args.gdot else list(
            np.logspace(math.log10(args.gdot_min), math.log10(args.gdot_max), args.n))
        Vs = [gi * Lz for gi in g]
    runs = []
    for field in args.fields:
        for V in Vs:
            params = dict(args.vars)
            params.update(V=f"{V:.10g}", field=field, mrdir=str(HERE))
            runs.append(dict(run=run_name(field, V), field=field, V=V, Lz=Lz,
                             gamma_dot=V / Lz, params=params))
    return runs


def command(args, run, resume=False):
    cmd = [args.binary, "-in", str(Path(args.deck).resolve()), "-log", "log.liggghts",
           "-screen", "screen.txt"]
    for k, v in run["params"].items():
        cmd += ["-var", k, str(v)]
    if resume:
        cmd += ["-var", "resume", "yes"]
    if args.np > 1:
        cmd = shlex.split(args.mpirun) + ["-np", str(args.np)] + cmd
    return cmd


def write_params(rdir, args, run):
    rdir.mkdir(parents=True, exist_ok=True)
    meta = dict(run=run["run"], field=run["field"], V=run["V"], Lz=run["Lz"],
                gamma_dot=run["gamma_dot"], deck=str(Path(args.deck).resolve()),
                np=args.np, vars=run["params"], command=command(args, run))
    (rdir / "params.json").write_text(json.dumps(meta, indent=1) + "\n")


# ----------------------------------------------------------------- CSV
def csv_row(out, run):
    rdir = out / run["run"]
    row = dict(run=run["run"], field=run["field"], V=f"{run['V']:.6g}", Lz=f"{run['Lz']:.6g}",
               gamma_dot=f"{run['gamma_dot']:.6g}", tau="", tau_err="", n_blocks="",
               t_transient="", status="pending")
    if (rdir / "done").exists():
        try:
            s = steady_stress(rdir / "stress.txt")
        except (OSError, ValueError):
            row["status"] = "failed"
            return row
        if s["n_blocks"] < 2:
            row["status"] = "short"
        else:
            row["status"] = "done"
        row.update(tau=f"{s['tau']:.6g}", tau_err=f"{s['tau_err']:.3g}",
                   n_blocks=str(s["n_blocks"]), t_transient=f"{s['t_transient']:.4g}")
    elif (rdir / "failed").exists():
        row["status"] = "failed"
    return row


def write_csv(out, runs, name="sweep.csv"):
    tmp = out / (name + ".tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CSV_COLUMNS)
        w.writeheader()
        for run in runs:
            w.writerow(csv_row(out, run))
    os.replace(tmp, out / name)   # atomic: a kill never leaves a half CSV
    return out / name


# ----------------------------------------------------------------- diagnosis
TS_WARN = re.compile(r"time-step is ([0-9.]+) % of (rayleigh|hertz) time")


def diagnose(rdir):
    """What LIGGGHTS said about a run: its first ERROR line and the largest time step
    fractions (of the Rayleigh and Hertz times) in its check/timestep/gran warnings and
    errors, with the remedy when the time step is the cause.  {} when there is no log."""
    log = rdir / "log.liggghts"
    if not log.exists():
        return {}
    d = {"error": "", "rayleigh_pct": 0.0, "hertz_pct": 0.0, "hint": ""}
    for line in log.read_text(errors="replace").splitlines():
        for m in TS_WARN.finditer(line):
            key = m.group(2) + "_pct"
            d[key] = max(d[key], float(m.group(1)))
        if line.startswith("ERROR") and not d["error"]:
            d["error"] = line.strip()
    if d["error"] and (TS_WARN.search(d["error"]) or d["rayleigh_pct"] > 100
                       or d["hertz_pct"] > 50):
        d["hint"] = ("the time step is too large for the contacts: reduce -var dt (about 10 % "
                     "of the Rayleigh time is safe) or soften the contacts with -var E")
    return d


def diagnosis_text(d):
    parts = []
    if d.get("error"):
        parts.append(d["error"])
    if d.get("rayleigh_pct", 0) > 0 or d.get("hertz_pct", 0) > 0:
        parts.append(f"time-step warnings: up to {d['rayleigh_pct']:.0f} % of the Rayleigh time, "
                     f"{d['hertz_pct']:.0f} % of the Hertz time")
    if d.get("hint"):
        parts.append("cause: " + d["hint"])
    return "; ".join(parts)


# ----------------------------------------------------------------- local runner
def stale_process(rdir):
    """Kill a liggghts-mr left running in rdir by an interrupted sweep (our own child)."""
    pidf = rdir / "running.pid"
    if not pidf.exists():
        return
    try:
        pid = int(pidf.read_text().split()[0])
        if Path(f"/proc/{pid}").exists() and \
                os.path.realpath(f"/proc/{pid}/cwd") == str(rdir.resolve()):
            os.killpg(pid, signal.SIGKILL)
            time.sleep(0.2)
    except (ValueError, OSError):
        pass
    pidf.unlink(missing_ok=True)


def checkpoint_step(rdir):
    """Newest restart the deck can continue from (periodic restart.N or the one LIGGGHTS
    wrote on SIGTERM), or 0."""
    steps = [0]
    for p in rdir.glob("restart*"):
        m = re.match(r"^restart(?:\.|_forced_liggghts_)(\d+)(?:\.data)?$", p.name)
        if m:
            steps.append(int(m.group(1)))
    return max(steps)


def reset_run(rdir):
    for p in rdir.iterdir():
        if p.name == "params.json":
            continue
        if p.is_dir():
            shutil.rmtree(p)
        else:
            p.unlink()


def expected_steps(run):
    try:
        p = run["params"]
        return max(1, round(float(p.get("t_run", 50e-6)) / float(p.get("dt", 2e-10))))
    except (ValueError, ZeroDivisionError):
        return 0


def progress_of(rdir):
    """Rows in stress.txt (written when the run ends or the buffer fills)."""
    try:
        with open(rdir / "stress.txt") as f:
            return sum(1 for line in f if line[:1] not in "#")
    except OSError:
        return 0


def current_step(rdir):
    """Last thermo step in screen.txt (the decks flush thermo output), or 0."""
    try:
        with open(rdir / "screen.txt", "rb") as f:
            f.seek(0, 2)
            f.seek(max(0, f.tell() - 4096))
            tail = f.read().decode(errors="replace").splitlines()
    except OSError:
        return 0
    for line in reversed(tail):
        parts = line.split()
        if len(parts) > 3 and parts[0].isdigit() and parts[1].isdigit():
            return int(parts[0])
    return 0


def run_local(args, out, runs):
    todo = [r for r in runs if not (out / r["run"] / "done").exists()]
    ndone0 = len(runs) - len(todo)
    print(f"sweep: {len(runs)} runs, {ndone0} already done, {len(todo)} to run, "
          f"{args.jobs} at a time, np {args.np} each; folder {out}", flush=True)
    active = {}
    nfin = ndone0
    stop = {"flag": False}

    def on_signal(signum, frame):
        stop["flag"] = True
    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    last_report = 0.0
    try:
        while (todo or active) and not stop["flag"]:
            while todo and len(active) < args.jobs:
                run = todo.pop(0)
                rdir = out / run["run"]
                stale_process(rdir)
                ckpt = checkpoint_step(rdir) if (rdir / "params.json").exists() else 0
                if ckpt and not (rdir / "failed").exists():
                    print(f"  resume {run['run']} from its checkpoint at step {ckpt}", flush=True)
                else:
                    ckpt = 0
                    write_params(rdir, args, run)
                    reset_run(rdir)
                p = subprocess.Popen(command(args, run, resume=bool(ckpt)), cwd=rdir,
                                     stdout=subprocess.DEVNULL,
                                     stderr=open(rdir / "stderr.txt", "w"),
                                     start_new_session=True)
                (rdir / "running.pid").write_text(f"{p.pid}\n")
                active[p.pid] = (p, run, time.time())
                if not ckpt:
                    print(f"  start {run['run']}", flush=True)
            time.sleep(0.2)
            for pid, (p, run, t0) in list(active.items()):
                rc = p.poll()
                if rc is None:
                    continue
                rdir = out / run["run"]
                dt = time.time() - t0
                (rdir / "running.pid").unlink(missing_ok=True)
                ok = rc == 0 and progress_of(rdir) > 0
                marker = "done" if ok else "failed"
                diag = diagnose(rdir)
                (rdir / marker).write_text(json.dumps(dict(returncode=rc, wall_s=dt,
                                                           **diag)) + "\n")
                del active[pid]
                nfin += 1
                row = csv_row(out, run)
                print(f"[{nfin}/{len(runs)}] {marker} {run['run']} in {dt:.1f} s: tau = "
                      f"{row['tau']} +- {row['tau_err']} Pa", flush=True)
                if not ok or diag.get("rayleigh_pct") or diag.get("hertz_pct"):
                    print("  " + (diagnosis_text(diag) or f"exit code {rc}, no ERROR line in "
                                  f"{rdir / 'log.liggghts'}"), flush=True)
                write_csv(out, runs)
            if active and time.time() - last_report > args.report:
                last_report = time.time()
                parts = []
                for p, run, t0 in active.values():
                    n, N = current_step(out / run["run"]), expected_steps(run)
                    parts.append(f"{run['run']} {100 * n / N:.0f}%" if N else run["run"])
                print("  running: " + ", ".join(parts), flush=True)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        if active:
            print("sweep: interrupted; stopping the active runs (rerun to resume)", flush=True)
            for p, run, t0 in active.values():
                try:
                    os.killpg(p.pid, signal.SIGTERM)
                except OSError:
                    pass
            for p, run, t0 in active.values():
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    os.killpg(p.pid, signal.SIGKILL)
                (out / run["run"] / "running.pid").unlink(missing_ok=True)
    path = write_csv(out, runs)
    print(f"sweep: wrote {path}", flush=True)
    return 1 if stop["flag"] else 0


# ----------------------------------------------------------------- Slurm
def write_slurm(args, out, runs, path):
    lines = ["#!/bin/bash",
             "#SBATCH --job-name=mr_sweep",
             f"#SBATCH --array=0-{len(runs) - 1}",
             f"#SBATCH --ntasks={args.np}",
             f"#SBATCH --time={args.slurm_time}",
             f"#SBATCH --output={out}/slurm-%A_%a.out",
             "# Written by input_decks/sweep.py: one array task per run; each task is one",
             "# mpirun in its run folder, skipped if the folder has a 'done' marker.",
             "# After the array: sweep.py --out OUT --collect (same options) writes sweep.csv.",
             "set -u", "RUNS=("]
    for run in runs:
        lines.append(f"  {shlex.quote(str(out / run['run']))}")
    lines += [")", "CMDS=("]
    for run in runs:
        write_params(out / run["run"], args, run)
        cmd = command(args, run)
        if args.np > 1:       # under Slurm: the allocation decides the ranks
            cmd = shlex.split(args.slurm_mpirun) + cmd[cmd.index(args.binary):]
        lines.append("  " + shlex.quote(" ".join(shlex.quote(c) for c in cmd)))
    lines += [")",
              'DIR="${RUNS[$SLURM_ARRAY_TASK_ID]}"',
              'cd "$DIR" || exit 1',
              '[ -f done ] && { echo "already done: $DIR"; exit 0; }',
              '# a task killed at its time limit (Slurm sends SIGTERM first: LIGGGHTS then',
              '# writes a restart) continues from its newest restart when resubmitted',
              'RESUME=""',
              'if ls restart.* restart_forced_liggghts_*.data >/dev/null 2>&1; then',
              '  echo "resuming $DIR from its last restart"; RESUME="-var resume yes"',
              'else',
              '  find . -mindepth 1 ! -name params.json -delete',
              'fi',
              't0=$(date +%s)',
              'eval "${CMDS[$SLURM_ARRAY_TASK_ID]} $RESUME"',
              'rc=$?',
              'if [ $rc -eq 0 ] && [ -s stress.txt ]; then',
              '  echo "{\\"returncode\\": 0, \\"wall_s\\": $(( $(date +%s) - t0 ))}" > done',
              'else',
              '  echo "{\\"returncode\\": $rc}" > failed',
              'fi',
              'exit $rc', ""]
    Path(path).write_text("\n".join(lines))
    os.chmod(path, 0o755)
    print(f"sweep: wrote Slurm job array {path} ({len(runs)} tasks, {args.np} ranks each); "
          f"submit with: sbatch {path}")


# ----------------------------------------------------------------- main
def parse(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="sweep_out", help="sweep folder (default sweep_out)")
    ap.add_argument("--deck", default=str(HERE / "in.shear_cell"))
    ap.add_argument("--binary", default=default_binary(),
                    help="liggghts-mr (default $MR_LIGGGHTS or build/liggghts-mr)")
    ap.add_argument("--fields", default="on,off", help="comma list of on,off,switch (default on,off)")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--V", nargs="+", help="wall speeds in m/s")
    g.add_argument("--gdot", nargs="+", help="nominal shear rates V/Lz in 1/s")
    ap.add_argument("--gdot-min", type=float, default=1e3)
    ap.add_argument("--gdot-max", type=float, default=1e5)
    ap.add_argument("-n", type=int, default=8, help="number of log-spaced shear rates (default 8)")
    ap.add_argument("--var", action="append", default=[], metavar="NAME=VALUE",
                    help="extra -var for every run (repeatable), e.g. --var t_run=20e-6")
    ap.add_argument("--jobs", type=int, default=1, help="runs at a time (default 1)")
    ap.add_argument("--np", type=int, default=1, help="MPI ranks per run (default 1)")
    ap.add_argument("--mpirun", default="mpirun --allow-run-as-root --oversubscribe")
    ap.add_argument("--report", type=float, default=30.0, help="progress report every s")
    ap.add_argument("--slurm", metavar="FILE", help="write a Slurm job-array script, do not run")
    ap.add_argument("--slurm-time", default="24:00:00")
    ap.add_argument("--slurm-mpirun", default="srun")
    ap.add_argument("--collect", action="store_true", help="only rebuild OUT/sweep.csv")
    ap.add_argument("--list", action="store_true", help="print the planned runs and exit")
    args = ap.parse_args(argv)
    args.fields = [f for f in args.fields.split(",") if f]
    args.vars = {}
    for kv in args.var:
        if "=" not in kv:
            ap.error(f"--var expects NAME=VALUE, got {kv!r}")
        k, v = kv.split("=", 1)
        if k in ("V", "field", "mrdir"):
            ap.error(f"--var {k} is set by the sweep itself")
        args.vars[k] = v
    if args.jobs < 1 or args.np < 1:
        ap.error("--jobs and --np must be >= 1")
    args.binary = resolve_binary(args.binary)
    return args


def main(argv=None):
    args = parse(argv)
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    runs = plan_runs(args)
    names = [r["run"] for r in runs]
    if len(set(names)) != len(names):
        print("sweep: ERROR: two runs share a name (repeated V?)", file=sys.stderr)
        return 2
    (out / "sweep.json").write_text(json.dumps(
        dict(argv=sys.argv[1:] if argv is None else list(argv), runs=names), indent=1) + "\n")
    if args.list:
        for r in runs:
            print(r["run"], " ".join(command(args, r)))
        return 0
    if args.slurm:
        write_slurm(args, out, runs, args.slurm)
        write_csv(out, runs)
        return 0
    if args.collect:
        print(f"sweep: wrote {write_csv(out, runs)}")
        return 0
    if not Path(args.binary).exists():
        print(f"sweep: ERROR: binary {args.binary} not found (set MR_LIGGGHTS or --binary)",
              file=sys.stderr)
        return 2
    return run_local(args, out, runs)


if __name__ == "__main__":
    sys.exit(main())
