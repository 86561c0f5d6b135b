#!/usr/bin/python3
"""Place MR particles in the shear cell without overlap; write LIGGGHTS commands.

Random sequential addition (RSA) of spheres into the gap of the shear cell
(doc/model.md section 1), reproducible from an integer seed, for one radius
(`--psd mono`, the default) or a radius distribution (`--psd lognormal|file`).

Geometry (SI units, metres):
  x in [0, Lx) periodic;  y in [0, Ly): flat walls at y = 0 and y = Ly
  ("walls") or periodic ("periodic");  z: the wall-sphere centre planes are
  z = 0 and z = Lz, wall spheres of radius Rw.  A particle of radius r has its
  centre in z in [Rw + r + gap r, Lz - Rw - r - gap r], so it touches no wall
  sphere, and (walls) y in [r + gap r, Ly - r - gap r].  Two particles i, j are
  never closer than (ri + rj)(1 + gap) centre to centre (minimum image in x, and
  in y when periodic).

Radius distributions (the particle count follows from phi):
  mono       radius Rp; N = round(phi Lx Ly Lz / (4/3 pi Rp^3)): phi is the volume
             fraction of the whole film between the wall-sphere centre planes, the
             definition that gives the paper's ~1820 particles at 28 % in
             125 x 25 x 69.6 um^3.
  lognormal  ln r normal with median --median (default Rp) and geometric standard
             deviation --gsd (> 1), truncated to [--rmin, --rmax] (default median
             gsd^-2 .. median gsd^2); radii are drawn until their volume is closest
             to phi Lx Ly Lz.
  file       --psd-file: a table of radii (m) and number fractions, two columns
             (whitespace or commas, '#' comments); rows outside [--rmin, --rmax]
             (when given) are dropped; the counts are the fractions times
             N = round(phi V / sum_k f_k v_k), rounded by largest remainder.
The polydisperse particles are placed largest first (each in turn gets new random
positions until it fits), which reaches higher fractions than random order.

Method (--method rsa): exactly sequential RSA, evaluated in batches: a batch of
candidate positions is checked against the placed particles (a grid of cells lying
wholly inside some particle's exclusion sphere rejects most late candidates by one
look-up; scipy cKDTree, periodic, for the rest), and the survivors against the
earlier accepted candidates of the same batch, in order.  For mono the candidates
are the stream of Python's random.Random(seed) (Mersenne Twister, three draws x, y,
z per attempt, continued in numpy), so the placement is the one of the
one-at-a-time RSA this script used before, bit for bit, in a fraction of the time.
--method fast: RSA while a batch places >= 5 % of its candidates, then the rest
where they overlap least, and the overlaps pushed apart (near the RSA limit, ~0.3
in this film, RSA would take ever longer).  auto: rsa for mono, fast otherwise.

Output (--out, included by the decks), two formats:
  create_atoms  one `create_atoms TYPE single x y z units box` line per particle
                (mono only; the radius is set by the deck);
  data          `read_data OUT.data add`: a LIGGGHTS data file with one line
                `id type diameter density x y z` per particle (IDs id0+1 .. id0+N,
                those create_atoms would give after id0 atoms; the file checks
                that id0 atoms exist).  LIGGGHTS sets each mass from the
                diameter and density; one command, so O(N) where N create_atoms
                commands cost O(N^2) in LIGGGHTS 3.8.
  auto (default) is create_atoms for mono and data otherwise.
Both start with a comment header and the variables n_packed, phi_packed (and, for a
radius distribution, r_packed_min: the smallest radius, read by the deck's dt guard).
Exit status 2 with a message if the packing cannot be reached or an input is bad.

Usage: mrcell_pack.py --Lx 125e-6 --Ly 25e-6 --Lz 69.6e-6 --phi 0.28 --seed 1
                      [--Rp 2e-6] [--Rw 2.5e-6] [--ybound walls|periodic]
                      [--psd mono|lognormal|file] [--median R] [--gsd S]
                      [--rmin R] [--rmax R] [--psd-file FILE] [--method auto|rsa|fast]
                      [--format auto|create_atoms|data] [--id0 N] [--rho 7500]
                      [--type 1] [--gap 1e-3] [--out packing.in]
Needs numpy and scipy.
"""
import argparse
import itertools
import math
import os
import random
import sys

