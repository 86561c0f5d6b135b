"""mrpost.runner: the command line, the binary look-up, running in a folder, log parsing."""
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from mrpost import runner

LOG = """\
LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0)
if "${V} == -1.0e300" then   "print 'ERROR: -var V is required'" "quit"
Step Atoms KinEng v_tau_up CPU
       0      106            0            0            0
     500      106 1.5e-15 12.5 0.1
    1000      106 2.5e-15 13.5 0.2
Loop time of 0.25 on 2 procs for 1000 steps with 106 atoms

Pair  time (%) = 0.125 (50)
Neigh time (%) = 0.025 (10)
Comm  time (%) = 0.05 (20)
Outpt time (%) = 0.01 (4)
Other time (%) = 0.04 (16)

Nlocal:    53 ave 54 max 52 min
Neighs:    812 ave 830 max 794 min
Total # of neighbors = 1624
Neighbor list builds = 7
Step Atoms KinEng v_tau_up CPU
    1000      106 2.5e-15 13.5 0
    1500      106 3.5e-15 14.5 0.1
ERROR: Fix check/timestep/gran (id tsstop): time-step is 236.4 % of rayleigh time (x.cpp:1)
ERROR on proc 1: second (x.cpp:2)
"""


def test_thermo_blocks_and_last():
    b = runner.thermo_blocks(LOG)
    assert len(b) == 2
    np.testing.assert_array_equal(b[0]["Step"], [0, 500, 1000])
    np.testing.assert_array_equal(b[1]["v_tau_up"], [13.5, 14.5])
    assert runner.thermo_last(LOG, "v_tau_up") == 14.5
    assert runner.thermo_last(LOG, "nosuch") is None


def test_last_thermo_step_of_a_growing_log(tmp_path):
    p = tmp_path / "log.liggghts"
    assert runner.last_thermo_step(p) == 0                  # not there yet
    p.write_text(LOG.split("ERROR: Fix")[0] + "    2000      106 1e-15")   # row half written
    assert runner.last_thermo_step(p) == 1500
    # a numeric line that is not under a Step header of its width is not a row
    p.write_text("mrcell_pack.py: 12 3 4 5 6\n")
    assert runner.last_thermo_step(p) == 0


def test_loop_timings():
    t = runner.loop_timings(LOG)
    assert (t["loop"], t["procs"], t["steps"], t["atoms"]) == (0.25, 2, 1000, 106)
    assert t["Pair"] == 0.125 and t["Outpt"] == 0.01 and t["Other"] == 0.04
    assert t["neighs"] == 812 and t["total_neighbors"] == 1624 and t["builds"] == 7
    with pytest.raises(ValueError, match="Loop time"):
        runner.loop_timings("Step\n")


def test_error_lines_skip_echoed_input():
    """An input line echoed to the log that prints an ERROR is not an error."""
    lines = runner.error_lines(LOG)
    assert lines == ["ERROR: Fix check/timestep/gran (id tsstop): time-step is 236.4 % of "
                     "rayleigh time (x.cpp:1)", "ERROR on proc 1: second (x.cpp:2)"]
    assert runner.error_message(LOG).startswith("Fix check/timestep/gran (id tsstop)")
    assert runner.error_message("no ERROR line") == ""
    helper = "shell python mrcell_pack.py\nmrcell_pack.py: ERROR: --phi must be in [0, 0.5)\n"
    assert runner.error_lines(helper) == ["mrcell_pack.py: ERROR: --phi must be in [0, 0.5)"]
    assert runner.error_message(helper) == "--phi must be in [0, 0.5)"
    # stderr first; a crash without an ERROR line is still named
    assert runner.first_error("", "ERROR: in log") == "ERROR: in log"
    assert runner.first_error("ERROR: in stderr", "ERROR: in log") == "ERROR: in stderr"
    crash = "[host:1] *** An error occurred in MPI_Init\nPrimary job terminated: MPI_ABORT was invoked"
    assert "MPI_ABORT" in runner.first_error(crash, "")
    assert runner.first_error("", "") == ""


def test_command_line(monkeypatch):
    cmd = runner.liggghts_command("/b/lmp", "in.x", {"V": 0.5, "field": "on"}, screen="none")
    assert cmd == ["/b/lmp", "-in", "in.x", "-log", "log.liggghts", "-screen", "none",
                   "-var", "V", "0.5", "-var", "field", "on"]
    monkeypatch.setattr(os, "geteuid", lambda: 0)
    par = runner.liggghts_command("/b/lmp", "in.x", np_=3, line_buffered=True)
    assert par[:6] == ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", "3", "stdbuf"]
    monkeypatch.setattr(os, "geteuid", lambda: 1000)
    assert "--allow-run-as-root" not in runner.mpirun(2)
    assert runner.mpirun(2, ["srun"]) == ["srun", "-np", "2"]


def test_binary_lookup(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert runner.resolve_binary("build/lmp") == str(tmp_path / "build" / "lmp")
    assert Path(runner.find_binary("sh")).is_absolute()                 # PATH look-up
    with pytest.raises(runner.BinaryNotFound, match="on PATH"):
        runner.find_binary("no-such-binary-xyz")
    with pytest.raises(runner.BinaryNotFound, match="at that path"):
        runner.find_binary("./no-such-binary-xyz")
    monkeypatch.setenv("MR_LIGGGHTS", "rel/liggghts-mr")
    assert runner.default_binary() == str(tmp_path / "rel" / "liggghts-mr")


def test_run_in_a_folder(tmp_path):
    py = sys.executable
    r = runner.run([py, "-c", "import sys; print('out'); print('ERROR: bad', file=sys.stderr);"
                    "open('log.liggghts','w').write('ERROR: logged\\n'); sys.exit(3)"],
                   tmp_path / "a", stdout="stdout.txt", stderr="stderr.txt")
    assert r.returncode == 3 and r.stdout == "out\n" and r.stderr == "ERROR: bad\n"
    assert (tmp_path / "a" / "stderr.txt").read_text() == "ERROR: bad\n"
    assert r.error() == "ERROR: bad" and r.log_text() == "ERROR: logged\n"
    r = runner.run([py, "-c", "print('x')"], tmp_path / "b")          # captured
    assert r.returncode == 0 and r.stdout == "x\n" and not r.timed_out
    r = runner.run([py, "-c", "import time; time.sleep(30)"], tmp_path / "c", timeout=0.5)
    assert r.timed_out and r.returncode != 0 and r.wall_s < 10
    p = runner.start([py, "-c", "print('bg')"], tmp_path / "d")
    assert p.wait(timeout=30) == 0
    assert (tmp_path / "d" / "stdout.txt").read_text() == "bg\n"
