"""fix mr/magnetize ... pole_faces zlo Z0 zhi Z1 mu_w MU (doc/fix_mr_magnetize.md, "Pole
faces"; src_plugin/mr_images.h): the film between permeable half-spaces by image dipoles.
Through liggghts-mr (run 0, full precision) against closed forms and an independent numpy
image sum: one dipole above one ideal face (perpendicular and parallel moments: the force of
its image), the force is -dU/dz of the self-image energy (f_ID[7]), finite mu_w scales the
single image by K = (mu_w - 1)/(mu_w + 1), two dipoles near a face (their own and each
other's images, the faces take the reaction: no third law), a dipole between two faces (the
image lattice, generated here by repeated reflection), mode local's moment in its image's
field (closed form for model linear), the combinations refused, and bad input."""
import numpy as np
import pytest

from mrharness import granular_header, read_dump, run_lmp, vec
from mrtest_util import MU0, dipole_B, dipole_energy, dipole_force

R = 2e-6
V = 4.0 / 3.0 * np.pi * R ** 3
MS = 1.2e6
CUTF = 6.0
BOX = (-40e-6, 40e-6, -40e-6, 40e-6, 0.0, 200e-6)
DUMP = ("dump d all custom 1 dump.txt id x y z fx fy fz tqx tqy tqz f_mr_moment[1] "
        "f_mr_moment[2] f_mr_moment[3]\ndump_modify d sort id format \"%d" + " %.17g" * 12
        + "\"\n")


LAST = {}   # the last thermo row of each run, by folder


def run(tmp, pos, field, faces, model=f"saturated {MS!r}", extra="", pair=True, check=True,
        pre_run="", np_=1):
    """run 0 of atoms at pos (radius R) magnetized along field, with pole_faces `faces`;
    returns (x, m, f, t, f_mag[7]) or the Run if not check."""
    lines = [granular_header(box=BOX, boundary="p p f")]
    for p in pos:
        lines.append(f"create_atoms 1 single {p[0]!r} {p[1]!r} {p[2]!r} units box\n")
    lines.append(f"set atom * diameter {2 * R!r} density 7500\n")
    lines.append(f"fix mag all mr/magnetize field {field[0]!r} {field[1]!r} {field[2]!r} "
                 f"model {model} pole_faces {faces} {extra}\n")
    if pair:
        lines.append(f"pair_style mr/dipole cutoff_factor {CUTF} halo no\npair_coeff * *\n")
    lines.append("variable U equal f_mag[7]\nthermo_style custom step v_U\n"
                 + pre_run + "thermo_modify format float %.17g\n" + DUMP + "run 0\n")
    r = run_lmp("".join(lines), tmp, check=False, np_=np_)
    if not check:
        return r
    assert r.returncode == 0, r.output[-3000:]
    fr = read_dump(tmp / "dump.txt")[-1][1]
    LAST[tmp] = {k: float(v[-1]) for k, v in r.thermo().items()}
    return (vec(fr, ""), vec(fr, "f_mr_moment"), vec(fr, "f"), vec(fr, "tq"),
            float(r.thermo()["U"][-1]))


def faces(zlo=10e-6, zhi=190e-6, mu="inf"):
    return f"zlo {zlo!r} zhi {zhi!r} mu_w {mu}"


M = MS * V   # the saturated moment


