"""fix mr/magnetize mode local: the self-consistent moments of a chain of 10 touching
spheres and of a random 28 % box, checked against an independent numpy solution.

Linear model: a dense solve of m_i = chi_eff V_i (H_ext + sum_j T_ij m_j) with the
guarded dipole field (evaluated at max(r, R_i + R_j)) within the pair cutoff; the
moments must match it to the iteration's tolerance,
|dm| <= ||(1 - diag(chi V) T)^-1|| x residual, and the residual the fix reports must be
that of the moments it kept. Nonlinear three-domain curve: the moments must satisfy
m_i = M(|H_i|) V_i H_i/|H_i| (curve written here from doc/model.md §5) to the
reported residual.
In both, the moments lie along the local field, so the pair's magnetic torque
m_i x B_i (B_ext included) vanishes to the tolerance, unlike in mode external."""
import numpy as np
import pytest
from scipy.optimize import brentq

from mrtest_util import (MU0, data_header, dump_lines, field_matrix, frame_arrays,
                         random_spheres, read_dump, rel_err, run_lmp, thermo_blocks,
                         three_domain_M, write_data)

R = 2e-6
CHAIN_BOX = (-20e-6, 20e-6, -20e-6, 20e-6, -25e-6, 25e-6)
BOX28 = (0.0, 30e-6, 0.0, 24e-6, 0.0, 20e-6)   # 120 spheres of 2 um: 27.9 %


def _chain():
    return np.array([[0.0, 0.0, -18e-6 + 2 * R * k] for k in range(10)]), np.full(10, R)


def _box28():
    rng = np.random.default_rng(11)
    pos, rad = random_spheres(rng, 120, BOX28, np.full(120, R), periodic=(True, False, False))
    vf = np.sum(4.0 / 3.0 * np.pi * rad ** 3) / np.prod(np.diff(np.reshape(BOX28, (3, 2))))
    assert 0.275 < vf < 0.285
    return pos, rad


CASES = {
    "chain": (_chain, CHAIN_BOX, "f f f", (False, False, False)),
    "box28": (_box28, BOX28, "p f f", (True, False, False)),
}


def _script(boundary, H, magopts, newton="off", before="", moving="", run="run 0"):
    """mode local on atoms.data with pair mr/dipole, sweeps and residual as thermo, a dump."""
    return (data_header("atoms.data", boundary=boundary, newton=newton) + before
            + f"fix mag all mr/magnetize field {H[0]} {H[1]} {H[2]} mode local {magopts}\n"
            + "pair_style mr/dipole\npair_coeff * *\n" + moving
            + "thermo_style custom step f_mag[1] f_mag[2] f_mag[6]\n"
            + "thermo_modify format float %.17g\n"
            + dump_lines() + run + "\n")


def _run(tmp_path, case, H, magopts, newton="off"):
    make, box, boundary, periodic = CASES[case]
    pos, rad = make()
    write_data(tmp_path / "atoms.data", box, pos, rad)
    run = run_lmp(_script(boundary, H, magopts, newton), tmp_path)
    th = thermo_blocks(run.output)[-1]
    frame = read_dump(tmp_path / "dump.txt")[0][1]
    x, m, f, t, r = frame_arrays(frame)
    assert np.array_equal(x, pos) and np.array_equal(r, rad)
    return run, th, x, m, t, rad, box, periodic


def _check_converged(run, th, tol, max_iter):
    iters, res, bad = th["mag[1]"][0], th["mag[2]"][0], th["mag[6]"][0]
    assert 1 < iters < max_iter, iters
    assert 0 < res < tol, res
    assert bad == 0
    assert not [w for w in run.warnings() if "mr/magnetize" in w]
    return res


def _check_torque(m, t, Hloc, res):
    """The pair's torque equals m x mu0 H_i (H_i from the dumped moments, computed
    here) and is ~0 relative to |m| |B|."""
    B = MU0 * Hloc
    scale = np.linalg.norm(m, axis=1) * np.linalg.norm(B, axis=1)
    tref = np.cross(m, B)
    assert np.max(np.abs(t - tref)) < 1e-12 * scale.max()
    rel = np.linalg.norm(t, axis=1) / scale
    assert rel.max() < 100 * res, (rel.max(), res)
    return rel.max()


