"""pair_style mr/dipole `halo yes` on many ranks: the staged exchange (mr_halo_exchange.h)
gives every rank the magnetic atoms and periodic images within reach of its subdomain.
Checked: forces, torques, per-atom energy and stress, energy and pressure at np 3, 4 and 8
(grids 3x1x1, 2x2x1, 2x2x2, oversubscribed) equal those of LIGGGHTS' ghosts (halo no) in
serial to 1e-12, with a 24 um cutoff longer than the subdomains and the 20 um period, with
two radii and with radii varying 3x; a 1000-step trajectory at np 4 follows the serial one
to round-off; the halo_stats counts equal a numpy count of the images within reach of each
subdomain, and at np 8 a rank receives at most 1/3 of what the all-gather sent it."""
import numpy as np
import pytest
from mrpost import runner

from mrtest_util import (data_header, dump_lines, random_spheres, read_dump, rel_err, run_lmp,
                         thermo_blocks, write_data)

BOX = (0.0, 60e-6, 0.0, 20e-6, 0.0, 30e-6)
H = np.array([2000.0, -1000.0, 7958.0])
COLS = "id x y z fx fy fz tqx tqy tqz c_pea c_sa[1] c_sa[2] c_sa[3] c_sa[4] c_sa[5] c_sa[6]"
GRID = {1: "1 1 1", 3: "3 1 1", 4: "2 2 1", 8: "2 2 2"}


def halo_stats(output):
    st = runner.halo_stats(output)
    assert st, output[-2000:]
    return st


def _config(kind):
    rng = np.random.default_rng(17)
    if kind == "two":
        radii = np.where(np.arange(120) % 7 == 0, 1.5e-6, 2e-6)
    else:  # polydisperse: 1 to 3 um
        radii = 1e-6 * (1.0 + 2.0 * rng.random(70))
    return random_spheres(rng, len(radii), BOX, radii, periodic=(True, True, False), gap=0.1e-6)


def _script(np_, pair, steps=0, extra_out="", skin=1e-6):
    return (data_header("atoms.data", boundary="p p f", newton="off", skin=skin,
                        extra=f"processors {GRID[np_]}\n")
            + f"fix mag all mr/magnetize field {H[0]!r} {H[1]!r} {H[2]!r}\n"
            + "pair_style hybrid/overlay gran model hertz tangential history "
            + f"mr/dipole {pair}\n"
            + "pair_coeff * * gran\npair_coeff * * mr/dipole\n" + extra_out
            + f"run {steps}\n")


def _static(tmp_path, name, kind, pair, np_):
    pos, rad = _config(kind)
    d = tmp_path / name
    d.mkdir()
    write_data(d / "atoms.data", BOX, pos, rad)
    out = ("compute e all pe pair\ncompute pea all pe/atom pair\n"
           "compute sa all stress/atom pair\ncompute t all temp\n"
           "compute p all pressure t virial\n"
           "thermo_style custom step atoms c_e c_p\nthermo_modify format float %.17g\n"
           + dump_lines(cols=COLS, fmt='"%d' + " %.17g" * (len(COLS.split()) - 1) + '"'))
    run = run_lmp(_script(np_, "cutoff_factor 12 " + pair, 0, out), d, np_=np_)
    return run, read_dump(d / "dump.txt")[0][1]


@pytest.mark.parametrize("kind", ["two", "poly"])
def test_halo_on_many_ranks_equals_serial_ghosts(binary, tmp_path, kind, request):
    if not request.getfixturevalue("have_mpirun"):
        pytest.skip("mpirun not available")
    ref_run, ref = _static(tmp_path, "ghost", kind, "halo no", 1)
    for np_ in (3, 4, 8):
        run, got = _static(tmp_path, f"halo{np_}", kind, "halo yes halo_stats yes", np_)
        assert len(got["id"]) == len(ref["id"]) == len(_config(kind)[0])
        for cols in (("fx", "fy", "fz"), ("tqx", "tqy", "tqz"), ("c_pea",),
                     tuple(f"c_sa[{k}]" for k in range(1, 7))):
            a = np.column_stack([got[c] for c in cols])
            b = np.column_stack([ref[c] for c in cols])
            assert np.any(b != 0.0), cols
            assert rel_err(a, b) < 1e-12, (np_, cols, rel_err(a, b))
        for col in ("e", "p"):
            a, b = thermo_blocks(run.output)[-1][col][0], thermo_blocks(ref_run.output)[-1][col][0]
            assert b != 0.0 and abs(a - b) <= 1e-12 * abs(b), (np_, col, a, b)
        st = halo_stats(run.output)
        assert st["ranks"] == np_ and st["records"] == len(ref["id"]) and st["builds"] == 1