import numpy as np
from scipy.spatial import cKDTree
from scipy.special import ndtr, ndtri

PSDS = ("mono", "lognormal", "file")
FORMATS = ("auto", "create_atoms", "data")
METHODS = ("auto", "rsa", "fast")
DEBUG = bool(os.environ.get("MRCELL_PACK_DEBUG"))    # relax: print each sweep to stderr
SLACK = 1.0 + 1e-9          # the trees only preselect pairs; Film.overlap() decides
PUSH = 1.03                 # Film.relax: pairs part to 1.03 x their contact distance


def _volume(r):
    return 4.0 / 3.0 * math.pi * np.asarray(r, float) ** 3


class Film:
    """The film between the wall-sphere planes and the particles placed in it so far.

    `place(X, r)` decides candidates in order as one-at-a-time RSA would: a candidate is
    accepted if it overlaps no placed particle and no earlier accepted candidate."""

    def __init__(self, Lx, Ly, Lz, Rw, ybound, gap, rmax, rmin=None):
        if ybound not in ("walls", "periodic"):
            raise ValueError(f"ybound must be walls or periodic, got {ybound!r}")
        self.Lx, self.Ly, self.Lz, self.Rw, self.gap = Lx, Ly, Lz, Rw, gap
        self.yper = ybound == "periodic"
        # non-periodic directions: a box so large that no image comes within a cutoff
        pad = 3.0 * (Lx + Ly + Lz) + 20.0 * rmax
        self.box = np.array([Lx, Ly if self.yper else pad, pad])
        self.P = np.empty((0, 3))
        self.R = np.empty(0)
        # "dead" cells: boxes lying wholly within (r_j + rmin)(1 + gap)(1 - 1e-9) of a placed
        # particle j, so any candidate there overlaps it; late in RSA most candidates
        # fall there, and a look-up replaces their tree query (the decisions are unchanged)
        self.rmin = rmax if rmin is None else rmin
        h = 2.0 * self.rmin * (1.0 + gap) / 6.0
        h = max(h, (Lx * Ly * Lz / 1e8) ** (1.0 / 3.0))    # at most ~1e8 cells (bytes)
        self.nc = np.array([max(1, math.ceil(L / h)) for L in (Lx, Ly, Lz)])
        self.hc = np.array([Lx, Ly, Lz]) / self.nc
        self.dead = np.zeros(self.nc, bool) if self.hc.max() < self.rmin else None
        self._stencils = {}

    def _cells(self, X):
        c = np.floor(X / self.hc).astype(np.int64)
        return np.clip(c, 0, self.nc - 1)

    def _stencil(self, rho):
        """Cell offsets o such that every point of cell c + o lies within rho of every
        point of cell c."""
        if rho not in self._stencils:
            m = int(np.ceil(rho / self.hc.min()))
            o = np.stack(np.meshgrid(*[np.arange(-m, m + 1)] * 3, indexing="ij"), -1)
            o = o.reshape(-1, 3)
            far = (((np.abs(o) + 1) * self.hc) ** 2).sum(1)
            self._stencils[rho] = o[far < rho * rho]
        return self._stencils[rho]

    def _mark(self, X, r):
        if self.dead is None or not len(X):
            return
        rho = float((r.min() + self.rmin) * (1.0 + self.gap) * (1.0 - 1e-9))
        o = self._stencil(rho).astype(np.int32)
        if not len(o):
            return
        nx, ny, nz = (int(v) for v in self.nc)
        flat = self.dead.reshape(-1)
        for k in range(0, len(X), 2048):
            c = self._cells(X[k:k + 2048]).astype(np.int32)
            cx = (c[:, 0, None] + o[None, :, 0]) % nx
            cy = c[:, 1, None] + o[None, :, 1]
            cz = c[:, 2, None] + o[None, :, 2]
            if self.yper:
                cy %= ny
                keep = (cz >= 0) & (cz < nz)
            else:
                keep = (cy >= 0) & (cy < ny) & (cz >= 0) & (cz < nz)
            idx = (cx.astype(np.int64) * ny + cy) * nz + cz
            flat[idx[keep]] = True

    def in_dead(self, X):
        if self.dead is None:
            return np.zeros(len(X), bool)
        c = self._cells(X)
        return self.dead[c[:, 0], c[:, 1], c[:, 2]]

    def ranges(self, r):
        """(ylo, yhi, zlo, zhi) of the centres of particles of radius r (arrays)."""
        g = self.gap * r
        zlo, zhi = self.Rw + r + g, self.Lz - self.Rw - r - g
        if self.yper:
            return np.zeros_like(r), np.full_like(r, self.Ly), zlo, zhi
        return r + g, self.Ly - r - g, zlo, zhi

    def candidates(self, u, r):
        """Positions from uniform draws u (B, 3) for radii r, in the order x, y, z."""
        ylo, yhi, zlo, zhi = self.ranges(r)
        return np.column_stack([u[:, 0] * self.Lx, ylo + u[:, 1] * (yhi - ylo),
                                zlo + u[:, 2] * (zhi - zlo)])

    def _wrap(self, X):
        W = X.copy()
        W[:, 0] = np.mod(W[:, 0], self.Lx)
        if self.yper:
            W[:, 1] = np.mod(W[:, 1], self.Ly)
        return W

    def _tree(self, X):
        return cKDTree(self._wrap(X), boxsize=self.box, balanced_tree=False,
                       compact_nodes=False)

    def overlap(self, A, ra, B, rb):
        """Pairwise (row by row): closer than (ra + rb)(1 + gap), minimum image.  The
        operations and their order are those of the one-at-a-time RSA (same bits)."""
        dx = A[:, 0] - B[:, 0]
        dx = dx - self.Lx * np.round(dx / self.Lx)
        dy = A[:, 1] - B[:, 1]
        if self.yper:
            dy = dy - self.Ly * np.round(dy / self.Ly)
        dz = A[:, 2] - B[:, 2]
        d = (ra + rb) * (1.0 + self.gap)
        return dx * dx + dy * dy + dz * dz < d * d

    def place(self, X, r, owner=None):
        """Accept candidates X (B, 3), radii r, in order; `owner` (B,) ints: candidates
        of one particle, of which at most the first fitting one is accepted.  Returns
        the indices of the accepted ones into X (increasing)."""
        B = len(X)
        ok = ~self.in_dead(X)
        if len(self.P):
            q = np.nonzero(ok)[0]
            rq = (r.max() + self.R.max()) * (1.0 + self.gap) * SLACK
            tree = self._tree(self.P)
            if r.min() == r.max() == self.R.min() == self.R.max():
                # equal spheres: the nearest decides, unless it is within SLACK of contact
                # and clear of it (then every placed sphere within rq is checked)
                _, j = tree.query(self._wrap(X[q]), k=1, distance_upper_bound=rq)
                hit = j < tree.n
                i, j = q[hit], j[hit]
                bad = self.overlap(X[i], r[i], self.P[j], self.R[j])
                ok[i[bad]] = False
                q = i[~bad]
            if len(q):
                i, j = self.near(tree, self._wrap(X[q]), rq)
                i = q[i]
                bad = self.overlap(X[i], r[i], self.P[j], self.R[j])
                ok[i[bad]] = False
        S = np.nonzero(ok)[0]
        pr = self._tree(X[S]).query_pairs(2.0 * r[S].max() * (1.0 + self.gap) * SLACK,
                                          output_type="ndarray") if len(S) > 1 else \
            np.empty((0, 2), int)
        a, b = S[pr[:, 0]], S[pr[:, 1]]          # a < b: a was tried first
        bad = self.overlap(X[a], r[a], X[b], r[b])
        a, b = a[bad], b[bad]
        order = np.argsort(b, kind="stable")
        a, b = a[order], b[order]
        start = np.searchsorted(b, S)
        stop = np.searchsorted(b, S, side="right")
        acc = [False] * B
        done = set()
        al = a.tolist()
        own = owner.tolist() if owner is not None else None
        for s, k0, k1 in zip(S.tolist(), start.tolist(), stop.tolist()):
            if own is not None and own[s] in done:
                continue
            if k1 > k0 and any(acc[q] for q in al[k0:k1]):
                continue
            acc[s] = True
            if own is not None:
                done.add(own[s])
        return np.nonzero(acc)[0]

    def commit(self, X, r):
        self.P = np.vstack([self.P, X])
        self.R = np.concatenate([self.R, r])
        self._mark(X, r)

    def near(self, tree, W, rq):
        """(i, j): the tree's points j within rq of the (wrapped) query points W[i]
        (a superset of them: the k nearest, and all of them where the k-th is within rq)."""
        kn = min(8, tree.n)
        _, j = tree.query(W, k=kn, distance_upper_bound=rq)
        j = j.reshape(len(W), kn)
        i = np.repeat(np.arange(len(W)), kn).reshape(len(W), kn)
        hit = j < tree.n
        i, j = i[hit], j[hit]
        full = np.nonzero(hit[:, -1])[0]
        if len(full):
            more = tree.query_ball_point(W[full], rq)
            i = np.concatenate([i, np.repeat(full, [len(m) for m in more])])
            j = np.concatenate([j, np.fromiter((q for m in more for q in m), int)])
        return i, j

    def relax(self, active, maxit=5000):
        """Push overlapping particles apart until none overlaps (overlap() is False for
        every pair): each overlapping pair moves apart along its axis to PUSH times its
        contact distance (overshooting the contact ends it in ~30 sweeps, not ~100),
        shared in inverse proportion to the volumes; centres are held inside their
        ranges.  Only particles of overlapping pairs move, so only they can be in a new
        overlap.  Returns the number of sweeps."""
        P, R = self.P, self.R
        self.dead = None                     # the particles move: no more dead cells
        ylo, yhi, zlo, zhi = self.ranges(R)
        rmax = R.max()
        for it in range(maxit):
            tree = self._tree(P)
            more = tree.query_ball_point(self._wrap(P[active]),
                                         (R[active] + rmax) * (1.0 + self.gap) * SLACK)
            cnt = np.fromiter((len(m) for m in more), int, count=len(more))
            i = np.repeat(active, cnt)
            j = np.fromiter(itertools.chain.from_iterable(more), int, count=int(cnt.sum()))
            if DEBUG:
                print("relax sweep", it, len(active), len(i), file=sys.stderr)
            keep = i != j
            i, j = i[keep], j[keep]
            bad = self.overlap(P[i], R[i], P[j], R[j])
            i, j = i[bad], j[bad]
            if not len(i):
                return it
            key = np.unique(np.minimum(i, j) * len(P) + np.maximum(i, j))
            i, j = key // len(P), key % len(P)
            d = P[i] - P[j]
            d[:, 0] -= self.Lx * np.round(d[:, 0] / self.Lx)
            if self.yper:
                d[:, 1] -= self.Ly * np.round(d[:, 1] / self.Ly)
            dist = np.sqrt((d * d).sum(1))
            tiny = dist < 1e-12 * R[i]
            d[tiny] = [0.0, 0.0, 1.0]
            dist[tiny] = 1.0
            push = (R[i] + R[j]) * (1.0 + self.gap) * PUSH - dist
            wi = R[j] ** 3 / (R[i] ** 3 + R[j] ** 3)
            step = d * (push / dist)[:, None]
            disp = np.zeros_like(P)
            np.add.at(disp, i, step * wi[:, None])
            np.add.at(disp, j, -step * (1.0 - wi)[:, None])
            P += disp
            P[:, 0] = np.mod(P[:, 0], self.Lx)
            if self.yper:
                P[:, 1] = np.mod(P[:, 1], self.Ly)
            else:
                P[:, 1] = np.clip(P[:, 1], ylo, yhi)
            P[:, 2] = np.clip(P[:, 2], zlo, zhi)
            active = np.unique(np.concatenate([i, j]))
        raise RuntimeError(f"overlap removal did not converge in {maxit} sweeps")