@pytest.mark.parametrize("case,chi,demag,H,relax,solver", [
    ("chain", 1.0, False, (2000.0, 0.0, 7958.0), 0.7, "jacobi"),
    ("chain", 4.0, True, (5000.0, -1000.0, 5000.0), 0.5, "jacobi"),
    ("box28", 1.0, False, (2000.0, 0.0, 7958.0), 0.7, "jacobi"),
    ("box28", 5.0, True, (0.0, 3000.0, 7958.0), 1.0, "jacobi"),
    ("chain", 4.0, True, (5000.0, -1000.0, 5000.0), 0.5, "anderson"),
    ("box28", 5.0, False, (0.0, 3000.0, 7958.0), 0.5, "anderson"),
])
def test_linear_matches_dense_solve(binary, tmp_path, case, chi, demag, H, relax, solver):
    tol, max_iter = 1e-10, 300
    opts = (f"model linear {chi!r} {'demag sphere' if demag else ''} tolerance {tol!r} "
            f"max_iter {max_iter} relax {relax!r} solver {solver}")
    run, th, x, m, t, rad, box, periodic = _run(tmp_path, case, H, opts)
    res = _check_converged(run, th, tol, max_iter)

    H = np.array(H)
    n = len(x)
    chi_eff = chi / (1.0 + chi / 3.0) if demag else chi     # M = chi (H - M/3)
    a = np.repeat(chi_eff * 4.0 / 3.0 * np.pi * rad ** 3, 3)
    T = field_matrix(x, rad, 6.0, box, periodic)
    A = np.eye(3 * n) - a[:, None] * T
    mref = np.linalg.solve(A, a * np.tile(H, n)).reshape(n, 3)
    # The error the stopping rule allows. The fix keeps the moments m whose sweep
    # passed the test: the change r = G(m) - m (G(m) = a (H + T m), the target of
    # the sweep) has max_i |r_i| = res max_i |G_i|, and m - mref = -A^-1 r.
    G = (a * (np.tile(H, n) + T @ m.ravel())).reshape(n, 3)
    res_here = np.max(np.linalg.norm(G - m, axis=1)) / np.max(np.linalg.norm(G, axis=1))
    assert res_here <= res * (1 + 1e-3) + 1e-14, (res_here, res)
    Ainv_norm = np.max(np.sum(np.abs(np.linalg.inv(A)), axis=1))
    bound = Ainv_norm * res * np.max(np.linalg.norm(G, axis=1))
    err = np.max(np.abs(m - mref))
    assert err <= 1.01 * bound + 1e-13 * np.max(np.abs(mref)), (err, bound)
    # mutual induction matters here: the external-field moments are far off
    mext = a.reshape(n, 3) * H
    assert rel_err(mext, mref) > 1e3 * Ainv_norm * tol

    Hloc = np.tile(H, (n, 1)) + (T @ m.ravel()).reshape(n, 3)
    _check_torque(m, t, Hloc, res)
    # in mode external the same pair torque would be large
    Hext_loc = np.tile(H, (n, 1)) + (T @ mext.ravel()).reshape(n, 3)
    text = np.cross(mext, MU0 * Hext_loc)
    assert np.max(np.linalg.norm(text, axis=1) / (np.linalg.norm(mext, axis=1) * np.linalg.norm(
        MU0 * Hext_loc, axis=1))) > 1e-2


def _curve_M(Hmag, demag):
    if not demag:
        return three_domain_M(Hmag)
    # M = f(H - M/3), root in [0, 3H]
    return np.array([brentq(lambda M: M - three_domain_M(h - M / 3.0), 0.0, 3.0 * h,
                            xtol=1e-12, rtol=1e-15) for h in Hmag])


