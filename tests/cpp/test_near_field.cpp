// Unit tests of the near-field correction (src_plugin/mr_near_field.h, doc/pair_mr_dipole.md):
// the point-dipole model of an isolated pair against its moments iterated to self-consistency
// with MR::add_dipole_H and the force of MR::dipole_pair; the table against the exact kernel
// (MR::two_sphere_adaptive) at gaps between its nodes; the switch at the range. Mode local
// with a table (nonlinear curve): MR::demag_field_of against MR::solve_demag, and
// MR::mutual_pair_coefficients against the closed form (linear) and against the dipoles
// iterated to self-consistency with the three-domain curve.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "mr_constants.h"
#include "mr_dipole.h"
#include "mr_magnetization.h"
#include "mr_near_field.h"
#include "mr_two_sphere.h"

namespace {

using MR::PI;

// The force on sphere 2 (at d e_z from sphere 1) of two point dipoles in the unit field
// (sin al, 0, cos al), the moments iterated m_i = v_i (H + H_j(r_i)) (mutual) or v_i H.
void iterated_dipole_force(double chi, double a1, double a2, double d, double al, bool mutual,
                           double *F2)
{
  const double beta = chi / (chi + 3.0);
  const double v1 = 4 * PI * a1 * a1 * a1 * beta, v2 = 4 * PI * a2 * a2 * a2 * beta;
  const double H[3] = {std::sin(al), 0.0, std::cos(al)};
  double m1[3] = {v1 * H[0], 0.0, v1 * H[2]}, m2[3] = {v2 * H[0], 0.0, v2 * H[2]};
  const double del21[3] = {0.0, 0.0, d}, del12[3] = {0.0, 0.0, -d};
  for (int it = 0; mutual && it < 200; ++it) {
    double H1[3] = {H[0], H[1], H[2]}, H2[3] = {H[0], H[1], H[2]};
    MR::add_dipole_H(del12, d * d, m2, 0.0, H1);  // at 1, displaced -d e_z from 2
    MR::add_dipole_H(del21, d * d, m1, 0.0, H2);
    for (int k = 0; k < 3; ++k) m1[k] = v1 * H1[k], m2[k] = v2 * H2[k];
  }
  MR::DipolePairResult out;
  MR::dipole_pair(del21, d * d, m2, m1, 0.0, out);
  for (int k = 0; k < 3; ++k) F2[k] = out.F[k];
}

TEST(NearField, PointDipoleCoefficientsMatchIteratedDipoles)
{
  for (bool mutual : {false, true})
    for (double chi : {0.5, 30.0, 1000.0}) {
      const double a1 = 2e-6, a2 = 1.3e-6, d = 4.1e-6;  // |T v| < 1: the iteration converges
      const MR::PairCoefficients c = MR::point_dipole_coefficients(chi, a1, a2, d, mutual);
      for (double al : {0.0, 0.5 * PI, 0.4}) {
        double F[3], e[3] = {0.0, 0.0, 1.0}, H[3] = {std::sin(al), 0.0, std::cos(al)}, G[3];
        iterated_dipole_force(chi, a1, a2, d, al, mutual, F);
        MR::two_sphere_force(c.Fa, c.Ft, c.X, e, H, G);
        const double s = std::fabs(c.Fa);
        for (int k = 0; k < 3; ++k)
          EXPECT_NEAR(G[k], F[k], 1e-12 * s) << "chi " << chi << " mutual " << mutual;
      }
    }
}

// The table's coordinate: ln without libm, against std::log over the gaps it sees and beyond.
TEST(NearField, LnMatchesStdLog)
{
  for (double x = 1e-6; x < 1e3; x *= 1.0003)
    ASSERT_NEAR(MR::near_field_ln(x), std::log(x), 1e-11 * std::fmax(1.0, std::fabs(std::log(x))))
        << x;
  EXPECT_EQ(MR::near_field_ln(1.0), 0.0);
  EXPECT_NEAR(MR::near_field_ln(std::sqrt(2.0)), 0.5 * std::log(2.0), 1e-12);  // the series edge
}

// The table's interpolation against the kernel at gaps between its nodes, relative to the
// exact force (max |Fa|, |Ft|): <= 1e-4 (measured: a few 1e-7).
void check_table(double chi, double a1, double a2, bool mutual)
{
  const double range = 2.0, abar = 0.5 * (a1 + a2);
  MR::NearFieldTable t;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(t.build(chi, a1, a2, range, mutual));
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[ info ] table chi %g a2/a1 %g mutual %d: %d nodes, built in %.2f s\n", chi,
              a2 / a1, (int)mutual, t.nodes(), secs);
  double worst = 0.0, worst_g = 0.0;
  const double u0 = std::log(MR::NearFieldTable::GAP_MIN), u1 = std::log(range);
  for (int k = 0; k < 23; ++k) {
    const double u = u0 + (u1 - u0) * (k + 0.37) / 23.0;  // off the nodes
    const double g = std::exp(u), d = a1 + a2 + g * abar;
    MR::TwoSphereResult r;
    ASSERT_TRUE(MR::two_sphere_adaptive(chi, a1, a2, d, 1e-10, r));
    const MR::PairCoefficients m = MR::point_dipole_coefficients(chi, a1, a2, d, mutual);
    const MR::PairCoefficients c = t.interpolated(d);
    const double s = std::fmax(std::fabs(r.Fa), std::fabs(r.Ft));
    const double err = std::fmax(std::fabs(c.Fa - (r.Fa - m.Fa)),
                                 std::fmax(std::fabs(c.Ft - (r.Ft - m.Ft)),
                                           std::fabs(c.X - (r.X - m.X)))) / s;
    if (err > worst) worst = err, worst_g = g;
  }
  std::printf("[ info ]   largest interpolation error %.2e of the exact force (gap %.3g abar)\n",
              worst, worst_g);
  EXPECT_LT(worst, 1e-4);
}