def _legacy_stream(seed):
    """numpy generator continuing Python's random.Random(seed): random_sample() returns
    the doubles random() would (both are MT19937 with 53-bit doubles)."""
    st = random.Random(int(seed)).getstate()[1]
    rs = np.random.RandomState()
    rs.set_state(("MT19937", np.array(st[:624], dtype=np.uint32), st[624]))
    return rs


def _stall(placed, n, attempts, phi):
    return RuntimeError(
        f"random sequential addition stalled: placed {placed} of {n} particles "
        f"after {attempts} attempts (volume fraction {phi:g} too high for RSA in this cell)")


def _check_fits(Lx, Ly, Lz, Rw, rmax, ybound, gap):
    g = gap * rmax
    if Lz - Rw - rmax - g < Rw + rmax + g or (ybound == "walls" and Ly - rmax - g < rmax + g):
        raise RuntimeError(f"the gap is too thin for particles of radius {rmax:g} "
                           f"(Lz {Lz:g}, Rw {Rw:g}, Ly {Ly:g})")


def pack(Lx, Ly, Lz, phi, seed, Rp=2e-6, Rw=2.5e-6, ybound="walls", gap=1e-3,
         max_attempts=None, n=None):
    """Equal spheres: return (positions (N, 3) array, N).  Raises RuntimeError if RSA
    stalls.  The attempts are those of one-at-a-time RSA with random.Random(seed)."""
    vp = 4.0 / 3.0 * math.pi * Rp ** 3
    if n is None:
        n = int(round(phi * Lx * Ly * Lz / vp))
    film = Film(Lx, Ly, Lz, Rw, ybound, gap, Rp)
    if n > 0:
        _check_fits(Lx, Ly, Lz, Rw, Rp, ybound, gap)
    if max_attempts is None:
        max_attempts = 2000 * max(n, 1) + 100000
    rs = _legacy_stream(seed)
    attempts, rate = 0, 1.0
    while len(film.P) < n:
        if attempts >= max_attempts:
            raise _stall(len(film.P), n, attempts, phi)
        need = n - len(film.P)
        nb = min(int(need / rate * 1.1) + 16, max(4096, len(film.P)), max_attempts - attempts)
        u = rs.random_sample(3 * nb).reshape(nb, 3)
        r = np.full(nb, Rp)
        X = film.candidates(u, r)
        idx = film.place(X, r)
        if len(idx) >= need:                      # stop where the n-th particle fits
            idx = idx[:need]
        film.commit(X[idx], r[idx])
        attempts += nb
        rate = max(len(idx) / nb, 1e-3)
    return film.P, n


