"""Dynamics through liggghts-mr: Hertz contacts + mr/dipole + Faxen drag.

Two iron spheres in the paper's field attract, bounce and come to rest in
contact at the Hertz overlap that balances the dipole force (closed form);
on the way in, kinetic + dipole energy + Stokes dissipation is conserved.
A perturbed column of ten spheres closes into a chain and straightens.
"""
import math

import numpy as np
import pytest


import mrharness as _h  # noqa: E402
granular_header, read_dump, run_lmp = _h.granular_header, _h.read_dump, _h.run_lmp

MU0 = 4e-7 * math.pi
R = 2e-6                    # iron sphere radius, m
RHO = 7500.0                # kg/m^3
H_EXT = 0.01 / MU0          # mu0 H = 0.01 T  ->  7957.747 A/m
ETA = 1e-3                  # water, Pa s
E_YOUNG, NU = 200e9, 0.29
DT = 2e-10

# doc/model.md §5: at H = 7958 A/m the three-domain curve is on its third branch
M_SAT, C_M1 = 1.273e6, -20.42e6
MAG = (M_SAT + C_M1 / H_EXT) * 4.0 / 3.0 * math.pi * R ** 3   # dipole moment, A m^2
MASS = RHO * 4.0 / 3.0 * math.pi * R ** 3
TAU_V = MASS / (6 * math.pi * ETA * R)


def u_aligned(r):
    """Dipole energy of two equal moments along their axis (doc/model.md §6)."""
    return -2.0 * MU0 / (4 * math.pi) * MAG ** 2 / r ** 3


def f_aligned(r):
    """Attraction of two equal moments along their axis."""
    return 3.0 * MU0 / (2 * math.pi) * MAG ** 2 / r ** 4


def hertz_overlap(force):
    """Overlap of two equal spheres pressed by `force`: F = 4/3 E* sqrt(R* d) d."""
    e_star = E_YOUNG / (2 * (1 - NU ** 2))
    r_star = R / 2
    return (force / (4.0 / 3.0 * e_star * math.sqrt(r_star))) ** (2.0 / 3.0)


def scene(positions, zhalf, mag_opts="", pair_opts="", nsteps=20000, thermo=50,
          dump_every=1000, extra=""):
    box = (-20e-6, 20e-6, -20e-6, 20e-6, -zhalf, zhalf)
    lines = [granular_header(box=box, boundary="p p f"),
             f"pair_style hybrid/overlay gran model hertz tangential history mr/dipole {pair_opts}",
             "pair_coeff * * gran",
             "pair_coeff * * mr/dipole"]
    for x, y, z in positions:
        lines.append(f"create_atoms 1 single {x:.17g} {y:.17g} {z:.17g} units box")
    lines += [
        f"set group all diameter {2 * R:.17g} density {RHO:.17g}",
        f"fix mag all mr/magnetize field 0 0 {H_EXT:.17g} {mag_opts}",
        "fix integ all nve/sphere",
        f"fix drag all mr/faxen viscosity {ETA} couette zlo {-zhalf} zhi {zhalf} "
        "vlo 0 0 0 vhi 0 0 0",
        f"timestep {DT}",
        "compute e all pe pair",
        "compute rke all erotate/sphere",
        extra,
        "thermo_style custom step atoms ke c_rke c_e",
        "thermo_modify lost error norm no format float %.17g",
        f"thermo {thermo}",
        f"dump d all custom {dump_every} dump.txt id x y z vx vy vz omegax omegay omegaz",
        'dump_modify d format "%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g"',
        f"run {nsteps}",
    ]
    return "\n".join(lines) + "\n"


def test_moment_constant_matches_curve():
    # the closed-form moment used below: third branch of the curve, 0.998 M_sat
    assert abs(MAG / (M_SAT * 4.0 / 3.0 * math.pi * R ** 3) - 0.998) < 1e-3