TEST(NearField, TableMatchesKernelBetweenNodes)
{
  check_table(1000.0, 2e-6, 2e-6, true);
  check_table(1000.0, 2e-6, 2e-6, false);
  check_table(10.0, 1e-6, 0.5e-6, true);
}

TEST(NearField, SwitchAndClamp)
{
  const double a = 1e-6, range = 2.0;
  MR::NearFieldTable t;
  ASSERT_TRUE(t.build(100.0, a, a, range, true));
  // full correction to half the range, none from the range on, continuous at both ends
  const MR::PairCoefficients half = t.interpolated(2 * a + 0.5 * range * a);
  const MR::PairCoefficients c1 = t.correction(2 * a + 0.5 * range * a * (1 + 1e-9));
  EXPECT_NEAR(c1.Fa, half.Fa, 1e-6 * std::fabs(half.Fa));
  const MR::PairCoefficients in = t.correction(2 * a + range * a * (1 - 1e-6));
  EXPECT_LT(std::fabs(in.Fa), 1e-10 * std::fabs(half.Fa));
  const MR::PairCoefficients out = t.correction(2 * a + range * a);
  EXPECT_EQ(out.Fa, 0.0);
  EXPECT_EQ(out.Ft, 0.0);
  EXPECT_EQ(out.X, 0.0);
  EXPECT_EQ(MR::near_field_taper(0.3, range), 1.0);
  EXPECT_NEAR(MR::near_field_taper(1.5, range), 0.5, 1e-15);
  // contact and overlap: the correction at the smallest gap
  const MR::PairCoefficients g0 = t.correction(2 * a + MR::NearFieldTable::GAP_MIN * a);
  for (double d : {2 * a, 1.9 * a, 0.0}) {
    const MR::PairCoefficients c = t.correction(d);
    EXPECT_NEAR(c.Fa, g0.Fa, 1e-10 * std::fabs(g0.Fa));
    EXPECT_NEAR(c.Ft, g0.Ft, 1e-10 * std::fabs(g0.Fa));
    EXPECT_NEAR(c.X, g0.X, 1e-10 * std::fabs(g0.Fa));
  }
}

