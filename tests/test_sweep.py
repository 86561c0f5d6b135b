"""input_decks/sweep.py: steady-state detection, resume after a kill, Slurm script."""
import csv
import json
import re
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from mrharness import BINARY, ROOT

DECKS = ROOT / "input_decks"
sys.path.insert(0, str(DECKS))
import sweep  # noqa: E402

PY = "/usr/bin/python3"
TINY = ["--var=Lx=25e-6", "--var=Ly=10e-6", "--var=Lz=20e-6", "--var=phi=0.1",
        "--var=nout=200"]


def read_csv(p):
    with open(p) as f:
        return list(csv.DictReader(f))


def test_mser_and_blocks_on_synthetic_series():
    rng = np.random.default_rng(5)
    n, tau, true = 400, 40.0, 3.0
    i = np.arange(n)
    x = true + 50.0 * np.exp(-i / tau) + rng.normal(0, 1.0, n)
    cut = sweep.mser_cut(x)
    assert 2 * tau <= cut <= 8 * tau               # the transient (50 e^{-i/40}) is dropped
    mean, err, nb = sweep.block_average(x[cut:])
    assert nb == 10
    assert abs(mean - true) < 4 * err
    assert 0.5 / np.sqrt(n - cut) < err < 3.0 / np.sqrt(n - cut)   # sigma/sqrt(N), white noise
    s = sweep.steady_stress({"v_tau_up": x, "v_time": i * 1e-7})
    assert s["cut"] == cut and np.isclose(s["t_transient"], cut * 1e-7)


def sweep_cmd(out, *extra):
    return [PY, str(DECKS / "sweep.py"), "--out", str(out), "--binary", str(BINARY), *TINY,
            *extra]


def test_sweep_resumes_after_kill(binary, tmp_path):
    out = tmp_path / "sw"
    # 4 field-off runs of ~1-2 s each, one at a time
    args = sweep_cmd(out, "--fields", "off", "--gdot", "1e3", "3e3", "1e4", "3e4",
                     "--var=t_run=16e-6", "--jobs", "1", "--report", "0.5")
    p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                         start_new_session=True)
    t0 = time.time()
    while time.time() - t0 < 120:
        dones = list(out.glob("*/done"))
        running = [d for d in out.glob("*/running.pid") if not (d.parent / "done").exists()]
        if dones and running:
            break
        time.sleep(0.05)
    assert dones and running, "sweep did not get going"
    p.send_signal(signal.SIGKILL)                  # no chance to clean up
    p.wait()
    first = {d.parent.name: d.stat().st_mtime_ns for d in out.glob("*/done")}
    killed_run = running[0].parent.name
    assert killed_run not in first
    r = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    assert f"{len(first)} already done" in r.stdout
    rows = read_csv(out / "sweep.csv")
    assert [row["run"] for row in rows] == [f"off_V{g * 20e-6:.6g}" for g in (1e3, 3e3, 1e4, 3e4)]
    assert len({row["run"] for row in rows}) == 4
    assert all(row["status"] == "done" for row in rows), rows
    assert list(rows[0]) == sweep.CSV_COLUMNS
    for name, mtime in first.items():                    # finished runs were not redone
        assert (out / name / "done").stat().st_mtime_ns == mtime
    for row in rows:
        assert np.isclose(float(row["gamma_dot"]), float(row["V"]) / 20e-6, rtol=1e-5)
        js = json.loads((out / row["run"] / "params.json").read_text())
        assert js["vars"]["field"] == "off" and float(js["vars"]["V"]) == float(row["V"])
    # the killed run was restarted from scratch: its table covers the whole run once
    t = sweep.read_table(out / killed_run / "stress.txt")
    assert len(t["TimeStep"]) == 400 and np.all(np.diff(t["TimeStep"]) == 200)