@pytest.mark.parametrize("direction", ["perpendicular", "parallel"])
def test_one_dipole_above_an_ideal_face(binary, tmp_path, direction):
    """Image K (-m_x, -m_y, m_z) at 2s: perpendicular F_z = -3 mu0 m^2 / (2 pi (2s)^4),
    parallel half of it, both towards the face; no lateral force, no torque."""
    s = 2.6e-6
    field = (0, 0, 8e3) if direction == "perpendicular" else (8e3, 0, 0)
    x, m, f, t, U = run(tmp_path, [(0, 0, 10e-6 + s)], field, faces())
    Fz = -3 * MU0 * M ** 2 / (2 * np.pi * (2 * s) ** 4)
    if direction == "parallel":
        Fz /= 2
    assert abs(f[0, 2] / Fz - 1) < 1e-12, f[0, 2] / Fz
    assert np.abs(f[0, :2]).max() < 1e-12 * abs(Fz) and np.abs(t).max() < 1e-30
    # U = -(1/2) m . B_img: perpendicular -mu0 m^2 / (4 pi (2s)^3), parallel half
    Uref = -MU0 * M ** 2 / (4 * np.pi * (2 * s) ** 3) / (1 if direction == "perpendicular" else 2)
    assert abs(U / Uref - 1) < 1e-12, U / Uref


def test_force_is_minus_dU_dz_of_the_self_image_energy(binary, tmp_path):
    """An oblique moment: F_z against the central difference of f_ID[7] over the height."""
    field = (3e3, 2e3, 6e3)
    s, h = 3.1e-6, 1e-9
    _, _, f, t, _ = run(tmp_path / "c", [(0, 0, 10e-6 + s)], field, faces())
    Up = run(tmp_path / "p", [(0, 0, 10e-6 + s + h)], field, faces())[4]
    Um = run(tmp_path / "m", [(0, 0, 10e-6 + s - h)], field, faces())[4]
    dUdz = (Up - Um) / (2 * h)
    assert abs(f[0, 2] / -dUdz - 1) < 1e-6, (f[0, 2], -dUdz)
    assert np.abs(t).max() > 0.0   # an oblique moment is turned by its image


@pytest.mark.parametrize("mu_w", [2.0, 11.0, 1000.0])
def test_finite_permeability_scales_by_K(binary, tmp_path, mu_w):
    s = 2.6e-6
    F = [run(tmp_path / str(mu), [(0, 0, 10e-6 + s)], (0, 0, 8e3), faces(mu=mu))[2][0, 2]
         for mu in ("inf", repr(mu_w))]
    K = (mu_w - 1) / (mu_w + 1)
    assert abs(F[1] / F[0] / K - 1) < 1e-12, F[1] / F[0] / K


def reflect(z, zlo, zhi, depth):
    """The images of height z by up to `depth` reflections in the planes zlo, zhi:
    {(z_img, n reflections, parity of the in-plane sign)}, built by repeated reflection."""
    seen = {(round(z * 1e15), 0): (z, 0)}
    front = [(z, 0, None)]
    for _ in range(depth):
        nxt = []
        for zz, n, last in front:
            for plane in (zlo, zhi):
                if plane == last:
                    continue   # reflecting twice in one plane gives the point back
                zi = 2 * plane - zz
                key = (round(zi * 1e15), n + 1)
                if key not in seen:
                    seen[key] = (zi, n + 1)
                    nxt.append((zi, n + 1, plane))
        front = nxt
    return [v for v in seen.values() if v[1] > 0]


def image_sum(x, m, zlo, zhi, K, cutf=CUTF, depth=40, virial=False):
    """Force, field (T) and energy on each dipole from the images of all (numpy, brute
    force): image of (x_j, m_j) after n reflections: K^n (-1)^n (m_x, m_y) , K^n m_z."""
    n = len(x)
    F, B, U = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n)
    W = np.zeros((3, 3))   # sum of (x_i - x_img) (x) F
    for j in range(n):
        for zi, k in reflect(x[j, 2], zlo, zhi, depth):
            mi = K ** k * np.array([(-1) ** k * m[j, 0], (-1) ** k * m[j, 1], m[j, 2]])
            xi = np.array([x[j, 0], x[j, 1], zi])
            for i in range(n):
                d = x[i] - xi
                if np.linalg.norm(d) < cutf * R:     # cutoff_factor (R_i + R_j) / 2
                    F[i] += dipole_force(m[i], mi, d, 2 * R)[0]
                    W += np.outer(d, dipole_force(m[i], mi, d, 2 * R)[0])
                    B[i] += dipole_B(mi, d, 2 * R)[0]
                    U[i] += 0.5 * dipole_energy(m[i], mi, d, 2 * R)[0]
    return (F, B, U, W) if virial else (F, B, U)