// The batched kernel (pair mr/dipole's path) against the scalar one: NearFieldTable::forces is
// correction(|del|) and two_sphere_force with e = del / |del| (bit for bit without FMA; its
// SIMD clones contract: to 1e-13 of (|Fa| + |Ft| + |X|) |H|^2), at gaps from overlap to beyond
// the range, oblique fields, unequal radii; mutual: the field less half of each partner's
// dipole field at the other (MR::add_dipole_H with the guard at R_i + R_j).
TEST(NearField, BatchedForcesAreTheScalarOnes)
{
  const double a1 = 1e-6, a2 = 0.7e-6, sig = a1 + a2, abar = 0.5 * sig, range = 1.0;
  MR::NearFieldTable t;
  ASSERT_TRUE(t.build(300.0, a1, a2, range, false));
  for (bool mutual : {false, true}) {
    MR::NearPairs b;
    typedef MR::NearPairs P;
    unsigned seed = 12345;
    auto uni = [&seed]() { seed = seed * 1103515245u + 12345u; return (seed >> 8) / 16777216.0; };
    b.n = 200;
    for (int k = 0; k < b.n; ++k) {
      const double g = -0.2 + 1.4 * range * uni(), d = sig + g * abar;  // overlap .. beyond
      const double th = PI * uni(), ph = 2 * PI * uni();
      const double e[3] = {std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
      for (int a = 0; a < 3; ++a) {
        b.col(P::DX + a)[k] = d * e[a];
        b.col(P::HX + a)[k] = 1e4 * (uni() - 0.3);
        b.col(P::MSX + a)[k] = 1e-13 * (uni() - 0.5);
      }
      b.col(P::SIG)[k] = sig;
    }
    const MR::NearPairs in = b;
    t.forces(b, mutual);
    int nonzero = 0;
    for (int k = 0; k < b.n; ++k) {
      const double del[3] = {in.col(P::DX)[k], in.col(P::DY)[k], in.col(P::DZ)[k]};
      const double r2 = del[0] * del[0] + del[1] * del[1] + del[2] * del[2], r = std::sqrt(r2);
      double H[3] = {in.col(P::HX)[k], in.col(P::HY)[k], in.col(P::HZ)[k]}, Hm[3] = {0, 0, 0};
      if (mutual) {  // m_i + m_j split in any way: the field is linear in the moment
        const double ms[3] = {in.col(P::MSX)[k], in.col(P::MSY)[k], in.col(P::MSZ)[k]};
        const double mi[3] = {0.3 * ms[0], 0.3 * ms[1], 0.3 * ms[2]};
        const double mj[3] = {ms[0] - mi[0], ms[1] - mi[1], ms[2] - mi[2]};
        const double mdel[3] = {-del[0], -del[1], -del[2]};
        MR::add_dipole_H(del, r2, mj, sig, Hm);   // of j at i
        MR::add_dipole_H(mdel, r2, mi, sig, Hm);  // of i at j
        for (int a = 0; a < 3; ++a) H[a] -= 0.5 * Hm[a];
      }
      const MR::PairCoefficients c = t.correction(r);
      const double ri = 1.0 / r, e[3] = {ri * del[0], ri * del[1], ri * del[2]};  // as the pair's
      double F[3];
      MR::two_sphere_force(c.Fa, c.Ft, c.X, e, H, F);
      const double got[3] = {b.col(P::FX)[k], b.col(P::FY)[k], b.col(P::FZ)[k]};
      const double s = (std::fabs(c.Fa) + std::fabs(c.Ft) + std::fabs(c.X)) *
                       (H[0] * H[0] + H[1] * H[1] + H[2] * H[2]);
      nonzero += s > 0.0;
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(got[a], F[a], 1e-13 * s) << k;
    }
    EXPECT_GT(nonzero, 100);  // most inside the range
  }
}

// The selection of the close partners: the indices, in order, of those inside r2c sig^2 with
// keep != 0, for every length (odd and even: the SSE2 pairs and the tail) and every pattern
// of the lanes.
TEST(NearField, SelectKeepsTheClosePartnersInOrder)
{
  unsigned seed = 777;
  auto uni = [&seed]() { seed = seed * 1103515245u + 12345u; return (seed >> 8) / 16777216.0; };
  for (int n = 0; n < 40; ++n) {
    std::vector<double> dx(n), dy(n), dz(n), sg(n), keep(n);
    std::vector<int> want, got(n + 1);
    const double r2c = 1.5 * 1.5;
    for (int k = 0; k < n; ++k) {
      dx[k] = 3 * uni() - 1.5, dy[k] = 3 * uni() - 1.5, dz[k] = uni() - 0.5, sg[k] = 0.5 + uni();
      keep[k] = uni() < 0.2 ? 0.0 : 1.0;
      const double r2 = dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k];
      if (r2 < r2c * (sg[k] * sg[k]) && keep[k] != 0.0) want.push_back(k);
    }
    const int nn = MR::near_field_select(n, dx.data(), dy.data(), dz.data(), sg.data(),
                                         keep.data(), r2c, got.data());
    ASSERT_EQ(nn, (int)want.size()) << n;
    for (int k = 0; k < nn; ++k) EXPECT_EQ(got[k], want[k]) << n;
  }
}

