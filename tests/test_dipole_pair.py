"""Two dipoles through liggghts-mr (run 0 + full-precision dump): force, torque and
energy of pair_style mr/dipole against the closed forms of doc/model.md §6.

Several isolated pairs share one box (each pair > 2 cutoffs from every other), each
pair magnetized by its own fix mr/magnetize (model saturated: m = Ms (4/3) pi R^3
along that fix's field), so one run covers several separations and field
orientations; a pair whose two atoms belong to two fixes with different fields has
non-parallel moments. One pair straddles the periodic x boundary (ghost atoms, so
newton on/off matter even in serial)."""
import numpy as np
import pytest

from mrtest_util import (DUMP_COLS, K, MU0, data_header, dipole_B, dipole_energy,
                         dipole_force, dump_lines, read_dump, rel_err, run_lmp, thermo_blocks,
                         write_data)

MS = 1.273e6
BOX = (-40e-6, 40e-6, -240e-6, 240e-6, -20e-6, 20e-6)   # x periodic, L = 80 um
LX = BOX[1] - BOX[0]
TOL = 1e-12


def _d(v, r):
    v = np.array(v, float)
    return v / np.linalg.norm(v) * r


# (name, R1, R2, d = x1 - x2, field of atom 1, field of atom 2, cx)
# cx: x of the pair centre (BOX[0] = on the periodic boundary).
PAIRS = [
    ("aligned", 2e-6, 2e-6, (0, 0, 4.5e-6), (0, 0, 7958), None, 0.0),
    ("side", 2e-6, 2e-6, (5e-6, 0, 0), (0, 0, 7958), None, 0.0),
    ("oblique", 2e-6, 2e-6, _d((3, 2, 4), 6e-6), (1000, 2000, 7958), None, 0.0),
    ("oblique_far", 2e-6, 2e-6, _d((-1, 3, 1), 9e-6), (5000, -3000, 2000), None, 0.0),
    ("unequal", 2e-6, 1.5e-6, _d((2, -1, 3), 7e-6), (-2000, 1000, 6000), None, 0.0),
    ("nonparallel", 2e-6, 2e-6, _d((1, 1, 2), 5.5e-6), (0, 0, 8000), (6000, 0, 6000), 0.0),
    ("across_pbc", 2e-6, 2e-6, _d((3, 0.5, 1), 6e-6), (800, -1500, 7000), None, BOX[0]),
    ("across_pbc_np", 2e-6, 1.5e-6, _d((-2, 1, 1.5), 5e-6), (0, 3000, 7000),
     (4000, 0, 5000), BOX[0]),
    # 10 um from the face on one side, 1 um on the other: needs the full ghost
    # cutoff (LIGGGHTS' granular comm optimization halves it)
    ("across_pbc_far", 2e-6, 2e-6, (11e-6, 1e-6, -1e-6), (3000, 0, 7000), None,
     BOX[0] + 4.5e-6),
    ("inside_rc", 2e-6, 2e-6, _d((1, 2, 2), 12e-6 * (1 - 1e-6)), (1000, 0, 7000), None, 0.0),
    ("outside_rc", 2e-6, 2e-6, _d((1, 2, 2), 12e-6 * (1 + 1e-6)), (1000, 0, 7000), None, 0.0),
]
GUARD = [  # overlapping: evaluated at the contact distance R1 + R2 (pair style alone)
    ("overlap", 2e-6, 2e-6, _d((1, -2, 3), 3.6e-6), (1000, 2000, 7958), None, 0.0),
]


def _layout(pairs):
    """Positions, radii and per-atom fields of the pairs, 40 um apart in y."""
    pos, rad, H = [], [], []
    for k, (_, R1, R2, d, H1, H2, cx) in enumerate(pairs):
        c = np.array([cx, BOX[2] + 20e-6 + 40e-6 * k, 0.0])
        d = np.array(d, float)
        for p in (c + d / 2, c - d / 2):
            p[0] = (p[0] - BOX[0]) % LX + BOX[0]   # wrap into the periodic box
            pos.append(p)
        rad += [R1, R2]
        H += [H1, H1 if H2 is None else H2]
    return np.array(pos), np.array(rad), np.array(H, float)


def _script(pairs, newton, pair_style, extra_out=""):
    pos, rad, H = _layout(pairs)
    lines = [data_header("pairs.data", boundary="p f f", newton=newton)]
    for i in range(len(pos)):
        lines.append(f"group g{i + 1} id {i + 1}\n"
                     f"fix mag{i + 1} g{i + 1} mr/magnetize field {H[i][0]!r} {H[i][1]!r} "
                     f"{H[i][2]!r} model saturated {MS!r}\n")
    lines.append(pair_style)
    lines.append("compute e all pe pair\ncompute pea all pe/atom pair\n"
                 "thermo_style custom step atoms c_e\nthermo_modify format float %.17g\n")
    lines.append(dump_lines(cols=DUMP_COLS + " c_pea"))
    lines.append(extra_out)
    lines.append("run 0\n")
    return "".join(lines), pos, rad, H