def read_psd_table(path):
    """(radii, number fractions normalised to 1) from a two-column table."""
    rows = []
    with open(path) as f:
        for k, line in enumerate(f, 1):
            line = line.split("#", 1)[0].replace(",", " ").split()
            if not line:
                continue
            if len(line) != 2:
                raise ValueError(f"--psd-file {path} line {k}: expected 'radius fraction', "
                                 f"got {' '.join(line)!r}")
            try:
                rows.append((float(line[0]), float(line[1])))
            except ValueError:
                raise ValueError(f"--psd-file {path} line {k}: not numbers: {' '.join(line)!r}")
    if not rows:
        raise ValueError(f"--psd-file {path}: no rows")
    t = np.array(rows)
    if np.any(t[:, 0] <= 0) or np.any(t[:, 1] < 0) or t[:, 1].sum() <= 0:
        raise ValueError(f"--psd-file {path}: radii must be > 0 and fractions >= 0, not all 0")
    return t[:, 0], t[:, 1] / t[:, 1].sum()


def lognormal_bounds(median, gsd, rmin=None, rmax=None):
    """The truncation range, defaults median gsd^-2 .. median gsd^2 (2 geometric sigma)."""
    rmin = median / gsd ** 2 if rmin is None else rmin
    rmax = median * gsd ** 2 if rmax is None else rmax
    return rmin, rmax


