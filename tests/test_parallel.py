"""np 1 against np 2 (processors 2 1 1: the domain is cut at the x midplane, and
x is periodic, so many dipole pairs cross a processor boundary and the periodic one):
run 0 forces, torques and moments agree to 1e-12 and with the independent direct sum,
in mode external and mode local; a 1000-step trajectory (hybrid gran + mr/dipole,
mr/faxen, nve/sphere) agrees to round-off growth."""
import numpy as np
import pytest

from mrtest_util import (MU0, data_header, direct_sum, dump_lines, field_matrix, frame_arrays,
                         random_spheres, read_dump, rel_err, run_lmp, write_data)

BOX = (0.0, 60e-6, 0.0, 40e-6, 0.0, 30e-6)
PERIODIC = (True, False, False)
H = np.array([2000.0, -1000.0, 7958.0])


@pytest.fixture(scope="module")
def mpi(have_mpirun):
    if not have_mpirun:
        pytest.skip("mpirun not available")


def _config(n=160, seed=5):
    rng = np.random.default_rng(seed)
    # pairs straddling the processor cut x = 30 um, one well beyond the
    # halved slab of LIGGGHTS' granular comm optimization
    fixed = [(np.array([29.5e-6, 5e-6, 5e-6]), 2e-6), (np.array([30.5e-6, 5e-6, 9.5e-6]), 2e-6),
             (np.array([20.5e-6, 35e-6, 25e-6]), 2e-6), (np.array([30.2e-6, 35e-6, 24e-6]), 2e-6)]
    radii = np.where(np.arange(n - len(fixed)) % 8 == 0, 1.5e-6, 2e-6)
    return random_spheres(rng, n - len(fixed), BOX, radii, periodic=PERIODIC, gap=0.05e-6,
                          fixed=fixed)


def _static(tmp_path, np_, mag, newton, pair=""):
    pos, rad = _config()
    d = tmp_path / f"np{np_}"
    d.mkdir()
    write_data(d / "atoms.data", BOX, pos, rad)
    script = (data_header("atoms.data", boundary="p f f", newton=newton,
                          extra=f"processors {np_} 1 1\n")
              + f"fix mag all mr/magnetize field {H[0]!r} {H[1]!r} {H[2]!r} {mag}\n"
              + f"pair_style mr/dipole {pair}\npair_coeff * *\n"
              + "thermo_style custom step atoms f_mag[1] f_mag[2]\n"
              + "thermo_modify format float %.17g\n"
              + dump_lines() + "run 0\n")
    run = run_lmp(script, d, np_=np_)
    assert "2 by 1 by 1 MPI processor grid" in run.output if np_ == 2 else True
    frame = read_dump(d / "dump.txt")[0][1]
    return pos, rad, frame_arrays(frame)


@pytest.mark.parametrize("mag,newton,pair", [
    ("", "off", ""),
    ("", "on", ""),
    ("", "off", "halo yes"),
    ("", "on", "halo yes"),
    ("model linear 1.0 mode local tolerance 1e-12 max_iter 200 relax 0.8", "off", ""),
    ("model linear 1.0 mode local tolerance 1e-12 max_iter 200 solver anderson", "off", ""),
    ("demag sphere mode local tolerance 1e-10", "on", ""),
])
def test_run0_np1_np2(binary, mpi, tmp_path, mag, newton, pair):
    pos, rad, (x1, m1, f1, t1, r1) = _static(tmp_path, 1, mag, newton, pair)
    _, _, (x2, m2, f2, t2, r2) = _static(tmp_path, 2, mag, newton, pair)
    assert np.array_equal(x1, pos) and np.array_equal(x2, pos)
    assert rel_err(m2, m1) < 1e-12
    assert rel_err(f2, f1) < 1e-12, rel_err(f2, f1)
    # torque scale |m||B|: in mode local the torque is ~0 (a residual-level cancellation)
    _, _, _, B = direct_sum(pos, m1, rad, 6.0, BOX, PERIODIC, Bext=np.tile(MU0 * H, (len(pos), 1)))
    tscale = np.max(np.linalg.norm(m1, axis=1) * np.linalg.norm(B, axis=1))
    assert np.max(np.abs(t2 - t1)) < 1e-12 * tscale, np.max(np.abs(t2 - t1)) / tscale
    # and both against the direct sum over the moments LIGGGHTS used
    n = len(pos)
    Bext = np.tile(MU0 * H, (n, 1))
    for m, f, t in ((m1, f1, t1), (m2, f2, t2)):
        fref, tref, _, B = direct_sum(pos, m, rad, 6.0, BOX, PERIODIC, Bext=Bext)
        assert rel_err(f, fref) < 1e-12
        scale = np.max(np.linalg.norm(m, axis=1) * np.linalg.norm(B, axis=1))
        assert np.max(np.abs(t - tref)) < 1e-12 * scale
    if "local" in mag:
        # the moments really are the local-field ones (not the external ones)
        T = field_matrix(pos, rad, 6.0, BOX, PERIODIC)
        Hloc = H[None, :] + (T @ m2.ravel()).reshape(n, 3)
        cosang = np.einsum("ij,ij->i", m2, Hloc) / (
            np.linalg.norm(m2, axis=1) * np.linalg.norm(Hloc, axis=1))
        assert np.min(cosang) > 1 - 1e-12
        cos_ext = m2 @ H / (np.linalg.norm(m2, axis=1) * np.linalg.norm(H))
        assert np.min(cos_ext) < 1 - 1e-3