def _run(tmp_path, pairs, newton, pair_style):
    script, pos, rad, H = _script(pairs, newton, pair_style)
    write_data(tmp_path / "pairs.data", BOX, pos, rad)
    run = run_lmp(script, tmp_path)
    frame = read_dump(tmp_path / "dump.txt")[0][1]
    energy = thermo_blocks(run.output)[-1]["e"][0]
    return frame, energy, rad, H


def _reference(pairs, rad, H, x, torque=True):
    """Closed forms for each pair: (F1, T1, T2, U) with independent moments."""
    out = []
    for k in range(len(pairs)):
        i, j = 2 * k, 2 * k + 1
        m = [MS * 4.0 / 3.0 * np.pi * rad[a] ** 3 * H[a] / np.linalg.norm(H[a]) for a in (i, j)]
        d = x[i] - x[j]
        d[0] -= LX * np.round(d[0] / LX)
        r = np.linalg.norm(d)
        rc = 3.0 * (rad[i] + rad[j])
        if r >= rc:
            out.append((np.zeros(3), np.zeros(3), np.zeros(3), 0.0, m, d))
            continue
        rmin = rad[i] + rad[j]
        F1 = dipole_force(m[0], m[1], d, rmin)[0]
        B1 = dipole_B(m[1], d, rmin)[0] + MU0 * H[i]
        B2 = dipole_B(m[0], -d, rmin)[0] + MU0 * H[j]
        T1 = np.cross(m[0], B1) if torque else np.zeros(3)
        T2 = np.cross(m[1], B2) if torque else np.zeros(3)
        U = dipole_energy(m[0], m[1], d, rmin)[0]
        out.append((F1, T1, T2, U, m, d))
    return out


PAIR_ALONE = "pair_style mr/dipole\npair_coeff * *\n"
PAIR_ALONE_NOTQ = "pair_style mr/dipole torque no\npair_coeff * *\n"
HYBRID = ("pair_style hybrid/overlay gran model hertz tangential history mr/dipole{opt}\n"
          "pair_coeff * * gran\npair_coeff * * mr/dipole\n")


def _check(frame, energy, pairs, rad, H, torque):
    x = np.column_stack([frame[c] for c in "xyz"])
    f = np.column_stack([frame[c] for c in ("fx", "fy", "fz")])
    t = np.column_stack([frame[c] for c in ("tqx", "tqy", "tqz")])
    mom = np.column_stack([frame[f"f_mr_moment[{k}]"] for k in (1, 2, 3)])
    pea = frame["c_pea"]
    ref = _reference(pairs, rad, H, x, torque)
    Utot = 0.0
    for k, (name, *_rest) in enumerate(pairs):
        i, j = 2 * k, 2 * k + 1
        F1, T1, T2, U, m, d = ref[k]
        Utot += U
        for a, mr in ((i, m[0]), (j, m[1])):
            assert rel_err(mom[a], mr) < 1e-14, (name, mom[a], mr)
        if not np.any(F1):   # beyond the cutoff: no force, energy or pair torque
            assert not np.any(f[[i, j]]), name
            assert pea[i] + pea[j] == 0.0, name
            for a, ma in ((i, m[0]), (j, m[1])):   # only m x B_ext (= 0 here)
                tq = np.cross(ma, MU0 * H[a]) if torque else np.zeros(3)
                assert np.max(np.abs(t[a] - tq)) <= 1e-15 * np.linalg.norm(ma) * MU0 * \
                    np.linalg.norm(H[a]), (name, t[a], tq)
            continue
        assert rel_err(f[i], F1) < TOL, (name, f[i], F1)
        assert rel_err(f[j], -F1) < TOL, (name, f[j], -F1)
        # Newton's third law, to round-off of the force scale
        assert np.max(np.abs(f[i] + f[j])) < 1e-14 * np.max(np.abs(F1)), name
        if torque:
            # torque scale: |T| or, where the torque vanishes by symmetry, the
            # dipole-dipole torque scale k |m1| |m2| / r^3
            scale = max(np.max(np.abs(T1)), np.max(np.abs(T2)),
                        K * np.linalg.norm(m[0]) * np.linalg.norm(m[1]) / np.linalg.norm(d) ** 3)
            assert np.max(np.abs(t[i] - T1)) < TOL * scale, (name, t[i], T1)
            assert np.max(np.abs(t[j] - T2)) < TOL * scale, (name, t[j], T2)
            # Angular momentum: T1 + T2 + d x F1 equals the torque of the applied
            # field alone (zero when both moments lie along one field). Under the
            # overlap guard all terms are those of the pair at the contact distance,
            # so the lever arm is that distance too (the guard does not conserve
            # angular momentum with the true, shorter lever arm).
            text = np.cross(m[0], MU0 * H[i]) + np.cross(m[1], MU0 * H[j])
            r = np.linalg.norm(d)
            lever = d * max(r, rad[i] + rad[j]) / r
            lhs = t[i] + t[j] + np.cross(lever, f[i])
            assert np.max(np.abs(lhs - text)) < 1e-12 * scale, (name, lhs, text)
        else:
            assert not np.any(t[[i, j]]), (name, t[i], t[j])
        assert abs(pea[i] + pea[j] - U) <= TOL * abs(U), (name, pea[i] + pea[j], U)
    assert abs(energy - Utot) <= TOL * np.max(np.abs([r[3] for r in ref])), (energy, Utot)
    return ref


