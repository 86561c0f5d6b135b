// Unit tests of the physics kernels of liggghts-mr (no LIGGGHTS needed):
// the magnetization curves and the demagnetization solve (doc/model.md §5),
// the two-dipole force/field/energy (section 6) and the Faxen drag with its
// exponential update (section 4). Every reference value is written here
// independently of the kernels (closed forms, long-double evaluation, finite
// differences), never copied from the code's output.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "mr_dipole.h"
#include "mr_faxen.h"
#include "mr_magnetization.h"

namespace {

using MR::PI;  // the constants come from mr_constants.h only
const double EPS = std::numeric_limits<double>::epsilon();

// ---- the paper's constants (doc/model.md §5), typed in again here -------
const double MS = 1.273e6, A1 = 200.0, A2 = 220.0;
const double B0 = -0.1427e6, B1 = 12.31e3, B2 = -37.96, B3 = 0.03965;
const double CM1 = -20.42e6;

double branch1(double H) { return A1 * H + A2 * H * H; }
double branch2(double H) { return B0 + B1 * H + B2 * H * H + B3 * H * H * H; }
double branch3(double H) { return MS + CM1 / H; }

double rel(double a, double b) { return std::fabs(a - b) / std::fabs(b); }

// ============================================================================
// Curve
// ============================================================================

TEST(Curve, JunctionsAtPublishedFields)
{
  const MR::ThreeDomainCurve c;
  // doc/model.md: H1 ~ 23.60 A/m, H2 ~ 320.8 A/m (4 significant digits).
  EXPECT_NEAR(c.H1, 23.60, 0.005);
  EXPECT_NEAR(c.H2, 320.8, 0.05);
  // Their definitions, evaluated with the formulas written here.
  EXPECT_LT(rel(branch1(c.H1), 0.1 * MS), 1e-13);
  EXPECT_LT(rel(branch3(c.H2), 0.95 * MS), 1e-13);
  // The cubic reaches 0.95 Ms at ~323.6 A/m (doc/model.md): bracket it.
  EXPECT_LT(branch2(323.5), 0.95 * MS);
  EXPECT_GT(branch2(323.7), 0.95 * MS);
}

TEST(Curve, ContinuousAtJunctions)
{
  const MR::ThreeDomainCurve c;
  // The neighbouring branches, each evaluated at the junction: < 0.1 %.
  EXPECT_LT(rel(branch2(c.H1), branch1(c.H1)), 1e-3);
  EXPECT_LT(rel(branch2(c.H2), branch3(c.H2)), 1e-3);
  // The curve itself on both sides of each junction.
  const double d = 1e-9;
  for (double Hj : {c.H1, c.H2}) {
    const double lo = c.M(Hj * (1 - d)), hi = c.M(Hj * (1 + d));
    EXPECT_LT(std::fabs(hi - lo) / lo, 1e-3) << "junction at H = " << Hj;
  }
}

TEST(Curve, BranchesAreTheFormulas)
{
  const MR::ThreeDomainCurve c;
  // Well inside each domain the curve is the domain's formula.
  for (double H : {0.01, 1.0, 10.0, 23.0}) EXPECT_LT(rel(c.M(H), branch1(H)), 1e-14) << H;
  for (double H : {24.0, 50.0, 100.0, 200.0, 320.0}) EXPECT_LT(rel(c.M(H), branch2(H)), 1e-14) << H;
  for (double H : {321.0, 1e3, 7958.0, 1e5, 1e6, 1e9}) EXPECT_LT(rel(c.M(H), branch3(H)), 1e-14) << H;
  EXPECT_EQ(c.M(0.0), 0.0);
  EXPECT_EQ(c.M(-5.0), 0.0);
}

TEST(Curve, Monotonic)
{
  const MR::MagnetizationCurve c = MR::MagnetizationCurve::three_domain();
  std::vector<double> H;
  // uniform 0 ... 1000 A/m in steps of 1e-3 A/m (covers both junctions) ...
  for (int k = 0; k <= 1000000; ++k) H.push_back(1e-3 * k);
  // ... then geometric up to 1e6 A/m, relative step 1e-5 ...
  for (double h = 1000.0; h <= 1e6; h *= 1.00001) H.push_back(h);
  H.push_back(1e6);
  // ... and points hugging each junction from both sides.
  for (double Hj : {c.td.H1, c.td.H2})
    for (int k = -20; k <= 20; ++k) H.push_back(Hj * (1 + 1e-12 * k));
  std::sort(H.begin(), H.end());
  int bad = 0;
  for (size_t k = 1; k < H.size(); ++k) {
    if (!(c.M(H[k]) >= c.M(H[k - 1]))) {
      if (++bad <= 5)
        ADD_FAILURE() << "M decreases: M(" << H[k - 1] << ") = " << c.M(H[k - 1]) << " > M("
                      << H[k] << ") = " << c.M(H[k]);
    }
  }
  EXPECT_EQ(bad, 0);
  EXPECT_GT(c.M(1e6), c.M(1e3));
}

TEST(Curve, PapersFieldGivesNearSaturation)
{
  const MR::ThreeDomainCurve c;
  // mu0 H = 0.01 T -> H = 7958 A/m; doc/model.md: M = 0.998 Ms.
  const double H = 0.01 / MR::MU0;
  EXPECT_NEAR(H, 7958.0, 0.5);
  EXPECT_NEAR(c.M(H) / MS, 0.998, 0.001);
}

TEST(Curve, SaturatesAtLargeField)
{
  const MR::ThreeDomainCurve c;
  double prev = 0.0;
  for (double H = 1e3; H <= 1e12; H *= 10.0) {
    const double M = c.M(H);
    EXPECT_LT(M, MS);
    EXPECT_GT(M, prev);
    // Ms - M = -c_-1 / H: the 1/H approach.
    EXPECT_LT(rel((MS - M) * H, -CM1), 1e-4) << H;  // rounding of Ms - M grows with H
    prev = M;
  }
  EXPECT_LT(rel(c.M(1e12), MS), 1e-10);
}

TEST(Curve, DerivativeMatchesFiniteDifference)
{
  const MR::MagnetizationCurve c = MR::MagnetizationCurve::three_domain();
  // Points well inside each domain; step small against the distance to a junction.
  for (double H : {0.5, 5.0, 15.0, 22.0, 30.0, 100.0, 250.0, 310.0, 400.0, 7958.0, 1e5, 1e6}) {
    const double dh = 1e-5 * H;
    const double fd = (c.M(H + dh) - c.M(H - dh)) / (2 * dh);
    // truncation ~1e-10; rounding of M(H +- dh) ~ eps M / dh (large near saturation)
    const double tol = 1e-7 + 4 * EPS * c.M(H) / (2 * dh * std::fabs(fd));
    EXPECT_LT(rel(c.dMdH(H), fd), tol) << "H = " << H;
  }
  // and the derivative of the formulas written here
  EXPECT_LT(rel(c.dMdH(10.0), A1 + 2 * A2 * 10.0), 1e-14);
  EXPECT_LT(rel(c.dMdH(100.0), B1 + 2 * B2 * 100.0 + 3 * B3 * 1e4), 1e-14);
  EXPECT_LT(rel(c.dMdH(1e4), -CM1 / 1e8), 1e-14);
}

TEST(Curve, LinearModel)
{
  for (double chi : {0.0, 0.5, 3.0, 1000.0}) {
    const MR::MagnetizationCurve c = MR::MagnetizationCurve::linear(chi);
    for (double H : {1e-3, 1.0, 7958.0, 1e6}) {
      EXPECT_DOUBLE_EQ(c.M(H), chi * H);
      EXPECT_DOUBLE_EQ(c.dMdH(H), chi);
    }
    EXPECT_EQ(c.M(0.0), 0.0);
  }
}

TEST(Curve, SaturatedModel)
{
  const double Ms = 8.0e5;
  const MR::MagnetizationCurve c = MR::MagnetizationCurve::saturated(Ms);
  for (double H : {1e-9, 1.0, 7958.0, 1e6}) {
    EXPECT_EQ(c.M(H), Ms);
    EXPECT_EQ(c.dMdH(H), 0.0);
  }
  EXPECT_EQ(c.M(0.0), 0.0);
  EXPECT_EQ(c.M(-1.0), 0.0);
}

// ============================================================================
// Demagnetization solve: M = f(H - M/3)
// ============================================================================

std::vector<double> demag_fields()
{
  std::vector<double> H;
  for (double h = 1.0; h <= 1.0000001e6; h *= std::pow(10.0, 0.05)) H.push_back(h);
  for (double h : {7958.0, 23.6, 320.8, 4.2e4, 4.3e4, 1e5, 4e5, 4.1e5}) H.push_back(h);
  return H;
}

// H where the solution has the internal field at the junction H2: the curve
// jumps up there by ~0.05 % (doc/model.md), so no M solves the equation exactly
// for H in [H2 + M(H2-)/3, H2 + M(H2+)/3]; the solve then pins H_in at H2.
bool in_H2_gap(const MR::ThreeDomainCurve &c, double H)
{
  return H >= c.H2 + branch2(c.H2) / 3.0 - 1e-6 && H <= c.H2 + branch3(c.H2) / 3.0 + 1e-6;
}

TEST(Demag, ThreeDomainSolvesTheEquation)
{
  const MR::MagnetizationCurve c = MR::MagnetizationCurve::three_domain();
  int n = 0;
  for (double H : demag_fields()) {
    if (in_H2_gap(c.td, H)) continue;
    int it = -1;
    const double M = MR::solve_demag(c, H, 1.0 / 3.0, 1e-14, &it);
    ASSERT_GT(M, 0.0) << H;
    EXPECT_LE(std::fabs(M - c.M(H - M / 3.0)), 1e-10 * M) << "H = " << H;
    EXPECT_LE(M, 3.0 * H);  // H_in >= 0
    EXPECT_GE(it, 1) << H;
    EXPECT_LT(it, 200) << H;
    ++n;
  }
  EXPECT_GT(n, 100);
}

// The warm start of solver krylov's per-particle solve: from the particle's M of the
// previous field evaluation (here 1e-4 off) Newton takes a few iterations instead of ~12,
// to the same root; a guess outside the bracket [0, H/N] is ignored.
TEST(Demag, GuessGivesTheSameRootInFewerIterations)
{
  const MR::MagnetizationCurve c = MR::MagnetizationCurve::three_domain();
  int n = 0, cold = 0, warm = 0;
  for (double H : demag_fields()) {
    if (in_H2_gap(c.td, H)) continue;
    int it0 = -1, it1 = -1, it2 = -1;
    const double M0 = MR::solve_demag(c, H, 1.0 / 3.0, 1e-14, &it0);
    for (double off : {1e-4, -1e-4}) {
      const double M1 = MR::solve_demag(c, H, 1.0 / 3.0, 1e-14, &it1, M0 * (1.0 + off));
      EXPECT_LT(rel(M1, M0), 1e-13) << H;
      if (H > 3e5) continue;  // near and above H2, f(H) itself is a good start
      EXPECT_LE(it1, 4) << H;
      warm += it1;
    }
    if (H <= 3e5) cold += 2 * it0;
    for (double bad : {-1.0, 0.0, 3.0 * H * (1.0 + 1e-9)}) {
      EXPECT_EQ(MR::solve_demag(c, H, 1.0 / 3.0, 1e-14, &it2, bad), M0) << H;
      EXPECT_EQ(it2, it0) << H;
    }
    EXPECT_EQ(MR::magnetization(c, H, true, M0 * (1.0 + 1e-4)),
              MR::solve_demag(c, H, 1.0 / 3.0, 1e-14, 0, M0 * (1.0 + 1e-4)));
    ++n;
  }
  EXPECT_GT(n, 100);
  EXPECT_LT(2 * warm, cold);  // per solve: 2-4 against 5-14
}

TEST(Demag, ThreeDomainAgainstBranchClosedForms)
{
  const MR::MagnetizationCurve c = MR::MagnetizationCurve::three_domain();
  // Branch 1 (M < 0.1 Ms, i.e. H below ~4.24e4 A/m): M = a1 h + a2 h^2 with
  // h = H - M/3  ->  a2 h^2 + (a1 + 3) h - 3H = 0.
  for (double H : {1.0, 10.0, 100.0, 1000.0, 7958.0, 3e4, 4.2e4}) {
    const double h = 2 * 3 * H / ((A1 + 3) + std::sqrt((A1 + 3) * (A1 + 3) + 12 * A2 * H));
    const double Mref = 3 * (H - h);
    ASSERT_LT(branch1(h), 0.1 * MS);
    EXPECT_LT(rel(MR::solve_demag(c, H), Mref), 1e-12) << H;
  }
  // Branch 3 (H_in > H2): (M - Ms)(H - M/3) = c_-1, the root below Ms:
  // M^2/3 - (H + Ms/3) M + (Ms H + c_-1) = 0.
  for (double H : {4.1e5, 5e5, 1e6, 1e7}) {
    const double b = H + MS / 3, q = MS * H + CM1;
    const double Mref = 2 * q / (b + std::sqrt(b * b - 4 * q / 3));
    ASSERT_GT(H - Mref / 3, 320.81);
    EXPECT_LT(rel(MR::solve_demag(c, H), Mref), 1e-12) << H;
  }
}

TEST(Demag, PapersFieldWithSphereDemag)
{
  // doc/model.md §5: at H = 7958 A/m the sphere's demag gives M ~ 3H,
  // about 2 % of Ms, ~50x weaker than the curve alone.
  const MR::MagnetizationCurve c = MR::MagnetizationCurve::three_domain();
  const double H = 7958.0;
  int it = -1;
  const double M = MR::solve_demag(c, H, 1.0 / 3.0, 1e-14, &it);
  EXPECT_LT(rel(M, 3 * H), 5e-3);
  EXPECT_NEAR(M / MS, 0.0187, 0.001);
  EXPECT_GT(c.M(H) / M, 45.0);
  EXPECT_LT(c.M(H) / M, 60.0);
  EXPECT_GE(it, 1);
  // stops at the rounding floor of g (f' ~ 4.6e3 here) instead of bisecting the bracket to
  // its last bit (52 iterations; the solve runs per particle per field evaluation)
  EXPECT_LE(it, 16);
  EXPECT_EQ(MR::magnetization(c, H, true), M);
  EXPECT_EQ(MR::magnetization(c, H, false), c.M(H));
}

TEST(Demag, InsideTheH2GapTheInternalFieldIsPinned)
{
  const MR::MagnetizationCurve c = MR::MagnetizationCurve::three_domain();
  const double lo = c.td.H2 + branch2(c.td.H2) / 3.0, hi = c.td.H2 + branch3(c.td.H2) / 3.0;
  ASSERT_GT(hi - lo, 100.0);  // a band ~186 A/m wide
  for (double s : {0.1, 0.5, 0.9}) {
    const double H = lo + s * (hi - lo);
    int it = -1;
    const double M = MR::solve_demag(c, H, 1.0 / 3.0, 1e-14, &it);
    EXPECT_LT(std::fabs((H - M / 3.0) - c.td.H2), 1e-9 * c.td.H2) << H;
    EXPECT_GE(M, branch2(c.td.H2) * (1 - 1e-12));
    EXPECT_LE(M, branch3(c.td.H2) * (1 + 1e-12));
    EXPECT_LT(it, 200);
  }
}

TEST(Demag, LinearClosedForm)
{
  for (double chi : {0.1, 1.0, 5.0, 1e3}) {
    const MR::MagnetizationCurve c = MR::MagnetizationCurve::linear(chi);
    for (double H : demag_fields()) {
      const double M = MR::solve_demag(c, H);
      EXPECT_LT(rel(M, chi * H / (1 + chi / 3)), 1e-14) << chi << " " << H;
      EXPECT_LE(std::fabs(M - c.M(H - M / 3.0)), 1e-10 * M);
    }
  }
  // other demagnetizing factors
  const MR::MagnetizationCurve c = MR::MagnetizationCurve::linear(2.0);
  EXPECT_LT(rel(MR::solve_demag(c, 100.0, 0.5), 200.0 / 2.0), 1e-14);
}

TEST(Demag, SaturatedModel)
{
  const double Ms = 1.273e6;
  const MR::MagnetizationCurve c = MR::MagnetizationCurve::saturated(Ms);
  for (double H : demag_fields()) {
    int it = -1;
    const double M = MR::solve_demag(c, H, 1.0 / 3.0, 1e-14, &it);
    EXPECT_LT(it, 200);
    if (H > Ms / 3 * (1 + 1e-12)) {
      EXPECT_LE(std::fabs(M - c.M(H - M / 3.0)), 1e-10 * M) << H;
      EXPECT_EQ(M, Ms);
    } else {
      // f jumps from 0 to Ms at H = 0: for H <= Ms/3 no M solves the equation
      // and the internal field is pinned at 0, M = 3H.
      EXPECT_LT(rel(M, 3 * H), 1e-14) << H;
    }
  }
}

TEST(Demag, ZeroField)
{
  for (const MR::MagnetizationCurve &c :
       {MR::MagnetizationCurve::three_domain(), MR::MagnetizationCurve::linear(2.0),
        MR::MagnetizationCurve::saturated(1e6)}) {
    EXPECT_EQ(MR::solve_demag(c, 0.0), 0.0);
    EXPECT_EQ(MR::solve_demag(c, -3.0), 0.0);
  }
}

// ============================================================================
// Two dipoles
// ============================================================================

typedef long double LD;
const LD K = MR::MU0_OVER_4PI;  // mu0 / (4 pi)

struct Ref {
  LD F[3], Bi[3], Bj[3], U;
};

// Closed forms of doc/model.md §6 written on the unnormalized r, in long
// double; the force is -grad U of U = k [mi.mj / r^3 - 3 (mi.r)(mj.r) / r^5]
// differentiated by hand:
//   -dU/dr = 3k [ (mi.mj) r + (mj.r) mi + (mi.r) mj ] / r^5 - 15 k (mi.r)(mj.r) r / r^7
Ref reference(const double *del, const double *mi, const double *mj)
{
  LD r[3], a[3], b[3];
  for (int k = 0; k < 3; ++k) r[k] = del[k], a[k] = mi[k], b[k] = mj[k];
  const LD r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
  const LD rr = std::sqrt(r2);
  const LD r3 = r2 * rr, r5 = r3 * r2, r7 = r5 * r2;
  const LD ar = a[0] * r[0] + a[1] * r[1] + a[2] * r[2];
  const LD br = b[0] * r[0] + b[1] * r[1] + b[2] * r[2];
  const LD ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  Ref out;
  for (int k = 0; k < 3; ++k) {
    out.F[k] = 3 * K * (ab * r[k] + br * a[k] + ar * b[k]) / r5 - 15 * K * ar * br * r[k] / r7;
    out.Bi[k] = K * (3 * br * r[k] / r5 - b[k] / r3);
    out.Bj[k] = K * (3 * ar * r[k] / r5 - a[k] / r3);
  }
  out.U = K * (ab / r3 - 3 * ar * br / r5);
  return out;
}

void cross_ld(const double *a, const LD *b, LD *c)
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

double norm3(const double *a) { return std::sqrt(MR::dot3(a, a)); }

double vec_rel(const double *x, const LD *ref)
{
  LD d = 0, n = 0;
  for (int k = 0; k < 3; ++k) {
    d += (x[k] - ref[k]) * (x[k] - ref[k]);
    n += ref[k] * ref[k];
  }
  return (double)std::sqrt(d / n);
}

double vec_rel(const double *x, const double *ref)
{
  LD r[3] = {ref[0], ref[1], ref[2]};
  return vec_rel(x, r);
}

void random_unit(std::mt19937_64 &g, double *u)
{
  std::normal_distribution<double> n(0.0, 1.0);
  double s;
  do {
    for (int k = 0; k < 3; ++k) u[k] = n(g);
    s = norm3(u);
  } while (s < 1e-3);
  for (int k = 0; k < 3; ++k) u[k] /= s;
}

// A random configuration: moments ~ the paper's 4.26e-11 A m^2, separations
// from 1 to 6 contact distances of 2 um spheres.
struct Config {
  double del[3], mi[3], mj[3], rsq;
};

std::vector<Config> configs(int n, unsigned seed = 12345)
{
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Config> out;
  const double R = 2e-6, m0 = 4.26e-11;
  for (int k = 0; k < n; ++k) {
    Config c;
    random_unit(g, c.del);
    random_unit(g, c.mi);
    random_unit(g, c.mj);
    const double r = 2 * R * (1 + 5 * u(g));
    const double si = m0 * (0.2 + u(g)), sj = m0 * (0.2 + u(g));
    for (int d = 0; d < 3; ++d) c.del[d] *= r, c.mi[d] *= si, c.mj[d] *= sj;
    c.rsq = MR::dot3(c.del, c.del);
    out.push_back(c);
  }
  return out;
}

TEST(Dipole, AgainstClosedForms)
{
  for (const Config &c : configs(200)) {
    MR::DipolePairResult p;
    MR::dipole_pair(c.del, c.rsq, c.mi, c.mj, 0.0, p);
    const Ref ref = reference(c.del, c.mi, c.mj);
    EXPECT_LT(vec_rel(p.F, ref.F), 1e-12);
    EXPECT_LT(vec_rel(p.Bi, ref.Bi), 1e-12);
    EXPECT_LT(vec_rel(p.Bj, ref.Bj), 1e-12);
    EXPECT_LT(std::fabs(p.U - ref.U) / std::fabs(ref.U), 1e-12);
    // torques T = m x B against the reference fields
    double Ti[3], Tj[3];
    MR::cross3(c.mi, p.Bi, Ti);
    MR::cross3(c.mj, p.Bj, Tj);
    LD Tir[3], Tjr[3];
    cross_ld(c.mi, ref.Bi, Tir);
    cross_ld(c.mj, ref.Bj, Tjr);
    EXPECT_LT(vec_rel(Ti, Tir), 1e-12);
    EXPECT_LT(vec_rel(Tj, Tjr), 1e-12);
  }
}

TEST(Dipole, TextbookCases)
{
  const double m = 4.26e-11, k = 1e-7;
  for (double r : {4e-6, 1e-5, 2.4e-5, 1.0}) {
    for (int axis = 0; axis < 3; ++axis) {
      double e[3] = {0, 0, 0}, p[3] = {0, 0, 0};
      e[axis] = 1;
      p[(axis + 1) % 3] = 1;
      const double del[3] = {r * e[0], r * e[1], r * e[2]};
      MR::DipolePairResult out;
      // aligned along e: attraction F = -6 k m^2 / r^4 e, U = -2 k m^2 / r^3
      const double ma[3] = {m * e[0], m * e[1], m * e[2]};
      MR::dipole_pair(del, r * r, ma, ma, 0.0, out);
      for (int d = 0; d < 3; ++d)
        EXPECT_NEAR(out.F[d], -6 * k * m * m / std::pow(r, 4) * e[d], 1e-12 * 6 * k * m * m / std::pow(r, 4));
      EXPECT_LT(rel(out.U, -2 * k * m * m / (r * r * r)), 1e-12);
      // field of an aligned dipole on its axis: 2 k m / r^3 (times mu0/mu0)
      EXPECT_LT(rel(out.Bi[axis], 2 * k * m / (r * r * r)), 1e-12);
      // side by side, both perpendicular to e: repulsion 3 k m^2 / r^4 e, U = k m^2 / r^3
      const double mp[3] = {m * p[0], m * p[1], m * p[2]};
      MR::dipole_pair(del, r * r, mp, mp, 0.0, out);
      for (int d = 0; d < 3; ++d)
        EXPECT_NEAR(out.F[d], 3 * k * m * m / std::pow(r, 4) * e[d], 1e-12 * 3 * k * m * m / std::pow(r, 4));
      EXPECT_LT(rel(out.U, k * m * m / (r * r * r)), 1e-12);
      EXPECT_LT(rel(out.Bi[(axis + 1) % 3], -k * m / (r * r * r)), 1e-12);
    }
  }
  // doc/model.md §6: two touching 2 um spheres at the paper's field attract
  // with 3 mu0 m^2 / (2 pi (2R)^4) = 4.2e-6 N.
  const double del[3] = {0, 0, 4e-6}, mz[3] = {0, 0, 4.26e-11};
  MR::DipolePairResult out;
  MR::dipole_pair(del, 16e-12, mz, mz, 4e-6, out);
  EXPECT_LT(rel(-out.F[2], 3 * MR::MU0 * 4.26e-11 * 4.26e-11 / (2 * PI * std::pow(4e-6, 4))),
            1e-12);
  EXPECT_NEAR(-out.F[2], 4.2e-6, 0.1e-6);  // doc/model.md §6: 4.25e-6 N
}

TEST(Dipole, ForceIsMinusGradientOfEnergy)
{
  for (const Config &c : configs(50, 777)) {
    MR::DipolePairResult p;
    MR::dipole_pair(c.del, c.rsq, c.mi, c.mj, 0.0, p);
    const double h = 1e-5 * std::sqrt(c.rsq);
    double fd[3];
    for (int k = 0; k < 3; ++k) {
      double dp[3] = {c.del[0], c.del[1], c.del[2]}, dm[3] = {c.del[0], c.del[1], c.del[2]};
      dp[k] += h;
      dm[k] -= h;
      MR::DipolePairResult up, um;
      MR::dipole_pair(dp, MR::dot3(dp, dp), c.mi, c.mj, 0.0, up);
      MR::dipole_pair(dm, MR::dot3(dm, dm), c.mi, c.mj, 0.0, um);
      fd[k] = -(up.U - um.U) / (2 * h);
    }
    EXPECT_LT(vec_rel(p.F, fd), 1e-7);
  }
}

// Rodrigues rotation of v about the unit axis n by angle t.
void rotate(const double *v, const double *n, double t, double *out)
{
  double nxv[3];
  MR::cross3(n, v, nxv);
  const double nv = MR::dot3(n, v);
  for (int k = 0; k < 3; ++k)
    out[k] = v[k] * std::cos(t) + nxv[k] * std::sin(t) + n[k] * nv * (1 - std::cos(t));
}

TEST(Dipole, TorqueIsMinusAngularDerivativeOfEnergy)
{
  // Rotating m_i by t about n changes U at the rate -n . (m_i x B_i).
  for (const Config &c : configs(30, 4242)) {
    MR::DipolePairResult p;
    MR::dipole_pair(c.del, c.rsq, c.mi, c.mj, 0.0, p);
    double T[3], n[3];
    MR::cross3(c.mi, p.Bi, T);
    for (int axis = 0; axis < 3; ++axis) {
      const double t = 1e-5;
      double n0[3] = {0, 0, 0};
      n0[axis] = 1;
      for (int k = 0; k < 3; ++k) n[k] = n0[k];
      double mp[3], mm[3];
      rotate(c.mi, n, t, mp);
      rotate(c.mi, n, -t, mm);
      MR::DipolePairResult up, um;
      MR::dipole_pair(c.del, c.rsq, mp, c.mj, 0.0, up);
      MR::dipole_pair(c.del, c.rsq, mm, c.mj, 0.0, um);
      const double dU = (up.U - um.U) / (2 * t);
      EXPECT_NEAR(-dU, T[axis], 1e-7 * norm3(T)) << axis;
    }
  }
}

TEST(Dipole, NewtonsThirdLaw)
{
  for (const Config &c : configs(100, 31)) {
    const double mdel[3] = {-c.del[0], -c.del[1], -c.del[2]};
    MR::DipolePairResult p, q;
    MR::dipole_pair(c.del, c.rsq, c.mi, c.mj, 0.0, p);
    MR::dipole_pair(mdel, c.rsq, c.mj, c.mi, 0.0, q);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(q.F[k], -p.F[k]);  // exact: the swap only flips signs
      EXPECT_EQ(q.Bi[k], p.Bj[k]);
      EXPECT_EQ(q.Bj[k], p.Bi[k]);
    }
    EXPECT_EQ(q.U, p.U);
  }
}

