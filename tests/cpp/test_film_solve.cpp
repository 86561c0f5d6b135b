// Unit tests of the local-solve drivers (mr_film_solve.h): the sweep loop of solver
// jacobi/anderson on scripted and scalar fixed points, and solver krylov's driver on a
// small cluster checked against the Jacobi fixed point of mr_local_field.h (an independent
// code path: induced_moment along H, with the demagnetized curve solved there), with and
// without the film's term, atoms outside the group left at zero.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mr_film_solve.h"

namespace {

// --- solve_sweeps ----------------------------------------------------------------------

// x = a x + b, one "sweep" computes the target and the relative change, apply() takes it.
struct Scalar {
  double a, b, x, target;
  int applied;
  double sweep(double &scale)
  {
    target = a * x + b;
    scale = std::fabs(target);
    return std::fabs(target - x) / std::fabs(target);
  }
};

MR::SweepSolve run(Scalar &s, double tol, int max_sweeps)
{
  return MR::solve_sweeps([&](double &scale) { return s.sweep(scale); },
                          [&]() { s.x = s.target, ++s.applied; }, std::function<void()>(),
                          tol, max_sweeps);
}

TEST(SolveSweeps, ConvergesAndKeepsTheLastMomentsUnapplied)
{
  Scalar s = {0.5, 1.0, 0.0, 0.0, 0};
  const MR::SweepSolve r = run(s, 1e-10, 200);
  EXPECT_FALSE(r.diverged);
  EXPECT_LT(r.residual, 1e-10);
  EXPECT_EQ(s.applied, r.sweeps - 1);  // the converged sweep is not applied
  EXPECT_NEAR(s.x, 2.0, 1e-9);
  // from the converged value: one sweep, nothing moved
  const double x = s.x;
  s.applied = 0;
  const MR::SweepSolve again = run(s, 1e-9, 200);
  EXPECT_EQ(again.sweeps, 1);
  EXPECT_EQ(s.applied, 0);
  EXPECT_EQ(s.x, x);
}

TEST(SolveSweeps, RepellingFixedPointIsDivergedSlowOneIsNot)
{
  Scalar grow = {2.0, 1.0, 0.0, 0.0, 0};  // targets double each sweep; residual stays 1/2
  const MR::SweepSolve g = run(grow, 1e-6, 20);
  EXPECT_TRUE(g.diverged);
  EXPECT_EQ(g.sweeps, 20);
  Scalar slow = {0.999, 1.0, 0.0, 0.0, 0};  // converging, targets 1 .. 5 in 5 sweeps
  const MR::SweepSolve s = run(slow, 1e-6, 5);
  EXPECT_FALSE(s.diverged);
  EXPECT_GE(s.residual, 1e-6);
  Scalar nan = {1.0, NAN, 0.0, 0.0, 0};
  const MR::SweepSolve n = run(nan, 1e-6, 20);
  EXPECT_TRUE(n.diverged);
  EXPECT_EQ(n.sweeps, 1);
}

TEST(SolveSweeps, MixingRestartsWhenTheResidualGrowsTenfold)
{
  const double script[5] = {1e-1, 1e-2, 5e-2, 0.5, 1e-9};  // 0.5 > 10 x best (1e-2)
  int k = 0, restarts = 0, applied = 0;
  const MR::SweepSolve r = MR::solve_sweeps(
      [&](double &scale) { scale = 1.0; return script[k++]; }, [&]() { ++applied; },
      [&]() { ++restarts; }, 1e-6, 50);
  EXPECT_EQ(r.sweeps, 5);
  EXPECT_EQ(restarts, 1);
  EXPECT_EQ(applied, 4);
  EXPECT_FALSE(r.diverged);
}

// --- solve_moments_krylov --------------------------------------------------------------

struct Cluster {
  int n;
  std::vector<double> xs, ms, R;
  std::vector<double *> x, mom;
  std::vector<int> mask, ilist, numneigh, neigh;
  std::vector<int *> firstneigh;
  explicit Cluster(const std::vector<double> &pos, double radius)
      : n((int)pos.size() / 3), xs(pos), ms(3 * n, 0.0), R(n, radius), x(n), mom(n), mask(n, 1),
        ilist(n), numneigh(n, n - 1), neigh(n * (n - 1)), firstneigh(n)
  {
    for (int i = 0; i < n; ++i) {
      x[i] = &xs[3 * i], mom[i] = &ms[3 * i], ilist[i] = i;
      int k = 0;
      for (int j = 0; j < n; ++j)
        if (j != i) neigh[i * (n - 1) + k++] = j;
      firstneigh[i] = &neigh[i * (n - 1)];
    }
  }
  MR::DipoleAtoms atoms() { const MR::DipoleAtoms a = {&x[0], &R[0], &mom[0]}; return a; }
  MR::PartnerLists lists()
  {
    const MR::PartnerLists l = {n, &ilist[0], &numneigh[0], &firstneigh[0], ~0};
    return l;
  }
  MR::GroupAtoms group() { const MR::GroupAtoms g = {n, &mask[0], 1, &x[0], &R[0]}; return g; }
};

const double RP = 1e-6, HALF_CUTF = 3.0;

// three spheres in a tilted chain, one beside it, one outside the group (mask 0) in
// contact range of the chain; all in the film [-6, 6] um
Cluster make_cluster()
{
  const double d = 2.05 * RP;
  Cluster c({0.0, 0.0, -d, 0.3 * RP, 0.0, 0.0, 0.6 * RP, 0.1 * RP, d, 2.6 * RP, 0.5 * RP, 0.4 * RP,
             -2.4 * RP, 0.2 * RP, 0.0},
            RP);
  c.mask[4] = 0;
  return c;
}

// Largest |target - m| / largest target of one Jacobi sweep (the fixed-point residual).
double jacobi_residual(Cluster &c, const MR::MagnetizationCurve &curve, bool demag,
                       const double *H0, const MR::FilmSlab *f)
{
  MR::Vec m(c.ms), dHz, target(3 * c.n, 0.0);
  const MR::GlobalSum sum = [](double v) { return v; };
  if (f) MR::film_offsets(c.group(), *f, MR::film_Ms(c.group(), *f, m, sum), dHz);
  double dmax = 0.0, mmax = 0.0;
  MR::local_targets(c.atoms(), c.lists(), &c.mask[0], 1, HALF_CUTF, curve, demag, H0,
                    &target[0], dmax, mmax, f ? &dHz[0] : 0);
  return dmax / mmax;
}

MR::MomentSolve solve(Cluster &c, const MR::MagnetizationCurve &curve, bool demag,
                      const double *H0, const MR::FilmSlab *f, MR::Vec &m)
{
  const MR::GlobalSum sum = [](double v) { return v; };
  MR::DipoleTensors t;
  t.set_pairs(c.atoms(), c.lists(), &c.mask[0], 1, c.n, c.n, HALF_CUTF);
  const MR::LinearOperator T = [&](const MR::Vec &v, MR::Vec &y) {
    MR::unpack_moments(c.group(), v, &c.mom[0]);
    MR::field_operator(t, &c.mom[0], c.group(), f, sum, v, y);
  };
  const MR::DotProduct dot = [](const MR::Vec &a, const MR::Vec &b) {
    return MR::serial_dot(a, b);
  };
  MR::pack_moments(c.group(), &c.mom[0], m);
  const MR::MomentSolve r =
      MR::solve_moments_krylov(c.group(), curve, demag, H0, f != 0, 1e-13, 400, T, dot, m);
  MR::unpack_moments(c.group(), m, &c.mom[0]);
  return r;
}

TEST(KrylovDriver, LinearAndThreeDomainMatchTheJacobiFixedPoint)
{
  const double H0[3] = {0.0, 0.0, 1e4};
  const MR::FilmSlab film = {MR::APPLIED_B, -6e-6, 6e-6, 8e-6, 8e-6, 2.0 * HALF_CUTF * RP};
  const MR::MagnetizationCurve curves[2] = {MR::MagnetizationCurve::linear(50.0),
                                            MR::MagnetizationCurve::three_domain()};
  for (int k = 0; k < 2; ++k)
    for (const MR::FilmSlab *f : {(const MR::FilmSlab *)0, &film}) {
      Cluster c = make_cluster();
      MR::Vec m;
      const MR::MomentSolve r = solve(c, curves[k], true, H0, f, m);
      EXPECT_TRUE(r.converged && !r.breakdown) << k << " " << (f != 0);
      EXPECT_GT(r.applications, 1);
      EXPECT_LT(jacobi_residual(c, curves[k], true, H0, f), 1e-9) << k << " " << (f != 0);
      for (int a = 0; a < 3; ++a) EXPECT_EQ(c.ms[12 + a], 0.0);  // outside the group
      // mutual induction along the chain: the chain's moments exceed the isolated sphere's
      double iso[3];
      MR::induced_moment(curves[k], true, RP, H0, iso);
      EXPECT_GT(c.ms[5], 1.05 * iso[2]);
    }
}

TEST(KrylovDriver, AppliedBLowersAndAppliedHRaisesTheMoments)
{
  // applied B lowers the local field (-2 Ms/3 deep inside), applied H raises it (+Ms/3)
  const double H0[3] = {0.0, 0.0, 1e4};
  const MR::MagnetizationCurve lin = MR::MagnetizationCurve::linear(50.0);
  MR::Vec none, b, h;
  Cluster c0 = make_cluster(), cb = make_cluster(), ch = make_cluster();
  const MR::FilmSlab fb = {MR::APPLIED_B, -6e-6, 6e-6, 8e-6, 8e-6, 2.0 * HALF_CUTF * RP};
  MR::FilmSlab fh = fb;
  fh.applied = MR::APPLIED_H;
  solve(c0, lin, true, H0, 0, none);
  solve(cb, lin, true, H0, &fb, b);
  solve(ch, lin, true, H0, &fh, h);
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT(b[3 * i + 2], none[3 * i + 2]) << i;
    EXPECT_GT(h[3 * i + 2], none[3 * i + 2]) << i;
  }
}

