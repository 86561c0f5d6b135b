"""pair_style mr/dipole `halo`: with the own halo the pair exchanges the magnetic atoms and
periodic images within reach of each subdomain itself (more ranks: test_halo_ranks.py), so LIGGGHTS' ghost shell stays at contact range.
Checked: the same forces, torques, energy, per-atom energy, virial and per-atom stress as
with LIGGGHTS' ghosts (halo no), serial and on 2 ranks, with a cutoff longer than the
periodic box; that auto takes the halo exactly when it should (fewer ghosts); and the
errors for the combinations it cannot serve."""
import re

import numpy as np
import pytest

from mrtest_util import (data_header, dump_lines, random_spheres, read_dump, rel_err, run_lmp,
                         thermo_blocks, write_data)

BOX = (0.0, 60e-6, 0.0, 20e-6, 0.0, 30e-6)
H = np.array([2000.0, -1000.0, 7958.0])
COLS = "id x y z fx fy fz tqx tqy tqz c_pea c_sa[1] c_sa[2] c_sa[3] c_sa[4] c_sa[5] c_sa[6]"


def _config():
    rng = np.random.default_rng(17)
    radii = np.where(np.arange(120) % 7 == 0, 1.5e-6, 2e-6)
    return random_spheres(rng, 120, BOX, radii, periodic=(True, True, False), gap=0.1e-6)


def _run(tmp_path, name, pair, np_=1, mag="", field=H):
    pos, rad = _config()
    d = tmp_path / name
    d.mkdir()
    write_data(d / "atoms.data", BOX, pos, rad)
    extra = f"processors {np_} 1 1\n" if np_ > 1 else ""
    script = (data_header("atoms.data", boundary="p p f", newton="off", extra=extra)
              + f"fix mag all mr/magnetize field {field[0]!r} {field[1]!r} {field[2]!r} {mag}\n"
              + "pair_style hybrid/overlay gran model hertz tangential history "
              + f"mr/dipole cutoff_factor 12 {pair}\n"
              + "pair_coeff * * gran\npair_coeff * * mr/dipole\n"
              + "compute e all pe pair\ncompute pea all pe/atom pair\n"
              + "compute sa all stress/atom pair\ncompute t all temp\n"
              + "compute p all pressure t virial\n"
              + "thermo_style custom step atoms c_e c_p\nthermo_modify format float %.17g\n"
              + dump_lines(cols=COLS, fmt='"%d' + " %.17g" * (len(COLS.split()) - 1) + '"')
              + "run 0\n")
    run = run_lmp(script, d, np_=np_)
    frame = read_dump(d / "dump.txt")[0][1]
    return run, frame


def _ghosts(run):
    m = re.search(r"Nghost:\s+([0-9.eE+-]+) ave", run.output)
    assert m, run.output[-2000:]
    return float(m.group(1))


@pytest.mark.parametrize("np_", [1, 2])
def test_halo_equals_ghosts(binary, tmp_path, np_, request):
    if np_ == 2 and not request.getfixturevalue("have_mpirun"):
        pytest.skip("mpirun not available")
    ref_run, ref = _run(tmp_path, "ghost", "halo no", np_)
    run, got = _run(tmp_path, "halo", "halo yes", np_)
    assert len(got["id"]) == len(ref["id"]) == len(_config()[0])
    for cols in (("fx", "fy", "fz"), ("tqx", "tqy", "tqz"), ("c_pea",),
                 tuple(f"c_sa[{k}]" for k in range(1, 7))):
        a = np.column_stack([got[c] for c in cols])
        b = np.column_stack([ref[c] for c in cols])
        assert np.any(b != 0.0), cols
        assert rel_err(a, b) < 1e-12, (cols, rel_err(a, b))
    for col in ("e", "p"):
        a, b = thermo_blocks(run.output)[-1][col][0], thermo_blocks(ref_run.output)[-1][col][0]
        assert b != 0.0 and abs(a - b) <= 1e-12 * abs(b), (col, a, b)
    # 24 um cutoff against the 20 um period in y: pairs through several images; and the
    # ghost shell shrank to contact range
    assert _ghosts(run) < 0.5 * _ghosts(ref_run), (_ghosts(run), _ghosts(ref_run))


def test_auto_takes_the_halo_with_every_k_only(binary, tmp_path):
    g_every1 = _ghosts(_run(tmp_path, "e1", "")[0])
    g_every5 = _ghosts(_run(tmp_path, "e5", "every 5")[0])
    g_local = _ghosts(_run(tmp_path, "loc", "every 5", mag="model linear 1.0 mode local")[0])
    g_forced = _ghosts(_run(tmp_path, "no", "every 5 halo no")[0])
    assert g_every5 < 0.5 * g_every1
    assert g_local == g_every1 == g_forced


@pytest.mark.parametrize("pair,mag,msg", [
    ("halo sometimes", "", "halo must be auto, yes or no, got 'sometimes'"),
    ("halo", "", "halo"),
    ("halo yes", "model linear 1.0 mode local",
     "halo yes cannot serve fix mr/magnetize mode local"),
    ("halo_stats often", "", "halo_stats"),
])
def test_bad_halo(binary, tmp_path, pair, mag, msg):
    pos, rad = _config()
    write_data(tmp_path / "atoms.data", BOX, pos, rad)
    script = (data_header("atoms.data", boundary="p p f", newton="off")
              + f"fix mag all mr/magnetize field 0 0 7958 {mag}\n"
              + f"pair_style mr/dipole {pair}\npair_coeff * *\nrun 0\n")
    run = run_lmp(script, tmp_path, check=False)
    assert msg in run.error_message(), run.output[-1500:]