// The corrected isolated pair is the exact pair: model + correction = kernel, at a node gap
// too (the nodes are the kernel's values to its tolerance).
TEST(NearField, ModelPlusCorrectionIsExact)
{
  const double a1 = 1e-6, a2 = 0.7e-6, chi = 300.0;
  for (bool mutual : {false, true}) {
    MR::NearFieldTable t;
    ASSERT_TRUE(t.build(chi, a1, a2, 2.0, mutual));
    for (double g : {0.01, 0.1, 0.5}) {
      const double d = a1 + a2 + g * 0.5 * (a1 + a2);
      MR::TwoSphereResult r;
      ASSERT_TRUE(MR::two_sphere_adaptive(chi, a1, a2, d, 1e-10, r));
      const MR::PairCoefficients m = MR::point_dipole_coefficients(chi, a1, a2, d, mutual);
      const MR::PairCoefficients c = t.correction(d);
      EXPECT_NEAR(m.Fa + c.Fa, r.Fa, 1e-5 * std::fabs(r.Fa)) << g;
      EXPECT_NEAR(m.Ft + c.Ft, r.Ft, 1e-5 * std::fabs(r.Fa)) << g;
      EXPECT_NEAR(m.X + c.X, r.X, 1e-5 * std::fabs(r.Fa)) << g;
    }
  }
}

// The field of the fix's curve with demag sphere that gives M, against the demag solve:
// demag_field_of(solve_demag(H)) = H to 1e-10 from 1 A/m to 1e7 A/m (8 Ms), to 1e-8 up to
// 1e8 A/m (the third branch's h = c / (M - Ms) from M - Ms ~ 0.2 A/m there: the solve's 1e-14
// of M is 6e-8 of Ms - M), except the 0.005 A/m plateau at 0.1 Ms (the lowest h of it:
// within 0.005 A/m) and the applied fields without an exact demag solution (403.26..403.44
// kA/m: the internal field H2); linear exact; M = 0 gives 0; M above the saturated curve's
// Ms HUGE_FIELD, and the three-domain Ms too.
TEST(NearField, DemagFieldInvertsTheDemagSolve)
{
  const MR::MagnetizationCurve td = MR::MagnetizationCurve::three_domain();
  const MR::MagnetizationCurve lin = MR::MagnetizationCurve::linear(1000.0);
  const double Hplat = td.td.H1 + 0.1 * td.td.Ms / 3.0;
  int n = 0;
  for (double H = 1.0; H <= 1e8; H *= 1.07) {
    const double Hi = MR::demag_field_of(td, MR::solve_demag(td, H));
    if (H > 403.2e3 && H < 403.5e3) continue;
    const double tol = std::fabs(H - Hplat) < 0.01 ? 0.0051 / H : (H <= 1e7 ? 1e-10 : 1e-8);
    EXPECT_NEAR(Hi / H, 1.0, tol) << "three_domain H " << H;
    EXPECT_NEAR(MR::demag_field_of(lin, MR::solve_demag(lin, H)) / H, 1.0, 1e-14) << H;
    ++n;
  }
  EXPECT_GT(n, 250);
  // the plateau itself: M = 0.1 Ms exactly, the lowest applied field that gives it
  EXPECT_NEAR(MR::demag_field_of(td, 0.1 * td.td.Ms), Hplat, 1e-6);
  EXPECT_EQ(MR::demag_field_of(td, 0.0), 0.0);
  EXPECT_EQ(MR::demag_field_of(MR::MagnetizationCurve::saturated(1e6), 1.001e6),
            MR::HUGE_FIELD);
  EXPECT_EQ(MR::demag_field_of(td, td.td.Ms), MR::HUGE_FIELD);
}

