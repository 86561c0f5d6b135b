"""VTK dumps as LIGGGHTS writes them (issue 11 #1): the deck's custom/vtk frame and its text
dump of the same step give the same box, periodicity, chains and moments."""
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from mrpost import cli
from mrpost import io as mio
from mrpost.chains import analyse_frame

ROOT = Path(__file__).resolve().parents[2]
BINARY = Path(os.environ.get("MR_LIGGGHTS", ROOT / "build" / "liggghts-mr")).resolve()
STEP = 10000


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """The issue's run: 25 um cell, field on, 2 us (10000 steps), dumps every 1000 (~5 s)."""
    pytest.importorskip("vtk")
    if not BINARY.exists():
        pytest.skip(f"no binary {BINARY}")
    d = tmp_path_factory.mktemp("vtkrun")
    deck = ROOT / "input_decks"
    cmd = [str(BINARY), "-in", str(deck / "in.shear_cell"), "-var", "mrdir", str(deck),
           "-var", "V", "0.488", "-var", "field", "on", "-var", "Lx", "25e-6",
           "-var", "t_run", "2e-6", "-var", "ndump", "1000", "-screen", "none"]
    r = subprocess.run(cmd, cwd=d, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert (d / "vtk" / f"mr_{STEP}.vtk").exists() and (d / "dump.mr").exists()
    return d


def _text_frame(d, step):
    got = [f for f in mio.iter_dump(d / "dump.mr") if f.timestep == step]
    assert len(got) == 1
    return got[0]


def _summary(ca):
    s = ca.summary()
    return (s["n_chains"], s["max_size"], s["n_spanning"], ca.sizes.tolist(),
            [round(c.tilt, 3) for c in ca.chains()])


def test_vtk_frame_equals_text_dump(run_dir):
    tf = _text_frame(run_dir, STEP)
    vf = mio.read_vtk(run_dir / "vtk" / f"mr_{STEP}.vtk")
    assert vf.timestep == STEP and vf.natoms == tf.natoms
    # the box from the boundingBox file, the periodicity from the log: as in the text dump
    np.testing.assert_allclose(vf.box, tf.box, rtol=1e-12)
    assert vf.boundary == tf.boundary == ("pp", "ff", "ff")
    np.testing.assert_array_equal(vf.ids, tf.ids)
    # the legacy VTK file is ASCII with 6 significant digits
    np.testing.assert_allclose(vf.positions, tf.positions, rtol=0, atol=1e-5 * 25e-6)
    mt, mv = tf.moments(), vf.moments()             # f_mag[1-3] read as three columns
    assert np.abs(mt).max() > 0
    np.testing.assert_allclose(mv, mt, rtol=0, atol=1e-5 * np.abs(mt).max())
    ct, cv = analyse_frame(tf), analyse_frame(vf)
    assert _summary(cv) == _summary(ct)
    assert ct.summary()["n_chains"] > 1


def test_cli_chains_vtk_equals_text(run_dir, capsys, monkeypatch):
    """The issue's commands: `mrpost chains vtk/mr_10000.vtk` = `mrpost chains dump.mr --start 10`;
    a glob of vtk/*.vtk also holds the boundingBox files, which are skipped."""
    monkeypatch.chdir(run_dir)
    assert cli.main(["-q", "chains", f"vtk/mr_{STEP}.vtk"]) == 0
    out_vtk = capsys.readouterr().out
    assert cli.main(["-q", "chains", "dump.mr", "--start", "10"]) == 0
    assert capsys.readouterr().out == out_vtk
    files = sorted(str(p) for p in Path("vtk").glob("*.vtk"))
    assert any(mio.is_box_file(f) for f in files)
    assert cli.main(["-q", "chains", *files]) == 0
    assert len(capsys.readouterr().out.strip().splitlines()) == 1 + 11   # header + 11 frames


def test_vtk_without_box_or_boundary_is_refused(run_dir, tmp_path):
    src = run_dir / "vtk" / f"mr_{STEP}.vtk"
    lone = tmp_path / "a"
    lone.mkdir()
    shutil.copy(src, lone)
    with pytest.raises(mio.DumpFormatError, match=rf"mr_boundingBox_{STEP}.vtk .* missing"):
        mio.read_vtk(lone / src.name)
    shutil.copy(run_dir / "vtk" / f"mr_boundingBox_{STEP}.vtk", lone)
    with pytest.raises(mio.DumpFormatError, match="periodicity unknown"):
        mio.read_vtk(lone / src.name)
    fr = mio.read_vtk(lone / src.name, boundary="p f f")
    assert fr.periodic == (True, False, False)
    with pytest.raises(ValueError, match="boundary 'p q f'"):
        mio.read_vtk(lone / src.name, boundary="p q f")
    fr2 = mio.read_vtk(run_dir / "vtk" / src.name, boundary="p p p")   # given beats the log
    assert fr2.periodic == (True, True, True)
