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
#include "mr_pair_engine.h"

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

// The reach of a pair of radii ai, aj: centres closer than (a_i + a_j)(1 + g_max / 2), i.e.
// reduced gap xi < g_max, interact. The one definition: the pair's neighbour cutoff, its
// sub-list, its kernel's cutoff and the ghost shell it asks for all take it from here.
inline double lubrication_reach(double ai, double aj, double g_max)
{
  return (ai + aj) * (1.0 + 0.5 * g_max);
}

// Reduced gap xi = 2 h / (a_i + a_j) of centres r apart, as the pair loop computes it from
// the pair's constants asum = a_i + a_j and two_by_asum = 2 / (a_i + a_j) (no division).
inline double reduced_gap_of(double r, double asum, double two_by_asum)
{
  return (r - asum) * two_by_asum;
}
inline double reduced_gap(double r, double ai, double aj)
{
  const double asum = ai + aj;
  return reduced_gap_of(r, asum, 2.0 / asum);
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

// The pair loop's kernel (mr_pair_engine.h): one pair from its gathered fields, x_i - x_j,
// v_j - v_i, w_i, w_j, and its constants (those of its radii, set_consts). A pair outside
// the reach (or at r = 0: the engine's dummy lanes) is computed at its cutoff and multiplied
// by 0: exact zeros, no branch.
struct LubricationKernel {
  static const bool FMA = true;  // its blocks with FMA contraction (mr_pair_engine.h)
  enum { C_RC2, C_ASUM, C_TWO_BY_ASUM, C_N1, C_N2, C_T, C_ALI, C_ALJ, C_R, NCONST };
  enum {
    D0, D1, D2, DV0, DV1, DV2, WI0, WI1, WI2, WJ0, WJ1, WJ2,
    F0, F1, F2, TI0, TI1, TI2, TJ0, TJ1, TJ2, NFIELD
  };
  enum { DEL = D0, FORCE = F0, TI = TI0, TJ = TJ0, NGATHER = 4 };
  // gathered: del = x_i - x_j, dv = v_j - v_i, w_i, w_j (the sources x, v, w, w)
  static constexpr engine::GatherField gather_field(int g)
  {
    return g == 0   ? engine::GatherField{D0, engine::I_MINUS_J}
           : g == 1 ? engine::GatherField{DV0, engine::J_MINUS_I}
           : g == 2 ? engine::GatherField{WI0, engine::OF_I}
                    : engine::GatherField{WJ0, engine::OF_J};
  }
  double g_min;

  // The constants of a pair of radii ai, aj with prefactors p, constant q at c[q stride].
  static void set_consts(double *c, int stride, const LubricationPrefactors &p, double ai,
                         double aj, double g_max)
  {
    const double rc = lubrication_reach(ai, aj, g_max);
    c[C_RC2 * stride] = rc * rc, c[C_ASUM * stride] = ai + aj;
    c[C_TWO_BY_ASUM * stride] = 2.0 / (ai + aj);
    c[C_N1 * stride] = p.n1, c[C_N2 * stride] = p.n2, c[C_T * stride] = p.t;
    c[C_ALI * stride] = p.alpha_i, c[C_ALJ * stride] = p.alpha_j, c[C_R * stride] = p.r;
  }

  // one pair: constant q at c[q cs], field q at b[q NB]
  inline __attribute__((always_inline)) void pair(const double *c, int cs, double *b) const
  {
    const int NB = engine::NB;
    const double del[3] = {b[D0 * NB], b[D1 * NB], b[D2 * NB]};
    const double rsq = del[0] * del[0] + del[1] * del[1] + del[2] * del[2];
    const double rc2 = c[C_RC2 * cs];
    const double keep = (rsq < rc2) & (rsq != 0.0) ? 1.0 : 0.0;
    const double r = std::sqrt(keep != 0.0 ? rsq : rc2);
    const double xe =
        regularised_gap(reduced_gap_of(r, c[C_ASUM * cs], c[C_TWO_BY_ASUM * cs]), g_min);
    const double inv = 1.0 / (r * xe);  // one division for 1/r and 1/xe
    const double rinv = xe * inv;
    const double nv[3] = {-del[0] * rinv, -del[1] * rinv, -del[2] * rinv};  // i to j
    const LubricationPrefactors p = {c[C_N1 * cs],  c[C_N2 * cs],  c[C_T * cs], c[C_ALI * cs],
                                     c[C_ALJ * cs], c[C_R * cs], g_min};
    LubricationCoeffs k;
    lubrication_coeffs(p, r * inv, -log_positive(xe), k);
    // keep is 0 or 1: scaling the three resistances by it zeroes all outputs of a pair out
    // of reach and leaves the others' bits as they are
    k.cn *= keep, k.ct *= keep, k.kr *= keep;
    // v_j - v_i and v_i - v_j are all lubrication_pair takes of the velocities: with v_i = 0
    // and v_j = dv = v_j - v_i they come out exactly the same
    const double vi[3] = {0.0, 0.0, 0.0};
    const double vj[3] = {b[DV0 * NB], b[DV1 * NB], b[DV2 * NB]};
    const double wi[3] = {b[WI0 * NB], b[WI1 * NB], b[WI2 * NB]};
    const double wj[3] = {b[WJ0 * NB], b[WJ1 * NB], b[WJ2 * NB]};
    double Fi[3], Ti[3], Tj[3];
    lubrication_pair(k, nv, vi, vj, wi, wj, Fi, Ti, Tj);
    for (int q = 0; q < 3; ++q)
      b[(F0 + q) * NB] = Fi[q], b[(TI0 + q) * NB] = Ti[q], b[(TJ0 + q) * NB] = Tj[q];
  }
};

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
