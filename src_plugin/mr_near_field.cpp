// The near-field correction of pair mr/dipole: mr_near_field.h, doc/pair_mr_dipole.md.
#include "mr_near_field.h"

#include <cmath>

#include "mr_constants.h"
#include "mr_simd.h"
#include "mr_two_sphere.h"

namespace MR {

const double NearFieldTable::GAP_MIN = 1e-3;

PairCoefficients point_dipole_coefficients(double chi, double a1, double a2, double d,
                                           bool mutual)
{
  const double beta = chi / (chi + 3.0);
  return point_dipole_pair(4.0 * PI * a1 * a1 * a1 * beta, 4.0 * PI * a2 * a2 * a2 * beta, d,
                           mutual);
}

PairCoefficients point_dipole_pair(double v1, double v2, double d, bool mutual)
{
  const double t = mutual ? 1.0 / (4.0 * PI * d * d * d) : 0.0;
  // m1 = v1 (H + c m2), m2 = v2 (H + c m1) per component, c = 2t along e and -t across
  double m1[2], m2[2];
  const double c[2] = {2.0 * t, -t};
  for (int k = 0; k < 2; ++k) {
    const double det = 1.0 - v1 * v2 * c[k] * c[k];
    m1[k] = v1 * (1.0 + c[k] * v2) / det;
    m2[k] = v2 * (1.0 + c[k] * v1) / det;
  }
  const double f = 3.0 * MU0 / (4.0 * PI * d * d * d * d);
  PairCoefficients out;
  out.Fa = -2.0 * f * m1[0] * m2[0];
  out.Ft = f * m1[1] * m2[1];
  out.X = f * (m1[0] * m2[1] + m1[1] * m2[0]);
  return out;
}

namespace {

// The h in [lo, hi] with f(h) = M (f(lo) <= M <= f(hi), f monotone): Newton from h,
// bisection where f' = 0 or the step leaves the bracket; stops at the residual's round-off.
double invert_in(const MagnetizationCurve &curve, double M, double lo, double hi, double h)
{
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double g = curve.M(h) - M;
    if (std::fabs(g) <= 4e-16 * M) break;
    if (g < 0.0) lo = h;
    else hi = h;
    const double fp = curve.dMdH(h);
    double next = fp > 0.0 ? h - g / fp : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    h = next;
  }
  return h;
}

}  // namespace

double demag_internal_field(const MagnetizationCurve &curve, double M)
{
  if (!(M > 0.0)) return 0.0;
  if (curve.kind == CURVE_LINEAR) return curve.chi > 0.0 ? M / curve.chi : HUGE_FIELD;
  if (curve.kind == CURVE_THREE_DOMAIN) {  // its branches (ThreeDomainCurve::M) inverted
    const ThreeDomainCurve &t = curve.td;
    if (M < 0.1 * t.Ms) {  // a1 h + a2 h^2 = M, below H1
      const double h = 2.0 * M / (t.a1 + std::sqrt(t.a1 * t.a1 + 4.0 * t.a2 * M));
      return h < t.H1 ? h : t.H1;
    }
    if (M >= t.Ms) return HUGE_FIELD;
    const double h3 = t.cm1 / (M - t.Ms);  // Ms + cm1 / h = M, from H2 on
    if (h3 >= t.H2) return h3;
    // the cubic (held at 0.1 Ms on its plateau), or H2 where M falls into the step there
    if (!(t.M(t.H2 * (1.0 - 1e-16)) > M)) return t.H2;
    const double M1 = 0.1 * t.Ms, M2 = t.M(t.H2 * (1.0 - 1e-16));
    return invert_in(curve, M, t.H1, t.H2, t.H1 + (t.H2 - t.H1) * (M - M1) / (M2 - M1));
  }
  double lo = 0.0, hi = M > 1.0 ? M : 1.0;  // any other curve: bracket, then Newton
  while (curve.M(hi) < M) {
    lo = hi, hi *= 4.0;
    if (hi > 1e20) return HUGE_FIELD;  // M at the supremum of f (saturated): no finite h
  }
  return invert_in(curve, M, lo, hi, 0.5 * (lo + hi));
}

double demag_field_of(const MagnetizationCurve &curve, double M)
{
  const double h = demag_internal_field(curve, M);
  return h >= HUGE_FIELD ? HUGE_FIELD : h + M / 3.0;
}

