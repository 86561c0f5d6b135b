"""Long runs that survive (issue 6) at the level of the shear-cell deck: checkpoints, a stop by
SIGTERM as a scheduler sends it, outputs readable after the stop, and `-var resume yes`
continuing the run so that the stress table has every row exactly once."""
import os
import signal
import subprocess
import time
import warnings

import numpy as np
import pytest

from mrharness import BINARY, ROOT

from mrpost import runner
from mrpost.io import read_ave_time, read_dump, table_segments

DECK = ROOT / "input_decks" / "in.shear_cell"
TINY = dict(Lx="25e-6", Ly="25e-6", Lz="20e-6", phi="0.15", seed="1", V="0.05", nout="500",
            mrdir=str(ROOT / "input_decks"), ndump="5000")


def cmd(**kw):
    c = ["stdbuf", "-oL", str(BINARY), "-in", str(DECK), "-log", "log.liggghts"]
    for k, v in {**TINY, **kw}.items():
        c += ["-var", k, str(v)]
    return c


def run(folder, **kw):
    folder.mkdir(parents=True, exist_ok=True)
    p = subprocess.run(cmd(**kw), cwd=folder, capture_output=True, text=True, errors="replace",
                       timeout=300)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-2000:]
    return p.stdout


def stop_when_written(folder, name, opts, delay=0.0, launcher=()):
    """Start the deck in folder (under `launcher`, e.g. mpirun) and SIGTERM it (the launcher)
    `delay` s after it wrote the file `name`; LIGGGHTS then writes its restart and exits 0
    (output in out1.txt)."""
    folder.mkdir()
    p = subprocess.Popen(list(launcher) + cmd(**opts), cwd=folder,
                         stdout=open(folder / "out1.txt", "w"), stderr=subprocess.STDOUT)
    t0 = time.time()
    while not (folder / name).exists() and p.poll() is None and time.time() - t0 < 120:
        time.sleep(0.01)
    time.sleep(delay)
    assert p.poll() is None, "run ended before it could be stopped"
    p.send_signal(signal.SIGTERM)
    rc = p.wait(timeout=60)
    # LIGGGHTS exits 0; mpirun reports the signal it was sent with exit status 1
    assert rc == (1 if launcher else 0), rc


def table(folder):
    t = read_ave_time(folder / "stress.txt")
    return t.data


def test_sigterm_stop_outputs_readable_and_resume_completes_table(tmp_path):
    opts = dict(field="on", t_run="10e-6", checkpoint="5000")
    ref = tmp_path / "ref"
    run(ref, **opts)
    a = table(ref)
    assert a[-1, 0] == 50000 and np.all(np.diff(a[:, 0]) == 500)

    cut = tmp_path / "cut"
    stop_when_written(cut, "restart.20000", opts)
    out1 = (cut / "out1.txt").read_text(errors="replace")
    assert "SIGINT/SIGTERM caught" in out1
    assert any(f.startswith("restart_forced_liggghts_") for f in os.listdir(cut))

    # what a user has after the stop: the partial table and the dumps read
    part = table(cut)
    assert 20000 <= part[-1, 0] < 50000 and np.all(np.diff(part[:, 0]) == 500)
    frames = read_dump(cut / "dump.mr")
    assert frames and frames[0].natoms > 0
    # a dump cut in the middle of a frame (a kill while writing): frame skipped, warned
    chopped = cut / "dump.chopped"
    data = (cut / "dump.mr").read_bytes()
    chopped.write_bytes(data[:len(data) - 200])
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        short = read_dump(chopped)
    assert len(short) == len(frames) - 1 and any("truncat" in str(x.message) for x in w)

    out2 = run(cut, resume="yes", **opts)
    assert "resumed from restart." in out2
    step = int(out2.split("resumed from restart.")[1].split(":")[0])
    assert 20000 <= step < 50000 and step % 500 == 0
    assert not table_segments(cut / "stress.txt")  # merged at the end
    b = table(cut)
    # every row once, the same steps as the uninterrupted run
    np.testing.assert_array_equal(b[:, 0], a[:, 0])
    # up to the restart the trajectory is the same run, to the digit
    upto = a[:, 0] <= step
    np.testing.assert_array_equal(b[upto], a[upto])
    assert np.all(np.isfinite(b))


def test_resume_continues_deterministic_run(tmp_path):
    """Field off (drag only, no contact): the resumed rows equal the uninterrupted run's to
    the size of the one-step perturbation LIGGGHTS' run setup makes (not bit-equal)."""
    opts = dict(field="off", checkpoint="5000")
    ref = tmp_path / "ref"
    run(ref, t_run="10e-6", **opts)
    half = tmp_path / "half"
    run(half, t_run="5e-6", **opts)            # "stopped" at step 25000 ...
    out = run(half, t_run="10e-6", resume="yes", **opts)  # ... and continued to 50000
    assert "resumed from restart.25000" in out
    a, b = table(ref), table(half)
    np.testing.assert_array_equal(b[:, 0], a[:, 0])
    names = read_ave_time(ref / "stress.txt").names
    drag = names.index("v_Fd_x")
    scale = np.abs(a[:, drag]).max()
    assert scale > 0
    assert np.abs(b[:, drag] - a[:, drag]).max() <= 1e-6 * scale