def test_trajectory_np4_follows_serial(binary, tmp_path, request):
    """1000 steps of 300 spheres at 2 m/s under the field (every 5: lists reused between
    rebuilds, records resent; a 0.2 um skin: several rebuilds); positions at np 4
    against serial."""
    if not request.getfixturevalue("have_mpirun"):
        pytest.skip("mpirun not available")
    rng = np.random.default_rng(5)
    box = (0.0, 80e-6, 0.0, 80e-6, 0.0, 40e-6)
    pos, rad = random_spheres(rng, 300, box, np.full(300, 2e-6), periodic=(True, True, False),
                              gap=0.3e-6)
    vel = rng.normal(0.0, 2.0, (300, 3))
    out = {}
    for np_ in (1, 4):
        d = tmp_path / f"np{np_}"
        d.mkdir()
        write_data(d / "atoms.data", box, pos, rad, vel=vel)
        extra = ("fix nve all nve/sphere\ntimestep 2e-10\n"
                 "thermo 1000\nthermo_style custom step atoms\n"
                 + dump_lines(cols="id x y z", fmt='"%d %.17g %.17g %.17g"', every=1000))
        script = _script(np_, "cutoff_factor 8 every 5 halo yes halo_stats yes", 1000, extra,
                         skin=0.2e-6)
        run = run_lmp(script, d, np_=np_)
        frames = read_dump(d / "dump.txt")
        assert frames[-1][0] == 1000
        x0 = frames[0][1]
        x1 = frames[-1][1]
        out[np_] = (np.column_stack([x1[c] for c in "xyz"]),
                    np.column_stack([x0[c] for c in "xyz"]), halo_stats(run.output))
    (x1, x0, st1), (x4, _, st4) = out[1], out[4]
    moved = np.max(np.linalg.norm(x1 - x0, axis=1))
    assert moved > 0.1e-6, moved   # the dipoles did move the spheres
    assert np.max(np.abs(x4 - x1)) < 1e-9 * moved, (np.max(np.abs(x4 - x1)), moved)
    # every 5th step and after each reneighboring; lists rebuilt only on some of them
    assert st4["exchanges"] >= 201 and 1 < st4["builds"] < st4["exchanges"], st4
    assert (st1["exchanges"], st1["builds"]) == (st4["exchanges"], st4["builds"])


def _lattice():
    """8192 spheres of 2 um on a jittered 5 um lattice, 160 x 160 x 40 um."""
    rng = np.random.default_rng(3)
    g = np.stack(np.meshgrid(np.arange(32), np.arange(32), np.arange(8), indexing="ij"), -1)
    pos = (g.reshape(-1, 3) + 0.5) * 5e-6 + rng.uniform(-0.4e-6, 0.4e-6, (8192, 3))
    return (0.0, 160e-6, 0.0, 160e-6, 0.0, 40e-6), pos, np.full(len(pos), 2e-6)


def _images_within(pos, lo, hi, reach, box, periodic):
    """Number of images (shifts over periodic dims) of the positions within reach of
    [lo, hi): the records a rank holds after the exchange."""
    L = np.array(box[1::2]) - np.array(box[0::2])
    n = 1
    for d in range(3):
        c = pos[:, d]
        if periodic[d]:
            shifts = np.arange(-3, 4)[None, :] * L[d]
            inside = (c[:, None] + shifts >= lo[d] - reach) & (c[:, None] + shifts < hi[d] + reach)
        else:
            inside = ((c >= lo[d] - reach) & (c < hi[d] + reach))[:, None]
        n = n * inside.sum(axis=1) if d else inside.sum(axis=1)
    return int(n.sum())


@pytest.mark.parametrize("np_", [1, 8])
def test_halo_counts(binary, tmp_path, np_, request):
    if np_ > 1 and not request.getfixturevalue("have_mpirun"):
        pytest.skip("mpirun not available")
    box, pos, rad = _lattice()
    write_data(tmp_path / "atoms.data", box, pos, rad)
    run = run_lmp(_script(np_, "cutoff_factor 4 halo yes halo_stats yes"), tmp_path, np_=np_)
    st = halo_stats(run.output)
    # reach: cutoff 4 x 2 um + skin 1 um; LIGGGHTS' grid 2 x 2 x 2
    reach, grid = 9e-6, [int(v) for v in GRID[np_].split()]
    L = np.array(box[1::2])
    held = []
    for ix in range(grid[0]):
        for iy in range(grid[1]):
            for iz in range(grid[2]):
                lo = np.array([ix, iy, iz]) * L / grid
                held.append(_images_within(pos, lo, lo + L / grid, reach, box, (1, 1, 0)))
    rec = 96.0   # bytes of a record (mr_halo_exchange.h)
    assert st["records"] == len(pos) and st["exchanges"] == 1
    assert st["held_max"] == max(held) and st["held_mean"] == pytest.approx(np.mean(held))
    # what a rank holds beyond its own records came in: bytes = records x record size (from
    # other ranks; serial: copies to itself, not counted)
    want = rec * (np.mean(held) - len(pos) / np_) if np_ > 1 else 0.0
    assert st["recv_mean"] == pytest.approx(want)
    assert st["sent_mean"] == pytest.approx(st["recv_mean"])
    assert st["allgather_max"] == 72.0 * (len(pos) - len(pos) / np_)
    if np_ == 8:
        assert st["recv_max"] <= st["allgather_max"] / 3.0, st
        assert st["mem_max"] < 0.5 * st["records"] * rec * 3, st
