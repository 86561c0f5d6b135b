"""Shared pieces of the liggghts-mr benchmarks.

- `make_config`: the 28 % suspension of the paper (MODEL.md section 8), random
  non-overlapping, seeded, between two walls of spheres;
- `write_liggghts_data` / `write_lammps_data`: the same configuration as a
  LIGGGHTS 3.8 data file (atom_style granular: `id type diameter density x y z`)
  and as a LAMMPS data file (atom_style hybrid sphere dipole:
  `id type x y z diameter density q mux muy muz`);
- `count_pairs`: pairs inside the mr/dipole cutoff, counted in numpy;
- `liggghts_deck`: the fixed-length shear-cell input used by the benchmarks;
- `run` / `parse_log`: run a binary and read LIGGGHTS' (or LAMMPS') timing split.

Geometry (SI, metres). x and y periodic (y periodic is the better-posed option
of MODEL.md section 1; it saves the two flat y walls). z: two walls of spheres,
R_w = 2.5 um on a 25 x 5 square lattice of spacing 2 R_w, centres on z = 0
(type 2, slides along +x) and z = Lz (type 3, fixed). MR particles type 1,
R = 2 um, density 7500, centres in [R_w + R + gap, Lz - R_w - R - gap].
Stdlib + numpy only.
"""
import math
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "input_decks"))
import mrcell_pack  # noqa: E402  (the decks' packing generator)
from sweep import resolve_binary  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


# a relative path (MR_LIGGGHTS=build/liggghts-mr) must survive the runs' own cwd
LIGGGHTS = resolve_binary(os.environ.get("MR_LIGGGHTS", str(ROOT / "build" / "liggghts-mr")))
LAMMPS = resolve_binary(os.environ.get("MR_LAMMPS", "lmp"))
MPIRUN = ["mpirun", "--allow-run-as-root", "--oversubscribe"]

MU0 = 4e-7 * math.pi
RP, RW, RHO = 2e-6, 2.5e-6, 7500.0
LX, LY, LZ = 125e-6, 25e-6, 69.6e-6
H_PAPER = 0.01 / MU0                      # 7957.747 A/m
M_PAPER = (1.273e6 - 20.42e6 / H_PAPER)   # three-domain curve, third branch (0.998 M_sat)


def make_config(phi=0.28, seed=1, Lx=LX, Ly=LY, Lz=LZ, Rp=RP, Rw=RW, gap=1e-3, n=None):
    """Return (pos (N,3), radius (N,), type (N,)): wall spheres first (square lattice of
    spacing 2 Rw on the planes z = 0 and z = Lz, types 2 and 3), then the MR particles
    placed by the decks' own generator (input_decks/mrcell_pack.py, random sequential
    addition, periodic x and y)."""
    a = 2 * Rw
    nwx, nwy = int(round(Lx / a)), int(round(Ly / a))
    wx, wy = np.meshgrid((np.arange(nwx) + 0.5) * a, (np.arange(nwy) + 0.5) * a, indexing="ij")
    wall = []
    for z, t in ((0.0, 2), (Lz, 3)):
        wall.append(np.column_stack([wx.ravel(), wy.ravel(), np.full(wx.size, z),
                                     np.full(wx.size, t)]))
    wall = np.vstack(wall)
    pts, _ = mrcell_pack.pack(Lx, Ly, Lz, phi, seed, Rp=Rp, Rw=Rw, ybound="periodic", gap=gap,
                              n=n)
    pts = np.array(pts, float).reshape(-1, 3)
    pos = np.vstack([wall[:, :3], pts])
    typ = np.concatenate([wall[:, 3].astype(int), np.ones(len(pts), int)])
    rad = np.where(typ == 1, Rp, Rw)
    return pos, rad, typ


def box_z(Lz=LZ, Rw=RW):
    return -Rw - 0.5e-6, Lz + Rw + 0.5e-6


def write_liggghts_data(path, pos, rad, typ, Lx=LX, Ly=LY, Lz=LZ, rho=RHO, ntypes=3):
    zl, zh = box_z(Lz)
    lines = ["LIGGGHTS data file: liggghts-mr benchmark suspension (benchmarks/mrbench.py)", "",
             f"{len(pos)} atoms", f"{ntypes} atom types", "",
             f"0 {Lx:.17g} xlo xhi", f"0 {Ly:.17g} ylo yhi", f"{zl:.17g} {zh:.17g} zlo zhi", "",
             "Atoms", ""]
    for i, (p, r, t) in enumerate(zip(pos, rad, typ)):
        lines.append(f"{i + 1} {t} {2 * r:.17g} {rho:.17g} {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}")
    Path(path).write_text("\n".join(lines) + "\n")