def test_checkpoint_must_be_multiple_of_nout(tmp_path):
    tmp_path.mkdir(exist_ok=True)
    p = subprocess.run(cmd(field="off", t_run="1e-7", checkpoint="750"), cwd=tmp_path,
                       capture_output=True, text=True, errors="replace", timeout=120)
    assert "checkpoint 750 must be a multiple of -var nout 500" in p.stdout


def test_sigterm_mid_window_without_checkpoints_keeps_every_row(tmp_path):
    """The default: no periodic checkpoints. The SIGTERM restart lands inside a table
    window (an arbitrary step); the resumed run continues from the deck's restart at the
    start of that window (mrpost adopt-restart), so the table has every row once, each a full nout-step
    average, and the rows before the stop are the uninterrupted run's to the digit
    (issue 11, item 2)."""
    opts = dict(field="on", t_run="10e-6")
    ref = tmp_path / "ref"
    run(ref, **opts)
    a = table(ref)
    assert len(a) == 100 and a[-1, 0] == 50000
    cut = tmp_path / "cut"
    stop_when_written(cut, "window_restart.b", opts, delay=0.137)   # somewhere in a window
    forced = [int(f.split("_")[-1].split(".")[0]) for f in os.listdir(cut)
              if f.startswith("restart_forced_liggghts_")]
    assert forced and not any(f.startswith("restart.") for f in os.listdir(cut))
    out2 = run(cut, resume="yes", **opts)
    step = int(out2.split("resumed from restart.")[1].split(":")[0])
    assert step % 500 == 0 and forced[0] - 500 < step <= forced[0], (step, forced)
    if forced[0] % 500:
        assert "set aside" in out2 and (cut / f"restart_forced.{forced[0]}.unused").exists()
    b = table(cut)
    np.testing.assert_array_equal(b[:, 0], a[:, 0])        # every row once
    upto = a[:, 0] <= step
    np.testing.assert_array_equal(b[upto], a[upto])
    assert np.all(np.isfinite(b))


def test_resume_with_nothing_on_a_row_starts_again(tmp_path):
    """Stopped inside the first window (no restart on a row yet): the resume starts the run
    from step 0 instead of continuing from a mid-window state."""
    folder = tmp_path / "r"
    folder.mkdir()
    (folder / "restart_forced_liggghts_137.data").write_bytes(b"x")
    (folder / "stress.seg137.txt").write_text("# stale\n")
    out = run(folder, field="off", t_run="2e-7", nout="500", resume="yes")
    assert "starts again from step 0" in out and "resumed from" not in out
    assert not (folder / "stress.seg137.txt").exists()
    t = table(folder)
    np.testing.assert_array_equal(t[:, 0], [500, 1000])


def test_resume_np2_to_np1_continues_every_column(tmp_path, have_mpirun):
    """Stopped at a checkpoint on 2 ranks, resumed on 1: every column of the table, the bulk
    stress and its parts included, continues the uninterrupted run. Before the restart files
    carried the step's forces, the resumed run started from forces recomputed with full-step
    velocities, and tau_bulk and tau_pv left the straight run by up to 1e-3 of their largest
    value within 1000 steps."""
    if not have_mpirun:
        pytest.skip("mpirun not available")
    # the paper's cell (a contact-rich film: in TINY's the perturbation stays below 1e-5)
    opts = dict(field="on", nout="100", checkpoint="1000", dt="1e-10", Lx="125e-6", Ly="25e-6",
                Lz="69.6e-6", phi="0.28", V="0.488", ndump="0")
    ref = tmp_path / "ref"
    run(ref, t_run="2e-7", **opts)
    cut = tmp_path / "cut"
    cut.mkdir()
    first = subprocess.run(runner.mpirun(2) + cmd(t_run="1e-7", **opts), cwd=cut,
                           capture_output=True, text=True, errors="replace", timeout=300)
    assert first.returncode == 0, first.stdout[-2000:] + first.stderr[-2000:]
    out = run(cut, t_run="2e-7", resume="yes", **opts)
    assert "resumed from restart.1000" in out
    a, b = read_ave_time(ref / "stress.txt"), read_ave_time(cut / "stress.txt")
    np.testing.assert_array_equal(b.data[:, 0], a.data[:, 0])
    after = a.data[:, 0] > 1000
    pv = np.abs(a["v_tau_pv"]).max()
    for k, name in enumerate(a.names):
        # the parts of tau_pv on the scale of the stress they make up (the kinetic part is
        # 1 % of it, a sum of signed products)
        part = name in ("v_tau_kin", "v_tau_con", "v_tau_dip", "v_tau_lub")
        scale = pv if part else np.abs(a.data[:, k]).max()
        d = np.abs(b.data[after, k] - a.data[after, k]).max()
        assert d <= 1e-5 * scale, (name, d / scale)