TEST(Dipole, AngularMomentumConserved)
{
  for (const Config &c : configs(200, 555)) {
    MR::DipolePairResult p;
    MR::dipole_pair(c.del, c.rsq, c.mi, c.mj, 0.0, p);
    double Ti[3], Tj[3], L[3];
    MR::cross3(c.mi, p.Bi, Ti);
    MR::cross3(c.mj, p.Bj, Tj);
    MR::cross3(c.del, p.F, L);
    const double scale = norm3(Ti) + norm3(Tj) + norm3(L);
    for (int k = 0; k < 3; ++k) EXPECT_LE(std::fabs(Ti[k] + Tj[k] + L[k]), 1e-12 * scale);
  }
}

TEST(Dipole, FieldEqualsMu0TimesH)
{
  for (const Config &c : configs(100, 8)) {
    MR::DipolePairResult p;
    MR::dipole_pair(c.del, c.rsq, c.mi, c.mj, 0.0, p);
    double Hi[3] = {1.5, -2.0, 0.25}, Hj[3] = {0, 0, 0};
    MR::add_dipole_H(c.del, c.rsq, c.mj, 0.0, Hi);  // field of j at i, added
    const double mdel[3] = {-c.del[0], -c.del[1], -c.del[2]};
    MR::add_dipole_H(mdel, c.rsq, c.mi, 0.0, Hj);  // field of i at j
    double Bi[3], Bj[3];
    for (int k = 0; k < 3; ++k) {
      Bi[k] = MR::MU0 * (Hi[k] - (k == 0 ? 1.5 : k == 1 ? -2.0 : 0.25));
      Bj[k] = MR::MU0 * Hj[k];
    }
    EXPECT_LT(vec_rel(Bi, p.Bi), 1e-12);
    EXPECT_LT(vec_rel(Bj, p.Bj), 1e-14);
    EXPECT_LT(rel(MR::MU0, 4e-7 * PI), 1e-15);
  }
  // and with the guard
  for (const Config &c : configs(20, 9)) {
    const double rmin = 2.0 * std::sqrt(c.rsq);
    MR::DipolePairResult p;
    MR::dipole_pair(c.del, c.rsq, c.mi, c.mj, rmin, p);
    double H[3] = {0, 0, 0}, B[3];
    MR::add_dipole_H(c.del, c.rsq, c.mj, rmin, H);
    for (int k = 0; k < 3; ++k) B[k] = MR::MU0 * H[k];
    EXPECT_LT(vec_rel(B, p.Bi), 1e-14);
  }
}

