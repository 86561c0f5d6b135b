"""fix mr/faxen through liggghts-mr: single free spheres against closed forms.

Faxen's laws in a linear Couette field (doc/model.md §4):
  F = 6 pi eta R (v_f(z) - v),  T = 8 pi eta R^3 (Omega_f - omega),
  v_f(z) = vlo + (vhi - vlo)(z - zlo)/L,  Omega_f = vort * (-(dv_y/dz), dv_x/dz, 0),
vort = 1/2 (curl/2, default) or 1 (`vorticity paper`).
"""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import mrharness as _h  # noqa: E402
granular_header, read_dump, run_lmp = _h.granular_header, _h.read_dump, _h.run_lmp

PI = math.pi
BOX = (-20e-6, 20e-6, -20e-6, 20e-6, -20e-6, 20e-6)
ZLO, ZHI = -18e-6, 22e-6        # the flow's walls need not be the box faces
L = ZHI - ZLO
COLS = ["id", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz", "radius", "mass"]


def sphere(z, R=2e-6, rho=7500.0, v=(0, 0, 0), w=(0, 0, 0), x=0.0, y=0.0):
    return dict(x=x, y=y, z=z, R=R, rho=rho, v=v, w=w)


def script(atoms, eta, vlo, vhi, dt, nsteps, dump_every=None, faxen_opts="", before="",
           after="", zlo=ZLO, zhi=ZHI, group="all", thermo_every=None, extra=""):
    """One granular box, the given spheres, nve/sphere, [before] mr/faxen [after]."""
    lines = [granular_header(box=BOX, boundary="p p f"),
             "pair_style gran model hertz tangential history",
             "pair_coeff * *"]
    for k, a in enumerate(atoms, start=1):
        lines += [
            f"create_atoms 1 single {a['x']:.17g} {a['y']:.17g} {a['z']:.17g} units box",
            f"set atom {k} diameter {2 * a['R']:.17g} density {a['rho']:.17g}",
            "set atom {} vx {:.17g} vy {:.17g} vz {:.17g} omegax {:.17g} omegay {:.17g} "
            "omegaz {:.17g}".format(k, *a["v"], *a["w"]),
        ]
    vl = " ".join(str(c) for c in vlo)
    vh = " ".join(str(c) for c in vhi)
    lines += [
        extra,
        "fix integ all nve/sphere",
        before,
        f"fix fx {group} mr/faxen viscosity {eta} couette zlo {zlo} zhi {zhi} "
        f"vlo {vl} vhi {vh} {faxen_opts}",
        after,
        f"timestep {dt!r}",
        "thermo_style custom step atoms f_fx[1] f_fx[2] f_fx[3] f_fx[4] f_fx[5] f_fx[6]",
        "thermo_modify lost error norm no format float %.17g",
        f"thermo {thermo_every or max(nsteps, 1)}",
    ]
    if dump_every:
        lines += [f"dump d all custom {dump_every} dump.txt {' '.join(COLS)}",
                  'dump_modify d format "%d' + " %.17g" * (len(COLS) - 1) + '"']
    lines.append(f"run {nsteps}")
    return "\n".join(lines) + "\n"


def mass(a):
    return a["rho"] * 4.0 / 3.0 * PI * a["R"] ** 3


def tau_v(a, eta):
    return mass(a) / (6 * PI * eta * a["R"])


def tau_w(a, eta):
    return 0.4 * mass(a) * a["R"] ** 2 / (8 * PI * eta * a["R"] ** 3)


def v_fluid(z, vlo, vhi, zlo=ZLO, zhi=ZHI):
    s = (z - zlo) / (zhi - zlo)
    return np.asarray(vlo, float) + (np.asarray(vhi, float) - np.asarray(vlo, float)) * s


def omega_fluid(vlo, vhi, vort, zlo=ZLO, zhi=ZHI):
    # (1/2 or 1) x curl of (u(z), w(z), 0) = (-dw/dz, du/dz, 0)
    L_ = zhi - zlo
    return vort * np.array([-(vhi[1] - vlo[1]) / L_, (vhi[0] - vlo[0]) / L_, 0.0])


def state(frame, i=0):
    v = np.array([frame["vx"][i], frame["vy"][i], frame["vz"][i]])
    w = np.array([frame["omegax"][i], frame["omegay"][i], frame["omegaz"][i]])
    return v, w


def fxcol(th, k):
    """Thermo column of f_fx[k] (LIGGGHTS prints it as fx[k])."""
    return th[f"f_fx[{k}]"] if f"f_fx[{k}]" in th else th[f"fx[{k}]"]


def rel(a, b):
    return np.linalg.norm(np.asarray(a) - np.asarray(b)) / np.linalg.norm(b)


PAPER_FLOW = ((0.1, 0, 0), (0, 0, 0))
GENERAL_FLOW = ((0.1, 0.03, 0), (-0.02, 0.05, 0))


@pytest.mark.parametrize("opt,vort,flow", [
    ("", 0.5, PAPER_FLOW),
    ("vorticity half", 0.5, GENERAL_FLOW),
    ("vorticity paper", 1.0, PAPER_FLOW),
    ("vorticity paper", 1.0, GENERAL_FLOW),
], ids=["default-paperflow", "half-general", "paper-paperflow", "paper-general"])
def test_free_sphere_relaxes_to_fluid_motion(binary, tmp_path, opt, vort, flow):
    vlo, vhi = flow
    eta = 1e-3
    a = sphere(3e-6, v=(-0.05, 0.02, 0.004), w=(300.0, 500.0, -800.0))
    dt = 1e-8
    nsteps = 20000                      # 30 tau_v, 100 tau_w
    assert nsteps * dt > 25 * tau_v(a, eta)
    run_lmp(script([a], eta, vlo, vhi, dt, nsteps, dump_every=nsteps, faxen_opts=opt), tmp_path)
    frames = read_dump(tmp_path / "dump.txt")
    _, f0 = frames[0]
    _, f = frames[-1]
    assert abs(f0["mass"][0] / mass(a) - 1) < 1e-12
    v, w = state(f)
    z = f["z"][0]
    # the particle drifted in z before its vz relaxed: v_f is taken at its final z
    assert abs(z - a["z"] - a["v"][2] * tau_v(a, eta)) < 1e-3 * a["v"][2] * tau_v(a, eta)
    # ... a drift that the 1e-6 check resolves
    assert rel(v_fluid(a["z"], vlo, vhi), v_fluid(z, vlo, vhi)) > 1e-4
    assert rel(v, v_fluid(z, vlo, vhi)) < 1e-6
    wf = omega_fluid(vlo, vhi, vort)
    assert rel(w, wf) < 1e-6
    if flow is PAPER_FLOW:   # Omega_y = -V/(2L), or -V/L with vorticity paper
        assert abs(wf[1] / (-vort * 2 * 0.1 / (2 * L)) - 1) < 1e-15


@pytest.mark.parametrize("push", ["addforce", "gravity"])
@pytest.mark.parametrize("scheme", ["exponential", "explicit"])
def test_stokes_terminal_velocity(binary, tmp_path, push, scheme):
    eta = 1e-3
    a = sphere(0.0)
    dt, nsteps = 1e-8, 20000
    if push == "addforce":
        F = np.array([1e-9, -2e-9, 5e-10])
        before = "fix push all addforce {} {} {}".format(*F)
    else:
        g = 9.81
        F = mass(a) * g * np.array([0.0, 0.6, -0.8])
        before = "fix push all gravity 9.81 vector 0 0.6 -0.8"
    run = run_lmp(script([a], eta, (0, 0, 0), (0, 0, 0), dt, nsteps, dump_every=nsteps,
                         faxen_opts=f"scheme {scheme}", before=before), tmp_path)
    # the pushing fix is defined before mr/faxen: no ordering warning
    assert not [m for m in run.warnings() if "mr/faxen" in m]
    _, f = read_dump(tmp_path / "dump.txt")[-1]
    v, w = state(f)
    assert rel(v, F / (6 * PI * eta * a["R"])) < 1e-6
    assert np.linalg.norm(w) < 1e-12
    # the fix's global vector: the drag balances the push
    th = run.thermo()
    drag = np.array([fxcol(th, k)[-1] for k in (1, 2, 3)])
    assert rel(drag, -F) < 1e-6


def test_force_defined_after_faxen_is_warned(binary, tmp_path):
    a = sphere(0.0)
    run = run_lmp(script([a], 1e-3, (0, 0, 0), (0, 0, 0), 1e-8, 0,
                         after="fix push all addforce 1e-9 0 0"), tmp_path)
    msgs = [m for m in run.warnings() if "mr/faxen" in m]
    assert msgs and "push" in msgs[0] and "addforce" in msgs[0], run.warnings()


# explicit: error ~ (t/tau) h/2 (< 8e-4 here); exponential: O(h^2), step-exact
@pytest.mark.parametrize("scheme,tol", [("explicit", 2e-3), ("exponential", 1e-6)])
def test_transient_is_exponential(binary, tmp_path, scheme, tol):
    eta = 1e-3
    a = sphere(0.0, v=(0.01, -0.004, 0.0), w=(0.0, 200.0, 1000.0))
    tv, tw = tau_v(a, eta), tau_w(a, eta)
    dt = 2e-4 * tw                      # h_w = 2e-4, h_v = 6e-5: small steps
    every = 500
    nsteps = every * int(5 * tv / dt / every)
    run = run_lmp(script([a], eta, (0, 0, 0), (0, 0, 0), dt, nsteps, dump_every=every,
                         faxen_opts=f"scheme {scheme}", thermo_every=every), tmp_path)
    frames = read_dump(tmp_path / "dump.txt")
    th = run.thermo()
    t = np.array([s for s, _ in frames]) * dt
    V = np.array([state(f)[0] for _, f in frames])
    W = np.array([state(f)[1] for _, f in frames])
    v0, w0 = np.array(a["v"]), np.array(a["w"])
    ev = np.exp(-t / tv)[:, None] * v0
    ew = np.exp(-t / tw)[:, None] * w0
    err_v = np.linalg.norm(V - ev, axis=1) / np.linalg.norm(ev, axis=1)
    keep = t < 8 * tw
    err_w = (np.linalg.norm(W - ew, axis=1) / np.linalg.norm(ew, axis=1))[keep]
    assert err_v.max() < tol, err_v.max()
    assert err_w.max() < tol, err_w.max()
    # ... and a 1 % error in tau would be seen
    wrong = np.exp(-t / (1.01 * tv))[:, None] * v0
    assert (np.linalg.norm(V - wrong, axis=1) / np.linalg.norm(wrong, axis=1)).max() > 5 * tol

    # the global vector is the drag 6 pi eta R (v_f - v) and 8 pi eta R^3 (Omega_f - omega)
    # (v_f = 0 here); at small steps the half-step velocity it uses differs by h/2
    assert np.array_equal(th["Step"], [s for s, _ in frames])
    F = np.column_stack([fxcol(th, k) for k in (1, 2, 3)])
    T = np.column_stack([fxcol(th, k) for k in (4, 5, 6)])
    Fd = -6 * PI * eta * a["R"] * V
    Td = -8 * PI * eta * a["R"] ** 3 * W
    assert (np.linalg.norm(F - Fd, axis=1) / np.linalg.norm(Fd, axis=1)).max() < 2 * dt / tv
    assert (np.linalg.norm(T - Td, axis=1) / np.linalg.norm(Td, axis=1))[keep].max() < 2 * dt / tw


def test_global_vector_is_total_drag(binary, tmp_path):
    """run 0: the drag at setup from the given velocities, summed over the group only.
    The exponential scheme folds the forces already on the atom (here a fix
    addforce defined before mr/faxen) into the step: F = phi (F_drag + F_o) - F_o."""
    eta = 2e-3
    vlo, vhi = (0.1, -0.05, 0), (0.02, 0.07, 0)
    rng = np.random.default_rng(3)
    atoms = [sphere(z, R=R, rho=rho, x=x, v=tuple(rng.normal(0, 0.05, 3)),
                    w=tuple(rng.normal(0, 2e3, 3)))
             for x, z, R, rho in [(-15e-6, -12e-6, 1e-6, 7500), (-5e-6, -3e-6, 1.5e-6, 7500),
                                  (5e-6, 6e-6, 2e-6, 5000), (15e-6, 14e-6, 2.5e-6, 7500)]]
    extra = "group drag id 1 2 3"              # atom 4 is outside the fix's group
    dt = 3e-7                                   # large h, so the exponential factor matters
    f_other = np.array([1e-9, -2e-9, 3e-9])
    for scheme in ("explicit", "exponential"):
        run = run_lmp(script(atoms, eta, vlo, vhi, dt, 0, faxen_opts=f"scheme {scheme}",
                             extra=extra, group="drag", before="fix push all addforce {} {} {}"
                             .format(*f_other)), tmp_path / scheme)
        th = run.thermo()
        got = np.array([fxcol(th, k)[0] for k in range(1, 7)])
        want = np.zeros(6)
        factors = []
        wf = omega_fluid(vlo, vhi, 0.5)
        for a in atoms[:3]:
            gv, gw = 6 * PI * eta * a["R"], 8 * PI * eta * a["R"] ** 3
            m, I = mass(a), 0.4 * mass(a) * a["R"] ** 2
            pv = pw = 1.0
            if scheme == "exponential":        # (1 - exp(-h))/h, h = gamma dt / inertia
                hv, hw = gv * dt / m, gw * dt / I
                pv, pw = -math.expm1(-hv) / hv, -math.expm1(-hw) / hw
                factors.append(pw)
            want[:3] += pv * (gv * (v_fluid(a["z"], vlo, vhi) - a["v"]) + f_other) - f_other
            want[3:] += pw * gw * (wf - a["w"])
        assert rel(got[:3], want[:3]) < 1e-12, scheme
        assert rel(got[3:], want[3:]) < 1e-12, scheme
        if scheme == "exponential":
            assert min(factors) < 0.7           # the factor really was exercised


def test_stiff_drag_exponential_stable_explicit_not(binary, tmp_path):
    """Viscous oil and small spheres: dt / tau_w = 16, dt / tau_v = 4.8."""
    eta = 1.0
    a = sphere(2e-6, R=0.5e-6)
    tv, tw = tau_v(a, eta), tau_w(a, eta)
    dt = 16 * tw
    assert dt / tw >= 10 and dt / tv > 2           # explicit needs dt < 2 tau
    vlo, vhi = PAPER_FLOW
    vf = v_fluid(a["z"], vlo, vhi)
    wf = omega_fluid(vlo, vhi, 0.5)

    # exponential (default): finite, monotone (no overshoot), converged
    n = 200
    run_lmp(script([a], eta, vlo, vhi, dt, n, dump_every=1), tmp_path / "exp")
    frames = read_dump(tmp_path / "exp" / "dump.txt")
    V = np.array([state(f)[0] for _, f in frames])
    W = np.array([state(f)[1] for _, f in frames])
    assert np.all(np.isfinite(V)) and np.all(np.isfinite(W))
    assert np.all(V[:, 0] >= 0) and np.all(V[:, 0] <= vf[0] * (1 + 1e-12))
    assert np.all(W[:, 1] <= 0) and np.all(W[:, 1] >= wf[1] * (1 + 1e-12))
    assert np.all(np.diff(V[:, 0]) >= 0) and np.all(np.diff(W[:, 1]) <= 0)
    assert rel(V[-1], vf) < 1e-6 and rel(W[-1], wf) < 1e-6

    # explicit at the same step: the deviation is amplified by 1 - dt/tau each
    # step (|1 - dt/tau| > 1), alternating in sign -- it blows up
    n = 8
    run_lmp(script([a], eta, vlo, vhi, dt, n, dump_every=1, faxen_opts="scheme explicit"),
            tmp_path / "explicit")
    frames = read_dump(tmp_path / "explicit" / "dump.txt")
    dv = np.array([state(f)[0][0] for _, f in frames]) - vf[0]
    dw = np.array([state(f)[1][1] for _, f in frames]) - wf[1]
    assert abs(dv[-1]) > 1e3 * abs(dv[0]) and abs(dw[-1]) > 1e6 * abs(dw[0])
    assert np.all(np.sign(dv[2:]) == -np.sign(dv[1:-1]))
    assert np.all(np.sign(dw[2:]) == -np.sign(dw[1:-1]))
    assert np.allclose(dv[2:] / dv[1:-1], 1 - dt / tv, rtol=1e-6, atol=0)
    assert np.allclose(dw[2:] / dw[1:-1], 1 - dt / tw, rtol=1e-6, atol=0)


def test_ramp_variable_is_followed(binary, tmp_path):
    """vlo_x = a t (v_name): v_x(t) = s a (t - tau (1 - exp(-t/tau))), s = (zhi - z)/L."""
    eta = 1e-3
    a0 = sphere(3e-6)
    tv, tw = tau_v(a0, eta), tau_w(a0, eta)
    dt = 1e-4 * tv
    nsteps = 30000                                # 3 tau_v
    acc = 5e3                                     # m/s^2: V reaches 0.1 m/s
    extra = f"variable V equal {acc!r}*step*{dt!r}"
    run_lmp(script([a0], eta, ("v_V", 0, 0), (0, 0, 0), dt, nsteps, dump_every=1000,
                   extra=extra), tmp_path)
    frames = read_dump(tmp_path / "dump.txt")[1:]
    t = np.array([s for s, _ in frames]) * dt
    V = np.array([state(f)[0] for _, f in frames])
    W = np.array([state(f)[1] for _, f in frames])
    s = (ZHI - a0["z"]) / L
    vx = s * acc * (t - tv * (-np.expm1(-t / tv)))
    wy = -0.5 * acc / L * (t - tw * (-np.expm1(-t / tw)))
    assert np.max(np.abs(V[:, 0] / vx - 1)) < 1e-6
    assert np.max(np.abs(W[:, 1] / wy - 1)) < 1e-6
    assert np.max(np.abs(V[:, 1:])) == 0 and np.max(np.abs(W[:, [0, 2]])) == 0
    # a constant V (the variable not followed) would be far off
    assert V[-1, 0] < 0.8 * s * acc * t[-1]


def test_all_values_as_variables(binary, tmp_path):
    """viscosity, both walls and wall velocities as v_name; against an ODE solve."""
    a0 = sphere(1e-6)
    eta0 = 1e-3
    tv = tau_v(a0, eta0)
    dt = 1e-4 * tv
    nsteps = 20000
    T = nsteps * dt
    # the time step is fixed; t = step * dt
    p = dict(dt=dt, T=T)
    extra = "\n".join([
        "variable t equal step*{dt!r}".format(**p),
        "variable eta equal 1e-3*(1+0.5*sin(2*PI*v_t/{T!r}))".format(**p),
        "variable zlo equal -18e-6+2e-6*v_t/{T!r}".format(**p),
        "variable zhi equal 22e-6-4e-6*v_t/{T!r}".format(**p),
        "variable ux equal 0.1*v_t/{T!r}".format(**p),
        "variable uy equal -0.04*(v_t/{T!r})^2".format(**p),
        "variable hx equal -0.03*v_t/{T!r}".format(**p),
    ])
    run_lmp(script([a0], "v_eta", ("v_ux", "v_uy", 0), ("v_hx", 0.01, 0), dt, nsteps,
                   dump_every=1000, zlo="v_zlo", zhi="v_zhi", extra=extra), tmp_path)
    frames = read_dump(tmp_path / "dump.txt")
    t = np.array([s for s, _ in frames]) * dt
    V = np.array([state(f)[0] for _, f in frames])
    W = np.array([state(f)[1] for _, f in frames])

    R, m = a0["R"], mass(a0)
    I = 0.4 * m * R ** 2

    def flow(tt):
        u = tt / T
        eta = eta0 * (1 + 0.5 * math.sin(2 * PI * u))
        zlo, zhi = -18e-6 + 2e-6 * u, 22e-6 - 4e-6 * u
        vlo = (0.1 * u, -0.04 * u * u, 0.0)
        vhi = (-0.03 * u, 0.01, 0.0)
        return eta, v_fluid(a0["z"], vlo, vhi, zlo, zhi), omega_fluid(vlo, vhi, 0.5, zlo, zhi)

    def rhs(tt, y):
        eta, vf, wf = flow(tt)
        return np.r_[6 * PI * eta * R * (vf - y[:3]) / m, 8 * PI * eta * R ** 3 * (wf - y[3:]) / I]

    sol = solve_ivp(rhs, (0, T), np.zeros(6), t_eval=t, rtol=1e-11, atol=1e-14, method="DOP853")
    ref = sol.y.T
    scale_v = np.max(np.abs(ref[:, :3]))
    scale_w = np.max(np.abs(ref[:, 3:]))
    err_v = np.max(np.abs(V - ref[:, :3])) / scale_v
    err_w = np.max(np.abs(W - ref[:, 3:])) / scale_w
    assert err_v < 1e-6 and err_w < 1e-6, (err_v, err_w)
    # the time dependence matters: with the flow frozen at its t = T/2 values
    # the answer would be far off
    eta_h, vf_h, wf_h = flow(T / 2)
    frozen = vf_h * -np.expm1(-t[-1] * 6 * PI * eta_h * R / m)
    assert rel(V[-1], frozen) > 0.1


def test_mixed_sizes_and_densities_each_follow_their_own_relaxation(binary, tmp_path):
    """Spheres of three radii and two densities, interleaved in atom order (the fix
    reuses drag coefficients and exponential factors while R and m repeat, so every
    change must be caught): under gravity from rest each follows its own
    v(t) = v_T (1 - exp(-t / tau)), v_T = m g / (6 pi eta R), tau = m / (6 pi eta R),
    checked at t = 3 us, where t / tau runs from 0.4 to 7."""
    eta, g, dt, n = 1e-3, 9.81, 1e-8, 300
    specs = [(2e-6, 7500.0), (1e-6, 7500.0), (2e-6, 7500.0), (1.5e-6, 2000.0), (1.5e-6, 7500.0),
             (1e-6, 2000.0)]
    atoms = [sphere(0.0, R=R, rho=rho, x=-15e-6 + 6e-6 * k) for k, (R, rho) in enumerate(specs)]
    run_lmp(script(atoms, eta, (0, 0, 0), (0, 0, 0), dt, n, dump_every=n,
                   before="fix push all gravity 9.81 vector 0 0 -1"), tmp_path)
    _, f = read_dump(tmp_path / "dump.txt")[-1]
    order = np.argsort(f["id"])
    for k, (R, rho) in enumerate(specs):
        m = rho * 4.0 / 3.0 * PI * R ** 3
        gamma = 6 * PI * eta * R
        vT = -m * g / gamma
        vz = f["vz"][order[k]]
        # O(h^2) of the velocity-Verlet half steps: 1.5e-6 at h = dt / tau = 6e-3
        assert abs(vz - vT * -math.expm1(-n * dt * gamma / m)) < 1e-5 * abs(vT), (k, R, rho, vz)