// Linear curve: the mutual pair of the nonlinear solve is point_dipole_pair's closed form.
TEST(NearField, MutualPairLinearIsTheClosedForm)
{
  const double R = 2e-6;
  for (double chi : {10.0, 1000.0}) {
    const MR::MagnetizationCurve lin = MR::MagnetizationCurve::linear(chi);
    const double v = 4.0 * PI * R * R * R * chi / (chi + 3.0);
    for (double d : {2.002 * R, 2.1 * R, 3.0 * R, 6.0 * R})
      for (double al : {0.0, 0.4, 1.2, 0.5 * PI}) {
        MR::PairCoefficients m;
        ASSERT_TRUE(MR::mutual_pair_coefficients(lin, R, d, 5e3 * std::cos(al),
                                                 5e3 * std::sin(al), &m));
        const MR::PairCoefficients c = MR::point_dipole_pair(v, v, d, true);
        EXPECT_NEAR(m.Fa / c.Fa, 1.0, 1e-12) << chi << " " << d / R << " " << al;
        EXPECT_NEAR(m.Ft / c.Ft, 1.0, 1e-12) << chi << " " << d / R << " " << al;
        EXPECT_NEAR(m.X / c.X, 1.0, 1e-12) << chi << " " << d / R << " " << al;
      }
  }
}

// Three-domain curve: the force of the coefficients in the field equals that of the two
// moments iterated m_i = V M_d(|H + H_j(r_i)|) along it (the fix's local solve for the
// isolated pair, by MR::add_dipole_H and MR::solve_demag, 300 sweeps: contraction < 1/4)
// with MR::dipole_pair's force, to 1e-10, from the linear range to saturation, along, across
// and oblique, at contact and farther.
TEST(NearField, MutualPairThreeDomainIsSelfConsistent)
{
  const MR::MagnetizationCurve td = MR::MagnetizationCurve::three_domain();
  const double R = 2e-6, V = MR::FOUR_THIRDS_PI * R * R * R;
  for (double Hm : {100.0, 8e3, 1e5, 3e5, 4.2e5, 6e5, 2.5e6, 1e7})
    for (double al : {0.0, 0.3, 0.25 * PI, 1.3, 0.5 * PI})
      for (double d : {2.001 * R, 2.2 * R, 4.0 * R}) {
        const double H[3] = {Hm * std::sin(al), 0.0, Hm * std::cos(al)};
        double m1[3], m2[3];
        for (int k = 0; k < 3; ++k) m1[k] = m2[k] = V * MR::solve_demag(td, Hm) / Hm * H[k];
        const double del21[3] = {0.0, 0.0, d}, del12[3] = {0.0, 0.0, -d};
        for (int it = 0; it < 300; ++it) {
          double H1[3] = {H[0], H[1], H[2]}, H2[3] = {H[0], H[1], H[2]};
          MR::add_dipole_H(del12, d * d, m2, 0.0, H1);
          MR::add_dipole_H(del21, d * d, m1, 0.0, H2);
          const double h1 = std::sqrt(MR::dot3(H1, H1)), h2 = std::sqrt(MR::dot3(H2, H2));
          const double s1 = V * MR::solve_demag(td, h1) / h1, s2 = V * MR::solve_demag(td, h2) / h2;
          for (int k = 0; k < 3; ++k) m1[k] = s1 * H1[k], m2[k] = s2 * H2[k];
        }
        MR::DipolePairResult out;
        MR::dipole_pair(del21, d * d, m2, m1, 0.0, out);
        MR::PairCoefficients c;
        ASSERT_TRUE(MR::mutual_pair_coefficients(td, R, d, Hm * std::cos(al),
                                                 Hm * std::sin(al), &c));
        const double e[3] = {0.0, 0.0, 1.0};
        double F[3];
        MR::two_sphere_force(c.Fa, c.Ft, c.X, e, H, F);
        const double scale = std::sqrt(MR::dot3(out.F, out.F));
        for (int k = 0; k < 3; ++k)
          EXPECT_NEAR(F[k], out.F[k], 1e-10 * scale) << Hm << " " << al << " " << d / R;
      }
}