void expect_same(const MR::DipolePairResult &a, const MR::DipolePairResult &b, double tol,
                 const char *what)
{
  EXPECT_LE(vec_rel(a.F, b.F), tol) << what;
  EXPECT_LE(vec_rel(a.Bi, b.Bi), tol) << what;
  EXPECT_LE(vec_rel(a.Bj, b.Bj), tol) << what;
  EXPECT_LE(std::fabs(a.U - b.U), tol * std::fabs(b.U)) << what;
}

TEST(Dipole, GuardInsideContact)
{
  for (const Config &c : configs(50, 2024)) {
    const double r = std::sqrt(c.rsq);
    const double e[3] = {c.del[0] / r, c.del[1] / r, c.del[2] / r};
    const double rmin = 4e-6;  // R_i + R_j of two 2 um spheres
    const double dc[3] = {e[0] * rmin, e[1] * rmin, e[2] * rmin};
    MR::DipolePairResult at_contact, bare;
    MR::dipole_pair(dc, MR::dot3(dc, dc), c.mi, c.mj, 0.0, bare);  // no guard at r = rmin
    MR::dipole_pair(dc, MR::dot3(dc, dc), c.mi, c.mj, rmin, at_contact);
    expect_same(at_contact, bare, 1e-14, "at contact");
    const Ref ref = reference(dc, c.mi, c.mj);
    EXPECT_LT(vec_rel(at_contact.F, ref.F), 1e-12);
    for (double s : {1 - 1e-12, 0.999, 0.9, 0.5, 0.1, 1e-3, 1e-8, 1e-30, 1e-100}) {
      const double d[3] = {dc[0] * s, dc[1] * s, dc[2] * s};
      MR::DipolePairResult p;
      MR::dipole_pair(d, MR::dot3(d, d), c.mi, c.mj, rmin, p);
      for (int k = 0; k < 3; ++k) ASSERT_TRUE(std::isfinite(p.F[k])) << s;
      expect_same(p, at_contact, 1e-13, "inside contact");
    }
    // just outside contact: continuous, and the guard is inactive
    const double d[3] = {dc[0] * (1 + 1e-12), dc[1] * (1 + 1e-12), dc[2] * (1 + 1e-12)};
    MR::DipolePairResult p, q;
    MR::dipole_pair(d, MR::dot3(d, d), c.mi, c.mj, rmin, p);
    MR::dipole_pair(d, MR::dot3(d, d), c.mi, c.mj, 0.0, q);
    expect_same(p, at_contact, 1e-11, "outside contact");
    expect_same(p, q, 0.0, "guard inactive");
    // the field helper uses the same guard
    double H0[3] = {0, 0, 0}, H1[3] = {0, 0, 0};
    const double dd[3] = {dc[0] * 1e-6, dc[1] * 1e-6, dc[2] * 1e-6};
    MR::add_dipole_H(dd, MR::dot3(dd, dd), c.mj, rmin, H0);
    MR::add_dipole_H(dc, MR::dot3(dc, dc), c.mj, rmin, H1);
    EXPECT_LT(vec_rel(H0, H1), 1e-13);
  }
}

