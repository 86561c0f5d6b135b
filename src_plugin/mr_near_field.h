/* liggghts-mr physics kernel: the near-field correction of pair mr/dipole (`near_field
   two_sphere`, doc/pair_mr_dipole.md, doc/model.md §6b). No LIGGGHTS.

   Two linear spheres (relative permeability 1 + chi, radii a1, a2, centres d apart, gap
   h = d - a1 - a2) in a uniform field H get from the point-dipole model the force
   F_model(H) and from the exact two-sphere solution (mr_two_sphere.h) F_exact(H); both are
   quadratic in H with the same structure (coefficients Fa, Ft, X per |H|^2, MR::two_sphere_force).
   The pair adds F_corr = w(h) [F_exact - F_model] with the coefficients of the difference read
   from a table in ln(h / abar) (abar = (a1 + a2)/2) made once at init, and the smooth switch w
   (1 below half the range, 0 beyond it). F_model is what the project gives the isolated pair:
   the isolated-sphere moments m_i = 4 pi a_i^3 beta H (mode external) or the two mutually
   induced point dipoles (mode local), beta = chi / (chi + 3) (demag sphere). */

#ifndef MR_NEAR_FIELD_H
#define MR_NEAR_FIELD_H

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "mr_constants.h"
#include "mr_magnetization.h"
#include "mr_two_sphere.h"