// Why pair mr/dipole solves the mode-local model per pair instead of tabulating it with the
// FE table (doc/pair_mr_dipole.md, "Near field from a table"): near saturation the model is
// not of the superposition form (F_a, F_t, X) -- at gap 0.01 R, 0.5 Ms, 45 degrees its force
// along e misses (F_a + F_t)/2 by 18 % of |F_a| -- and between the table's field nodes 1/3 and
// 0.4 Ms (gap 0.1 R, across) a log-linear interpolation of it is 7 % off.
TEST(NearField, MutualPairThreeDomainIsNotTabulable)
{
  const MR::MagnetizationCurve td = MR::MagnetizationCurve::three_domain();
  const double R = 2e-6, Ms = td.td.Ms;
  MR::PairCoefficients a, t, o;
  const double H = 0.5 * Ms, d = 2.01 * R, c45 = std::sqrt(0.5) * H;
  ASSERT_TRUE(MR::mutual_pair_coefficients(td, R, d, H, 0.0, &a));
  ASSERT_TRUE(MR::mutual_pair_coefficients(td, R, d, 0.0, H, &t));
  ASSERT_TRUE(MR::mutual_pair_coefficients(td, R, d, c45, c45, &o));
  const double par45 = 0.5 * (o.Fa + o.Ft), super = 0.5 * (a.Fa + t.Ft);  // per |H|^2
  EXPECT_GT(std::fabs(par45 - super), 0.15 * std::fabs(a.Fa)) << par45 << " " << super;
  EXPECT_LT(std::fabs(par45 - super), 0.25 * std::fabs(a.Fa)) << par45 << " " << super;
  const double x0 = 0.333333, x1 = 0.4, xm = std::sqrt(x0 * x1);
  double F[3];
  for (int k = 0; k < 3; ++k) {
    const double x = k == 0 ? x0 : (k == 1 ? x1 : xm);
    MR::PairCoefficients c;
    ASSERT_TRUE(MR::mutual_pair_coefficients(td, R, 2.1 * R, 0.0, x * Ms, &c));
    F[k] = c.Ft * x * x;  // the force across over Ms^2
  }
  const double interp = std::sqrt(F[0] * F[1]);
  EXPECT_GT(std::fabs(interp / F[2] - 1.0), 0.05) << interp << " " << F[2];
}

}  // namespace

// pair mr/dipole's "did not converge" errors of near_field table in mode local (a defect if
// ever met): the per-pair Newton converges over the whole domain the pair calls it on -- gaps
// from the table's smallest (1e-3 R, contacts clamped there) to beyond near_range, fields from
// 1e-6 to 10 Ms at any angle -- from any warm start in (0, 2|H|) and without one.
TEST(NearField, MutualPairConvergesOverItsWholeDomain)
{
  const MR::MagnetizationCurve td = MR::MagnetizationCurve::three_domain();
  const double R = 2e-6, Ms = td.td.Ms;
  int calls = 0;
  for (double g : {1e-3, 1e-2, 0.1, 0.5, 1.0, 2.0, 4.0})
    for (double x = 1e-6; x <= 10.0; x *= 3.1)
      for (double deg : {0.0, 10.0, 45.0, 80.0, 90.0})
        for (double start : {0.0, 1e-9, 0.5, 1.0, 1.999}) {
          const double H = x * Ms, al = deg * MR::PI / 180.0;
          MR::PairCoefficients c;
          ASSERT_TRUE(MR::mutual_pair_coefficients(td, R, (2.0 + g) * R, H * std::cos(al),
                                                   H * std::sin(al), &c, start * 2.0 * H))
              << g << " " << x << " " << deg << " " << start;
          ASSERT_TRUE(std::isfinite(c.Fa) && std::isfinite(c.Ft) && std::isfinite(c.X));
          EXPECT_LT(c.Fa, 0.0);  // attraction along the line of centres, at any field
          ++calls;
        }
  EXPECT_EQ(calls, 7 * 15 * 5 * 5);
}