def test_two_dipoles_near_a_face(binary, tmp_path):
    """Each is pulled by its own image and by the other's; the pair force (pair mr/dipole)
    is equal and opposite, the image forces are not (the face takes the reaction). The
    fix's virial (x_i - x_img) F enters compute pressure: P_xx and P_zz change by W / V."""
    pos = np.array([(0, 0, 13e-6), (4.5e-6, 1e-6, 12.5e-6)])
    field = (2e3, 0, 7e3)
    press = "compute p all pressure thermo_temp virial\nthermo_style custom step v_U c_p[1] c_p[3] c_p[5]\n"
    x, m, f, t, U = run(tmp_path / "on", pos, field, faces(), pre_run=press)
    _, _, f0, t0, _ = run(tmp_path / "off", pos, field, "none", pre_run=press)
    Fi, Bi, Ui, Wi = image_sum(x, m, 10e-6, 190e-6, 1.0, virial=True)
    vol = np.prod(np.diff(np.reshape(BOX, (3, 2)), axis=1))
    for col, (a, b) in (("p[1]", (0, 0)), ("p[3]", (2, 2))):
        dP = LAST[tmp_path / "on"][col] - LAST[tmp_path / "off"][col]
        assert abs(dP / (Wi[a, b] / vol) - 1) < 1e-9, (col, dP, Wi[a, b] / vol)
    # xz: the two cross terms (x_i - x_img,j) F_z cancel between i and j (mirror symmetry)
    dPxz = LAST[tmp_path / "on"]["p[5]"] - LAST[tmp_path / "off"]["p[5]"]
    assert abs(dPxz) <= 1e-12 * abs(Wi[2, 2] / vol) and abs(Wi[0, 2]) <= 1e-12 * abs(Wi[2, 2])
    assert np.abs(f - f0 - Fi).max() < 1e-12 * np.abs(Fi).max(), (f - f0, Fi)
    assert np.abs(t - t0 - np.cross(m, Bi)).max() < 1e-12 * np.abs(np.cross(m, Bi)).max()
    assert abs(U / Ui.sum() - 1) < 1e-12
    assert np.abs((f - f0).sum(axis=0)).max() > 0.1 * np.abs(Fi).max()   # no third law


@pytest.mark.parametrize("mu,np_", [("inf", 1), ("7.5", 1), ("7.5", 2)])
def test_dipole_between_two_faces_is_the_image_lattice(binary, tmp_path, mu, np_):
    """A gap L of 5 um (spheres of 4 um), the cutoff 12 um: beyond the first images, the
    second ones (z +- 2L) and third ones contribute. np 2: the partner a ghost atom."""
    zlo, zhi = 10e-6, 15e-6
    pos = np.array([(-2e-6, 0, 12.3e-6), (2.2e-6, -1e-6, 12.7e-6)])
    field = (1e3, 2e3, 5e3)
    x, m, f, t, U = run(tmp_path / "on", pos, field, faces(zlo, zhi, mu), np_=np_)
    _, _, f0, t0, _ = run(tmp_path / "off", pos, field, "none", np_=np_)
    K = 1.0 if mu == "inf" else (float(mu) - 1) / (float(mu) + 1)
    Fi, Bi, Ui = image_sum(x, m, zlo, zhi, K)
    assert np.abs(f - f0 - Fi).max() < 1e-11 * np.abs(Fi).max()
    assert np.abs(t - t0 - np.cross(m, Bi)).max() < 1e-11 * np.abs(np.cross(m, Bi)).max()
    assert abs(U / Ui.sum() - 1) < 1e-11
    # the lattice beyond the first images matters here: first images alone are off
    F1, _, _ = image_sum(x, m, zlo, zhi, K, depth=1)
    assert np.abs(F1 - Fi).max() > 1e-3 * np.abs(Fi).max()


