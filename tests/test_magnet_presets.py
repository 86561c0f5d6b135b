"""The magnetism presets of the shear-cell deck (doc/shear_cell.md, "Magnetism presets"):
`-var magnet paper` (the default, the paper's model) and `-var magnet physical` (mutual
induction, demagnetization, the film's far field, no torque, solver krylov); a -var of its
own overrides a preset's value; an unknown preset is named."""
import math

import numpy as np
import pytest

from mrharness import ROOT, read_dump, run_lmp

DECKS = ROOT / "input_decks"
DECK = (DECKS / "in.shear_cell").read_text()
RP = 2e-6
H = 7957.747
DUMP = ('dump dm mr custom 10 moments.txt id f_mag[1] f_mag[2] f_mag[3]\n'
        'dump_modify dm format "%d %.17g %.17g %.17g" sort id\n')


def cell(tmp, t_run="4e-9", **kw):
    tmp.mkdir(parents=True, exist_ok=True)
    (tmp / "extra.in").write_text(DUMP)
    v = dict(mrdir=str(DECKS), Lx="25e-6", Ly="10e-6", Lz="20e-6", phi="0.1", t_run=t_run,
             nout="10", V="0.1", field="on", extra="extra.in")
    v.update({k: str(x) for k, x in kw.items()})
    return run_lmp(DECK, tmp, variables=v, check=False)


def mean_mz(tmp):
    frame = read_dump(tmp / "moments.txt")[-1][1]
    return float(np.mean(frame["f_mag[3]"]))


def test_physical_preset_runs_and_prints_its_settings(binary, tmp_path):
    r = cell(tmp_path / "physical", magnet="physical")
    assert r.returncode == 0, r.output[-2000:]
    out = r.output
    for line in ["check: -var magnet = physical (allowed: paper physical)",
                 "magnet    = preset physical",
                 "magnetic walls no",
                 "magnetism = mode local, demag sphere, torque no,",
                 "film      = far_field slab (slab: faces zlo 0 zhi 20e-6 m), applied H",
                 "local solve = solver krylov,"]:
        assert line in out, line
    assert not [w for w in r.warnings() if "mr/" in w], r.warnings()
    # demagnetized: M of the order of 3 H (an isolated sphere), raised by the neighbours and
    # the film, far below the paper's M = 0.998 Msat = 1.36e6 A/m
    M = mean_mz(tmp_path / "physical") / (4.0 / 3.0 * math.pi * RP ** 3)
    m_iso = 3.0 * H
    assert 0.9 * m_iso < M < 5.0 * m_iso, M / m_iso
    # the film's term is on: applied H adds Ms (1 + c(z)) > 0 to every local field
    r0 = cell(tmp_path / "none", magnet="physical", far_field="none")
    assert "film      = far_field none (" in r0.output
    assert mean_mz(tmp_path / "physical") > mean_mz(tmp_path / "none")


def test_single_vars_override_the_preset(binary, tmp_path):
    r = cell(tmp_path, t_run="0", magnet="physical", torque="yes", solver="jacobi",
             applied="B", ff_zlo="2.5e-6", ff_zhi="17.5e-6")
    assert r.returncode == 0, r.output[-2000:]
    assert "magnetism = mode local, demag sphere, torque yes," in r.output
    assert ("film      = far_field slab (slab: faces zlo 2.5e-6 zhi 17.5e-6 m), applied B"
            in r.output)
    assert "local solve = solver jacobi," in r.output


def test_paper_preset_is_the_default(binary, tmp_path):
    a = cell(tmp_path / "default")
    b = cell(tmp_path / "paper", magnet="paper")
    assert a.returncode == 0 and b.returncode == 0
    assert "magnetism = mode external, demag none, torque yes," in b.output
    assert "film      = far_field none (slab: faces zlo 0 zhi 20e-6 m), applied H" in b.output
    assert "magnetic walls yes" in b.output
    for f in ("moments.txt", "stress.txt"):
        assert (tmp_path / "default" / f).read_bytes() == (tmp_path / "paper" / f).read_bytes()


@pytest.mark.parametrize("var,value", [("magnet", "realistic"), ("far_field", "sphere")])
def test_unknown_preset_is_named(binary, tmp_path, var, value):
    r = cell(tmp_path, t_run="0", **{var: value})
    assert r.returncode != 0
    assert f"check: -var {var} = {value} (allowed:" in r.output
    assert "Label wasn't found" in r.error_message()
