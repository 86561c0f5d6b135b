// Unit tests of the magnetization kernels of liggghts-mr (no LIGGGHTS needed):
// the magnetization curves and the demagnetization solve (doc/model.md §5).
// Every reference value is written here independently of the kernels (closed
// forms, finite differences), never copied from the code's output.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "mr_magnetization.h"
#include "kernel_test_util.h"

namespace {

using namespace kernel_test;

// ---- the paper's constants (doc/model.md §5), typed in again here -------
const double MS = 1.273e6, A1 = 200.0, A2 = 220.0;
const double B0 = -0.1427e6, B1 = 12.31e3, B2 = -37.96, B3 = 0.03965;
const double CM1 = -20.42e6;

double branch1(double H) { return A1 * H + A2 * H * H; }
double branch2(double H) { return B0 + B1 * H + B2 * H * H + B3 * H * H * H; }
double branch3(double H) { return MS + CM1 / H; }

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

}  // namespace

// model three_domain Ms: the paper's curve scaled, M_s(H) = s M(H / s) and dM_s/dH(H) =
// M'(H / s), across all three domains and at the scaled domain limits (continuous there)
TEST(ThreeDomain, ScaledToMsIsTheSameShape)
{
  const MR::MagnetizationCurve p = MR::MagnetizationCurve::three_domain();
  const double s = 1.71e6 / p.td.Ms;
  const MR::MagnetizationCurve q = MR::MagnetizationCurve::three_domain(1.71e6);
  EXPECT_EQ(q.td.Ms, 1.71e6);
  EXPECT_NEAR(q.td.H1, s * p.td.H1, 1e-12 * s * p.td.H1);
  EXPECT_NEAR(q.td.H2, s * p.td.H2, 1e-12 * s * p.td.H2);
  for (double H = 1e-3; H < 1e8; H *= 1.37) {
    EXPECT_NEAR(q.M(H), s * p.M(H / s), 1e-12 * s * p.M(H / s)) << H;
    EXPECT_NEAR(q.dMdH(H), p.dMdH(H / s), 1e-10 * std::fabs(p.dMdH(H / s)) + 1e-12) << H;
  }
  // at the limits the scaled curve steps by s times the paper's own steps (at H2 the paper's
  // cubic ends 4e-4 Ms below 0.95 Ms)
  for (int k = 0; k < 2; ++k) {
    const double Hp = k ? p.td.H2 : p.td.H1, Hq = k ? q.td.H2 : q.td.H1;
    const double jp = p.M(Hp * (1 + 1e-9)) - p.M(Hp * (1 - 1e-9));
    const double jq = q.M(Hq * (1 + 1e-9)) - q.M(Hq * (1 - 1e-9));
    EXPECT_NEAR(jq, s * jp, 1e-6 * q.td.Ms) << k;
    EXPECT_LT(std::fabs(jq), 1e-3 * q.td.Ms) << k;
  }
  EXPECT_EQ(MR::MagnetizationCurve::three_domain(0.0).td.Ms, p.td.Ms);  // 0: the paper's
}