namespace MR {

// Force coefficients per |H|^2 (N m^2 / A^2) on sphere 2 of a pair, e from sphere 1 to 2:
// F2 = (Fa H_par^2 + Ft |H_perp|^2) e + X H_par H_perp.
struct PairCoefficients {
  double Fa, Ft, X;
};

// The point-dipole pair of two isolated spheres at centre distance d (d > 0): the moments
// m_i = 4 pi a_i^3 beta H_i with H_i = H (mutual false: mode external) or H plus the partner's
// dipole field (mutual true: the 2x2 solve of mode local, in closed form per component).
PairCoefficients point_dipole_coefficients(double chi, double a1, double a2, double d,
                                           bool mutual);
// The same for the polarizabilities v1, v2 (m_i = v_i H_i, m^3): v_i = 4 pi a_i^3 beta above;
// for a nonlinear curve in mode external v_i = |m_i| / |H| (pair mr/dipole's near_field table).
PairCoefficients point_dipole_pair(double v1, double v2, double d, bool mutual);

// near_field table in mode local (doc/pair_mr_dipole.md, "Near field from a table"). The
// magnitude |H| of the field that gives a sphere with `demag sphere` and the curve f the
// magnetization M >= 0: the inverse of solve_demag, H = h + M/3 with f(h) = M (the internal
// field h, demag_internal_field; the three-domain curve's plateau at 0.1 Ms gives its lowest
// h, H1). M at or above the curve's supremum (the three-domain Ms) gives HUGE_FIELD. Near
// saturation the inverse amplifies a relative error of M by (M/H) / (dM_d/dH), 1 below the
// knee Ms/3, 4.4e3 at 0.5 Ms, 3.5e4 at Ms (three-domain; doc/pair_mr_dipole.md).
static const double HUGE_FIELD = 1e30;
double demag_field_of(const MagnetizationCurve &curve, double M);
// The internal field h alone (h + M/3 is demag_field_of's; HUGE_FIELD likewise): the
// three-domain curve by its branches (closed forms below 0.1 Ms and from 0.95 Ms, Newton on
// the cubic), any other curve by bracketing and Newton.
double demag_internal_field(const MagnetizationCurve &curve, double M);
// The isolated pair of equal spheres (radius R, `demag sphere`, the curve) at centre distance
// d (>= 2R) in the uniform field with the parts Hpar along e and Hperp across it (A/m): the
// two mutually induced point dipoles of mode local, equal by symmetry, m = V M_d(|H_l|) H_l/|H_l|
// with H_l = H + T m (V = 4/3 pi R^3, M_d the demag solve), as m_par = s H_par / (1 - 2 c s),
// m_perp = s H_perp / (1 + c s) (c = 1 / (4 pi d^3), s = V M / |H_l|), solved for the spheres'
// internal field h (M = f(h), |H_l| = h + M/3) by safeguarded Newton to ~1e-12 of h, from
// h0 (> 0: e.g. the two atoms' own internal fields' mean; otherwise the isolated sphere's).
// Their force coefficients per |H|^2 (point_dipole_pair's form: for a linear curve its mutual
// pair of v = 4 pi R^3 beta) into *out; false (out zero) if not converged in 100 steps.
bool mutual_pair_coefficients(const MagnetizationCurve &curve, double R, double d, double Hpar,
                              double Hperp, PairCoefficients *out, double h0 = -1.0);

// ln x for normal x > 0, to 1e-11 relative: x = 2^e m, m in [sqrt(1/2), sqrt(2)),
// ln m = 2 atanh((m - 1)/(m + 1)) by its series to s^13. Branch free, for the table's
// coordinate (build and lookup use it alike).
inline double near_field_ln(double x)
{
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  const std::uint64_t top = (b + 0x00095f619980c433ULL) >> 52;  // exponent of x / sqrt(2) + 1
  const std::uint64_t mb = b - ((top - 1023) << 52);            // x / 2^e
  double m;
  std::memcpy(&m, &mb, sizeof m);
  // e = top - 1023 as a double without an int64 conversion (none in SSE2: the loops of
  // NearFieldTable::forces vectorize): the bits of 2^52 + top, less 2^52 + 1023, exact
  const std::uint64_t eb = 0x4330000000000000ULL | top;
  double e;
  std::memcpy(&e, &eb, sizeof e);
  e -= 4503599627371519.0;  // 2^52 + 1023
  const double s = (m - 1.0) / (m + 1.0), s2 = s * s;
  const double p = 1.0 + s2 * (1.0 / 3 + s2 * (1.0 / 5 + s2 * (1.0 / 7 + s2 * (1.0 / 9 +
                   s2 * (1.0 / 11 + s2 * (1.0 / 13))))));
  return e * 0.6931471805599453 + 2.0 * s * p;
}

// The switch of the correction: 1 for g <= range/2, 0 for g >= range, smoothstep (C1) between
// (g, range: the gap over abar), as near_field_smoothstep(near_field_taper_t(g, range)): t
// clamped to [0, 1] (1 at range/2, 0 at range) gives exactly 1 and 0 there. Branch free; the
// two parts separate for NearFieldTable::forces (in one loop GCC 12 turns the selects into
// branches and does not vectorize it).
inline double near_field_taper_t(double g, double range)
{
  double t = 2.0 * (range - g) / range;
  t = t > 1.0 ? 1.0 : t;
  t = t < 0.0 ? 0.0 : t;
  return t;
}
inline double near_field_smoothstep(double t) { return t * t * (3.0 - 2.0 * t); }
inline double near_field_taper(double g, double range)
{
  return near_field_smoothstep(near_field_taper_t(g, range));
}

// The partners k < n (columns del = dx, dy, dz, sig) with |del|^2 < r2c sig^2 and keep != 0:
// their indices into nk (room for n + 1), in order; returns the count. Branch free; with SSE2
// two at a time (movemask: the first set lane, then the second), the rest one at a time.
inline int near_field_select(int n, const double *__restrict__ dx, const double *__restrict__ dy,
                             const double *__restrict__ dz, const double *__restrict__ sg,
                             const double *__restrict__ keep, double r2c, int *__restrict__ nk)
{
  int nn = 0, k = 0;
#ifdef __SSE2__
  const __m128d c = _mm_set1_pd(r2c), zero = _mm_setzero_pd();
  for (; k + 1 < n; k += 2) {
    const __m128d x = _mm_loadu_pd(dx + k), y = _mm_loadu_pd(dy + k), z = _mm_loadu_pd(dz + k);
    const __m128d s = _mm_loadu_pd(sg + k);
    const __m128d r2 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(x, x), _mm_mul_pd(y, y)), _mm_mul_pd(z, z));
    const __m128d in = _mm_and_pd(_mm_cmplt_pd(r2, _mm_mul_pd(c, _mm_mul_pd(s, s))),
                                  _mm_cmpneq_pd(_mm_loadu_pd(keep + k), zero));
    const int m = _mm_movemask_pd(in);
    nk[nn] = k + (m == 2);
    nk[nn + 1] = k + 1;
    nn += (m & 1) + (m >> 1);
  }
#endif
  for (; k < n; ++k) {
    const double r2 = dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k];
    nk[nn] = k;
    nn += (r2 < r2c * (sg[k] * sg[k])) & (keep[k] != 0.0);
  }
  return nn;
}

// The close pairs of one table gathered for NearFieldTable::forces (pair mr/dipole's
// near_field two_sphere: the correction of a whole evaluation's close pairs in batches):
// per pair the rows i, j, del = x_i - x_j, sig = R_i + R_j, the pair's field H (mode local:
// before the guard's mutual part, which forces takes off with MS = m_i + m_j, filled in that
// mode only), the kernel's scratch and the force F on i.
class NearPairs {
 public:
  enum { DX, DY, DZ, SIG, HX, HY, HZ, MSX, MSY, MSZ, RINV, TAPER, SCALE, W0, W1, W2, W3,
         FA, FT, XX, FX, FY, FZ, NCOL };
  static const int CAP = 256;  // pairs per batch (the columns stay in the L2 cache)
  NearPairs() : n(0), cols_(NCOL * (size_t)CAP), i(CAP), j(CAP), node(CAP) {}
  double *col(int c) { return &cols_[(size_t)c * CAP]; }
  const double *col(int c) const { return &cols_[(size_t)c * CAP]; }
  int n;  // pairs held