// The pair style's inner-loop evaluators (dipole_pair_general, dipole_pair_aligned)
// against the long-double closed forms, outside contact, and against
// dipole_pair with the guard inside contact.
// F, T_i, T_j and U of one pair against the closed forms, relative 1e-12.
void expect_pair_matches_reference(const double *F, const double *Ti, const double *Tj, double U,
                                   const double *del, const double *mi, const double *mj)
{
  const Ref ref = reference(del, mi, mj);
  LD Tir[3], Tjr[3];
  cross_ld(mi, ref.Bi, Tir);
  cross_ld(mj, ref.Bj, Tjr);
  EXPECT_LT(vec_rel(F, ref.F), 1e-12);
  EXPECT_LT(vec_rel(Ti, Tir), 1e-12);
  EXPECT_LT(vec_rel(Tj, Tjr), 1e-12);
  EXPECT_LT(std::fabs(U - ref.U) / std::fabs(ref.U), 1e-12);
}

TEST(Dipole, InnerLoopGeneralAgainstClosedForms)
{
  const double sig = 4e-6;  // R_i + R_j; configs() keep r >= sig
  for (const Config &c : configs(200, 77)) {
    double F[3], Ti[3], Tj[3], U;
    MR::dipole_pair_general(c.del[0], c.del[1], c.del[2], c.rsq, sig, c.mi[0], c.mi[1],
                            c.mi[2], c.mj[0], c.mj[1], c.mj[2], F[0], F[1], F[2], Ti[0],
                            Ti[1], Ti[2], Tj[0], Tj[1], Tj[2], U);
    expect_pair_matches_reference(F, Ti, Tj, U, c.del, c.mi, c.mj);
  }
}