def write_lammps_data(path, pos, rad, typ, mom, Lx=LX, Ly=LY, Lz=LZ, rho=RHO, ntypes=3,
                      scale=1e6):
    """LAMMPS atom_style hybrid sphere dipole; lengths multiplied by `scale`
    (um), moments given per atom (any consistent unit: only timing is used)."""
    zl, zh = box_z(Lz)
    s = scale
    lines = ["LAMMPS data file: liggghts-mr benchmark suspension (lengths in um)", "",
             f"{len(pos)} atoms", f"{ntypes} atom types", "",
             f"0 {Lx * s:.17g} xlo xhi", f"0 {Ly * s:.17g} ylo yhi",
             f"{zl * s:.17g} {zh * s:.17g} zlo zhi", "", "Atoms # hybrid", ""]
    for i, (p, r, t, m) in enumerate(zip(pos, rad, typ, mom)):
        lines.append(f"{i + 1} {t} {p[0] * s:.17g} {p[1] * s:.17g} {p[2] * s:.17g} "
                     f"{2 * r * s:.17g} {rho:.17g} 0 {m[0]:.17g} {m[1]:.17g} {m[2]:.17g}")
    Path(path).write_text("\n".join(lines) + "\n")


def pair_distances(pos, rad, typ, rmax_factor, Lx=LX, Ly=LY, exclude_walls=True):
    """All pairs (i<j) with |r_ij| < rmax_factor (R_i+R_j)/2, minimum image in
    x and y; wall-wall pairs dropped (the decks exclude them).
    Returns (i, j, del (n,3) = r_i - r_j, r)."""
    n = len(pos)
    I, J, D = [], [], []
    for i in range(n - 1):
        d = pos[i] - pos[i + 1:]
        d[:, 0] -= Lx * np.round(d[:, 0] / Lx)
        d[:, 1] -= Ly * np.round(d[:, 1] / Ly)
        r2 = np.einsum("ij,ij->i", d, d)
        rc = 0.5 * rmax_factor * (rad[i] + rad[i + 1:])
        ok = r2 < rc * rc
        if exclude_walls and typ[i] != 1:
            ok &= typ[i + 1:] == 1
        idx = np.nonzero(ok)[0]
        I.append(np.full(idx.size, i))
        J.append(i + 1 + idx)
        D.append(d[idx])
    I, J, D = np.concatenate(I), np.concatenate(J), np.vstack(D)
    return I, J, D, np.sqrt(np.einsum("ij,ij->i", D, D))


def count_pairs(pos, rad, typ, cutoff_factor=6.0, skin=0.0, **kw):
    """Pairs with r < cutoff_factor (R_i+R_j)/2 + skin (wall-wall excluded)."""
    I, J, D, r = pair_distances(pos, rad, typ, cutoff_factor + 2 * skin / (2 * RP), **kw)
    rc = 0.5 * cutoff_factor * (rad[I] + rad[J]) + skin
    return int(np.sum(r < rc))


# ------------------------------------------------------------------ decks
def liggghts_deck(data, nsteps, dt=2e-10, magnetism="external", cutoff=6.0, V=0.488,
                  H=H_PAPER, eta=1e-3, skin=1e-6, torque="yes", tolerance=1e-6, Efac=1.0,
                  model="three_domain", demag="none", magwalls=True, thermo=None,
                  extra="", Lz=LZ, Lx=LX, Ly=LY, dump=None, integrate=True, gran=True,
                  mag_extra="", pair_extra=""):
    """Shear cell on a data file. magnetism: none | external | local.
    Efac scales Young's modulus (softened contacts). integrate=False keeps
    every atom in place (pair-only timing)."""
    E = 200e9 * Efac
    zl, zh = box_z(Lz)
    mag = magnetism != "none"
    magtypes = "1 2 3" if magwalls else "1"
    L = [f"# liggghts-mr benchmark deck (benchmarks/mrbench.py): magnetism {magnetism}",
         "atom_style granular", "atom_modify map array", "boundary p p f", "newton off",
         "communicate single vel yes", "units si", "hard_particles yes",
         f"read_data {data}",
         f"neighbor {skin:.17g} bin",
         "neigh_modify delay 0 every 1 check yes exclude type 2 2 exclude type 3 3 "
         "exclude type 2 3",
         f"fix m1 all property/global youngsModulus peratomtype {E:g} {E:g} {E:g}",
         "fix m2 all property/global poissonsRatio peratomtype 0.29 0.29 0.29",
         "fix m3 all property/global coefficientRestitution peratomtypepair 3 " + " ".join(["0.8"] * 9),
         "fix m4 all property/global coefficientFriction peratomtypepair 3 " + " ".join(["0.03"] * 9),
         "group mr type 1", "group lower type 2", "group upper type 3",
         f"group magnetic type {magtypes}"]
    if mag and gran:
        L += [f"pair_style hybrid/overlay gran model hertz tangential history mr/dipole "
              f"cutoff_factor {cutoff:g} torque {torque} {pair_extra}",
              "pair_coeff * * gran", "pair_coeff * * mr/dipole"]
    elif mag:
        L += [f"pair_style mr/dipole cutoff_factor {cutoff:g} torque {torque}", "pair_coeff * *"]
    else:
        L += ["pair_style gran model hertz tangential history", "pair_coeff * *"]
    L.append(f"timestep {dt:.17g}")
    if integrate:
        L += [f"velocity lower set {V:.17g} 0 0 units box",
              f"fix slide lower move linear {V:.17g} 0 0",
              "fix integ mr nve/sphere"]
    if mag:
        L.append(f"fix mag magnetic mr/magnetize field 0 0 {H:.17g} model {model} "
                 f"mode {magnetism} demag {demag} tolerance {tolerance:g} {mag_extra}")
    if integrate:
        L += ["variable zlo equal xcm(lower,z)", "variable zhi equal xcm(upper,z)",
              "variable vlo equal vcm(lower,x)", "variable vhi equal vcm(upper,x)",
              f"fix drag mr mr/faxen viscosity {eta:g} couette zlo v_zlo zhi v_zhi "
              "vlo v_vlo 0 0 vhi v_vhi 0 0"]
    L += ["compute fup upper reduce sum fx fz",
          f"variable tau_up equal c_fup[1]/({Lx:.17g}*{Ly:.17g})"]
    L.append(extra)
    if dump:
        L.append(dump)
    L += ["thermo_style custom step atoms ke v_tau_up cpu",
          "thermo_modify norm no lost error",
          f"thermo {thermo or nsteps}",
          f"run {nsteps}"]
    return "\n".join(L) + "\n"


