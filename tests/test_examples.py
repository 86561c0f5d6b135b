"""The examples run as documented (README) and give the physics they promise."""
import math
import re

from mrharness import ROOT, run_lmp

from mrpost import runner


def test_two_particles_rest_at_the_hertz_overlap(tmp_path):
    run = run_lmp((ROOT / "examples" / "in.two_particles").read_text(), tmp_path)
    gap = float(re.search(r"final surface gap (\S+) m", run.output).group(1))
    # closed form: the dipole force at contact (the pair evaluates at R_i + R_j once the
    # spheres overlap) balanced by Hertz, F = 4/3 E* sqrt(R*) d^1.5
    R, E, nu = 2e-6, 200e9, 0.29
    m = 0.998 * 1.273e6 * 4 / 3 * math.pi * R ** 3          # M/Ms = 0.998 at the paper's field
    F = 6e-7 * m ** 2 / (2 * R) ** 4
    Estar, Rstar = E / (2 * (1 - nu ** 2)), R / 2
    d = (3 * F / (4 * Estar * math.sqrt(Rstar))) ** (2 / 3)
    assert abs(-gap - d) < 2e-3 * d, (gap, d)
    th = run.thermo()
    assert th["Atoms"][-1] == 2 and th["KinEng"][-1] < 1e-30


def test_two_particles_leaves_only_the_log(binary, tmp_path):
    """The README runs the example from the repository root: it must leave nothing there
    but log.liggghts (ignored by git); the dump only on request (issue 11, item 11)."""
    deck = ROOT / "examples" / "in.two_particles"
    for folder, extra, expected in ((tmp_path / "a", {}, {"log.liggghts"}),
                                    (tmp_path / "b", {"dump": "yes"},
                                     {"log.liggghts", "dump.two_particles"})):
        cmd = runner.liggghts_command(binary, deck, extra)
        r = runner.run(cmd, folder, timeout=300)
        assert r.returncode == 0, r.output[-2000:]
        assert {p.name for p in folder.iterdir()} == expected