TEST(Dipole, InnerLoopAlignedAgainstClosedForms)
{
  const double sig = 4e-6;
  std::mt19937_64 g(99);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const Config &c : configs(200, 78)) {
    double h[3];
    random_unit(g, h);
    // moments along +-h, one of them possibly antiparallel
    const double mui = 4.26e-11 * (0.2 + u(g)), muj = 4.26e-11 * (u(g) - 0.3);
    const double mi[3] = {mui * h[0], mui * h[1], mui * h[2]};
    const double mj[3] = {muj * h[0], muj * h[1], muj * h[2]};
    double F[3], A[3], U;
    MR::dipole_pair_aligned(c.del[0], c.del[1], c.del[2], c.rsq, sig, 1e-7 * mui * muj, h[0],
                            h[1], h[2], F[0], F[1], F[2], A[0], A[1], A[2], U);
    double T[3];
    MR::cross3(h, A, T);  // T_i = T_j = h x A
    expect_pair_matches_reference(F, T, T, U, c.del, mi, mj);
  }
}

TEST(Dipole, InnerLoopGuardMatchesDipolePair)
{
  const double sig = 4e-6;
  for (const Config &c : configs(50, 79)) {
    for (double s : {1.0, 0.9, 0.3, 1e-3}) {  // r = s * sig: at and inside contact
      const double r = std::sqrt(c.rsq);
      const double d[3] = {c.del[0] / r * sig * s, c.del[1] / r * sig * s, c.del[2] / r * sig * s};
      const double rsq = MR::dot3(d, d);
      MR::DipolePairResult p;
      MR::dipole_pair(d, rsq, c.mi, c.mj, sig, p);
      double F[3], Ti[3], Tj[3], U, Tip[3], Tjp[3];
      MR::dipole_pair_general(d[0], d[1], d[2], rsq, sig, c.mi[0], c.mi[1], c.mi[2], c.mj[0],
                              c.mj[1], c.mj[2], F[0], F[1], F[2], Ti[0], Ti[1], Ti[2], Tj[0],
                              Tj[1], Tj[2], U);
      MR::cross3(c.mi, p.Bi, Tip);
      MR::cross3(c.mj, p.Bj, Tjp);
      EXPECT_LT(vec_rel(F, p.F), 1e-13) << s;
      EXPECT_LT(vec_rel(Ti, Tip), 1e-13) << s;
      EXPECT_LT(vec_rel(Tj, Tjp), 1e-13) << s;
      EXPECT_LT(std::fabs(U - p.U) / std::fabs(p.U), 1e-13) << s;
    }
  }
}

