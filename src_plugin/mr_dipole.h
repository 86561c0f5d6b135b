/* liggghts-mr physics kernel: two point dipoles (doc/model.md §6).
   Pure functions on 3-vectors, no LIGGGHTS dependency; the pair style and the
   local-field solve of fix mr/magnetize call these. Equations: doc/pair_mr_dipole.md. */

#ifndef MR_DIPOLE_H
#define MR_DIPOLE_H

#include <cmath>

#include "mr_constants.h"

namespace MR {

inline double dot3(const double *a, const double *b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

inline void cross3(const double *a, const double *b, double *c)
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

// Everything one pair contributes. r = r_i - r_j.
struct DipolePairResult {
  double F[3];   // force on i (the force on j is -F)
  double Bi[3];  // field of j at i, T
  double Bj[3];  // field of i at j, T
  double U;      // pair energy, J
};

// Evaluates the pair at separation vector del = r_i - r_j with |del|^2 = rsq > 0.
// The terms are evaluated at distance max(|del|, rmin) along e = del/|del|:
// rmin is the guard against overlap (the contact distance R_i + R_j in the
// pair style); rmin = 0 gives the bare point-dipole formulas.
inline void dipole_pair(const double *del, double rsq, const double *mi, const double *mj,
                        double rmin, DipolePairResult &out)
{
  const double r = std::sqrt(rsq);
  const double rinv = 1.0 / r;
  const double e[3] = {del[0] * rinv, del[1] * rinv, del[2] * rinv};
  const double reval = r > rmin ? r : rmin;
  const double r3inv = MU0_OVER_4PI / (reval * reval * reval);
  const double r4inv = 3.0 * r3inv / reval;

  const double mie = dot3(mi, e), mje = dot3(mj, e), mij = dot3(mi, mj);
  // (mie * mje) first: swapping i and j (del -> -del) then flips F exactly.
  const double c = mij - 5.0 * (mie * mje);
  for (int k = 0; k < 3; ++k) {
    out.F[k] = r4inv * (mie * mj[k] + mje * mi[k] + c * e[k]);
    out.Bi[k] = r3inv * (3.0 * mje * e[k] - mj[k]);
    out.Bj[k] = r3inv * (3.0 * mie * e[k] - mi[k]);
  }
  out.U = r3inv * (mij - 3.0 * (mie * mje));
}

// The field tensor of a point dipole at the point displaced by del from it (|del|^2 = rsq
// > 0), H = D m with D = p (3 e e^T - I), in its factors: writes the unit vector e = del / r,
// returns p = 1 / (4 pi r_eval^3), with the guard of dipole_pair, r_eval = max(r, rmin).
// add_dipole_H and the pole faces' image table (mr_images.cpp) are built on it.
inline double dipole_tensor(const double *del, double rsq, double rmin, double *e)
{
  const double r = std::sqrt(rsq);
  const double rinv = 1.0 / r;
  e[0] = del[0] * rinv, e[1] = del[1] * rinv, e[2] = del[2] * rinv;
  const double reval = r > rmin ? r : rmin;
  return 1.0 / (4.0 * PI * reval * reval * reval);
}

// Field H = B / mu0 (A/m) of a dipole m at the point displaced by del from it,
// with the same guard as dipole_pair. Adds into H.
inline void add_dipole_H(const double *del, double rsq, const double *m, double rmin, double *H)
{
  double e[3];
  const double pre = dipole_tensor(del, rsq, rmin, e);
  const double me = 3.0 * dot3(m, e);
  for (int k = 0; k < 3; ++k) H[k] += pre * (me * e[k] - m[k]);
}


// The pair style's inner-loop forms of dipole_pair: scalars in and out, no
// branches, inlined into loops the compiler vectorizes. In: d = r_i - r_j,
// rsq = |d|^2 > 0, sig = R_i + R_j (the guard: 1/r_eval = min(1/r, 1/sig)).

// General moments m_i, m_j. Out: F (force on i), Ti = m_i x B_j(r_i),
// Tj = m_j x B_i(r_j), U (pair energy). Same formulas as dipole_pair.
inline void dipole_pair_general(double dx, double dy, double dz, double rsq, double sig,
                                double mix, double miy, double miz, double jx, double jy,
                                double jz, double &Fx, double &Fy, double &Fz, double &Tix,
                                double &Tiy, double &Tiz, double &Tjx, double &Tjy,
                                double &Tjz, double &U)
{
  const double rinv = 1.0 / std::sqrt(rsq);
  const double sinv = 1.0 / sig;
  const double re = rinv < sinv ? rinv : sinv;
  const double ex = dx * rinv, ey = dy * rinv, ez = dz * rinv;
  const double r3 = MU0_OVER_4PI * (re * re * re);
  const double r4 = 3.0 * r3 * re;
  const double mie = mix * ex + miy * ey + miz * ez;
  const double mje = jx * ex + jy * ey + jz * ez;
  const double mij = mix * jx + miy * jy + miz * jz;
  const double mm = mie * mje;
  const double c = mij - 5.0 * mm;
  Fx = r4 * (mie * jx + mje * mix + c * ex);
  Fy = r4 * (mie * jy + mje * miy + c * ey);
  Fz = r4 * (mie * jz + mje * miz + c * ez);
  const double cx = miy * jz - miz * jy;  // m_i x m_j
  const double cy = miz * jx - mix * jz;
  const double cz = mix * jy - miy * jx;
  const double a = 3.0 * mje, b = 3.0 * mie;
  Tix = r3 * (a * (miy * ez - miz * ey) - cx);
  Tiy = r3 * (a * (miz * ex - mix * ez) - cy);
  Tiz = r3 * (a * (mix * ey - miy * ex) - cz);
  Tjx = r3 * (b * (jy * ez - jz * ey) + cx);
  Tjy = r3 * (b * (jz * ex - jx * ez) + cy);
  Tjz = r3 * (b * (jx * ey - jy * ex) + cz);
  U = r3 * (mij - 3.0 * mm);
}

// Moments along one unit vector h, m = mu h (mode external in a uniform field),
// kmm = mu0/(4 pi) mu_i mu_j: with c = h.e and s = kmm / r^3,
//   F_i = 3 s / r [2 c h + (1 - 5 c^2) e],  U = s (1 - 3 c^2),
//   T_i = T_j = h x A with A = 3 c s e,
// so only A is returned for the torques (the caller sums A over partners and
// takes h x sum once per atom). Same guard as dipole_pair.
inline void dipole_pair_aligned(double dx, double dy, double dz, double rsq, double sig,
                                double kmm, double hx, double hy, double hz, double &Fx,
                                double &Fy, double &Fz, double &Ax, double &Ay, double &Az,
                                double &U)
{
  const double rinv = 1.0 / std::sqrt(rsq);
  const double sinv = 1.0 / sig;
  const double re = rinv < sinv ? rinv : sinv;
  const double ex = dx * rinv, ey = dy * rinv, ez = dz * rinv;
  const double c = hx * ex + hy * ey + hz * ez;
  const double s = kmm * (re * re * re);
  const double f = 3.0 * s * re;
  const double a = f * 2.0 * c, b = f * (1.0 - 5.0 * c * c);
  Fx = a * hx + b * ex;
  Fy = a * hy + b * ey;
  Fz = a * hz + b * ez;
  const double t = 3.0 * c * s;
  Ax = t * ex;
  Ay = t * ey;
  Az = t * ez;
  U = s * (1.0 - 3.0 * c * c);
}

}  // namespace MR

#endif