def lognormal_mean_volume(median, gsd, rmin, rmax):
    """Mean sphere volume 4/3 pi E[r^3] of the lognormal truncated to [rmin, rmax]:
    E[r^3] = e^(3 mu + 9 s^2/2) (Phi(zb - 3 s) - Phi(za - 3 s)) / (Phi(zb) - Phi(za))."""
    mu, s = math.log(median), math.log(gsd)
    za, zb = (math.log(rmin) - mu) / s, (math.log(rmax) - mu) / s
    return 4.0 / 3.0 * math.pi * math.exp(3 * mu + 4.5 * s * s) * \
        (ndtr(zb - 3 * s) - ndtr(za - 3 * s)) / (ndtr(zb) - ndtr(za))


def lognormal_quantile(median, gsd, rmin, rmax):
    """The inverse CDF u -> r (u in [0, 1]) of the lognormal truncated to [rmin, rmax]
    (exact truncation); ValueError if the range holds no probability."""
    mu, s = math.log(median), math.log(gsd)
    ca, cb = ndtr((math.log(rmin) - mu) / s), ndtr((math.log(rmax) - mu) / s)
    if not cb > ca:
        raise ValueError(f"[--rmin, --rmax] = [{rmin:g}, {rmax:g}] holds no probability")
    return lambda u: np.exp(mu + s * ndtri(ca + u * (cb - ca)))