// ============================================================================
// Faxen drag
// ============================================================================

MR::CouetteFlow paper_flow()
{
  MR::CouetteFlow f;
  f.zlo = 1e-6;
  f.zhi = 70.6e-6;
  f.vlo[0] = 0.488, f.vlo[1] = -0.05, f.vlo[2] = 0.0;
  f.vhi[0] = 0.0, f.vhi[1] = 0.12, f.vhi[2] = 0.0;
  f.vort = 0.5;
  return f;
}

TEST(Faxen, CouetteVelocityIsLinear)
{
  const MR::CouetteFlow f = paper_flow();
  double v[3];
  f.velocity(f.zlo, v);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(v[k], f.vlo[k]);
  f.velocity(f.zhi, v);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(v[k], f.vhi[k], 1e-15);
  const double L = f.zhi - f.zlo;
  for (double s : {-0.5, 0.0, 0.1, 0.37, 0.5, 0.9, 1.0, 1.5}) {
    const double z = f.zlo + s * L;
    f.velocity(z, v);
    for (int k = 0; k < 3; ++k) {
      const double ref = (f.vlo[k] * (f.zhi - z) + f.vhi[k] * (z - f.zlo)) / L;
      EXPECT_NEAR(v[k], ref, 1e-15) << s;
    }
  }
}

