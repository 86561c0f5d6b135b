"""~200 random non-overlapping dipoles in a box periodic in x (and y): pair_style
mr/dipole forces, torques and energy against an independent direct pair sum in
numpy over all periodic images, including pairs placed across the periodic
boundary and pairs exactly at, just inside and just outside the cutoff."""
import numpy as np
import pytest

from mrtest_util import (MU0, check_direct_sum, dipole_run0, direct_sum, pair_list,
                         random_spheres, rel_err, saturated_moments)

BOX = (0.0, 60e-6, 0.0, 40e-6, 0.0, 30e-6)
L = np.array([BOX[1] - BOX[0], BOX[3] - BOX[2], BOX[5] - BOX[4]])
H = np.array([2000.0, -1000.0, 7958.0])
TOL = 1e-12


def _deliberate():
    """(name, x1, R1, x2, R2) of the pairs placed on purpose."""
    out = []
    # exactly at the cutoff 3 (R1 + R2), along x from x = 0: the separation and
    # its square are then exactly the doubles the pair style compares
    rc = 3.0 * (2e-6 + 2e-6)
    out.append(("at_rc", np.array([0.0, 5e-6, 5e-6]), 2e-6, np.array([rc, 5e-6, 5e-6]), 2e-6))
    rc2 = 3.0 * (2e-6 + 1.5e-6)
    e = np.array([1.0, 2.0, 2.0]) / 3.0
    p = np.array([30e-6, 14e-6, 8e-6])
    out.append(("inside_rc", p, 2e-6, p + e * rc2 * (1 - 1e-9), 1.5e-6))
    p = np.array([30e-6, 28e-6, 8e-6])
    out.append(("outside_rc", p, 1.5e-6, p + e * rc2 * (1 + 1e-9), 2e-6))
    # across the periodic x boundary: 5 um apart through x = 0
    out.append(("across_x", np.array([1e-6, 35e-6, 24e-6]), 2e-6,
                np.array([56e-6, 33e-6, 25e-6]), 2e-6))
    out.append(("across_x_near", np.array([59.5e-6, 20e-6, 20e-6]), 1.5e-6,
                np.array([3e-6, 21e-6, 18.5e-6]), 2e-6))
    # 10.3 um apart in x through x = 0, one of them 9.8 um from the face: beyond the
    # slab that LIGGGHTS' granular comm optimization sends by default
    out.append(("across_x_far", np.array([0.5e-6, 12e-6, 27e-6]), 2e-6,
                np.array([50.2e-6, 13e-6, 26e-6]), 2e-6))
    return out


def _config(seed, periodic):
    rng = np.random.default_rng(seed)
    fixed = []
    for _, x1, R1, x2, R2 in _deliberate():
        fixed += [(x1, R1), (x2, R2)]
    n_rand = 200 - len(fixed)
    radii = np.where(np.arange(n_rand) % 10 == 0, 1.5e-6, 2e-6)
    pos, rad = random_spheres(rng, n_rand, BOX, radii, periodic=periodic, gap=0.1e-6,
                              fixed=fixed)
    return pos, rad


def _check_cutoff_cases(pos, rad, f, periodic):
    """The deliberate pairs are where they were put, and each pair's status
    (inside or outside the cutoff) is what the direct sum assumed."""
    I, J, d = pair_list(pos, rad, 6.0, BOX, periodic)
    pairs = set(zip(I.tolist(), J.tolist()))
    k = 0
    for name, *_ in _deliberate():
        inside = (k, k + 1) in pairs
        assert inside == (name in ("inside_rc", "across_x", "across_x_near", "across_x_far")), name
        k += 2
    # no random pair within 1e-10 of its cutoff (the comparison there is ambiguous)
    I, J, d = pair_list(pos, rad, 6.0 * (1 + 1e-10), BOX, periodic)
    r = np.linalg.norm(d, axis=1)
    rc = 3.0 * (rad[I] + rad[J])
    near = np.abs(r / rc - 1.0) < 1e-10
    for i, j in zip(I[near], J[near]):
        assert (i, j) == (0, 1), (i, j)   # the deliberate pair exactly at rc