TRAJ_BOX = (0.0, 40e-6, 0.0, 26e-6, 0.0, 30e-6)
TRAJ_COLS = "id type radius x y z vx vy vz omegax omegay omegaz"


def _trajectory(tmp_path, np_, pos, rad, mag, H, pair=""):
    d = tmp_path / f"traj{np_}"
    d.mkdir()
    write_data(d / "atoms.data", TRAJ_BOX, pos, rad)
    script = (data_header("atoms.data", boundary="p p f", newton="off",
                          extra=f"processors {np_} 1 1\n", skin=0.5e-6)
              + f"fix mag all mr/magnetize field {H[0]!r} {H[1]!r} {H[2]!r} {mag}\n"
              + f"pair_style hybrid/overlay gran model hertz tangential history mr/dipole {pair}\n"
              + "pair_coeff * * gran\npair_coeff * * mr/dipole\n"
              + "fix integr all nve/sphere\n"
              + "fix drag all mr/faxen viscosity 1e-3 couette zlo 0 zhi 30e-6 "
                "vlo 0.3 0 0 vhi 0 0 0\n"
              + "timestep 2e-10\n"
              + "thermo_style custom step atoms\nthermo 500\n"
              + dump_lines(every=1000, cols=TRAJ_COLS) + "run 1000\n")
    run = run_lmp(script, d, np_=np_)
    frames = read_dump(d / "dump.txt")
    assert [s for s, _ in frames] == [0, 1000]
    return run, frames


@pytest.mark.parametrize("mag,H,pair", [
    ("", H, ""),
    # every 5 takes the own halo (halo auto)
    ("", H, "every 5"),
    # linear iron needs a 100x stronger field for moments (and motion) like the paper's
    ("model linear 1.0 mode local tolerance 1e-10", 100 * H, ""),
])
def test_trajectory_np1_np2(binary, mpi, tmp_path, mag, H, pair):
    """60 spheres 0.1-0.6 um apart in the paper's field attract, collide (Hertz) and
    drift in the Couette flow for 1000 steps of 0.2 ns. The np1 and np2 runs sum
    forces in different orders; the difference must stay at round-off growth:
    positions within 1e-8 of the largest displacement, velocities within 1e-8 of
    the largest velocity."""
    rng = np.random.default_rng(2)
    pos, rad = random_spheres(rng, 60, TRAJ_BOX, np.full(60, 2e-6), periodic=(True, True, False),
                              gap=0.1e-6)
    pos[:, 2] = np.clip(pos[:, 2], 4e-6, 26e-6)   # stay clear of the open z faces
    # (re-checked below: clipping must not create overlaps)
    dd = pos[:, None, :] - pos[None, :, :]
    L = np.array([TRAJ_BOX[1], TRAJ_BOX[3], TRAJ_BOX[5]])
    dd[..., :2] -= L[:2] * np.round(dd[..., :2] / L[:2])
    r = np.linalg.norm(dd, axis=2) + np.eye(60)
    keep = np.ones(60, bool)
    for i in range(60):
        if keep[i]:
            keep[(np.arange(60) > i) & (r[i] < 4.1e-6)] = False
    pos, rad = pos[keep], rad[keep]
    assert len(pos) >= 45

    run1, fr1 = _trajectory(tmp_path, 1, pos, rad, mag, H, pair)
    run2, fr2 = _trajectory(tmp_path, 2, pos, rad, mag, H, pair)
    a0, a1, b1 = fr1[0][1], fr1[1][1], fr2[1][1]
    n = len(pos)
    assert len(a1["id"]) == n and len(b1["id"]) == n    # no atom lost
    X = lambda f: np.column_stack([f[c] for c in ("x", "y", "z")])
    V = lambda f: np.column_stack([f[c] for c in ("vx", "vy", "vz")])
    W = lambda f: np.column_stack([f[c] for c in ("omegax", "omegay", "omegaz")])
    disp = X(a1) - X(a0)
    disp -= np.array([40e-6, 26e-6, 0.0]) * np.round(disp / np.array([40e-6, 26e-6, 1.0]))
    dmax = np.max(np.abs(disp))
    assert dmax > 1e-8   # the particles did move (and collided: see velocities)
    dx = X(b1) - X(a1)
    dx -= np.array([40e-6, 26e-6, 0.0]) * np.round(dx / np.array([40e-6, 26e-6, 1.0]))
    assert np.max(np.abs(dx)) < 1e-8 * dmax, np.max(np.abs(dx)) / dmax
    assert rel_err(V(b1), V(a1)) < 1e-8, rel_err(V(b1), V(a1))
    assert rel_err(W(b1), W(a1)) < 1e-8, rel_err(W(b1), W(a1))