TEST(Faxen, FluidAngularVelocity)
{
  MR::CouetteFlow f = paper_flow();
  const double L = f.zhi - f.zlo;
  double w[3];
  f.omega(w);
  // half the curl (doc/model.md §4): Omega_y = 1/2 (vhi_x - vlo_x)/L,
  // Omega_x = -1/2 (vhi_y - vlo_y)/L
  EXPECT_LT(rel(w[1], 0.5 * (0.0 - 0.488) / L), 1e-15);
  EXPECT_LT(rel(w[0], -0.5 * (0.12 + 0.05) / L), 1e-15);
  EXPECT_EQ(w[2], 0.0);
  // the paper's case: Omega_y = -V/(2 Lz) = -0.488 / (2 * 69.6 um) ~ -3506 1/s
  EXPECT_NEAR(w[1], -3505.7, 0.5);
  // the paper's printed (doubled) value
  f.vort = 1.0;
  double wp[3];
  f.omega(wp);
  EXPECT_LT(rel(wp[1], (0.0 - 0.488) / L), 1e-15);
  EXPECT_LT(rel(wp[1], 2 * w[1]), 1e-15);
  EXPECT_LT(rel(wp[0], 2 * w[0]), 1e-15);
  // equals vort x curl v computed by finite differences of the velocity
  double va[3], vb[3];
  f.velocity(f.zlo + 0.25 * L, va);
  f.velocity(f.zlo + 0.75 * L, vb);
  EXPECT_LT(rel(wp[1], (vb[0] - va[0]) / (0.5 * L)), 1e-12);
  EXPECT_LT(rel(wp[0], -(vb[1] - va[1]) / (0.5 * L)), 1e-12);
}

TEST(Faxen, DragCoefficients)
{
  for (double eta : {1e-3, 0.1, 1.0})
    for (double R : {0.5e-6, 2e-6}) {
      EXPECT_LT(rel(MR::stokes_drag_coeff(eta, R), 6 * PI * eta * R), 1e-15);
      EXPECT_LT(rel(MR::rotational_drag_coeff(eta, R), 8 * PI * eta * R * R * R), 1e-15);
      // relaxation times of doc/model.md: tau_v = 2 rho R^2 / (9 eta), tau_w = rho R^2 / (15 eta)
      const double rho = 7500, m = rho * 4.0 / 3.0 * PI * R * R * R, I = 0.4 * m * R * R;
      EXPECT_LT(rel(m / MR::stokes_drag_coeff(eta, R), 2 * rho * R * R / (9 * eta)), 1e-14);
      EXPECT_LT(rel(I / MR::rotational_drag_coeff(eta, R), rho * R * R / (15 * eta)), 1e-14);
    }
  // water, 2 um iron: 6.7 us and 2 us
  EXPECT_NEAR(2 * 7500 * 4e-12 / (9 * 1e-3), 6.7e-6, 0.05e-6);
}

// (1 - exp(-h)) / h in long double: the series for small h, the formula
// itself where it does not cancel.
LD phi_ref(LD h)
{
  if (h < 0.5L) {
    LD term = 1, sum = 0;
    for (int n = 1; n < 40; ++n) {
      sum += term;
      term *= -h / (n + 1);
    }
    return sum;
  }
  return (1 - std::exp(-h)) / h;
}

TEST(Faxen, EtdPhi)
{
  int n = 0;
  for (double h = 1e-12; h <= 1e3 * (1 + 1e-9); h *= std::pow(10.0, 0.01), ++n) {
    const double p = MR::etd_phi(h);
    EXPECT_LE(std::fabs(p - phi_ref(h)), 1e-12 * phi_ref(h)) << "h = " << h;
  }
  EXPECT_GT(n, 1400);
  // continuity across the switch to the series (h = 1e-8)
  for (double h : {1e-8}) {
    const double a = MR::etd_phi(h * (1 - 1e-12)), b = MR::etd_phi(h * (1 + 1e-12));
    EXPECT_LT(std::fabs(a - b), 4 * EPS);
    EXPECT_LE(b, a);
  }
  EXPECT_EQ(MR::etd_phi(0.0), 1.0);
  // monotonically decreasing from 1
  double prev = 1.0;
  for (double h = 1e-12; h <= 1e3; h *= 1.01) {
    const double p = MR::etd_phi(h);
    EXPECT_LE(p, prev + 2 * EPS * prev) << h;
    prev = p;
  }
}