def test_mode_local_moment_sees_its_image(binary, tmp_path):
    """model linear chi, one sphere at height s, field along z: m = a H0 / (1 - 2 a / (4 pi
    (2s)^3)), a = V chi / (1 + chi/3) (demag sphere), from its image K m at 2s."""
    chi, H0, s = 5.0, 1e4, 2.2e-6
    a = V * chi / (1 + chi / 3)
    _, m, f, _, _ = run(tmp_path, [(0, 0, 10e-6 + s)], (0, 0, H0), faces(),
                        model=f"linear {chi}",
                        extra="demag sphere mode local tolerance 1e-14 max_iter 500")
    mref = a * H0 / (1 - 2 * a / (4 * np.pi * (2 * s) ** 3))
    assert abs(m[0, 2] / mref - 1) < 1e-10, m[0, 2] / mref
    assert abs(m[0, 2] / (a * H0) - 1) > 0.01   # the image raises the moment
    Fz = -3 * MU0 * mref ** 2 / (2 * np.pi * (2 * s) ** 4)
    assert abs(f[0, 2] / Fz - 1) < 1e-9


@pytest.mark.parametrize("model", ["linear 5.0", "three_domain"])
def test_krylov_equals_jacobi_with_images(binary, tmp_path, model):
    """solver krylov's operator holds the images: the moments of a cluster between two close
    faces equal the Jacobi sweeps' to the tolerance."""
    pos = [(0, 0, 12.3e-6), (4.2e-6, -1e-6, 12.7e-6), (-1e-6, 4.1e-6, 12.5e-6)]
    fc = faces(10e-6, 15e-6, "20")
    common = "demag sphere mode local tolerance 1e-12 max_iter 3000"
    mj = run(tmp_path / "j", pos, (0, 1e3, 3e4), fc, model=model, extra=common)[1]
    mk = run(tmp_path / "k", pos, (0, 1e3, 3e4), fc, model=model,
             extra=common + " solver krylov")[1]
    m0 = run(tmp_path / "none", pos, (0, 1e3, 3e4), "none", model=model, extra=common)[1]
    assert np.abs(mk - mj).max() < 1e-9 * np.abs(mj).max(), np.abs(mk - mj).max()
    assert np.abs(mj - m0).max() > 1e-3 * np.abs(mj).max()   # the images matter here


@pytest.mark.parametrize("solver", ["jacobi", "krylov"])
def test_far_field_with_ideal_faces_is_the_cavity_field(binary, tmp_path, solver):
    """far_field slab with ideal pole faces: film and images are an infinite medium, the far
    term is Ms/3 at every height (no face correction c(z)). One linear sphere between faces
    5 um apart: m = a H0 / (1 - a / (3 A L) - a sum_img 2 / (4 pi d^3)), the images on its
    axis at distances d (all with m_z, K = 1) from repeated reflection, A L the film's volume."""
    chi, H0, z = 5.0, 1e4, 12.1e-6
    zlo, zhi = 10e-6, 15e-6
    a = V * chi / (1 + chi / 3)
    fc = faces(zlo, zhi)
    _, m, _, _, _ = run(tmp_path, [(0, 0, z)], (0, 0, H0), fc, model=f"linear {chi}",
                        extra=f"demag sphere mode local tolerance 1e-14 max_iter 3000 solver "
                              f"{solver} far_field slab zlo {zlo!r} zhi {zhi!r}")
    d = np.array([abs(z - zi) for zi, _ in reflect(z, zlo, zhi, 40)])
    d = d[d < CUTF * R]
    lattice = np.sum(2 / (4 * np.pi * np.maximum(d, 2 * R) ** 3))
    A = (BOX[1] - BOX[0]) * (BOX[3] - BOX[2])
    mref = a * H0 / (1 - a / (3 * A * (zhi - zlo)) - a * lattice)
    assert abs(m[0, 2] / mref - 1) < 1e-10, m[0, 2] / mref
    # the far term is there: without it the moment is lower by a / (3 A L) ~ 6e-4
    assert abs(m[0, 2] / (a * H0 / (1 - a * lattice)) - 1) > 1e-4


