"""fix mr/magnetize solver krylov: the warm start extrapolated from the last two solves
(doc/far_field.md, "Solver targets"). A suspension of 72 spheres moving fast (up to 10 m/s,
0.8 um in 400 steps, through contacts), three_domain with demag sphere at 0.2 T:

- the warm-started solves reach the tolerance, and the last one's moments equal those of a
  cold solve (from the external-field moments) at the same positions within it;
- the extrapolated start saves field evaluations (the start from the last moments, the
  binary before the change: 4.09 per step and no step with a single evaluation; this one
  1.91, 184 of 400 steps with one);
- each atom's record of the previous solve moves with the atom: with the atoms sorted in
  memory at every reneighboring, and under mpirun -np 2 (the columns near x = 0 and the
  periodic faces cross between the ranks), every step takes the same field evaluations and
  the moments agree to round-off."""
import numpy as np
import pytest

from mrharness import read_dump, run_lmp, thermo_blocks, vec
from test_restart import PHYSICS, SETUP

N = 400
TOL = 1e-6
MODEL = f"model three_domain demag sphere solver krylov tolerance {TOL:g} max_iter 200"
# columns at x = -0.15 um and 19.35 um: next to the boundary of two ranks and the periodic face
MOTION = """\
displace_atoms  all move 3.1e-6 0 0 units box
variable        vx atom 10*sin(2.1e5*y+1.3e5*z)
variable        vy atom 6*cos(1.7e5*x)
variable        vz atom 5*cos(3.1e5*x+0.7e5*y)
velocity        all set v_vx v_vy v_vz
"""
DUMP = ("dump {name} all custom {every} dump.{name} id x y z f_mag[1] f_mag[2] f_mag[3]\n"
        "dump_modify {name} sort id format \"%d" + " %.17g" * 6 + "\"\n")


def script(sort=False):
    s = SETUP + PHYSICS.format(mode="local", model=MODEL, cutf=6, torque="no",
                               field="0 0 159154.943") + MOTION
    if sort:
        s += "atom_modify sort 1 2e-6\n"
    s += "thermo_style custom step f_mag[1] f_mag[2] f_mag[6]\nthermo 1\n"
    # the moving run, then `run 0`: a new run solves from the external-field moments (cold)
    return (s + DUMP.format(name="end", every=N) + f"run {N}\nundump end\n"
            + DUMP.format(name="cold", every=1) + "run 0\n")


def moments(path):
    """The moments of the last frame, and the positions."""
    fr = read_dump(path)[-1][1]
    return np.hstack([vec(fr, "f_mag"), vec(fr, "")])


def run(tmp, np_=1, sort=False):
    r = run_lmp(script(sort), tmp, np_=np_)
    assert not [w for w in r.warnings() if "mr/" in w], r.warnings()
    th = thermo_blocks(r.output)[0]   # the moving run
    assert len(th["mag[1]"]) == N + 1
    return r, th, moments(tmp / "dump.end"), moments(tmp / "dump.cold")


def test_warm_start_converges_and_saves_evaluations(tmp_path):
    r, th, m, cold = run(tmp_path)
    ev, res = th["mag[1]"], th["mag[2]"]
    assert th["mag[6]"][-1] == 0 and res.max() <= TOL, res.max()
    # the same moments as a cold solve at the final positions, within the tolerance
    m, cold = m[:, :3], cold[:, :3]
    assert np.linalg.norm(m - cold) / np.linalg.norm(cold) < TOL
    warm = ev[1:]
    assert warm.mean() < 2.5 and (warm == 1).sum() > N // 4, (warm.mean(), (warm == 1).sum())
    assert warm.max() <= 10, warm.max()
    print(f"\nwarm start: {warm.mean():.2f} field evaluations per step (max {warm.max():.0f}), "
          f"{(warm == 1).sum()} of {N} steps with one; cold {ev[0]:.0f}")


@pytest.mark.parametrize("np_,sort", [(1, True), (2, False)])
def test_records_move_with_the_atoms(tmp_path, have_mpirun, np_, sort):
    if np_ > 1 and not have_mpirun:
        pytest.fail("mpirun not found: the parallel check needs it")
    _, th0, m0, _ = run(tmp_path / "ref")
    out, th, m, _ = run(tmp_path / "other", np_=np_, sort=sort)
    assert np.array_equal(th0["mag[1]"], th["mag[1]"]), np.nonzero(th0["mag[1]"] != th["mag[1]"])
    # create_atoms numbers the atoms rank by rank: the same atom by its position
    d = np.linalg.norm(m0[:, None, 3:] - m[None, :, 3:], axis=2)
    match = d.argmin(axis=1)
    assert np.array_equal(np.sort(match), np.arange(len(m0))) and d.min(axis=1).max() < 1e-12
    m0, m = m0[:, :3], m[match, :3]
    assert np.abs(m - m0).max() < 1e-9 * np.abs(m0).max(), np.abs(m - m0).max()