def test_pair_attracts_and_rests_in_contact(binary, tmp_path):
    gap = 1e-6
    z0 = R + gap / 2
    run = run_lmp(scene([(0, 0, -z0), (0, 0, z0)], 20e-6), tmp_path)
    th = run.thermo()
    frames = read_dump(tmp_path / "dump.txt")

    # nobody lost (thermo_modify lost error would also have stopped the run)
    assert np.all(th["Atoms"] == 2)
    assert all(len(f["id"]) == 2 for _, f in frames)

    # energy at the start is the closed-form dipole energy at 5 um
    d0 = 2 * z0
    assert abs(th["e"][0] / u_aligned(d0) - 1) < 1e-12

    # approach: until first contact, KE + U + (Stokes dissipation) = E0.
    # Dissipation rate sum_i 6 pi eta R v_i^2 = 2 KE / tau_v (walls at rest).
    ke, u, t = th["KinEng"], th["e"], th["Step"] * DT
    e0 = ke[0] + u[0]
    du = u_aligned(2 * R) - u_aligned(d0)          # < 0: energy released up to contact
    # contact: the pair energy reaches its guarded value u_aligned(2R)
    first = np.argmax(u <= u_aligned(2 * R) * (1 - 1e-9))
    assert first > 5
    diss = np.concatenate([[0.0], np.cumsum(0.5 * (ke[1:] + ke[:-1]) * np.diff(t))]) * 2 / TAU_V
    balance = (ke + u + diss - e0)[:first]
    assert np.max(np.abs(balance)) < 2e-4 * abs(du), np.max(np.abs(balance)) / abs(du)
    # and the dissipation is a real, small loss (so the check above is not vacuous)
    assert 0.005 * abs(du) < diss[first - 1] < 0.2 * abs(du)

    # at rest in contact: overlap = Hertz overlap under the dipole force at contact
    # (the pair guard evaluates the dipole terms at r = R_i + R_j)
    _, last = frames[-1]
    d = last["z"][1] - last["z"][0]
    assert abs(d - 2 * R) < 1e-3 * R
    overlap = 2 * R - d
    assert abs(overlap / hertz_overlap(f_aligned(2 * R)) - 1) < 1e-4
    vrel = last["vz"][1] - last["vz"][0]
    vmax = max(abs(f["vz"][1] - f["vz"][0]) for _, f in frames)
    assert vmax > 1.0                      # they did collide at m/s speeds
    assert abs(vrel) < 1e-9 * vmax
    # symmetric: the centre of mass stays, nothing moves sideways or spins
    assert abs(last["z"].sum()) < 1e-12
    assert np.max(np.abs(np.r_[last["x"], last["y"], last["vx"], last["vy"]])) < 1e-12
    assert np.max(np.abs(th["rke"])) < 1e-20 * np.max(ke)

    # kinetic energy decays: its last values are a negligible fraction of its peak
    assert ke.max() > 0.3 * abs(du)
    assert np.max(ke[-20:]) < 1e-12 * ke.max()


def column(n=10, gap=1e-6, lateral=0.3e-6, seed=7):
    rng = np.random.default_rng(seed)
    pitch = 2 * R + gap
    return [(*rng.uniform(-lateral, lateral, 2), (k - (n - 1) / 2) * pitch) for k in range(n)]


def lateral_dev(frame):
    x = frame["x"] - frame["x"].mean()
    y = frame["y"] - frame["y"].mean()
    return np.hypot(x, y).max()


# external moments with the paper's torque m x B keep a bent chain spinning
# (doc/model.md §6), so alignment is checked with the torque off and with
# local moments (which lie along the local field); the paper's combination is
# checked to form the chain only.
@pytest.mark.parametrize("mag_opts,pair_opts,aligns", [
    ("", "torque no", True),
    ("mode local", "torque yes", True),
    ("", "torque yes", False),
], ids=["external-torque-no", "local-torque-yes", "external-torque-yes"])
def test_column_forms_chain_along_z(binary, tmp_path, mag_opts, pair_opts, aligns):
    pos = column()
    nsteps = 200000                      # 40 us = 6 tau_v
    run = run_lmp(scene(pos, 40e-6, mag_opts, pair_opts, nsteps=nsteps, thermo=10000,
                        dump_every=20000), tmp_path)
    th = run.thermo()
    assert np.all(th["Atoms"] == 10)
    frames = read_dump(tmp_path / "dump.txt")
    _, first = frames[0]
    _, last = frames[-1]
    assert len(last["id"]) == 10
    dev0, dev1 = lateral_dev(first), lateral_dev(last)
    assert dev0 > 0.2e-6

    # a chain: sorted along z, every neighbour pair in contact, overlaps of the
    # order of the Hertz overlap (a few nm), no gaps
    order = np.argsort(last["z"])
    p = np.column_stack([last["x"], last["y"], last["z"]])[order]
    dist = np.linalg.norm(np.diff(p, axis=0), axis=1)
    assert np.all(np.abs(dist - 2 * R) < 1e-3 * R), dist - 2 * R
    assert np.all(dist < 2 * R)
    # the chain is the whole column: its height is ~9 diameters (less if it zigzags)
    assert abs(p[-1, 2] - p[0, 2] - 9 * 2 * R) < (0.01 if aligns else 0.05) * R

    if aligns:
        assert dev1 < 0.03 * dev0, (dev0, dev1)
        assert th["KinEng"][-1] < 1e-4 * th["KinEng"].max()
    else:
        assert dev1 < dev0, (dev0, dev1)