 private:
  std::vector<double> cols_;

 public:
  std::vector<int> i, j, node;  // rows of the pair's atoms; the table's node block (scratch)
};

class NearFieldTable {
 public:
  // smallest gap of the table over abar: closer (contacts, overlaps) is clamped to it
  static const double GAP_MIN;
  // nodes per unit of ln(h / abar)
  static const int NODES_PER_E = 16;

  NearFieldTable()
      : a1_(0), a2_(0), abar_(0), inv_abar_(0), mu0_abar2_(0), range_(0), u0_(0), du_(0),
        inv_du_(0), n_(0) {}
  // Tabulates the correction for chi (> 0, finite), radii a1, a2 (> 0), gaps GAP_MIN .. range
  // (over abar, range > GAP_MIN) and the model of `mutual`. The exact force by
  // two_sphere_adaptive to tol. False (and the kernel's failing gap in *bad_gap) if a
  // solve did not converge.
  bool build(double chi, double a1, double a2, double range, bool mutual, double tol = 1e-9,
             double *bad_gap = 0);
  // The tapered correction at centre distance d (m) (zero for h >= range abar); the gap is
  // clamped at GAP_MIN abar. Radii as built (sphere 1 is a1). Inline: the pair's inner loop.
  PairCoefficients correction(double d) const
  {
    const double w = near_field_taper((d - a1_ - a2_) * inv_abar_, range_);
    PairCoefficients out = {0.0, 0.0, 0.0};
    if (w == 0.0) return out;
    out = interpolated(d);
    out.Fa *= w, out.Ft *= w, out.X *= w;
    return out;
  }
  // The same without taper, by interpolation (for the tests: against the kernel)
  PairCoefficients interpolated(double d) const
  {
    int k;
    double w[4], scale;
    locate(clamped_gap(d), k, w, scale);
    PairCoefficients out;
    out.Fa = scale * combine(k, w, 0);
    out.Ft = scale * combine(k, w, 1);
    out.X = scale * combine(k, w, 2);
    return out;
  }
  // The tapered correction's force on atom i of each of the b.n pairs of b (the table's
  // radii; del = x_i - x_j, e = del / |del|): F = two_sphere_force(correction(|del|), e, H),
  // with H less the guard's mutual part (mutual: mode local; as pair mr/dipole's) first.
  // correction() and two_sphere_force per pair (bit for bit without FMA), in passes of
  // independent pairs (branch free: the arithmetic vectorizes, the table's loads become
  // gathers) in SIMD clones (mr_simd.h: AVX-512, AVX2 with FMA, the baseline).
  void forces(NearPairs &b, bool mutual) const;
  double a1() const { return a1_; }
  double a2() const { return a2_; }
  double range() const { return range_; }
  int nodes() const { return n_; }

 private:
  // interpolated's first part, branch free (forces' vectorized passes): the gap over abar at
  // centre distance d clamped at GAP_MIN (contact, overlap and NaN), then at that gap g the
  // node block k (nodes k-1 .. k+2), its four-point Lagrange weights in ln(g) and the scale
  // mu0 abar^2 / (d/abar)^4 (two functions: in one loop GCC 12 branches on the clamp)
  double clamped_gap(double d) const
  {
    const double g = (d - a1_ - a2_) * inv_abar_;
    return g > GAP_MIN ? g : GAP_MIN;
  }
  void locate(double g, int &k, double *w, double &scale) const
  {
    const double s = (near_field_ln(g) - u0_) * inv_du_;  // >= 0
    const int hi = n_ - 3;
    k = (int)s;
    k = k > 1 ? k : 1;  // nodes 1 .. n - 3 (n >= 4); two selects (vectorize)
    k = k < hi ? k : hi;
    const double t = s - k;
    const double tp = t + 1.0, tm = t - 1.0, t2 = t - 2.0;
    w[0] = -t * tm * t2 * (1.0 / 6.0), w[1] = 0.5 * tp * tm * t2;
    w[2] = -0.5 * tp * t * t2, w[3] = tp * t * tm * (1.0 / 6.0);
    const double dd = 2.0 + g;  // d / abar
    const double dd2 = dd * dd;
    scale = mu0_abar2_ / (dd2 * dd2);
  }
  // its second part: component c (Fa, Ft, X) of the block k with the weights w, unscaled
  double combine(int k, const double *w, int c) const
  {
    const double *a = &g_[3 * (k - 1) + c];
    return w[0] * a[0] + w[1] * a[3] + w[2] * a[6] + w[3] * a[9];
  }

  double a1_, a2_, abar_, inv_abar_, mu0_abar2_, range_;
  double u0_, du_, inv_du_;   // node k at u = u0 + k du, u = ln(h / abar)
  int n_;
  std::vector<double> g_;     // 3 per node: (exact - model) / (mu0 abar^2) * (d / abar)^4
};

}  // namespace MR

#endif