@pytest.mark.parametrize("case,demag,H,opts", [
    ("chain", False, (2000.0, 0.0, 7958.0), ""),           # the fix's defaults
    ("chain", True, (0.0, 0.0, 7958.0), "max_iter 200"),   # 49 sweeps: the default 50 is tight
    ("box28", True, (2000.0, 0.0, 7958.0), ""),
    # saturated iron without demagnetization: neighbour fields ~10x H_ext, the
    # Jacobi iteration needs ~650 sweeps at relax 0.5 (the default max_iter 50
    # ends unconverged, with a warning)
    ("box28", False, (2000.0, 0.0, 7958.0), "max_iter 1500"),
])
def test_three_domain_self_consistent(binary, tmp_path, case, demag, H, opts):
    tol = 1e-6
    max_iter = int(opts.split()[1]) if "max_iter" in opts else 50
    run, th, x, m, t, rad, box, periodic = _run(
        tmp_path, case, H, ("demag sphere " if demag else "") + opts)
    res = _check_converged(run, th, tol, max_iter)
    n = len(x)
    T = field_matrix(x, rad, 6.0, box, periodic)
    Hloc = np.array(H)[None, :] + (T @ m.ravel()).reshape(n, 3)
    Hmag = np.linalg.norm(Hloc, axis=1)
    V = 4.0 / 3.0 * np.pi * rad ** 3
    G = (_curve_M(Hmag, demag) * V / Hmag)[:, None] * Hloc
    # the residual as the fix defines it, of the moments it kept, from the curve here
    res_here = np.max(np.linalg.norm(G - m, axis=1)) / np.max(np.linalg.norm(G, axis=1))
    assert res_here <= res * (1 + 1e-3) + 1e-12, (res_here, res)
    _check_torque(m, t, Hloc, res)


def test_anderson_needs_fewer_sweeps_than_jacobi(binary, tmp_path):
    """Same linear problem, same tolerance: Anderson mixing converges in far fewer sweeps
    (the moments themselves are checked against the dense solve above)."""
    sweeps = {}
    for solver in ("jacobi", "anderson"):
        opts = f"model linear 5.0 tolerance 1e-10 max_iter 1000 relax 0.5 solver {solver}"
        (tmp_path / solver).mkdir()
        run, th, *_ = _run(tmp_path / solver, "box28", (0.0, 3000.0, 7958.0), opts)
        sweeps[solver] = _check_converged(run, th, 1e-10, 1000) and th["mag[1]"][0]
    assert sweeps["anderson"] < 0.5 * sweeps["jacobi"], sweeps


def test_every_k_solves_on_multiples_of_k_and_on_field_changes(binary, tmp_path):
    """mode local `every 7`: the particles move under their dipole forces, so every solve
    changes the moments; the solve (f_mag[1] > 0 sweeps) runs at the start of the run,
    on multiples of 7 and when the field changes (a v_name switch at step 10), and the
    moments are held bit for bit in between."""
    pos, rad = _box28()
    write_data(tmp_path / "atoms.data", BOX28, pos, rad)
    script = _script("p f f", (2000.0, 0.0, "v_hz"),
                     "model linear 1.0 tolerance 1e-12 max_iter 200 relax 0.7 solve_every 7",
                     before="variable hz equal 7958.0-1000.0*(step>=10)\n",
                     moving="fix nve all nve/sphere\ntimestep 2e-10\nthermo 1\n", run="run 30")
    run = run_lmp(script, tmp_path)
    th = thermo_blocks(run.output)[-1]
    steps = [int(s) for s in th["Step"]]
    sweeps = dict(zip(steps, th["mag[1]"]))
    solves = sorted(s for s in steps if sweeps[s] > 0)
    assert solves == [0, 7, 10, 14, 21, 28], solves
    assert all(th["mag[6]"] == 0)
    frames = {s: frame_arrays(fr)[1] for s, fr in read_dump(tmp_path / "dump.txt")}
    for s in range(1, 31):
        if s in solves:
            assert not np.array_equal(frames[s], frames[s - 1]), s
        else:
            assert np.array_equal(frames[s], frames[s - 1]), s