def sample_radii(psd, phi, volume, seed, Rp=2e-6, median=None, gsd=None, rmin=None,
                 rmax=None, table=None):
    """Radii (N,) whose total volume is closest to phi * volume, for a distribution."""
    target = phi * volume
    if psd == "mono":
        return np.full(int(round(target / (4.0 / 3.0 * math.pi * Rp ** 3))), Rp)
    if psd == "file":
        rad, frac = table
        keep = np.ones(len(rad), bool)
        if rmin is not None:
            keep &= rad >= rmin
        if rmax is not None:
            keep &= rad <= rmax
        if not keep.any():
            raise ValueError(f"no --psd-file radius lies in [{rmin}, {rmax}]")
        rad, frac = rad[keep], frac[keep] / frac[keep].sum()
        n = int(round(target / float(np.dot(frac, _volume(rad)))))
        exact = frac * n                              # largest remainder: counts sum to n
        cnt = np.floor(exact).astype(int)
        rest = n - cnt.sum()
        cnt[np.argsort(-(exact - cnt), kind="stable")[:rest]] += 1
        return np.repeat(rad, cnt)
    if psd != "lognormal":
        raise ValueError(f"psd must be one of {', '.join(PSDS)}, got {psd!r}")
    median = Rp if median is None else median
    if not (median > 0 and gsd is not None and gsd > 1):
        raise ValueError(f"lognormal needs --median > 0 and --gsd > 1, got {median}, {gsd}")
    rmin, rmax = lognormal_bounds(median, gsd, rmin, rmax)
    if not (0 < rmin < rmax):
        raise ValueError(f"need 0 < --rmin < --rmax, got {rmin:g}, {rmax:g}")
    quantile = lognormal_quantile(median, gsd, rmin, rmax)
    rng = np.random.default_rng(int(seed) % 2 ** 63)
    vmean = lognormal_mean_volume(median, gsd, rmin, rmax)
    out = np.empty(0)
    while _volume(out).sum() < target or len(out) == 0:
        m = int(1.1 * target / vmean) + 64
        out = np.concatenate([out, np.clip(quantile(rng.random(m)), rmin, rmax)])
    cum = np.cumsum(_volume(out))
    k = int(np.searchsorted(cum, target))           # cum[k] >= target
    if k > 0 and target - cum[k - 1] < cum[k] - target:
        return out[:k]
    return out[:k + 1]