bool mutual_pair_coefficients(const MagnetizationCurve &curve, double R, double d, double Hpar,
                              double Hperp, PairCoefficients *out, double h0)
{
  const PairCoefficients zero = {0.0, 0.0, 0.0};
  *out = zero;
  const double H = std::sqrt(Hpar * Hpar + Hperp * Hperp);
  if (!(H > 0.0)) return true;  // no field, no force (any finite coefficients do)
  const double V = FOUR_THIRDS_PI * R * R * R, c = 1.0 / (4.0 * PI * d * d * d);
  const double a2 = Hpar * Hpar, t2 = Hperp * Hperp;
  // the internal field h of both spheres: M = f(h), |H_l| = h + M/3 and s = V M / |H_l| must
  // give the geometry's |H_l|^2 = a2 / (1 - 2cs)^2 + t2 / (1 + cs)^2 (2cs <= 1/4 as d >= 2R,
  // M <= 3 |H_l|): r(h) = |H_l| - L(s(h)) < 0 at h = 0, > 0 at h = 2H (L <= 4H/3)
  double lo = 0.0, hi = 2.0 * H;
  double h = h0 > 0.0 && h0 < hi ? h0 : demag_internal_field(curve, solve_demag(curve, H));
  double s = 0.0;
  for (int it = 0; it < 100; ++it) {
    const double M = curve.M(h), fp = curve.dMdH(h), Hl = h + M / 3.0;
    s = Hl > 0.0 ? V * M / Hl : V * fp / (1.0 + fp / 3.0);  // h = 0: the limit
    const double qa = 1.0 / (1.0 - 2.0 * c * s), qt = 1.0 / (1.0 + c * s);
    const double L = std::sqrt(a2 * qa * qa + t2 * qt * qt);
    const double r = Hl - L;
    if (r < 0.0) lo = h;
    else hi = h;
    // dr/dh = 1 + f'/3 - dL/ds ds/dh, ds/dh = V (f' Hl - M (1 + f'/3)) / Hl^2
    const double dLds = (2.0 * c * a2 * qa * qa * qa - c * t2 * qt * qt * qt) / L;
    const double dsdh = Hl > 0.0 ? V * (fp * Hl - M * (1.0 + fp / 3.0)) / (Hl * Hl) : 0.0;
    const double dr = 1.0 + fp / 3.0 - dLds * dsdh;
    double next = dr > 0.0 ? h - r / dr : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    // Newton's last step from within 1e-6: its error is ~1e-12 (quadratic convergence; the
    // model to 1e-10 of the iterated dipoles, tests/cpp/test_near_field.cpp; 2.4 steps on
    // average from the atoms' own internal fields on the physical paper scene, 3 at 1e-8)
    const bool last = dr > 0.0 && std::fabs(next - h) <= 1e-6 * h && next > lo && next < hi;
    if (last) {
      const double Mn = curve.M(next), Hn = next + Mn / 3.0;
      s = V * Mn / Hn;
    }
    if (last || std::fabs(r) <= 1e-14 * L || hi - lo <= 1e-15 * hi) {
      const double sa = s / (1.0 - 2.0 * c * s), st = s / (1.0 + c * s);
      const double f = 3.0 * MU0 / (4.0 * PI * d * d * d * d);
      out->Fa = -2.0 * f * sa * sa;
      out->Ft = f * st * st;
      out->X = 2.0 * f * sa * st;
      return true;
    }
    h = next;
  }
  return false;
}

bool NearFieldTable::build(double chi, double a1, double a2, double range, bool mutual,
                           double tol, double *bad_gap)
{
  a1_ = a1, a2_ = a2, abar_ = 0.5 * (a1 + a2), range_ = range;
  inv_abar_ = 1.0 / abar_, mu0_abar2_ = MU0 * abar_ * abar_;
  u0_ = near_field_ln(GAP_MIN);
  const double u1 = near_field_ln(range);
  n_ = (int)std::ceil((u1 - u0_) * NODES_PER_E) + 1;
  if (n_ < 4) n_ = 4;
  du_ = (u1 - u0_) / (n_ - 1);
  inv_du_ = 1.0 / du_;
  g_.assign(3 * (size_t)n_, 0.0);
  // in units of abar: the coefficients scale as mu0 abar^2 (the problem is scale free)
  const double p = a1 / abar_, q = a2 / abar_;
  int L = 0;
  for (int k = n_ - 1; k >= 0; --k) {  // from the far end: the order grows as the gap closes
    const double g = k == n_ - 1 ? range : std::exp(u0_ + k * du_), d = p + q + g;
    TwoSphereResult r;
    if (!two_sphere_adaptive(chi, p, q, d, tol, r, 3000, L > 0 ? (2 * L) / 3 : 0)) {
      if (bad_gap) *bad_gap = g;
      return false;
    }
    L = r.L;
    const PairCoefficients m = point_dipole_coefficients(chi, p, q, d, mutual);
    const double s = d * d * d * d / MU0;
    g_[3 * k] = (r.Fa - m.Fa) * s;
    g_[3 * k + 1] = (r.Ft - m.Ft) * s;
    g_[3 * k + 2] = (r.X - m.X) * s;
  }
  return true;
}