@pytest.mark.parametrize("boundary,newton,model,halo", [
    ("p f f", "off", "three_domain", "no"),
    ("p p f", "on", "linear", "no"),
    ("p f f", "off", "three_domain", "yes"),
    ("p p f", "on", "linear", "yes"),
])
def test_direct_sum(binary, tmp_path, boundary, newton, model, halo):
    _direct_sum_case(tmp_path, boundary, newton, model, halo)


@pytest.mark.parametrize("halo", ["no", "yes"])
def test_direct_sum_with_nonmagnetic_atoms(binary, tmp_path, halo):
    """The small spheres (type 2, 10 %) outside the fix's group: no moment, no magnetic
    force or torque, and nothing from them on the others (the aligned kernel takes
    them in without a test: they must add exact zeros)."""
    x, m, f, t = _direct_sum_case(tmp_path, "p p f", "off", "three_domain", halo, group="type1")
    small = m[:, 0] == 0.0
    assert 10 <= small.sum() <= 40 and np.all(m[small] == 0.0)
    assert np.all(f[small] == 0.0) and np.all(t[small] == 0.0)


def _direct_sum_case(tmp_path, boundary, newton, model, halo, group="all"):
    periodic = tuple(c == "p" for c in boundary.split())
    pos, rad = _config(7 if model == "linear" else 3, periodic)
    n = len(pos)
    chi = 1.5
    x, m, f, t, energy = dipole_run0(
        tmp_path, BOX, pos, rad, H, boundary, newton, types=np.where(rad < 1.8e-6, 2, 1),
        ntypes=2, fix_group=group, extra="group type1 type 1\n", pair_args=f"halo {halo}",
        fix_args=f"model linear {chi!r} demag sphere" if model == "linear" else "")
    _check_cutoff_cases(pos, rad, f, periodic)

    # the moments: along H, proportional to R^3; for the linear model with the
    # sphere's demagnetization M = chi H / (1 + chi/3)
    Hn = np.linalg.norm(H)
    V = 4.0 / 3.0 * np.pi * rad ** 3
    if group != "all":
        V = np.where(rad < 1.8e-6, 0.0, V)   # type 2 outside the group
    if model == "linear":
        mref = (chi * Hn / (1.0 + chi / 3.0)) * V[:, None] * (H / Hn)
    else:
        mref = saturated_moments(m, V, H)    # saturated at this field (three-domain curve)
    assert rel_err(m, mref) < 1e-14

    fref, _, _ = check_direct_sum(x, mref, f, t, energy, rad, 6.0, BOX, periodic, H, TOL)
    Bext = np.tile(MU0 * H, (n, 1))

    # The test can see a missing image or a wrong cutoff decision: dropping the
    # periodic images or moving the cutoff changes the reference by far more than TOL.
    f_noimg, *_ = direct_sum(x, mref, rad, 6.0, BOX, (False, False, False), Bext=Bext)
    assert rel_err(f_noimg, fref) > 1e-3
    f_rc, *_ = direct_sum(x, mref, rad, 6.0 * (1 + 2e-9), BOX, periodic, Bext=Bext)
    assert rel_err(f_rc, fref) > 1e-6
    return x, m, f, t


@pytest.mark.parametrize("halo", ["no", "yes"])
def test_cutoff_longer_than_the_periodic_box(binary, tmp_path, halo):
    """cutoff_factor 24: the 48 um cutoff of two 2 um spheres exceeds the 40 um period
    in y, so a pair interacts through several periodic images at once (LIGGGHTS then
    sends several layers of ghosts; the own halo builds several images). Forces,
    torques and energy against the direct sum over all images within the cutoff."""
    periodic = (True, True, False)
    pos, rad = _config(11, periodic)
    x, m, f, t, energy = dipole_run0(tmp_path, BOX, pos, rad, H, "p p f", "off",
                                     types=np.where(rad < 1.8e-6, 2, 1), ntypes=2,
                                     pair_args=f"cutoff_factor 24 halo {halo}")
    check_direct_sum(x, m, f, t, energy, rad, 24.0, BOX, periodic, H, TOL)
    # the case is real: pairs farther apart than the y period take part, and a sum
    # that kept only the nearest image of each pair would differ
    I, J, d = pair_list(x, rad, 24.0, BOX, periodic)
    assert np.sum(np.linalg.norm(d, axis=1) > L[1]) > 1000
    nearest = np.abs(d[:, 1]) <= L[1] / 2
    assert not np.all(nearest)