def pack_radii(Lx, Ly, Lz, radii, seed, Rw=2.5e-6, ybound="walls", gap=1e-3,
               max_attempts=None, phi=None, method="fast", min_rate=0.05):
    """Spheres of the given radii, largest first: return (positions (N, 3), radii (N,)).

    method rsa: random sequential addition until every particle fits (RuntimeError if
    it stalls).  method fast: RSA while a batch still places at least `min_rate` of its
    candidates; the rest are put where they overlap least among 16 random tries, and
    the overlaps are pushed apart (Film.relax): near the RSA limit (~0.3 in the film)
    this finishes in seconds where RSA would take ever longer."""
    if method not in ("rsa", "fast"):
        raise ValueError(f"method must be rsa or fast, got {method!r}")
    radii = np.sort(np.asarray(radii, float))[::-1]
    n = len(radii)
    rmax = radii.max() if n else 0.0
    film = Film(Lx, Ly, Lz, Rw, ybound, gap, rmax, radii.min() if n else None)
    if n == 0:
        return film.P, film.R
    _check_fits(Lx, Ly, Lz, Rw, rmax, ybound, gap)
    if max_attempts is None:
        max_attempts = 2000 * n + 100000
    if phi is None:
        phi = _volume(radii).sum() / (Lx * Ly * Lz)
    rs = np.random.default_rng([int(seed) % 2 ** 63, 0x5EED])
    queue = np.arange(n)                              # particles still to place, in order
    attempts = 0
    while len(queue):
        if attempts >= max_attempts:
            raise _stall(n - len(queue), n, attempts, phi)
        # a few trials per particle when few are left (one rebuild of the trees per batch)
        k = int(np.clip(max(4096, len(film.P) // 2) // len(queue), 1, 64))
        owner = np.tile(queue, k)[:max_attempts - attempts]
        r = radii[owner]
        X = film.candidates(rs.random((len(owner), 3)), r)
        idx = film.place(X, r, owner)
        film.commit(X[idx], r[idx])
        attempts += len(owner)
        queue = queue[~np.isin(queue, owner[idx])]
        if method == "fast" and len(queue) and len(idx) < min_rate * len(owner):
            break
    if len(queue):
        r = radii[queue]
        tries = 16
        X = film.candidates(rs.random((len(queue) * tries, 3)), np.repeat(r, tries))
        tree = film._tree(film.P)
        dist, j = tree.query(film._wrap(X), k=1)
        gapd = (dist - film.R[j] - np.repeat(r, tries)).reshape(len(queue), tries)
        best = np.argmax(gapd, axis=1)
        film.commit(X.reshape(len(queue), tries, 3)[np.arange(len(queue)), best], r)
        film.relax(np.arange(n - len(queue), n))
    return film.P, film.R


def write_packing(path, pts, radii, header, fmt, ptype=1, id0=0, rho=7500.0):
    """Write the include file (and, for fmt data, the data file path + '.data')."""
    n = len(pts)
    with open(path, "w") as f:
        f.write(header)
        if fmt == "create_atoms":
            f.write("".join(f"create_atoms {ptype} single {x:.17g} {y:.17g} {z:.17g} units box\n"
                            for (x, y, z) in pts.tolist()))
            return
        data = path + ".data"
        f.write(f'if "$(count(all)) != {id0}" then "print \'ERROR: {path} was written for '
                f'{id0} atoms before the particles (mrcell_pack.py --id0), found $(count(all))\'"'
                f' "quit"\n')
        f.write(f"read_data {data} add\n")
    with open(data, "w") as f:
        f.write(f"LIGGGHTS data file: {n} MR particles from mrcell_pack.py, "
                f"read with read_data ... add\n\n{n} atoms\n\nAtoms\n\n")
        f.write("".join(f"{id0 + i + 1} {ptype} {2.0 * r:.17g} {rho:.17g} "
                        f"{x:.17g} {y:.17g} {z:.17g}\n"
                        for i, ((x, y, z), r) in enumerate(zip(pts.tolist(), radii.tolist()))))


def _opt_float(s):
    return None if s in ("auto", "none", "") else float(s)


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
    ap.add_argument("--psd", default="mono", choices=PSDS)
    ap.add_argument("--median", type=_opt_float, default=None,
                    help="lognormal: median radius (m; default Rp)")
    ap.add_argument("--gsd", type=float, default=1.5,
                    help="lognormal: geometric standard deviation (> 1; default 1.5)")
    ap.add_argument("--rmin", type=_opt_float, default=None,
                    help="smallest radius (m; lognormal default median/gsd^2; auto)")
    ap.add_argument("--rmax", type=_opt_float, default=None,
                    help="largest radius (m; lognormal default median gsd^2; auto)")
    ap.add_argument("--psd-file", default=None,
                    help="file: table of radius (m) and number fraction")
    ap.add_argument("--method", default="auto", choices=METHODS,
                    help="rsa: pure RSA (mono: today's packings bit for bit); fast: RSA, "
                    "then overlap removal for the last particles; auto: rsa for mono, "
                    "fast otherwise")
    ap.add_argument("--format", default="auto", choices=FORMATS)
    ap.add_argument("--id0", type=int, default=0,
                    help="data format: atoms existing before the particles (their IDs follow)")
    ap.add_argument("--rho", type=float, default=7500.0,
                    help="data format: particle density written per atom (kg/m3)")
    ap.add_argument("--type", type=int, default=1)
    ap.add_argument("--gap", type=float, default=1e-3,
                    help="minimum clearance as a fraction of the radius (default 1e-3)")
    ap.add_argument("--out", default="packing.in")
    a = ap.parse_args(argv)
    err = None
    if not (0.0 <= a.phi < 0.5):
        err = f"--phi must be in [0, 0.5), got {a.phi}"
    elif a.psd == "file" and a.psd_file in (None, "none", ""):
        err = "--psd file needs --psd-file TABLE"
    elif a.format == "create_atoms" and a.psd != "mono":
        err = f"--format create_atoms carries no radius: use --format data with --psd {a.psd}"
    elif a.id0 < 0 or a.rho <= 0:
        err = f"--id0 must be >= 0 and --rho > 0, got {a.id0}, {a.rho}"
    if err:
        print(f"mrcell_pack.py: ERROR: {err}", file=sys.stderr)
        return 2
    fmt = a.format if a.format != "auto" else ("create_atoms" if a.psd == "mono" else "data")
    method = a.method if a.method != "auto" else ("rsa" if a.psd == "mono" else "fast")
    V = a.Lx * a.Ly * a.Lz
    try:
        if a.psd == "mono" and method == "rsa":
            pts, n = pack(a.Lx, a.Ly, a.Lz, a.phi, a.seed, a.Rp, a.Rw, a.ybound, a.gap)
            rad = np.full(n, a.Rp)
            vp = 4.0 / 3.0 * math.pi * a.Rp ** 3
            phi_real = n * vp / V
            desc = f"Rp {a.Rp:.6g}"
        else:
            table = read_psd_table(a.psd_file) if a.psd == "file" else None
            radii = sample_radii(a.psd, a.phi, V, a.seed, a.Rp, a.median, a.gsd, a.rmin,
                                 a.rmax, table)
            pts, rad = pack_radii(a.Lx, a.Ly, a.Lz, radii, a.seed, a.Rw, a.ybound, a.gap,
                                  phi=a.phi, method=method)
            n = len(rad)
            phi_real = float(_volume(rad).sum()) / V
            desc = f"psd {a.psd}"
            if a.psd == "mono":
                desc = f"Rp {a.Rp:.6g}"
            elif a.psd == "lognormal":
                med = a.Rp if a.median is None else a.median
                lo, hi = lognormal_bounds(med, a.gsd, a.rmin, a.rmax)
                desc += f" median {med:.6g} gsd {a.gsd:.6g} rmin {lo:.6g} rmax {hi:.6g}"
            else:
                desc += f" file {a.psd_file}"
            if n:
                desc += f", radii {rad.min():.6g} .. {rad.max():.6g}"
            desc += f", method {method}"
    except (RuntimeError, ValueError, OSError) as e:
        print(f"mrcell_pack.py: ERROR: {e}", file=sys.stderr)
        return 2
    header = (f"# mrcell_pack.py: {n} particles, {desc}, phi requested {a.phi:.6g}, "
              f"achieved {phi_real:.6g}, seed {a.seed}, ybound {a.ybound}\n"
              f"variable n_packed equal {n}\n"
              f"variable phi_packed equal {phi_real:.10g}\n")
    if a.psd != "mono" and n:   # the deck's time-step guard reads it (mono: Rp)
        header += f"variable r_packed_min equal {float(rad.min()):.17g}\n"
    write_packing(a.out, pts, rad, header, fmt, a.type, a.id0, a.rho)
    print(f"mrcell_pack.py: wrote {a.out}: {n} particles, phi {phi_real:.5f} (requested "
          f"{a.phi:.5f}), seed {a.seed}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