@pytest.mark.parametrize("newton,halo", [("off", "no"), ("on", "no"), ("off", "yes"),
                                         ("on", "yes")])
def test_pair_alone_closed_forms(binary, tmp_path, newton, halo):
    pairs = PAIRS + GUARD
    style = PAIR_ALONE.replace("mr/dipole", f"mr/dipole halo {halo}")
    frame, energy, rad, H = _run(tmp_path, pairs, newton, style)
    ref = _check(frame, energy, pairs, rad, H, torque=True)
    # the configurations really are different: the set spans attraction,
    # repulsion and oblique forces, and the guard pair sits at the contact value
    F = {p[0]: r[0] for p, r in zip(pairs, ref)}
    assert F["aligned"][2] < 0 < F["side"][0]
    k = [p[0] for p in pairs].index("overlap")
    _, R1, R2, d, *_ = pairs[k]
    m = ref[k][4]
    Fbare = dipole_force(m[0], m[1], d)[0]
    assert np.linalg.norm(Fbare) > 1.5 * np.linalg.norm(F["overlap"])


@pytest.mark.parametrize("newton,torque,halo", [("off", "no", "no"), ("off", "yes", "no"),
                                                ("off", "yes", "yes")])
def test_hybrid_with_gran(binary, tmp_path, newton, torque, halo):
    """hybrid/overlay gran + mr/dipole (gran with history needs newton off), particles
    not touching: the same closed forms (with LIGGGHTS' ghosts and with the own halo),
    and torque no gives zero torque with unchanged forces."""
    style = HYBRID.format(opt=(" torque no" if torque == "no" else "") + f" halo {halo}")
    frame, energy, rad, H = _run(tmp_path, PAIRS, newton, style)
    _check(frame, energy, PAIRS, rad, H, torque=(torque == "yes"))


def test_torque_no_changes_only_torque(binary, tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    fa, ea, rad, H = _run(tmp_path / "a", PAIRS, "off", PAIR_ALONE)
    fb, eb, _, _ = _run(tmp_path / "b", PAIRS, "off", PAIR_ALONE_NOTQ)
    for c in ("fx", "fy", "fz"):
        assert np.array_equal(fa[c], fb[c])
    assert ea == eb
    for c in ("tqx", "tqy", "tqz"):
        assert not np.any(fb[c])
    assert np.max(np.abs(fa["tqx"])) > 0
    _check(fb, eb, PAIRS, rad, H, torque=False)


@pytest.mark.parametrize("newton", ["off", "on"])
def test_force_is_minus_grad_energy(binary, tmp_path, newton):
    """F_2 = -dU/dx_2 by central differences of the reported pair energy of separate
    run 0's with atom 2 of each pair displaced by +-h along x, y, z."""
    pairs = [p for p in PAIRS if p[0] in ("aligned", "oblique", "unequal", "nonparallel")]
    script, pos, rad, H = _script(pairs, newton, PAIR_ALONE)
    write_data(tmp_path / "pairs.data", BOX, pos, rad)
    h = 2e-10
    npair = len(pairs)
    groups = "".join(f"group pair{k} id {2 * k + 1} {2 * k + 2}\n"
                     f"compute u{k} pair{k} reduce sum c_pea\n" for k in range(npair))
    cols = " ".join(f"c_u{k}" for k in range(npair))
    script = script.replace("thermo_style custom step atoms c_e",
                            groups + f"thermo_style custom step atoms c_e {cols}")
    moved = []
    for axis in range(3):
        for sign in (1, -1):
            lines = []
            xs = []
            for k in range(npair):
                p = pos[2 * k + 1].copy()
                p[axis] += sign * h
                xs.append(p[axis])
                lines.append(f"set atom {2 * k + 2} x {p[0]!r} y {p[1]!r} z {p[2]!r}\n")
            moved.append(xs)
            script += "".join(lines) + "run 0\n"
    run = run_lmp(script, tmp_path)
    blocks = thermo_blocks(run.output)
    assert len(blocks) == 7
    frame = read_dump(tmp_path / "dump.txt")[0][1]
    f = np.column_stack([frame[c] for c in ("fx", "fy", "fz")])
    for k in range(npair):
        F2 = f[2 * k + 1]
        grad = np.zeros(3)
        for axis in range(3):
            up = blocks[1 + 2 * axis][f"u{k}"][0]
            dn = blocks[2 + 2 * axis][f"u{k}"][0]
            grad[axis] = (up - dn) / (moved[2 * axis][k] - moved[2 * axis + 1][k])
        assert rel_err(-grad, F2) < 1e-6, (pairs[k][0], -grad, F2)
        # and the undisplaced energy itself against the closed form
        U = _reference([pairs[k]], rad[2 * k:2 * k + 2], H[2 * k:2 * k + 2],
                       pos[2 * k:2 * k + 2])[0][3]
        assert abs(blocks[0][f"u{k}"][0] - U) < TOL * abs(U), (pairs[k][0], U)
