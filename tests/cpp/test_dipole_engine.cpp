// Unit tests of pair mr/dipole's loop on the pair engine (src_plugin/mr_dipole_batch.h over
// mr_pair_engine.h's block_uniform), no LIGGGHTS: one atom's partners, gathered a block at a
// time (more than one block of candidates included), run through the kernels
// MR::DipoleKernel / MR::DipoleAlignedKernel in the engine's lanes (padded to a multiple of
// LANES) and accumulated, against a plain loop over the same candidates with the scalar
// formulas of mr_dipole.h: the same bits (the kernels' blocks have no FMA contraction, in
// every clone), and against MR::dipole_pair (the reference tests/cpp/test_dipole.cpp checks
// against closed forms) to round-off; the dummy lanes finite.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "mr_dipole_batch.h"

namespace {

namespace E = MR::engine;
typedef MR::DipoleFields C;

const double CUTF = 3.0;  // cutoff_factor 6: cutoff 3 (R_i + R_j)

// Atom 0 and n partners packed as the pair packs them (x y z R; m and flag; m.h), some out
// of the cutoff, some without moment, one coincident with atom 0 (dropped by r2 > 0).
struct Scene {
  int n;
  std::vector<double> xs, ms, mh;
  std::vector<int> jlist;
  double h[3];
};

Scene make_scene(int n, unsigned seed, bool aligned)
{
  Scene s;
  s.n = n;
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const double hn = std::sqrt(0.1 * 0.1 + 0.2 * 0.2 + 1.0);
  s.h[0] = 0.1 / hn, s.h[1] = 0.2 / hn, s.h[2] = 1.0 / hn;
  for (int k = 0; k <= n; ++k) {
    const double R = 2e-6 * (1.0 + 0.25 * U(g));
    double x[3];  // atom 0 at the origin, partner 1 in reach, 5 coincident with atom 0
    for (int q = 0; q < 3; ++q) x[q] = k == 0 || k == 5 ? 0.0 : k == 1 ? 4e-6 : 14e-6 * U(g);
    double m[3];
    if (aligned) {
      const double mu = k % 7 == 3 ? 0.0 : 1e-13 * (1.0 + 0.5 * U(g));
      for (int q = 0; q < 3; ++q) m[q] = mu * s.h[q];
    } else {
      for (int q = 0; q < 3; ++q) m[q] = k % 7 == 3 ? 0.0 : 1e-13 * U(g);
    }
    s.xs.resize(4 * (k + 1)), s.ms.resize(4 * (k + 1)), s.mh.resize(k + 1);
    MR::pack_atom(x, R, m, aligned ? s.h : nullptr, &s.xs[4 * k], &s.ms[4 * k], &s.mh[k]);
    if (k > 0) s.jlist.push_back(k);
  }
  return s;
}

// The engine's way: for_blocks, run, accumulate into acc (6 per atom), as pair mr/dipole's
// evaluate does; the aligned torques rotated (h x A). Returns the partners in reach.
int engine_acc(const Scene &s, bool aligned, std::vector<double> &acc)
{
  MR::DipoleBatch batch;
  acc.assign(6 * (s.n + 1), 0.0);
  int total = 0;
  const double *h = aligned ? s.h : nullptr;
  auto block = [&](int n) {
    batch.run(n, &s.ms[0], aligned ? s.mh[0] : 0.0, h);
    batch.accumulate(n, aligned, &acc[0]);
    total += n;
  };
  if (aligned)
    batch.for_blocks<true, false>(&s.xs[0], &s.jlist[0], s.n, ~0, &s.xs[0], &s.ms[0], &s.mh[0],
                                  nullptr, CUTF, &acc[0], block);
  else
    batch.for_blocks<false, false>(&s.xs[0], &s.jlist[0], s.n, ~0, &s.xs[0], &s.ms[0],
                                   &s.mh[0], nullptr, CUTF, &acc[0], block);
  if (aligned) MR::rotate_torques(h, s.n + 1, &acc[0]);
  return total;
}

#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")
// The plain loop: every candidate in reach with a moment through the scalar formula, in list
// order, atom 0's sums added once (as the old loop of mr_dipole_batch.h did).
void scalar_acc(const Scene &s, bool aligned, std::vector<double> &acc, int &count)
{
  acc.assign(6 * (s.n + 1), 0.0);
  count = 0;
  const double *xi = &s.xs[0], *mi = &s.ms[0];
  double ai[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  for (int j : s.jlist) {
    const double *xj = &s.xs[4 * j], *mj = &s.ms[4 * j];
    const double d[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
    const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], sig = xi[3] + xj[3];
    const double rc = CUTF * sig;
    if (!(r2 < rc * rc && r2 > 0.0) || (!aligned && mj[3] == 0.0)) continue;
    ++count;
    double F[3], Ti[3], Tj[3], U;
    if (aligned) {
      MR::dipole_pair_aligned(d[0], d[1], d[2], r2, sig, MR::MU0_OVER_4PI * s.mh[0] * s.mh[j],
                              s.h[0], s.h[1], s.h[2], F[0], F[1], F[2], Ti[0], Ti[1], Ti[2], U);
      for (int q = 0; q < 3; ++q) Tj[q] = Ti[q];
    } else {
      MR::dipole_pair_general(d[0], d[1], d[2], r2, sig, mi[0], mi[1], mi[2], mj[0], mj[1],
                              mj[2], F[0], F[1], F[2], Ti[0], Ti[1], Ti[2], Tj[0], Tj[1], Tj[2],
                              U);
    }
    double *aj = &acc[6 * j];
    for (int q = 0; q < 3; ++q) {
      ai[q] += F[q], ai[3 + q] += Ti[q];
      aj[q] -= F[q], aj[3 + q] += Tj[q];
    }
  }
  for (int c = 0; c < 6; ++c) acc[c] += ai[c];
  if (aligned) MR::rotate_torques(s.h, s.n + 1, &acc[0]);
}
#pragma GCC pop_options

// The reference: MR::dipole_pair's force and torques m x B on each atom.
void reference_acc(const Scene &s, std::vector<double> &acc)
{
  acc.assign(6 * (s.n + 1), 0.0);
  const double *xi = &s.xs[0], *mi = &s.ms[0];
  for (int j : s.jlist) {
    const double *xj = &s.xs[4 * j], *mj = &s.ms[4 * j];
    const double d[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
    const double r2 = MR::dot3(d, d), sig = xi[3] + xj[3];
    if (!(r2 < CUTF * sig * CUTF * sig && r2 > 0.0) || mj[3] == 0.0 || mi[3] == 0.0) continue;
    MR::DipolePairResult r;
    MR::dipole_pair(d, r2, mi, mj, sig, r);
    double Ti[3], Tj[3];
    MR::cross3(mi, r.Bi, Ti), MR::cross3(mj, r.Bj, Tj);
    for (int q = 0; q < 3; ++q) {
      acc[q] += r.F[q], acc[3 + q] += Ti[q];
      acc[6 * j + q] -= r.F[q], acc[6 * j + 3 + q] += Tj[q];
    }
  }
}

double scale_of(const std::vector<double> &v, int c0)
{
  double s = 0.0;
  for (size_t k = c0; k < v.size(); k += 6)
    for (int q = 0; q < 3; ++q) s = std::fmax(s, std::fabs(v[k + q]));
  return s;
}

void check(int n, unsigned seed, bool aligned)
{
  const Scene s = make_scene(n, seed, aligned);
  std::vector<double> got, plain, ref;
  const int count = engine_acc(s, aligned, got);
  int pcount = 0;
  scalar_acc(s, aligned, plain, pcount);
  reference_acc(s, ref);
  ASSERT_EQ(count, pcount);
  ASSERT_GT(count, 0);
  if (n >= 13) ASSERT_LT(count, n - 2);  // some dropped (out of reach, no moment, coincident)
  for (size_t k = 0; k < got.size(); ++k) ASSERT_EQ(got[k], plain[k]) << "entry " << k;
  const double fs = scale_of(ref, 0), ts = scale_of(ref, 3);
  for (size_t k = 0; k < got.size(); ++k)
    ASSERT_NEAR(got[k], ref[k], 1e-12 * (k % 6 < 3 ? fs : ts)) << "entry " << k;
}

TEST(DipoleEngine, GeneralKernelSameBitsAsScalarLoop)
{
  for (int n : {1, 7, 8, 13, 64, 65, 150}) check(n, 11u + n, false);
}

TEST(DipoleEngine, AlignedKernelSameBitsAsScalarLoop)
{
  for (int n : {1, 7, 8, 13, 64, 65, 150}) check(n, 23u + n, true);
}

// A block of one pair padded to LANES: the dummy lanes (x_i - x_j = 0, R_i + R_j > 0) give
// finite values, and the real lane the bits of the scalar formula.
TEST(DipoleEngine, DummyLanesFinite)
{
  std::vector<double> B(C::NFIELD * E::NB, 0.0);
  for (int l = 0; l < E::LANES; ++l) {
    B[C::SIG * E::NB + l] = 4e-6;
    B[C::MX * E::NB + l] = 1e-13, B[C::MY * E::NB + l] = -2e-14, B[C::MZ * E::NB + l] = 5e-14;
  }
  B[C::DX * E::NB] = 5e-6, B[C::DY * E::NB] = -1e-6, B[C::DZ * E::NB] = 2e-6;
  const double mi[3] = {3e-14, 1e-14, 8e-14};
  const double ca[4] = {MR::MU0_OVER_4PI * 1e-13, 0.0, 0.0, 1.0};
  for (int kernel = 0; kernel < 2; ++kernel) {
    if (kernel == 0) E::block_uniform(MR::DipoleKernel(), mi, &B[0], E::LANES, nullptr, nullptr);
    else E::block_uniform(MR::DipoleAlignedKernel(), ca, &B[0], E::LANES, nullptr, nullptr);
    for (int l = 0; l < E::LANES; ++l)
      for (int f = C::FX; f <= C::U; ++f) ASSERT_TRUE(std::isfinite(B[f * E::NB + l])) << l;
  }
  const double d[3] = {5e-6, -1e-6, 2e-6}, r2 = MR::dot3(d, d);
  double F[3], A[3], U;
  MR::dipole_pair_aligned(d[0], d[1], d[2], r2, 4e-6, ca[0] * 1e-13, 0.0, 0.0, 1.0, F[0], F[1],
                          F[2], A[0], A[1], A[2], U);
  for (int q = 0; q < 3; ++q) {
    EXPECT_EQ(B[(C::FX + q) * E::NB], F[q]);
    EXPECT_EQ(B[(C::TIX + q) * E::NB], A[q]);
  }
  EXPECT_EQ(B[C::U * E::NB], U);
}

}  // namespace