def test_slurm_script(binary, tmp_path):
    out = tmp_path / "sl"
    script = tmp_path / "sweep.sbatch"
    r = subprocess.run(sweep_cmd(out, "--slurm", str(script), "--np", "2",
                                 "--var=t_run=2e-7"), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    text = script.read_text()
    subprocess.run(["bash", "-n", str(script)], check=True)
    assert "#SBATCH --array=0-15" in text and "#SBATCH --ntasks=2" in text
    cmds = [l for l in text.splitlines() if l.startswith("  '") and "-in" in l]
    assert len(cmds) == 16
    assert all(c.lstrip(" '").startswith("srun ") for c in cmds)
    Vs = sorted({float(c.split("-var V ")[1].split()[0]) for c in cmds})
    g = np.array(Vs) / 20e-6                    # Lz of TINY
    assert len(Vs) == 8 and np.isclose(g[0], 1e3) and np.isclose(g[-1], 1e5)
    assert sum("-var field on" in c for c in cmds) == 8
    assert sum("-var field off" in c for c in cmds) == 8
    assert len(read_csv(out / "sweep.csv")) == 16
    # run task 3 here, with srun replaced by a direct call (1 rank)
    fake = tmp_path / "bin"
    fake.mkdir()
    (fake / "srun").write_text('#!/bin/bash\nexec "$@"\n')
    (fake / "srun").chmod(0o755)
    env = dict(os.environ, SLURM_ARRAY_TASK_ID="3", PATH=f"{fake}:{os.environ['PATH']}")
    subprocess.run(["bash", str(script)], env=env, check=True, capture_output=True, timeout=120)
    run3 = [l.strip() for l in text.split("RUNS=(")[1].split(")")[0].splitlines() if l.strip()][3]
    run3 = Path(run3.strip("'"))
    assert (run3 / "done").exists() and (run3 / "stress.txt").exists()
    r = subprocess.run(sweep_cmd(out, "--collect", "--np", "2", "--var=t_run=2e-7"),
                       capture_output=True, text=True)
    rows = {row["run"]: row for row in read_csv(out / "sweep.csv")}
    assert rows[run3.name]["status"] == "done" and len(rows) == 16


def test_interrupted_sweep_continues_runs_from_checkpoints(binary, tmp_path):
    """SIGINT to the sweep: it stops its run with SIGTERM (LIGGGHTS writes a restart); the
    next call continues that run from its newest restart, says so, and the run's table
    ends up with every row exactly once."""
    out = tmp_path / "sw"
    args = sweep_cmd(out, "--fields", "off", "--gdot", "1e3", "--var=t_run=16e-6",
                     "--var=checkpoint=10000", "--jobs", "1", "--report", "0.5")
    p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    rdir = out / f"off_V{1e3 * 20e-6:.6g}"
    t0 = time.time()
    while not (rdir / "restart.20000").exists() and time.time() - t0 < 120:
        time.sleep(0.02)
    assert (rdir / "restart.20000").exists(), "run did not get going"
    p.send_signal(signal.SIGINT)
    first = p.communicate(timeout=120)[0]
    assert "interrupted" in first and not (rdir / "done").exists()
    r = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    m = re.search(r"resume (\S+) from its checkpoint at step (\d+)", r.stdout)
    assert m and m.group(1) == rdir.name and int(m.group(2)) >= 20000, r.stdout
    t = sweep.read_table(rdir / "stress.txt")
    assert len(t["TimeStep"]) == 400 and np.all(np.diff(t["TimeStep"]) == 200)
    assert read_csv(out / "sweep.csv")[0]["status"] == "done"


def test_sweep_surfaces_the_time_step_error(binary, tmp_path):
    """A run whose time step is above the Rayleigh time is stopped by the deck's
    `check/timestep/gran ... error yes` at step 100; the sweep prints LIGGGHTS' ERROR,
    the time-step fractions and the remedy, and keeps them in the run's `failed` marker."""
    out = tmp_path / "ts"
    r = subprocess.run(sweep_cmd(out, "--fields", "on", "--gdot", "1e4", "--var=dt=5e-9",
                                 "--var=t_run=2e-6", "--var=nout=50", "--jobs", "1"),
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    assert re.search(r"failed on_V\S+ in", r.stdout), r.stdout
    assert re.search(r"ERROR: Fix check/timestep/gran \(id tsstop\): time-step is "
                     r"2[0-9][0-9]\.\d+ % of rayleigh time", r.stdout), r.stdout
    assert "cause: the time step is too large for the contacts: reduce -var dt" in r.stdout
    run = next(out.glob("on_V*"))
    marker = json.loads((run / "failed").read_text())
    assert marker["returncode"] != 0 and 200 < marker["rayleigh_pct"] < 300
    assert "reduce -var dt" in marker["hint"]
    # stopped at the first check (step 100), long before the particles could leave the box
    log = (run / "log.liggghts").read_text(errors="replace")   # LIGGGHTS may print junk after an ERROR
    assert "Lost atoms" not in log and "Atom types must start" not in log
    assert read_csv(out / "sweep.csv")[0]["status"] == "failed"


def test_diagnose_reads_warnings_without_error(tmp_path):
    """A run that only warned: the largest fractions are read, no cause is claimed."""
    (tmp_path / "log.liggghts").write_text(
        "WARNING: time-step is 23.500000 % of rayleigh time (x.cpp:1)\n"
        "WARNING: time-step is 31.250000 % of rayleigh time (x.cpp:1)\n"
        "WARNING: time-step is 4.000000 % of hertz time (x.cpp:1)\n")
    d = sweep.diagnose(tmp_path)
    assert d["rayleigh_pct"] == 31.25 and d["hertz_pct"] == 4.0
    assert d["error"] == "" and d["hint"] == ""
    assert "31 % of the Rayleigh time" in sweep.diagnosis_text(d)


def test_relative_binary_is_made_absolute(tmp_path, monkeypatch):
    """Each run starts in its own folder: a relative --binary must not break it."""
    monkeypatch.chdir(tmp_path)
    a = sweep.parse(["--out", "s", "--binary", "build/liggghts-mr"])
    assert a.binary == str(tmp_path / "build" / "liggghts-mr")
    assert sweep.parse(["--out", "s", "--binary", "liggghts"]).binary == "liggghts"   # on PATH