BAD = [
    ("zlo 1e-5 zhi 1e-6 mu_w inf", "pole_faces needs zlo < zhi, got zlo 1e-05 zhi 1e-06"),
    ("zlo 0 zhi 1e-4 mu_w 0", "pole_faces mu_w must be > 0"),
    ("zlo 0 zhi 1e-4 mu_w abc", "keyword 'pole_faces mu_w' expects a finite number, got 'abc'"),
    ("zlo 0 zhi 1e-4 mu 5", "pole_faces needs 'zlo Z0 zhi Z1 mu_w MU' (or none)"),
    ("bottom 0 top 1e-4 mu_w 5", "pole_faces needs 'zlo Z0 zhi Z1 mu_w MU' (or none)"),
    # the short form of the text: named, not "missing its value"
    ("-4e-6 4e-6", "pole_faces needs 'zlo Z0 zhi Z1 mu_w MU' (or none), got '-4e-6 4e-6'"),
    ("zlo 0 zhi 1e-4", "pole_faces needs 'zlo Z0 zhi Z1 mu_w MU' (or none), got 'zlo 0 zhi 1e-4'"),
    ("zlo 0 zhi 1e-4 mu_w 50 far_field slab zlo 0 zhi 1e-4 mode local",
     "pole_faces with far_field slab needs ideal faces (mu_w inf), got mu_w 50"),
    ("zlo 0 zhi 1e-4 mu_w inf far_field slab zlo 0 zhi 1e-4 mode local applied B",
     "pole_faces with far_field slab needs applied H"),
    ("zlo 0 zhi 1e-4 mu_w inf far_field slab zlo 0 zhi 2e-4 mode local",
     "pole_faces and far_field slab need the same faces, got pole_faces zlo 0 zhi 0.0001"),
]


@pytest.mark.parametrize("args,says", BAD)
def test_bad_input(binary, tmp_path, args, says):
    r = run(tmp_path, [(0, 0, 20e-6)], (0, 0, 8e3), args, check=False)
    assert r.returncode != 0 and says in r.error_message(), r.error_message()


def test_atom_outside_the_faces_and_no_pair(binary, tmp_path):
    r = run(tmp_path / "out", [(0, 0, 5e-6)], (0, 0, 8e3), faces(), check=False)
    assert r.returncode != 0
    assert "atom 1 at z = 5e-06 lies outside the faces zlo 1e-05 zhi 0.00019" in r.error_message()
    r = run(tmp_path / "nopair", [(0, 0, 20e-6)], (0, 0, 8e3), faces(), pair=False,
            extra="\npair_style gran model hertz tangential history\npair_coeff * *",
            check=False)
    assert r.returncode != 0 and "pole_faces needs pair_style mr/dipole" in r.error_message()


def moving_pair(velocity, pair_extra):
    """Two spheres near the lower face moving at `velocity`, saturated, ideal faces, nve."""
    lines = [granular_header(box=BOX, boundary="p p f", skin=0.5e-6)]
    for p in [(-3e-6, 0, 13e-6), (3e-6, 0.5e-6, 13.5e-6)]:
        lines.append(f"create_atoms 1 single {p[0]!r} {p[1]!r} {p[2]!r} units box\n")
    return "".join(lines) + (
        f"set atom * diameter {2 * R!r} density 7500\nvelocity all set {velocity} units box\n"
        f"fix mag all mr/magnetize field 1e3 0 8e3 model saturated {MS!r} "
        f"pole_faces {faces()}\n"
        f"pair_style mr/dipole cutoff_factor {CUTF} halo no{pair_extra}\npair_coeff * *\n"
        "fix nve all nve/sphere\ntimestep 1e-9\n")