def _env_without_pythonpath():
    """The environment of a user who runs the deck as the README shows: no PYTHONPATH, so
    the deck's shell-outs see only what their python has installed."""
    return {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}


def test_resume_with_the_default_python_merges_the_table(tmp_path):
    """Issue 21, defect 1: after scripts/setup.sh the deck's default python is the project's
    venv (liggghts-mr predefines mr_python), so a resumed run's rows are merged into
    stress.txt itself (read raw here: mrpost's reader would merge the segments on its own)
    and no stress.seg*.txt is left beside it."""
    folder = tmp_path / "r"
    folder.mkdir()
    env = _env_without_pythonpath()
    opts = dict(TINY, field="off", nout="250", checkpoint="250", ndump="0")
    for t_run, extra in (("1e-7", []), ("2e-7", ["-var", "resume", "yes"])):
        c = [str(BINARY), "-in", str(DECK), "-log", "log.liggghts", "-var", "t_run", t_run]
        for k, v in opts.items():
            c += ["-var", k, str(v)]
        p = subprocess.run(c + extra, cwd=folder, capture_output=True, text=True,
                           errors="replace", timeout=300, env=env)
        assert p.returncode == 0 and "=== done: " in p.stdout, p.stdout[-3000:]
    assert "resumed from restart.500" in p.stdout and "merged 1 resumed segment" in p.stdout
    assert not list(folder.glob("stress.seg*.txt"))
    rows = [ln.split()[0] for ln in (folder / "stress.txt").read_text().splitlines()
            if ln.strip() and not ln.startswith("#")]
    assert rows == ["250", "500", "750", "1000"]


def test_python_without_mrpost_stops_before_the_run(tmp_path):
    """A -var python that cannot import mrpost is an ERROR naming it before anything runs
    (not a failed merge after the run)."""
    env = _env_without_pythonpath()
    p = subprocess.run(cmd(field="off", t_run="1e-7", python="/usr/bin/python3"),
                       cwd=tmp_path, capture_output=True, text=True, errors="replace",
                       timeout=120, env=env)
    assert "ERROR: -var python /usr/bin/python3 cannot run mrpost" in p.stdout, p.stdout
    assert not (tmp_path / "stress.txt").exists() and not (tmp_path / "packing.in").exists()


def test_sigterm_to_mpirun_writes_the_forced_restart(tmp_path, have_mpirun):
    """Issue 21, defect 3: SIGTERM to `mpirun -np 2 liggghts-mr ...` (as a scheduler or a
    user's kill sends it): Open MPI forwards it to the ranks, every rank finishes its step,
    LIGGGHTS writes restart_forced_liggghts_<step>.data, and the resume continues from it
    where it is on a table row (else from the window restart)."""
    if not have_mpirun:
        pytest.skip("mpirun not available")
    opts = dict(field="on", t_run="10e-6", checkpoint="5000")
    cut = tmp_path / "cut"
    stop_when_written(cut, "restart.10000", opts, launcher=runner.mpirun(2))
    out1 = (cut / "out1.txt").read_text(errors="replace")
    assert "SIGINT/SIGTERM caught" in out1 and "Forced restart written" in out1, out1[-2000:]
    forced = [f for f in os.listdir(cut) if f.startswith("restart_forced_liggghts_")]
    assert len(forced) == 1, os.listdir(cut)
    out2 = run(cut, resume="yes", **opts)
    assert "resumed from restart." in out2
    rows = table(cut)[:, 0]
    np.testing.assert_array_equal(rows, np.arange(500, 50001, 500))