namespace {

// NearFieldTable::forces' gathers: per pair the coefficients from the node block node[k] with
// its weights, scaled and tapered (interpolated()'s sums written out, the same order; a
// function of its own: in forces' body GCC 12 does not vectorize it)
MR_SIMD_CLONES void table_rows(int n, const int *__restrict__ node, const double *__restrict__ G,
                               const double *__restrict__ w0, const double *__restrict__ w1,
                               const double *__restrict__ w2, const double *__restrict__ w3,
                               const double *__restrict__ scale, const double *__restrict__ tw,
                               double *__restrict__ Fa, double *__restrict__ Ft,
                               double *__restrict__ X)
{
  for (int k = 0; k < n; ++k) {
    const int q = 3 * (node[k] - 1);  // an index, not a pointer: GCC 12 gathers only so
    Fa[k] = scale[k] * (w0[k] * G[q] + w1[k] * G[q + 3] + w2[k] * G[q + 6] + w3[k] * G[q + 9]) *
            tw[k];
    Ft[k] = scale[k] * (w0[k] * G[q + 1] + w1[k] * G[q + 4] + w2[k] * G[q + 7] +
                        w3[k] * G[q + 10]) * tw[k];
    X[k] = scale[k] * (w0[k] * G[q + 2] + w1[k] * G[q + 5] + w2[k] * G[q + 8] +
                       w3[k] * G[q + 11]) * tw[k];
  }
}

}  // namespace

MR_SIMD_CLONES void NearFieldTable::forces(NearPairs &b, bool mutual) const
{
  typedef NearPairs P;
  const int n = b.n;
  const double *__restrict__ dx = b.col(P::DX), *__restrict__ dy = b.col(P::DY);
  const double *__restrict__ dz = b.col(P::DZ);
  double *__restrict__ Hx = b.col(P::HX), *__restrict__ Hy = b.col(P::HY);
  double *__restrict__ Hz = b.col(P::HZ);
  double *__restrict__ rinv = b.col(P::RINV), *__restrict__ taper = b.col(P::TAPER);
  double *__restrict__ scale = b.col(P::SCALE), *__restrict__ w0 = b.col(P::W0);
  double *__restrict__ w1 = b.col(P::W1), *__restrict__ w2 = b.col(P::W2);
  double *__restrict__ w3 = b.col(P::W3), *__restrict__ Fa = b.col(P::FA);
  double *__restrict__ Ft = b.col(P::FT), *__restrict__ X = b.col(P::XX);
  double *__restrict__ Fx = b.col(P::FX), *__restrict__ Fy = b.col(P::FY);
  double *__restrict__ Fz = b.col(P::FZ);
  int *__restrict__ node = &b.node[0];
  if (mutual) {  // less half of j's field at i and of i's at j: the field of m_i + m_j
    const double *__restrict__ sg = b.col(P::SIG), *__restrict__ msx = b.col(P::MSX);
    const double *__restrict__ msy = b.col(P::MSY), *__restrict__ msz = b.col(P::MSZ);
    for (int k = 0; k < n; ++k) {
      const double r2 = dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k];
      const double r = std::sqrt(r2);
      const double reval = r > sg[k] ? r : sg[k];
      const double pre = 0.5 / (4.0 * PI * reval * reval * reval);
      const double me = 3.0 * (msx[k] * dx[k] + msy[k] * dy[k] + msz[k] * dz[k]) / r2;
      Hx[k] -= pre * (me * dx[k] - msx[k]);
      Hy[k] -= pre * (me * dy[k] - msy[k]);
      Hz[k] -= pre * (me * dz[k] - msz[k]);
    }
  }
  // the distance, the taper (t: smoothstep below) and the clamped gap (in scale); the node
  // block and its weights; 1 / r: passes that vectorize (GCC 12)
  for (int k = 0; k < n; ++k) {
    const double r = std::sqrt(dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k]);
    rinv[k] = r;
    taper[k] = near_field_taper_t((r - a1_ - a2_) * inv_abar_, range_);
    scale[k] = clamped_gap(r);
  }
  for (int k = 0; k < n; ++k) {
    double w[4];
    locate(scale[k], node[k], w, scale[k]);
    w0[k] = w[0], w1[k] = w[1], w2[k] = w[2], w3[k] = w[3];
  }
  for (int k = 0; k < n; ++k) rinv[k] = 1.0 / rinv[k];
  for (int k = 0; k < n; ++k) taper[k] = near_field_smoothstep(taper[k]);
  table_rows(n, node, &g_[0], w0, w1, w2, w3, scale, taper, Fa, Ft, X);
  for (int k = 0; k < n; ++k) {  // the force
    const double e[3] = {rinv[k] * dx[k], rinv[k] * dy[k], rinv[k] * dz[k]};
    const double H[3] = {Hx[k], Hy[k], Hz[k]};
    double F[3];
    two_sphere_force(Fa[k], Ft[k], X[k], e, H, F);
    Fx[k] = F[0], Fy[k] = F[1], Fz[k] = F[2];
  }
}

}  // namespace MR