TEST(KrylovDriver, ZeroSusceptibilityAndTheFilmHelpers)
{
  const double H0[3] = {0.0, 0.0, 1e4};
  Cluster c = make_cluster();
  MR::Vec m;
  const MR::MomentSolve r = solve(c, MR::MagnetizationCurve::linear(0.0), true, H0, 0, m);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.applications, 0);
  for (double v : m) EXPECT_EQ(v, 0.0);
  // film_rc: the first group atom's; film_check: centres outside, radii range
  c.mask[0] = 0;
  c.R[1] = 1.5 * RP;
  EXPECT_DOUBLE_EQ(MR::film_rc(c.group(), 6.0), 9.0 * RP);
  const MR::FilmSlab f = {MR::APPLIED_B, -1e-6, 6e-6, 8e-6, 8e-6, 6.0 * RP};
  const MR::FilmCheck chk = MR::film_check(c.group(), f);
  EXPECT_EQ(chk.outside, 0.0);  // atom 0 (z = -2.05 um) is outside but not in the group
  EXPECT_DOUBLE_EQ(chk.rmax, 1.5 * RP);
  EXPECT_DOUBLE_EQ(chk.minus_rmin, -RP);
  c.mask[0] = 1;
  EXPECT_EQ(MR::film_check(c.group(), f).outside, 1.0);
  // film_offsets: the slab term at each group atom, zero outside the group
  MR::Vec dHz;
  MR::film_offsets(c.group(), f, 1e3, dHz);
  EXPECT_EQ((int)dHz.size(), c.n + 1);
  EXPECT_EQ(dHz[4], 0.0);
  EXPECT_DOUBLE_EQ(dHz[2], MR::farfield_term(MR::APPLIED_B, 1e3, c.xs[8], -1e-6, 6e-6, 6.0 * RP));
}