def test_sigterm_reaching_one_rank_stops_all_ranks_at_one_step(tmp_path, have_mpirun):
    """The worst case of ranks that catch mpirun's forwarded SIGTERM at different steps: the
    signal reaches one rank only. With LIGGGHTS' own handler that rank alone goes for the
    collective restart write and the run hangs; the deck's fix mr/signals makes all ranks
    act on it at the same step: one forced restart, every rank exits 0."""
    if not have_mpirun:
        pytest.skip("mpirun not available")
    cut = tmp_path / "cut"
    cut.mkdir()
    opts = dict(field="on", t_run="10e-6", checkpoint="5000")
    p = subprocess.Popen(runner.mpirun(2) + cmd(**opts), cwd=cut,
                         stdout=open(cut / "out1.txt", "w"), stderr=subprocess.STDOUT)
    t0 = time.time()
    while not (cut / "restart.10000").exists() and p.poll() is None and time.time() - t0 < 120:
        time.sleep(0.01)
    assert p.poll() is None, "run ended before it could be stopped"
    kids = subprocess.run(["pgrep", "-P", str(p.pid)], capture_output=True,
                          text=True).stdout.split()
    assert len(kids) == 2, kids   # the two ranks (each stdbuf exec'd into liggghts-mr)
    os.kill(int(max(kids, key=int)), signal.SIGTERM)
    try:
        rc = p.wait(timeout=90)
    except subprocess.TimeoutExpired:
        p.kill()
        pytest.fail("the ranks did not stop together (hang)")
    out = (cut / "out1.txt").read_text(errors="replace")
    assert rc == 0, out[-2000:]
    assert "fix mr/signals: all ranks, step" in out and "Forced restart written" in out
    forced = [f for f in os.listdir(cut) if f.startswith("restart_forced_liggghts_")]
    assert len(forced) == 1, os.listdir(cut)
    step = int(forced[0].split("_")[-1].split(".")[0])
    assert 10000 < step < 50000


# full-precision forces and torques of every atom (the deck's dumps have none), one file per run
FORCE_DUMP = """dump dF all custom {every} forces.$(step).txt id fx fy fz tqx tqy tqz
dump_modify dF sort id format "%d %.17g %.17g %.17g %.17g %.17g %.17g"
"""


def _resume_is_the_straight_run(tmp_path, **kw):
    """The deck (small cell, serial) run to step 600 straight, and to 300 then resumed to 600:
    after the restart step the resumed run's forces and torques (full precision, every atom)
    are the straight run's bit for bit, and every column of the stress table too."""
    opts = dict(phi="0.3", nout="100", checkpoint="300", ndump="0", nsample="1",
                extra="forces.in", **kw)
    dt = 2e-10
    folders = {}
    for name in ("ref", "cut"):
        folders[name] = tmp_path / name
        folders[name].mkdir()
        (folders[name] / "forces.in").write_text(FORCE_DUMP.format(every=100))
    run(folders["ref"], t_run=f"{600 * dt:g}", **opts)
    run(folders["cut"], t_run=f"{300 * dt:g}", **opts)
    out = run(folders["cut"], t_run=f"{600 * dt:g}", resume="yes", **opts)
    assert "resumed from restart.300" in out
    ref = {f.timestep: f for f in read_dump(folders["ref"] / "forces.0.txt")}
    resumed = read_dump(folders["cut"] / "forces.300.txt")
    assert [f.timestep for f in resumed] == [300, 400, 500, 600]
    cols = ["fx", "fy", "fz", "tqx", "tqy", "tqz"]
    for f in resumed[1:]:            # the forces the resumed run computed (not its setup's)
        a = np.column_stack([ref[f.timestep][c] for c in cols])
        b = np.column_stack([f[c] for c in cols])
        np.testing.assert_array_equal(f["id"], ref[f.timestep]["id"])
        assert np.abs(a).max() > 0
        np.testing.assert_array_equal(b, a, err_msg=f"step {f.timestep}")
    a, b = read_ave_time(folders["ref"] / "stress.txt"), read_ave_time(folders["cut"] / "stress.txt")
    np.testing.assert_array_equal(b.data, a.data)


def test_resume_keeps_the_sticking_contacts_history(tmp_path):
    """A contact that sticks (its tangential force below friction times the normal force)
    carries its tangential displacement in pair gran's history, which LIGGGHTS copies from its
    neighbour list to the atoms (what a restart file holds) only when the list is rebuilt, at
    the start of a step: a restart written at the end of the step held the history without that
    step's increment. fix mr/faxen copies it again after the forces on a step that writes a
    restart. Before, this resumed run's forces left the uninterrupted run's by 1e-2 (relative,
    an atom's) within 100 steps and tau_bulk by 3e-5 of its largest value (friction 0.5: at the
    deck's 0.03 most contacts slide, and the sliding ones forget the lost increment)."""
    _resume_is_the_straight_run(tmp_path, field="on", friction="0.5", vinit="0.5")


def test_resume_goes_on_from_the_restarts_moments(tmp_path):
    """The physical preset (mode local, solver krylov): a run starts its moments from the
    external field and solves them to the tolerance; resumed at the restart's step, fix
    mr/magnetize goes on from the restart's moments and its warm-start records instead.
    Before, the resumed run's forces left the uninterrupted run's by 1.8e-6 of the largest
    within 100 steps (the solve's tolerance 1e-6), and v_Fd_z, a sum that cancels to
    round-off, by more than its own largest value."""
    _resume_is_the_straight_run(tmp_path, field="on", magnet="physical")
