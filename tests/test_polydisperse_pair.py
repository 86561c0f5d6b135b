"""pair_style mr/dipole with radii varying 3x (1, 1.5, 2 and 3 um in ONE atom type): forces,
torques and energy against the numpy direct sum at 1e-12, over all periodic images.

Every place where the radii enter is exercised with unequal radii: the pair cutoff
3 (R_i + R_j) (pairs of unequal spheres exactly at, just inside and just outside it, and
a pair of the largest spheres just inside 18 um, far beyond the cutoff of the smallest, so
the neighbor list must be built from the largest radius of the type), the overlap guard
max(r, R_i + R_j) (overlapping unequal pairs), the moments m = M V_i, and the periodic
images (unequal pairs across x = 0)."""
import numpy as np
import pytest

from mrtest_util import (MU0, check_direct_sum, dipole_run0, direct_sum, pair_list,
                         random_spheres, rel_err, saturated_moments)

BOX = (0.0, 60e-6, 0.0, 40e-6, 0.0, 30e-6)
H = np.array([1000.0, 500.0, 7958.0])
TOL = 1e-12
RADII = (1e-6, 1.5e-6, 2e-6, 3e-6)


def _deliberate():
    """(name, inside the cutoff?, x1, R1, x2, R2) of the pairs placed on purpose."""
    e = np.array([2.0, 1.0, 2.0]) / 3.0
    out = []
    # exactly at 3 (1 + 3) um along x from x = 0: r and r^2 are the doubles compared
    rc = 3.0 * (1e-6 + 3e-6)
    out.append(("at_rc_1_3", False, np.array([0.0, 4e-6, 4e-6]), 1e-6,
                np.array([rc, 4e-6, 4e-6]), 3e-6))
    p = np.array([20e-6, 10e-6, 6e-6])
    out.append(("inside_rc_1_3", True, p, 3e-6, p + e * rc * (1 - 1e-9), 1e-6))
    p = np.array([40e-6, 30e-6, 6e-6])
    out.append(("outside_rc_3_1", False, p, 1e-6, p + e * rc * (1 + 1e-9), 3e-6))
    # the largest pair: 18 um, beyond every cutoff of a pair with a 1 um sphere
    rc33 = 3.0 * (3e-6 + 3e-6)
    out.append(("inside_rc_3_3_across_x", True, np.array([2e-6, 20e-6, 15e-6]), 3e-6,
                np.array([2e-6 - rc33 * (1 - 1e-9) * 0.8 + 60e-6, 20e-6 + rc33 * 0.6 * (1 - 1e-9),
                          15e-6]), 3e-6))
    rc11 = 3.0 * (1e-6 + 1e-6)
    p = np.array([50e-6, 5e-6, 20e-6])
    out.append(("outside_rc_1_1", False, p, 1e-6, p + np.array([0.0, 0.0, rc11 * (1 + 1e-9)]),
                1e-6))
    # overlap guard: evaluated at R_i + R_j = 4 um, not at r = 3.4 um (nor 2 or 6 um)
    p = np.array([10e-6, 30e-6, 20e-6])
    out.append(("overlap_1_3", True, p, 1e-6, p + e * 3.4e-6, 3e-6))
    p = np.array([45e-6, 16e-6, 24e-6])
    out.append(("overlap_1_5_2", True, p, 1.5e-6, p + np.array([0.0, 3.0e-6, 0.0]), 2e-6))
    return out


def _config(seed, periodic):
    rng = np.random.default_rng(seed)
    fixed = []
    for _, _, x1, R1, x2, R2 in _deliberate():
        fixed += [(x1, R1), (x2, R2)]
    n_rand = 140 - len(fixed)
    radii = np.array(RADII)[np.arange(n_rand) % 4]
    return random_spheres(rng, n_rand, BOX, radii, periodic=periodic, gap=0.2e-6, fixed=fixed)


@pytest.mark.parametrize("boundary,newton,halo", [
    ("p f f", "off", "no"),
    ("p p f", "on", "no"),
    ("p f f", "off", "yes"),
    ("p p f", "on", "yes"),
])
def test_unequal_radii_direct_sum(binary, tmp_path, boundary, newton, halo):
    periodic = tuple(c == "p" for c in boundary.split())
    pos, rad = _config(11, periodic)
    n = len(pos)
    assert rad.max() / rad.min() == 3.0
    x, m, f, t, energy = dipole_run0(tmp_path, BOX, pos, rad, H, boundary, newton,
                                     pair_args=f"halo {halo}")

    # the deliberate pairs are inside or outside the cutoff as intended
    I, J, d = pair_list(pos, rad, 6.0, BOX, periodic)
    pairs = set(zip(I.tolist(), J.tolist()))
    for k, (name, inside, *_) in enumerate(_deliberate()):
        assert ((2 * k, 2 * k + 1) in pairs) == inside, name
    # no other pair within 1e-10 of its cutoff (the comparison there is ambiguous)
    I, J, d = pair_list(pos, rad, 6.0 * (1 + 1e-10), BOX, periodic)
    near = np.abs(np.linalg.norm(d, axis=1) / (3.0 * (rad[I] + rad[J])) - 1.0) < 1e-10
    assert set(zip(I[near].tolist(), J[near].tolist())) <= {(0, 1)}

    # moments along H, m = M V_i with one M (saturated three-domain curve)
    mref = saturated_moments(m, 4.0 / 3.0 * np.pi * rad ** 3, H)
    assert rel_err(m, mref) < 1e-14
    fref, _, _ = check_direct_sum(x, mref, f, t, energy, rad, 6.0, BOX, periodic, H, TOL)
    Bext = np.tile(MU0 * H, (n, 1))

    # the reference can tell: cutoffs and guards from the largest or the smallest radius
    # instead of each pair's own change the forces by far more than TOL
    for R in (rad.max(), rad.min()):
        fw = direct_sum(x, mref, np.full(n, R), 6.0, BOX, periodic, Bext=Bext)[0]
        assert rel_err(fw, fref) > 1e-6, R
    I, J, d = pair_list(x, rad, 6.0, BOX, periodic)
    overlap = np.linalg.norm(d, axis=1) < rad[I] + rad[J]
    assert np.any(overlap & (rad[I] != rad[J]))   # overlapping unequal pairs are in the sum