def lammps_dipole_deck(data, nsteps, cutoff_um=12.0, cutoff_wall_um=13.5, skin_um=1.0):
    """LAMMPS lj/cut/dipole/cut, epsilon 0, on the same configuration, fixed
    positions (no integrator): every step is one pair evaluation."""
    return f"""# LAMMPS reference: lj/cut/dipole/cut with epsilon 0 (benchmarks/mrbench.py)
units lj
atom_style hybrid sphere dipole
boundary p p f
newton off
read_data {data}
neighbor {skin_um:g} bin
neigh_modify delay 0 every 1 check yes exclude type 2 2 exclude type 3 3 exclude type 2 3
pair_style lj/cut/dipole/cut {cutoff_um:g}
pair_coeff * * 0.0 1.0
pair_coeff 1 2 0.0 1.0 {cutoff_wall_um:g}
pair_coeff 1 3 0.0 1.0 {cutoff_wall_um:g}
thermo_style custom step pe
thermo {nsteps}
run {nsteps}
"""


# ------------------------------------------------------------------ running
def run(cmd_binary, script, workdir, np_=1, timeout=3600, log="log.txt"):
    """Write in.bench, run it, return (wall seconds, output text, log text)."""
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "in.bench").write_text(script)
    cmd = [cmd_binary, "-in", "in.bench", "-log", log]
    if np_ > 1:
        cmd = MPIRUN + ["-np", str(np_)] + cmd
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, timeout=timeout)
    wall = time.perf_counter() - t0
    out = p.stdout + p.stderr
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed in {workdir}:\n{out[-3000:]}")
    logtext = (workdir / log).read_text() if (workdir / log).exists() else out
    return wall, out, logtext


_SPLIT = re.compile(r"^(Pair|Neigh|Comm|Outpt|Output|Modify|Other|Bond|Kspace)\s*\|?\s*"
                    r"(?:time \(%\) =\s*)?([0-9.eE+-]+)", re.M)


def parse_log(text):
    """Loop time, steps, atoms and the cost split of the last run in a
    LIGGGHTS 3.8 or LAMMPS log. Returns a dict (seconds)."""
    res = {}
    m = list(re.finditer(r"Loop time of ([0-9.eE+-]+) on (\d+) procs? for (\d+) steps with "
                         r"(\d+) atoms", text))
    if not m:
        raise ValueError("no 'Loop time' line in log")
    last = m[-1]
    res["loop"] = float(last.group(1))
    res["procs"] = int(last.group(2))
    res["steps"] = int(last.group(3))
    res["atoms"] = int(last.group(4))
    tail = text[last.end():]
    for name, val in _SPLIT.findall(tail):
        key = "Outpt" if name == "Output" else name
        if key not in res:
            res[key] = float(val)
    mm = re.search(r"Neighs:\s+([0-9.eE+-]+) ave", tail)
    if mm:
        res["neighs"] = float(mm.group(1))
    mm = re.search(r"Total # of neighbors = ([0-9.eE+-]+)", tail)
    if mm:
        res["total_neighbors"] = float(mm.group(1))
    mm = re.search(r"Neighbor list builds = (\d+)", tail)
    if mm:
        res["builds"] = int(mm.group(1))
    return res


def thermo_last(text, column):
    """Last value of a thermo column in a log."""
    lines = text.splitlines()
    val = None
    for k, line in enumerate(lines):
        if line.split()[:1] == ["Step"]:
            names = line.split()
            ic = names.index(column)
            for row in lines[k + 1:]:
                parts = row.split()
                if len(parts) != len(names):
                    break
                try:
                    val = float(parts[ic])
                except ValueError:
                    break
    return val