def _approach(tmp_path, name, neigh):
    """Two dipoles side by side (repelling), 5.05 um apart against a 5 um cutoff
    (cutoff_factor 2.5) and a 0.03 um skin, closing at 2 m/s: they enter the cutoff
    after ~60 steps, having moved farther than half the skin since the lists were built."""
    from mrharness import granular_header
    s = granular_header(skin=3e-8, boundary="f f f") + (
        "create_atoms 1 single -2.525e-6 0 0 units box\n"
        "create_atoms 1 single 2.525e-6 0 0 units box\n"
        "set atom * diameter 4e-6 density 7500\n"
        f"neigh_modify {neigh}\n"
        "pair_style mr/dipole cutoff_factor 2.5 halo yes\npair_coeff * *\n"
        "fix mag all mr/magnetize field 0 0 7957.747\n"
        "velocity all set -1.0 0 0 units box\n"
        "group left id 1\nvelocity left set 1.0 0 0 units box\n"
        "variable v1 equal vx[1]\n"
        "fix nve all nve/sphere\ntimestep 2e-10\n"
        "thermo_style custom step v_v1\nthermo_modify format float %.17g\nthermo 100\n"
        "run 400\n")
    return thermo_blocks(run_lmp(s, tmp_path / name).output)[-1]["v1"]


def test_halo_list_follows_moves_without_reneighboring(binary, tmp_path):
    """LIGGGHTS told not to reneighbor (every 1000 check no): the halo list must still be
    rebuilt by its own half-skin check, giving the run of a normally reneighbored one."""
    ref = _approach(tmp_path, "check", "delay 0 every 1 check yes")
    got = _approach(tmp_path, "stale", "delay 1000 every 1000 check no")
    assert ref[0] == 1.0 and ref[-1] < 1.0 - 1e-2   # the repulsion acted (slowed the approach)
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=0)


@pytest.mark.parametrize("select", [
    "neigh_modify exclude type 1 2\n",
    "group big type 1\nneigh_modify exclude group big big\n",
    "hybrid",   # pair_coeff 1 1 and 2 2 for mr/dipole only: no 1-2 dipole pairs
])
def test_halo_honours_exclusions_and_pair_coeff(binary, tmp_path, select):
    """Pairs that LIGGGHTS' lists leave out for the pair (neigh_modify exclude by type or
    group; a hybrid sub-style given only some type pairs) are left out by the own halo
    too: forces and energy equal those of halo no, and differ from the run without the
    selection."""
    pos, rad = _config()
    types = np.where(rad < 1.8e-6, 2, 1)
    out = {}
    for name, pair, sel in (("ghost", "halo no", select), ("halo", "halo yes", select),
                            ("all", "halo yes", "")):
        d = tmp_path / name
        d.mkdir()
        write_data(d / "atoms.data", BOX, pos, rad, types=types, ntypes=2)
        coeff = ("pair_coeff * * gran\npair_coeff 1 1 mr/dipole\npair_coeff 2 2 mr/dipole\n"
                 if sel == "hybrid" else "pair_coeff * * gran\npair_coeff * * mr/dipole\n")
        script = (data_header("atoms.data", boundary="p p f", newton="off", ntypes=2)
                  + (sel if sel != "hybrid" else "")
                  + f"fix mag all mr/magnetize field {H[0]!r} {H[1]!r} {H[2]!r}\n"
                  + "pair_style hybrid/overlay gran model hertz tangential history "
                  + f"mr/dipole cutoff_factor 12 {pair}\n" + coeff
                  + "compute e all pe pair\nthermo_style custom step c_e\n"
                  + "thermo_modify format float %.17g\n"
                  + dump_lines(cols="id type x y z fx fy fz", fmt='"%d %d' + " %.17g" * 6 + '"')
                  + "run 0\n")
        run = run_lmp(script, d)
        fr = read_dump(d / "dump.txt")[0][1]
        out[name] = (np.column_stack([fr[c] for c in ("fx", "fy", "fz")]),
                     thermo_blocks(run.output)[-1]["e"][0])
    (fg, eg), (fh, eh), (fa, ea) = out["ghost"], out["halo"], out["all"]
    assert rel_err(fh, fg) < 1e-12 and abs(eh - eg) <= 1e-12 * abs(eg)
    assert rel_err(fa, fg) > 1e-3    # the selection removed pairs that matter


def test_halo_yes_needs_an_orthogonal_box(binary, tmp_path):
    from mrharness import granular_header
    s = granular_header(boundary="p p f").replace(
        "region          box block -2e-05 2e-05 -2e-05 2e-05 -2e-05 2e-05 units box",
        "region          box prism -2e-05 2e-05 -2e-05 2e-05 -2e-05 2e-05 1e-06 0 0 units box")
    assert "prism" in s
    s += ("create_atoms 1 single 0 0 0 units box\ncreate_atoms 1 single 5e-6 0 0 units box\n"
          "set atom * diameter 4e-6 density 7500\nfix mag all mr/magnetize field 0 0 7958\n"
          "pair_style mr/dipole halo yes\npair_coeff * *\nrun 0\n")
    run = run_lmp(s, tmp_path, check=False)
    assert "halo yes needs an orthogonal box" in run.error_message(), run.output[-1500:]
