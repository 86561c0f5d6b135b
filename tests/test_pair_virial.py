"""pair_style mr/dipole tallies its virial: the pressure LIGGGHTS reports for the pair equals
the closed form sum over pairs of r_ij . F_ij / (3 V), with newton on and off, alone and under
hybrid/overlay with gran."""
import numpy as np
import pytest

from mrharness import granular_header, run_lmp

K = 1e-7
R = 2e-6
BOX = (-20e-6, 20e-6, -20e-6, 20e-6, -20e-6, 20e-6)
POS = np.array([[0, 0, -5e-6], [0.5e-6, 0.3e-6, 0.2e-6], [-0.4e-6, 0, 5.4e-6], [6e-6, 0, 0]])
H = np.array([2000.0, 0.0, 7957.747])


def closed_form():
    M = 200.0 * np.linalg.norm(H)                         # model linear 200, no demag
    m = M * 4 / 3 * np.pi * R ** 3 * H / np.linalg.norm(H)
    w = 0.0
    for i in range(len(POS)):
        for j in range(i + 1, len(POS)):
            d = POS[i] - POS[j]
            r = np.linalg.norm(d)
            if r >= 6 * R:
                continue
            e = d / r
            mie, mje, mij = m @ e, m @ e, m @ m
            F = 3 * K / r ** 4 * (mie * m + mje * m + (mij - 5 * mie * mje) * e)
            w += d @ F
    V = np.prod([BOX[1] - BOX[0], BOX[3] - BOX[2], BOX[5] - BOX[4]])
    return w / (3 * V)


@pytest.mark.parametrize("newton,hybrid,halo", [("off", False, "no"), ("on", False, "no"),
                                                ("off", True, "no"), ("on", False, "yes"),
                                                ("off", True, "yes")])
def test_virial_matches_closed_form(tmp_path, newton, hybrid, halo):
    s = granular_header(box=BOX, boundary="f f f", newton=newton)
    s += "".join(f"create_atoms 1 single {x!r} {y!r} {z!r} units box\n" for x, y, z in POS)
    s += "set atom * diameter 4e-6 density 7500\n"
    if hybrid:
        s += ("pair_style hybrid/overlay gran model hertz tangential history mr/dipole "
              f"halo {halo}\n"
              "pair_coeff * * gran\npair_coeff * * mr/dipole\n")
    else:
        s += f"pair_style mr/dipole halo {halo}\npair_coeff * *\n"
    s += (f"fix mag all mr/magnetize field {H[0]!r} {H[1]!r} {H[2]!r} model linear 200\n"
          "compute t all temp\ncompute p all pressure t virial\n"
          "thermo_style custom step c_p\nthermo_modify format float %.17g\nrun 0\n")
    p = run_lmp(s, tmp_path).thermo()["p"][0]
    ref = closed_form()
    assert abs(ref) > 0
    assert abs(p - ref) <= 1e-10 * abs(ref), (p, ref)
