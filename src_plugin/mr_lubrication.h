/* liggghts-mr physics kernel: pairwise hydrodynamic lubrication between two
   spheres, the leading near-field terms of Jeffrey & Onishi (1984), J. Fluid
   Mech. 139, 261 (also Kim & Karrila, Microhydrodynamics, ch. 11). No LIGGGHTS
   dependency; equations, sources and the regularisation: doc/pair_mr_lubrication.md. */

#ifndef MR_LUBRICATION_H
#define MR_LUBRICATION_H

#include <cmath>
#include <cstdint>
#include <cstring>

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

// ln x for positive, normal, finite x (no checks: x <= 0, subnormals, inf and nan give
// garbage), to < 1 ulp: fdlibm's e_log.c (Sun Microsystems 1993; musl's log.c before 2018)
// without its branches, so that GCC vectorizes a loop of it (SSE2: 64-bit integer shifts,
// adds and masks; the exponent converted to double by the 2^52 trick, as SSE2/AVX2 have
// no int64 -> double conversion). std::log is a library call that stays scalar.
inline double log_positive(double x)
{
  const double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;
  const double Lg1 = 6.666666666666735130e-01, Lg2 = 3.999999999940941908e-01,
               Lg3 = 2.857142874366239149e-01, Lg4 = 2.222219843214978396e-01,
               Lg5 = 1.818357216161805012e-01, Lg6 = 1.531383769920937332e-01,
               Lg7 = 1.479819860511658591e-01;
  uint64_t ix;
  std::memcpy(&ix, &x, sizeof ix);
  // x = 2^k m with m in [sqrt(2)/2, sqrt(2)): shift the exponent field by the high word of
  // sqrt(2)/2, read k, put m's exponent back
  ix += (UINT64_C(0x3ff00000) - 0x3fe6a09e) << 32;
  const uint64_t kb = (ix >> 52) | UINT64_C(0x4330000000000000);  // 2^52 + (k + 1023)
  const uint64_t mb = (ix & UINT64_C(0x000fffffffffffff)) + (UINT64_C(0x3fe6a09e) << 32);
  double kd, m;
  std::memcpy(&kd, &kb, sizeof kd);
  std::memcpy(&m, &mb, sizeof m);
  const double dk = kd - (4503599627370496.0 + 1023.0);  // exact
  // ln m = 2 atanh(s) = f - f^2/2 + s (f^2/2 + R(s^2)), f = m - 1, s = f / (2 + f)
  const double f = m - 1.0, hfsq = 0.5 * f * f, s = f / (2.0 + f), z = s * s, w = z * z;
  const double t1 = w * (Lg2 + w * (Lg4 + w * Lg6));
  const double t2 = z * (Lg1 + w * (Lg3 + w * (Lg5 + w * Lg7)));
  return s * (hfsq + (t2 + t1)) + dk * ln2_lo - hfsq + f + dk * ln2_hi;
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
  lubrication_coeffs(p, 1.0 / xe, -log_positive(xe), c);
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
  // (the fewest operations, as a pair loop runs this for every pair in range; no branches
  // on ct, kr: a term switched off has a zero coefficient and adds zeros, so that the loop
  // vectorizes)
  //   du = (v_i - v_j)_t + Om x n,  Om = alpha_i w_i + alpha_j w_j
  //   n x du = n x (v_i - v_j) + Om_t,  Om_t = Om - (Om.n) n
  const double dv[3] = {vj[0] - vi[0], vj[1] - vi[1], vj[2] - vi[2]};
  const double vn = dv[0] * n[0] + dv[1] * n[1] + dv[2] * n[2];
  const double Om[3] = {c.alpha_i * wi[0] + c.alpha_j * wj[0],
                        c.alpha_i * wi[1] + c.alpha_j * wj[1],
                        c.alpha_i * wi[2] + c.alpha_j * wj[2]};
  const double Omn = Om[0] * n[0] + Om[1] * n[1] + Om[2] * n[2];
  const double Omxn[3] = {Om[1] * n[2] - Om[2] * n[1], Om[2] * n[0] - Om[0] * n[2],
                          Om[0] * n[1] - Om[1] * n[0]};
  const double nxdv[3] = {n[1] * dv[2] - n[2] * dv[1], n[2] * dv[0] - n[0] * dv[2],
                          n[0] * dv[1] - n[1] * dv[0]};
  const double dw[3] = {wi[0] - wj[0], wi[1] - wj[1], wi[2] - wj[2]};
  const double dwn = dw[0] * n[0] + dw[1] * n[1] + dw[2] * n[2];
  // F_i = cn vn n - ct du = (cn - ct) vn n + ct (dv - Om x n)
  const double a = (c.cn - c.ct) * vn, cti = c.ct * c.alpha_i, ctj = c.ct * c.alpha_j;
  for (int k = 0; k < 3; ++k) {
    Fi[k] = a * n[k] + c.ct * (dv[k] - Omxn[k]);
    const double nxdu = (Om[k] - Omn * n[k]) - nxdv[k];
    const double t = c.kr * (dw[k] - dwn * n[k]);
    Ti[k] = -(cti * nxdu + t);
    Tj[k] = t - ctj * nxdu;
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