// --- warm_start_moments ----------------------------------------------------------------

// Records of 5 per atom (moment, step, rate), as the fix's per-atom property holds them.
struct Records {
  std::vector<double> v;
  std::vector<double *> p;
  explicit Records(int n) : v(5 * n, 0.0), p(n)
  {
    for (int i = 0; i < n; ++i) p[i] = &v[5 * i], v[5 * i + 3] = v[5 * i + 4] = -1.0;
  }
};

// moments moving linearly in time, m_i(t) = a_i + b_i t, of the group atoms 0..3 (packed:
// zero outside the group); jump: atom 1's m_z 1 % higher from t = 2 on
void linear_moments(double t, MR::Vec &m, bool jump = false)
{
  m.assign(15, 0.0);
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) m[3 * i + k] = 1e-13 * (1.0 + i + k) + 1e-17 * (k - i + 5) * t;
  if (jump && t >= 2.0) m[3 * 1 + 2] *= 1.01;
}

TEST(WarmStart, ExtrapolatesSmoothChangesHoldsJumpsAndAtomsWithoutRecords)
{
  Cluster c = make_cluster();  // atom 4 outside the group
  Records r(c.n);
  for (int k = 0; k < 5; ++k) r.v[20 + k] = 7.0;  // outside the group: never touched
  MR::Vec m, want;
  // no records yet (prev_step -1): m stays, the records become m of the last solve
  linear_moments(0.0, m);
  const MR::Vec m0 = m;
  EXPECT_EQ(MR::warm_start_moments(c.group(), -1.0, 0.0, 1.0, &r.p[0], m), 0);
  EXPECT_EQ(m, m0);
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(r.p[i][k], m0[3 * i + k]);
    EXPECT_EQ(r.p[i][3], 0.0);
    EXPECT_EQ(r.p[i][4], -1.0);
  }
  // step 2 from the solves at 0 and 1: exact for a linear motion; atom 2 inserted since
  // (its record's step is not 0): it keeps its moment
  r.p[2][3] = -1.0;
  linear_moments(1.0, m);
  const MR::Vec m1 = m;
  EXPECT_EQ(MR::warm_start_moments(c.group(), 0.0, 1.0, 2.0, &r.p[0], m), 3);
  linear_moments(2.0, want);
  for (int q = 0; q < 12; ++q)
    if (q / 3 == 2) EXPECT_EQ(m[q], m1[q]);
    else EXPECT_NEAR(m[q], want[q], 1e-12 * std::fabs(want[q])) << q;
  for (int k = 12; k < 15; ++k) EXPECT_EQ(m[k], 0.0);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(r.v[20 + k], 7.0);
  EXPECT_GT(r.p[0][4], 0.0);
  EXPECT_EQ(r.p[2][4], -1.0);
  // step 3: atom 1's moment jumped at the last solve (a partner crossed the cutoff):
  // held; the others move on
  linear_moments(2.0, m, true);
  const MR::Vec m2 = m;
  EXPECT_EQ(MR::warm_start_moments(c.group(), 1.0, 2.0, 3.0, &r.p[0], m), 3);
  linear_moments(3.0, want);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(m[3 + k], m2[3 + k]);
  EXPECT_NEAR(m[0], want[0], 1e-12 * want[0]);
  EXPECT_NEAR(m[6], want[6], 1e-12 * want[6]);  // atom 2 has its record now
  // step 4: atom 1 moves smoothly again (its rate is below the jump's): extrapolated
  linear_moments(3.0, m, true);
  const MR::Vec m3 = m;
  EXPECT_EQ(MR::warm_start_moments(c.group(), 2.0, 3.0, 4.0, &r.p[0], m), 4);
  EXPECT_NEAR(m[5], 2.0 * m3[5] - m2[5], 1e-12 * m3[5]);
  // irregular steps: linear in time (s = 1/2), and never further than the last interval
  linear_moments(5.0, m, true);
  EXPECT_EQ(MR::warm_start_moments(c.group(), 3.0, 5.0, 6.0, &r.p[0], m), 4);
  linear_moments(6.0, want, true);
  for (int q = 0; q < 12; ++q) EXPECT_NEAR(m[q], want[q], 1e-12 * want[q]) << q;
  linear_moments(6.0, m, true);
  const MR::Vec m6 = m;
  EXPECT_EQ(MR::warm_start_moments(c.group(), 5.0, 6.0, 8.0, &r.p[0], m), 0);
  EXPECT_EQ(m, m6);
  EXPECT_EQ(r.p[0][3], 6.0);
}

}  // namespace
