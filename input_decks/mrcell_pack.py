#!/usr/bin/python3
"""Place MR particles in the shear cell without overlap; write LIGGGHTS commands.

Random sequential addition (RSA) of equal spheres of radius Rp into the gap of
the shear cell (MODEL.md section 1), reproducible from an integer seed
(Python's Mersenne Twister, stable across Python versions for random()).

Geometry (SI units, metres):
  x in [0, Lx) periodic;  y in [0, Ly): flat walls at y = 0 and y = Ly
  ("walls") or periodic ("periodic");  z: the wall-sphere centre planes are
  z = 0 and z = Lz, wall spheres of radius Rw.  Particle centres are kept in
  z in [Rw + Rp + gap, Lz - Rw - Rp - gap], so no particle touches a wall
  sphere, and (walls) y in [Rp + gap, Ly - Rp - gap].

The particle count is N = round(phi Lx Ly Lz / (4/3 pi Rp^3)): phi is the volume
fraction of the whole film between the wall-sphere centre planes, the
definition that gives the paper's ~1820 particles at 28 % in 125 x 25 x 69.6 um^3.
No two particles are closer than 2 Rp (1 + gap_rel) centre to centre.

Output: one `create_atoms TYPE single x y z units box` line per particle
(included by the decks), and a comment header with N and the achieved fraction.
Exit status 2 with a message if the packing cannot be reached.

Usage: mrcell_pack.py --Lx 125e-6 --Ly 25e-6 --Lz 69.6e-6 --phi 0.28 --seed 1
                      [--Rp 2e-6] [--Rw 2.5e-6] [--ybound walls|periodic]
                      [--type 1] [--gap 1e-3] [--out packing.in]
Stdlib only.
"""
import argparse
import math
import random
import sys


def pack(Lx, Ly, Lz, phi, seed, Rp=2e-6, Rw=2.5e-6, ybound="walls", gap=1e-3,
         max_attempts=None, n=None):
    """Return (list of (x, y, z), N).  Raises RuntimeError if RSA stalls."""
    vp = 4.0 / 3.0 * math.pi * Rp ** 3
    if n is None:
        n = int(round(phi * Lx * Ly * Lz / vp))
    g = gap * Rp
    zlo, zhi = Rw + Rp + g, Lz - Rw - Rp - g
    if ybound == "walls":
        ylo, yhi, yper = Rp + g, Ly - Rp - g, False
    elif ybound == "periodic":
        ylo, yhi, yper = 0.0, Ly, True
    else:
        raise ValueError(f"ybound must be walls or periodic, got {ybound!r}")
    if n > 0 and (zhi < zlo or yhi < ylo):
        raise RuntimeError(f"the gap is too thin for particles of radius {Rp:g} "
                           f"(Lz {Lz:g}, Rw {Rw:g}, Ly {Ly:g})")
    dmin = 2.0 * Rp * (1.0 + gap)
    d2 = dmin * dmin
    # cell list with cells >= dmin
    ncx = max(1, int(Lx / dmin))
    ncy = max(1, int(Ly / dmin))
    ncz = max(1, int((zhi - zlo + 2 * dmin) / dmin))
    cx, cy, cz = Lx / ncx, Ly / ncy, (zhi - zlo + 2 * dmin) / ncz
    cells = {}
    rng = random.Random(int(seed))
    pts = []
    if max_attempts is None:
        max_attempts = 2000 * max(n, 1) + 100000
    attempts = 0
    while len(pts) < n:
        attempts += 1
        if attempts > max_attempts:
            raise RuntimeError(
                f"random sequential addition stalled: placed {len(pts)} of {n} particles "
                f"after {attempts - 1} attempts (volume fraction {phi:g} too high for RSA "
                f"in this cell)")
        x = rng.random() * Lx
        y = ylo + rng.random() * (yhi - ylo) if not yper else rng.random() * Ly
        z = zlo + rng.random() * (zhi - zlo)
        ix, iy, iz = int(x / cx) % ncx, int(y / cy) % ncy, int((z - zlo + dmin) / cz)
        ok = True
        for jx in (ix - 1, ix, ix + 1):
            for jy in (iy - 1, iy, iy + 1):
                if not yper and (jy < 0 or jy >= ncy):
                    continue
                for jz in (iz - 1, iz, iz + 1):
                    for (px, py, pz) in cells.get((jx % ncx, jy % ncy, jz), ()):
                        dx = x - px
                        dx -= Lx * round(dx / Lx)
                        dy = y - py
                        if yper:
                            dy -= Ly * round(dy / Ly)
                        dz = z - pz
                        if dx * dx + dy * dy + dz * dz < d2:
                            ok = False
                            break
                    if not ok:
                        break
                if not ok:
                    break
            if not ok:
                break
        if ok:
            pts.append((x, y, z))
            cells.setdefault((ix, iy, iz), []).append((x, y, z))
    return pts, n


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--Lx", type=float, required=True)
    ap.add_argument("--Ly", type=float, required=True)
    ap.add_argument("--Lz", type=float, required=True)
    ap.add_argument("--phi", type=float, required=True)
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--Rp", type=float, default=2e-6)
    ap.add_argument("--Rw", type=float, default=2.5e-6)
    ap.add_argument("--ybound", default="walls", choices=["walls", "periodic"])
    ap.add_argument("--type", type=int, default=1)
    ap.add_argument("--gap", type=float, default=1e-3,
                    help="minimum clearance as a fraction of Rp (default 1e-3)")
    ap.add_argument("--out", default="packing.in")
    a = ap.parse_args(argv)
    if not (0.0 <= a.phi < 0.5):
        print(f"mrcell_pack.py: ERROR: --phi must be in [0, 0.5), got {a.phi}", file=sys.stderr)
        return 2
    try:
        pts, n = pack(a.Lx, a.Ly, a.Lz, a.phi, a.seed, a.Rp, a.Rw, a.ybound, a.gap)
    except (RuntimeError, ValueError) as e:
        print(f"mrcell_pack.py: ERROR: {e}", file=sys.stderr)
        return 2
    vp = 4.0 / 3.0 * math.pi * a.Rp ** 3
    phi_real = n * vp / (a.Lx * a.Ly * a.Lz)
    with open(a.out, "w") as f:
        f.write(f"# mrcell_pack.py: {n} particles, Rp {a.Rp:.6g}, phi requested {a.phi:.6g}, "
                f"achieved {phi_real:.6g}, seed {a.seed}, ybound {a.ybound}\n")
        f.write(f"variable n_packed equal {n}\n")
        f.write(f"variable phi_packed equal {phi_real:.10g}\n")
        for (x, y, z) in pts:
            f.write(f"create_atoms {a.type} single {x:.17g} {y:.17g} {z:.17g} units box\n")
    print(f"mrcell_pack.py: wrote {a.out}: {n} particles, phi {phi_real:.5f} (requested "
          f"{a.phi:.5f}), seed {a.seed}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