def test_moving_particles_keep_their_images(binary, tmp_path):
    """300 steps of two moving spheres (reneighborings): at the end the force is the pair's
    plus the images' of the final positions; the restart record names the faces."""
    script = (moving_pair("4 0 0", "") + DUMP.replace("custom 1 ", "custom 300 ")
              + "run 300\nwrite_restart state.restart\n")
    r = run_lmp(script, tmp_path)
    assert int(r.output.split("Neighbor list builds =")[1].split()[0]) >= 1
    fr = read_dump(tmp_path / "dump.txt")[-1][1]
    x, m, f = vec(fr, ""), vec(fr, "f_mr_moment"), vec(fr, "f")
    assert abs(x[0, 0] - (-3e-6)) > 1e-6   # moved by more than the skin
    Fi, _, _ = image_sum(x, m, 10e-6, 190e-6, 1.0)
    d = x[0] - x[1]
    d[0] -= 80e-6 * np.round(d[0] / 80e-6)
    Fp = dipole_force(m[0], m[1], d, 2 * R)[0]
    ref = Fi + np.array([Fp, -Fp])
    assert np.abs(f - ref).max() < 1e-10 * np.abs(ref).max(), (f, ref)
    again = ("atom_style granular\natom_modify map array\ncommunicate single vel yes\n"
             "newton off\nhard_particles yes\nread_restart state.restart\nneighbor 0.5e-6 bin\n"
             f"fix mag all mr/magnetize field 1e3 0 8e3 model saturated {MS!r} "
             f"pole_faces {faces(mu='50')}\n"
             f"pair_style mr/dipole cutoff_factor {CUTF} halo no\npair_coeff * *\nrun 1\n")
    msgs = " ".join(w for w in run_lmp(again, tmp_path).warnings() if "mr/magnetize" in w)
    assert "pole_faces zlo 1e-05 zhi 0.00019 mu_w inf; this input sets" in msgs, msgs
    assert "pole_faces zlo 1e-05 zhi 0.00019 mu_w 50" in msgs.split("this input sets")[1], msgs


def test_atom_outside_the_faces_on_another_rank(binary, tmp_path):
    """Under np 2 the rank that holds the atom below the face and the other one stop alike
    (error->all from every rank: no hang), naming the atom."""
    r = run(tmp_path, [(-20e-6, 0, 20e-6), (20e-6, 0, 5e-6)], (0, 0, 8e3), faces(), np_=2,
            check=False)
    assert r.returncode != 0
    assert "atom 2 at z = 5e-06 lies outside the faces" in r.error_message(), r.output[-2000:]


@pytest.mark.parametrize("every", [1, 4])
def test_images_replayed_with_the_pair_every_k(binary, tmp_path, every):
    """pair mr/dipole every k replays its forces between evaluations; the images do the same
    (from the same evaluation), so the total force on the spheres is constant over a replay
    and changes at the next evaluation; with every 1 it changes every step."""
    r = run_lmp(moving_pair("0 0 4", f" every {every}") + DUMP + "run 8\n", tmp_path)
    assert int(r.output.split("Neighbor list builds =")[1].split()[0]) == 0
    f = np.array([vec(fr, "f") for _, fr in read_dump(tmp_path / "dump.txt")])  # steps 0..8
    assert f.shape[0] == 9
    change = [np.abs(f[s] - f[s - 1]).max() / np.abs(f[0]).max() for s in range(1, 9)]
    if every == 1:
        assert min(change) > 1e-6, change           # the self-image moves with z
    else:
        for s in range(1, 9):
            if s % every:
                assert change[s - 1] == 0.0, (s, change)   # replayed bit for bit
            else:
                assert change[s - 1] > 1e-6, (s, change)   # evaluated again