TEST(Faxen, ExplicitDragIsStokes)
{
  const double v[3] = {0.1, -0.2, 0.3}, vf[3] = {0.488, 0.0, -0.01}, Fo[3] = {1e-9, 2e-9, -3e-9};
  const double gamma = 3.77e-8, m = 2.5e-13;
  for (double dt : {1e-12, 1e-9, 1e-3}) {
    double F[3];
    MR::faxen_drag(m, gamma, v, vf, Fo, dt, true, F);
    for (int k = 0; k < 3; ++k) EXPECT_LE(std::fabs(F[k] - gamma * (vf[k] - v[k])), 1e-15 * std::fabs(F[k]));
  }
}

// The velocity-Verlet kick pattern of LIGGGHTS' nve/sphere seen from the
// half-step velocities: the drag is evaluated at v_half (after the first
// half kick) with the other forces Fo already summed, and the two half kicks
// around the force evaluation add up to v_half <- v_half + dt/m (Fo + F_drag).
void kick(double m, double gamma, double dt, const double *vf, const double *Fo, bool expl,
          double *v)
{
  double F[3];
  MR::faxen_drag(m, gamma, v, vf, Fo, dt, expl, F);
  for (int k = 0; k < 3; ++k) v[k] += dt / m * (Fo[k] + F[k]);
}

TEST(Faxen, ExponentialSchemeRelaxesByExpMinusH)
{
  const MR::CouetteFlow flow = paper_flow();
  const double R = 2e-6, rho = 7500, eta = 1e-3;
  const double m = rho * 4.0 / 3.0 * PI * R * R * R, I = 0.4 * m * R * R;
  double vf[3], wf[3];
  flow.velocity(30e-6, vf);
  flow.omega(wf);
  struct Dof {
    double inertia, gamma, target_rate[3], Fo[3], v0[3];
  };
  const Dof dofs[2] = {
      {m, MR::stokes_drag_coeff(eta, R), {vf[0], vf[1], vf[2]}, {1e-9, -2e-9, 5e-10}, {-0.3, 0.2, 0.05}},
      {I, MR::rotational_drag_coeff(eta, R), {wf[0], wf[1], wf[2]}, {3e-15, 1e-15, -2e-15}, {1e5, -4e4, 2e4}}};
  for (const Dof &d : dofs) {
    for (double h : {1e-4, 0.1, 1.0, 10.0, 1000.0}) {
      const double dt = h * d.inertia / d.gamma;
      const double decay = std::exp(-h);
      double vt[3], v[3], dev0[3];
      for (int k = 0; k < 3; ++k) {
        vt[k] = d.target_rate[k] + d.Fo[k] / d.gamma;  // terminal rate
        v[k] = d.v0[k];
        dev0[k] = v[k] - vt[k];
      }
      // round-off scale: v itself, and the other force's contribution h Fo/gamma
      // that the kick adds and the drag takes back (Fo + F_drag cancels).
      double scale = 0;
      for (int k = 0; k < 3; ++k)
        scale = std::max(scale, std::fabs(vt[k]) + std::fabs(v[k]) + h * std::fabs(d.Fo[k] / d.gamma));
      const int steps = 20;
      for (int s = 0; s < steps; ++s) {
        double before[3];
        for (int k = 0; k < 3; ++k) before[k] = v[k] - vt[k];
        kick(d.inertia, d.gamma, dt, d.target_rate, d.Fo, false, v);
        for (int k = 0; k < 3; ++k) {
          const double after = v[k] - vt[k];
          // shrinks by exactly exp(-h); the absolute term is the rounding of v itself
          EXPECT_LE(std::fabs(after - decay * before[k]), 1e-12 * std::fabs(before[k]) + 8 * EPS * scale)
              << "h = " << h << " step " << s << " k " << k;
          // never overshoots the terminal rate
          EXPECT_GE(after * dev0[k], -8 * EPS * scale * std::fabs(dev0[k])) << "h = " << h;
          EXPECT_LE(std::fabs(after), std::fabs(before[k]) + 8 * EPS * scale) << "h = " << h;
        }
      }
      // after the 20 steps: the deviation is exp(-20 h) of the start
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(v[k] - vt[k], dev0[k] * std::exp(-steps * h), 1e-11 * std::fabs(dev0[k]) + 40 * EPS * scale)
            << "h = " << h;
    }
  }
}

TEST(Faxen, ExplicitSchemeOvershootsAtLargeH)
{
  // The contrast that motivates the exponential scheme: the explicit drag
  // multiplies the deviation by (1 - h) per step, unstable for h > 2.
  const double m = 1.0, gamma = 10.0, dt = 1.0;  // h = 10
  const double vf[3] = {1, 0, 0}, Fo[3] = {0, 0, 0};
  double v[3] = {0, 0, 0};
  kick(m, gamma, dt, vf, Fo, true, v);
  EXPECT_NEAR(v[0] - 1.0, -9.0 * (0.0 - 1.0), 1e-12);
}

TEST(Faxen, ExponentialApproachesExplicitForSmallH)
{
  const double m = 2.5e-13, gamma = 3.77e-8;
  const double v[3] = {0.1, -0.2, 0.3}, vf[3] = {0.488, 0.0, -0.01}, Fo[3] = {1e-9, 2e-9, -3e-9};
  for (double h : {1e-2, 1e-3, 1e-4, 1e-6, 1e-9}) {
    const double dt = h * m / gamma;
    double Fe[3], Fx[3];
    MR::faxen_drag(m, gamma, v, vf, Fo, dt, false, Fe);
    MR::faxen_drag(m, gamma, v, vf, Fo, dt, true, Fx);
    for (int k = 0; k < 3; ++k) {
      const double base = gamma * (vf[k] - v[k]) + Fo[k];
      // F_exp - F_explicit = (phi(h) - 1)(gamma (vf - v) + Fo) = -h/2 (...) + O(h^2)
      const double diff = Fe[k] - Fx[k];
      EXPECT_LE(std::fabs(diff), 0.5 * h * std::fabs(base) * (1 + h) + 4 * EPS * std::fabs(Fx[k])) << h;
      if (h >= 1e-4) {
        EXPECT_NEAR(diff / (-h * base), 0.5, 2 * h) << h;
      }
    }
  }
}

}  // namespace
