/* liggghts-mr physics kernel: pairwise hydrodynamic lubrication between two
   spheres, the leading near-field terms of Jeffrey & Onishi (1984), J. Fluid
   Mech. 139, 261 (also Kim & Karrila, Microhydrodynamics, ch. 11). No LIGGGHTS
   dependency; equations, sources and the regularisation: doc/pair_mr_lubrication.md. */

#ifndef MR_LUBRICATION_H
#define MR_LUBRICATION_H

#include <cmath>

#include "mr_constants.h"

namespace MR {

// Jeffrey-Onishi coefficient functions of the radius ratio b = a_j / a_i, as
// published (JO 1984 eqs. 3.17, 4.6, 5.7, 6.9, 7.7; LF-DEM LubricationFunctions.h):
//   X11A = g1/xi + g2 ln(1/xi)   normalised by 6 pi eta a_i
//   Y11A = g2_YA ln(1/xi)        normalised by 6 pi eta a_i
//   Y11B = g2_YB ln(1/xi)        normalised by 4 pi eta a_i^2
//   Y11C = g2_YC ln(1/xi)        normalised by 8 pi eta a_i^3
//   Y12C = g4_YC ln(1/xi)        normalised by pi eta (a_i + a_j)^3
namespace jo {
inline double g1_XA(double b) { return 2.0 * b * b / ((1 + b) * (1 + b) * (1 + b)); }
inline double g2_XA(double b)
{
  return b * (1 + 7 * b + b * b) / (5.0 * (1 + b) * (1 + b) * (1 + b));
}
inline double g2_YA(double b)
{
  return 4.0 * b * (2 + b + 2 * b * b) / (15.0 * (1 + b) * (1 + b) * (1 + b));
}
inline double g2_YB(double b) { return -b * (4 + b) / (5.0 * (1 + b) * (1 + b)); }
inline double g2_YC(double b) { return 2.0 * b / (5.0 * (1 + b)); }
inline double g4_YC(double b)
{
  return 4.0 * b * b / (5.0 * (1 + b) * (1 + b) * (1 + b) * (1 + b));
}
}  // namespace jo

struct LubricationSettings {
  double eta;        // carrier viscosity, Pa s
  double g_max;      // reduced gap xi beyond which the pair feels nothing
  double g_min;      // resistance held at its value at xi = g_min below it (and in contact)
  bool tangential;   // log-order sliding term (YA, YB)
  bool rotation;     // log-order relative-rotation term (the rest of YC)
};

// Reduced gap xi = 2 h / (a_i + a_j) of centres r apart.
inline double reduced_gap(double r, double ai, double aj)
{
  return 2.0 * (r - ai - aj) / (ai + aj);
}

// The coefficients of one pair at reduced gap xi (already known < g_max).
//   cn: normal squeeze, F_i = cn ((v_j - v_i).n) n
//   ct: sliding, F_i = -ct du with the surfaces' relative velocity
//       du = (v_i - v_j)_t + alpha_i w_i x n + alpha_j w_j x n, torques T = -ct alpha (n x du)
//   kr: relative rotation, T_i = -kr (w_i - w_j)_t = -T_j
// ct with alpha_i, alpha_j reproduces JO's Y11A, Y12A, Y11B, Y12B, Y21B exactly; kr is what
// Y11C, Y12C add beyond ct alpha^2 (kr = 6 pi eta a_i^3 b^3 / ((1+b)(2+b+2b^2)) ln(1/xi) >= 0).
struct LubricationCoeffs {
  double cn, ct, alpha_i, alpha_j, kr;
};

// The parts of the coefficients that depend on the radii only (a pair loop computes them
// once per pair of radii): cn = n1/xe + n2 L, ct = t L, kr = r L, L = ln(1/xe),
// xe = max(xi, g_min).
struct LubricationPrefactors {
  double n1, n2, t, alpha_i, alpha_j, r, g_min;
};

inline void lubrication_prefactors(const LubricationSettings &s, double ai, double aj,
                                   LubricationPrefactors &p)
{
  const double b = aj / ai, k = 6.0 * PI * s.eta * ai;
  p.g_min = s.g_min;
  p.n1 = k * jo::g1_XA(b);
  p.n2 = k * jo::g2_XA(b);
  p.t = p.alpha_i = p.alpha_j = p.r = 0.0;
  if (!s.tangential && !s.rotation) return;
  const double ya = jo::g2_YA(b);
  const double t = k * ya;
  // alpha_i = -4 pi a_i^2 Y11B / (6 pi a_i Y11A); alpha_j from Y21B = -Y12B(1/b),
  // Y12B(b) = -4/(1+b)^2 g2_YB(b) ln(1/xi), normalised by pi (a_i + a_j)^2
  const double ai_ = -(2.0 / 3.0) * ai * jo::g2_YB(b) / ya;
  const double aj_ = -(2.0 / 3.0) * ai * b * b * jo::g2_YB(1.0 / b) / ya;
  if (s.tangential) p.t = t, p.alpha_i = ai_, p.alpha_j = aj_;
  if (s.rotation) p.r = 8.0 * PI * s.eta * ai * ai * ai * jo::g2_YC(b) - t * ai_ * ai_;
}

// The regularised gap xe = max(xi, g_min); a pair loop computes 1/xe and ln(1/xe) of all
// pairs in range first (independent iterations), then the coefficients from them.
inline double regularised_gap(double xi, double g_min) { return xi > g_min ? xi : g_min; }

inline void lubrication_coeffs(const LubricationPrefactors &p, double inv_xe, double L,
                               LubricationCoeffs &c)
{
  c.cn = p.n1 * inv_xe + p.n2 * L;
  c.ct = p.t * L;
  c.alpha_i = p.alpha_i;
  c.alpha_j = p.alpha_j;
  c.kr = p.r * L;
}

inline void lubrication_coeffs(const LubricationPrefactors &p, double xi, LubricationCoeffs &c)
{
  const double xe = regularised_gap(xi, p.g_min);
  lubrication_coeffs(p, 1.0 / xe, -std::log(xe), c);
}

inline void lubrication_coeffs(const LubricationSettings &s, double ai, double aj, double xi,
                               LubricationCoeffs &c)
{
  LubricationPrefactors p;
  lubrication_prefactors(s, ai, aj, p);
  lubrication_coeffs(p, xi, c);
}

// Force on i (F_j = -F_i) and torques on i and j of a pair with coefficients c;
// n: unit vector from i to j. Velocities v, angular velocities w.
inline void lubrication_pair(const LubricationCoeffs &c, const double *n, const double *vi,
                             const double *vj, const double *wi, const double *wj, double *Fi,
                             double *Ti, double *Tj)
{
  const double vn = (vj[0] - vi[0]) * n[0] + (vj[1] - vi[1]) * n[1] + (vj[2] - vi[2]) * n[2];
  for (int k = 0; k < 3; ++k) Fi[k] = c.cn * vn * n[k], Ti[k] = Tj[k] = 0.0;
  if (c.ct != 0.0) {
    double du[3];
    du[0] = vi[0] - vj[0] + vn * n[0] + c.alpha_i * (wi[1] * n[2] - wi[2] * n[1]) +
            c.alpha_j * (wj[1] * n[2] - wj[2] * n[1]);
    du[1] = vi[1] - vj[1] + vn * n[1] + c.alpha_i * (wi[2] * n[0] - wi[0] * n[2]) +
            c.alpha_j * (wj[2] * n[0] - wj[0] * n[2]);
    du[2] = vi[2] - vj[2] + vn * n[2] + c.alpha_i * (wi[0] * n[1] - wi[1] * n[0]) +
            c.alpha_j * (wj[0] * n[1] - wj[1] * n[0]);
    const double nxdu[3] = {n[1] * du[2] - n[2] * du[1], n[2] * du[0] - n[0] * du[2],
                            n[0] * du[1] - n[1] * du[0]};
    for (int k = 0; k < 3; ++k) {
      Fi[k] -= c.ct * du[k];
      Ti[k] -= c.ct * c.alpha_i * nxdu[k];
      Tj[k] -= c.ct * c.alpha_j * nxdu[k];
    }
  }
  if (c.kr != 0.0) {
    const double dw[3] = {wi[0] - wj[0], wi[1] - wj[1], wi[2] - wj[2]};
    const double dwn = dw[0] * n[0] + dw[1] * n[1] + dw[2] * n[2];
    for (int k = 0; k < 3; ++k) {
      const double t = c.kr * (dw[k] - dwn * n[k]);
      Ti[k] -= t;
      Tj[k] += t;
    }
  }
}

// Explicit stability: the largest relaxation rate of the pair's relative motion,
// rate = c / m_eff for each of the three terms (masses m, moments of inertia I). A
// velocity-Verlet step damps a rate k exactly when k dt <= 1 for a chain of such pairs
// (2 for one isolated pair); the pair style requires k dt <= 1.
inline double lubrication_rate(const LubricationCoeffs &c, double mi, double mj, double Ii,
                               double Ij)
{
  const double rn = c.cn * (1.0 / mi + 1.0 / mj);
  const double rt = c.ct * (1.0 / mi + 1.0 / mj + c.alpha_i * c.alpha_i / Ii +
                            c.alpha_j * c.alpha_j / Ij);
  const double rr = c.kr * (1.0 / Ii + 1.0 / Ij);
  double r = rn > rt ? rn : rt;
  return r > rr ? r : rr;
}

// The smallest g_min for which lubrication_rate(g_min) dt <= 1 (the rate falls with the
// gap): bisection in log xi between 1e-12 and g_max; g_max itself if even that is too stiff.
inline double smallest_stable_gmin(LubricationSettings s, double ai, double aj, double mi,
                                   double mj, double Ii, double Ij, double dt)
{
  LubricationCoeffs c;
  double lo = 1e-12, hi = s.g_max;
  s.g_min = hi;
  lubrication_coeffs(s, ai, aj, hi, c);
  if (lubrication_rate(c, mi, mj, Ii, Ij) * dt > 1.0) return hi;
  for (int it = 0; it < 200 && hi / lo > 1.0 + 1e-12; ++it) {
    const double mid = std::sqrt(lo * hi);
    s.g_min = mid;
    lubrication_coeffs(s, ai, aj, mid, c);
    if (lubrication_rate(c, mi, mj, Ii, Ij) * dt > 1.0) lo = mid;
    else hi = mid;
  }
  return hi;
}

}  // namespace MR

#endif
