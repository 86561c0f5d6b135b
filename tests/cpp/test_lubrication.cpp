// Unit tests of the lubrication kernel (src_plugin/mr_lubrication.h), no LIGGGHTS.
// The reference is Jeffrey & Onishi's (1984) resistance matrix, assembled here
// independently of the kernel: the published coefficient functions typed in again,
// their normalisations 3 pi eta (a_a + a_b), pi eta (a_a + a_b)^2, pi eta (a_a + a_b)^3,
// the index symmetries (X12 = -2/(1+l) X11, Y21B(l) = -Y12B(1/l), X22(l) = X11(1/l), ...)
// and F_a = -sum_b (A_ab U_b + B_ba^T W_b), T_a = -sum_b (B_ab U_b + C_ab W_b).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "mr_lubrication.h"

namespace {

const double PI = 3.14159265358979323846;
const double ETA = 1.3e-3;
const double XIS[] = {0.002, 0.01, 0.1, 0.4};
const double BETAS[] = {1.0, 1.25, 0.8};

struct V3 {
  double x[3];
  double &operator[](int k) { return x[k]; }
  double operator[](int k) const { return x[k]; }
};
V3 v3(double a, double b, double c) { V3 r = {{a, b, c}}; return r; }
V3 operator+(V3 a, const V3 &b) { for (int k = 0; k < 3; ++k) a[k] += b[k]; return a; }
V3 operator-(V3 a, const V3 &b) { for (int k = 0; k < 3; ++k) a[k] -= b[k]; return a; }
V3 operator*(double s, V3 a) { for (int k = 0; k < 3; ++k) a[k] *= s; return a; }
double dot(const V3 &a, const V3 &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 cross(const V3 &a, const V3 &b)
{
  return v3(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}
double norm(const V3 &a) { return std::sqrt(dot(a, a)); }
V3 tang(const V3 &a, const V3 &d) { return a - dot(a, d) * d; }

// ---- Jeffrey & Onishi 1984, leading terms (typed in from the paper) ----------
double g1XA(double l) { return 2 * l * l / std::pow(1 + l, 3); }
double g2XA(double l) { return l * (1 + 7 * l + l * l) / (5 * std::pow(1 + l, 3)); }
double g2YA(double l) { return 4 * l * (2 + l + 2 * l * l) / (15 * std::pow(1 + l, 3)); }
double g2YB(double l) { return -l * (4 + l) / (5 * std::pow(1 + l, 2)); }
double g2YC(double l) { return 2 * l / (5 * (1 + l)); }
double g4YC(double l) { return 4 * l * l / (5 * std::pow(1 + l, 4)); }

struct Flags {
  bool xa, ya_yb, yc;
};

// Forces and torques on spheres 1 and 2 (radii a1, a2, d from 1 to 2) from JO's matrix.
void jo_reference(Flags fl, double a1, double a2, double xi, const V3 &d, const V3 *U,
                  const V3 *W, V3 *F, V3 *T)
{
  const double lam = a2 / a1, L = std::log(1 / xi);
  const double ab[2][2] = {{2 * a1, a1 + a2}, {a1 + a2, 2 * a2}};  // a_a + a_b
  double XA[2][2], YA[2][2], YB[2][2], YC[2][2];
  XA[0][0] = g1XA(lam) / xi + g2XA(lam) * L;
  XA[0][1] = XA[1][0] = -2 / (1 + lam) * XA[0][0];
  XA[1][1] = g1XA(1 / lam) / xi + g2XA(1 / lam) * L;
  YA[0][0] = g2YA(lam) * L;
  YA[0][1] = YA[1][0] = -2 / (1 + lam) * YA[0][0];
  YA[1][1] = g2YA(1 / lam) * L;
  const double y12b = -4 / std::pow(1 + lam, 2) * g2YB(lam) * L;
  const double y12b_inv = -4 / std::pow(1 + 1 / lam, 2) * g2YB(1 / lam) * L;
  YB[0][0] = g2YB(lam) * L;
  YB[0][1] = y12b;
  YB[1][0] = -y12b_inv;
  YB[1][1] = -g2YB(1 / lam) * L;
  YC[0][0] = g2YC(lam) * L;
  YC[0][1] = YC[1][0] = g4YC(lam) * L;
  YC[1][1] = g2YC(1 / lam) * L;
  for (int a = 0; a < 2; ++a) {
    F[a] = T[a] = v3(0, 0, 0);
    for (int b = 0; b < 2; ++b) {
      const double nA = 3 * PI * ETA * ab[a][b], nB = PI * ETA * ab[a][b] * ab[a][b];
      const double nBt = nB;  // B_ba has the same normalisation (a_b + a_a)^2
      const double nC = PI * ETA * std::pow(ab[a][b], 3);
      if (fl.xa) F[a] = F[a] - nA * XA[a][b] * dot(U[b], d) * d;
      if (fl.ya_yb) {
        F[a] = F[a] - nA * YA[a][b] * tang(U[b], d);
        // (B_ba^T W)_i = Y_ba eps_jik d_k W_j = Y_ba (d x W)_i
        F[a] = F[a] - nBt * YB[b][a] * cross(d, W[b]);
        // (B_ab U)_i = Y_ab eps_ijk d_k U_j = -Y_ab (d x U)_i
        T[a] = T[a] + nB * YB[a][b] * cross(d, U[b]);
      }
      if (fl.yc) T[a] = T[a] - nC * YC[a][b] * tang(W[b], d);
    }
  }
}

struct Kernel {
  V3 F[2], T[2];
};

Kernel kernel(bool tangential, bool rotation, double a1, double a2, double xi, const V3 &d,
              const V3 *U, const V3 *W)
{
  MR::LubricationSettings s = {ETA, 0.5, 1e-3, tangential, rotation};
  MR::LubricationCoeffs c;
  MR::lubrication_coeffs(s, a1, a2, xi, c);
  Kernel k;
  MR::lubrication_pair(c, d.x, U[0].x, U[1].x, W[0].x, W[1].x, k.F[0].x, k.T[0].x, k.T[1].x);
  k.F[1] = -1.0 * k.F[0];
  return k;
}

void random_state(std::mt19937 &g, double a, V3 &d, V3 *U, V3 *W)
{
  std::normal_distribution<double> N(0.0, 1.0);
  d = v3(N(g), N(g), N(g));
  d = (1 / norm(d)) * d;
  for (int p = 0; p < 2; ++p) {
    U[p] = v3(N(g), N(g), N(g));
    W[p] = (1.0 / a) * v3(N(g), N(g), N(g));
  }
}

// A random pair state: sphere radii a1 = 2 um and a2 = beta a1 at reduced gap xi
struct Case {
  double beta, xi, a1, a2;
  V3 d, U[2], W[2];
};

// fn(Case) for every beta of BETAS, xi of xis and repetition, the states drawn from g in
// that order
template <class Xis, class Fn>
void for_each_case(std::mt19937 &g, const Xis &xis, int reps, Fn fn)
{
  for (double beta : BETAS)
    for (double xi : xis)
      for (int rep = 0; rep < reps; ++rep) {
        Case c;
        c.beta = beta, c.xi = xi, c.a1 = 2e-6, c.a2 = beta * c.a1;
        random_state(g, c.a1, c.d, c.U, c.W);
        fn(c);
      }
}

void expect_close(const V3 &got, const V3 &ref, double scale, const char *what)
{
  EXPECT_LE(norm(got - ref), 1e-12 * scale) << what << ": got (" << got[0] << ", " << got[1]
                                             << ", " << got[2] << ") ref (" << ref[0] << ", "
                                             << ref[1] << ", " << ref[2] << ")";
}

// The kernel (tangential, rotation) against JO's terms fl at the state q: forces and
// torques of both spheres to 1e-12 (a term JO gives none of must be exactly 0)
Kernel expect_jo(const Flags &fl, bool tangential, bool rotation, const Case &q)
{
  V3 F[2], T[2];
  jo_reference(fl, q.a1, q.a2, q.xi, q.d, q.U, q.W, F, T);
  Kernel k = kernel(tangential, rotation, q.a1, q.a2, q.xi, q.d, q.U, q.W);
  for (int p = 0; p < 2; ++p) {
    expect_close(k.F[p], F[p], norm(F[p]), "force");
    expect_close(k.T[p], T[p], norm(T[p]), "torque");
  }
  return k;
}

}  // namespace

// Normal squeeze alone: F_1 = -6 pi eta a1 X11A ((U1 - U2).d) d, F_2 = -F_1.
TEST(Lubrication, NormalTermIsJeffreyOnishiXA)
{
  std::mt19937 g(1);
  for_each_case(g, XIS, 1, [](const Case &q) {
    Kernel k = expect_jo(Flags{true, false, false}, false, false, q);  // torques exactly 0
    // the closed form for equal spheres: 1/(4 xi) + 9/40 ln(1/xi)
    if (q.beta == 1.0) {
      const double c = 6 * PI * ETA * q.a1 * (0.25 / q.xi + 9.0 / 40 * std::log(1 / q.xi));
      V3 ref = c * dot(q.U[1] - q.U[0], q.d) * q.d;
      expect_close(k.F[0], ref, norm(ref), "equal spheres");
    }
  });
}

// The whole log-order matrix (tangential yes rotation yes) is JO's XA + YA + YB + YC.
TEST(Lubrication, FullKernelIsJeffreyOnishiMatrix)
{
  std::mt19937 g(2);
  for_each_case(g, XIS, 3, [](const Case &q) {
    expect_jo(Flags{true, true, true}, true, true, q);
    // tangential part of the force against JO's YA + YB alone
    V3 Ft[2], Tt[2];
    jo_reference(Flags{false, true, false}, q.a1, q.a2, q.xi, q.d, q.U, q.W, Ft, Tt);
    Kernel kt = kernel(true, false, q.a1, q.a2, q.xi, q.d, q.U, q.W);
    Kernel kn = kernel(false, false, q.a1, q.a2, q.xi, q.d, q.U, q.W);
    expect_close(kt.F[0] - kn.F[0], Ft[0], norm(Ft[0]), "tangential force");
  });
}

// Each term against its closed form: sliding ct du with the contact lever arms
// alpha_i = a_i (4+b)(1+b) / (2 (2+b+2b^2)), alpha_j = a_i b (1+b)(1+4b) / (2 (2+b+2b^2));
// relative rotation kr = 6 pi eta a_i^3 b^3 / ((1+b)(2+b+2b^2)) ln(1/xi).
TEST(Lubrication, SlidingAndRotationTermsAreTheirClosedForms)
{
  std::mt19937 g(3);
  for_each_case(g, XIS, 1, [](const Case &c) {
    const double b = c.beta, xi = c.xi, a1 = c.a1, a2 = c.a2, L = std::log(1 / xi);
    const V3 d = c.d, *U = c.U, *W = c.W;
    const double q = 2 + b + 2 * b * b;
    const double ct = 6 * PI * ETA * a1 * 4 * b * q / (15 * std::pow(1 + b, 3)) * L;
    const double al1 = a1 * (4 + b) * (1 + b) / (2 * q);
    const double al2 = a1 * b * (1 + b) * (1 + 4 * b) / (2 * q);
    const double kr = 6 * PI * ETA * std::pow(a1, 3) * b * b * b / ((1 + b) * q) * L;
    V3 du = tang(U[0] - U[1], d) + al1 * cross(W[0], d) + al2 * cross(W[1], d);
    Kernel kt = kernel(true, false, a1, a2, xi, d, U, W);
    Kernel kn = kernel(false, false, a1, a2, xi, d, U, W);
    V3 Fs = -ct * du;
    expect_close(kt.F[0] - kn.F[0], Fs, norm(Fs), "sliding force");
    V3 T1 = al1 * cross(d, Fs), T2 = al2 * cross(d, Fs);
    expect_close(kt.T[0], T1, norm(T1), "sliding torque i");
    expect_close(kt.T[1], T2, norm(T2), "sliding torque j");
    Kernel kr_ = kernel(false, true, a1, a2, xi, d, U, W);
    V3 Tr = -kr * tang(W[0] - W[1], d);
    expect_close(kr_.T[0], Tr, norm(Tr), "rotation torque i");
    expect_close(kr_.T[1], -1.0 * Tr, norm(Tr), "rotation torque j");
    if (b == 1.0) EXPECT_NEAR(ct / (6 * PI * ETA * a1 * L), 1.0 / 6, 1e-15);
  });
}

// Rigid-body motion of the pair (U = V + Omega x x, W = Omega) feels no lubrication.
TEST(Lubrication, RigidMotionIsForceFree)
{
  std::mt19937 g(4);
  for (double b : BETAS) {
    const double a1 = 2e-6, a2 = b * a1, xi = 0.01;
    V3 d, U[2], W[2];
    random_state(g, a1, d, U, W);
    // at the leading order in xi the lever arms add up to a1 + a2 (JO's identity)
    const V3 x2 = (a1 + a2) * d;
    W[1] = W[0];
    U[1] = U[0] + cross(W[0], x2);
    Kernel k = kernel(true, true, a1, a2, xi, d, U, W);
    const double Fs = 6 * PI * ETA * a1 * norm(U[0]), Ts = Fs * a1;
    // the normal part sees the O(xi) approach of rigid rotation only: none along d
    EXPECT_LE(norm(k.F[0]), 1e-12 * Fs);
    EXPECT_LE(norm(k.T[0]), 1e-12 * Ts);
    EXPECT_LE(norm(k.T[1]), 1e-12 * Ts);
  }
}

// Dissipation -(F.U + T.W) summed over the pair is >= 0, and equals the closed form
// cn (du_n)^2 + ct |du|^2 + kr |dw_t|^2.
TEST(Lubrication, DissipationIsNonNegative)
{
  std::mt19937 g(5);
  for_each_case(g, XIS, 20, [](const Case &q) {
    const double a1 = q.a1, a2 = q.a2, xi = q.xi;
    const V3 d = q.d, *U = q.U, *W = q.W;
    Kernel k = kernel(true, true, a1, a2, xi, d, U, W);
    double P = 0;
    for (int p = 0; p < 2; ++p) P -= dot(k.F[p], U[p]) + dot(k.T[p], W[p]);
    EXPECT_GE(P, 0.0);
    MR::LubricationSettings s = {ETA, 0.5, 1e-3, true, true};
    MR::LubricationCoeffs c;
    MR::lubrication_coeffs(s, a1, a2, xi, c);
    const double un = dot(U[1] - U[0], d);
    V3 du = tang(U[0] - U[1], d) + c.alpha_i * cross(W[0], d) + c.alpha_j * cross(W[1], d);
    V3 dw = tang(W[0] - W[1], d);
    const double ref = c.cn * un * un + c.ct * dot(du, du) + c.kr * dot(dw, dw);
    EXPECT_NEAR(P, ref, 1e-12 * ref);
  });
}

// The pair style acts only for xi < g_max; below g_min (and in contact, xi <= 0) the
// coefficients are held at their g_min values.
TEST(Lubrication, CutoffAndRegularisation)
{
  MR::LubricationSettings s = {ETA, 0.5, 1e-3, true, true};
  const double a1 = 2e-6;
  for (double b : BETAS) {
    MR::LubricationCoeffs at, below, contact, overlap;
    MR::lubrication_coeffs(s, a1, b * a1, 1e-3, at);
    MR::lubrication_coeffs(s, a1, b * a1, 1e-5, below);
    MR::lubrication_coeffs(s, a1, b * a1, 0.0, contact);
    MR::lubrication_coeffs(s, a1, b * a1, -0.01, overlap);
    for (const MR::LubricationCoeffs *c : {&below, &contact, &overlap}) {
      EXPECT_EQ(c->cn, at.cn);
      EXPECT_EQ(c->ct, at.ct);
      EXPECT_EQ(c->kr, at.kr);
    }
    const double g1 = 2 * b * b / std::pow(1 + b, 3);
    EXPECT_NEAR(at.cn, 6 * PI * ETA * a1 * (g1 / 1e-3 + g2XA(b) * std::log(1e3)), 1e-12 * at.cn);
    // just above g_min the resistance is larger than at 2 g_min: not clamped there
    MR::LubricationCoeffs c2;
    MR::lubrication_coeffs(s, a1, b * a1, 2e-3, c2);
    EXPECT_LT(c2.cn, at.cn);
  }
  // reduced gap: xi = 2 h / (a_i + a_j), the pair style's cutoff is xi < g_max
  EXPECT_NEAR(MR::reduced_gap(5e-6, 2e-6, 2e-6), 0.5, 1e-15);
  EXPECT_NEAR(MR::reduced_gap(4.5e-6, 2e-6, 2.5e-6), 0.0, 1e-15);
}

// The pair loop's kernel (LubricationKernel::pair, what mr_pair_engine.h runs for each pair)
// from the geometry and velocities of two spheres: Jeffrey & Onishi's matrix at the reduced
// gap of their centres; exact zeros at and beyond the reach (a_i + a_j)(1 + g_max / 2) and at
// r = 0 (the engine's dummy lanes).
TEST(Lubrication, PairLoopKernelIsJeffreyOnishiAtTheCentresGap)
{
  std::mt19937 g(6);
  const MR::LubricationSettings s = {ETA, 0.5, 1e-3, true, true};
  typedef MR::LubricationKernel K;
  const int NB = MR::engine::NB;
  const double xis[] = {0.0005, 0.002, 0.01, 0.1, 0.4, 0.5, 0.6};
  for_each_case(g, xis, 1, [&s](const Case &cs) {
    const double beta = cs.beta, xi = cs.xi, a1 = cs.a1, a2 = cs.a2;
    const V3 d = cs.d, *U = cs.U, *W = cs.W;
    V3 F[2], T[2];
    const double r = (a1 + a2) * (1 + xi / 2);
    MR::LubricationPrefactors p;
    MR::lubrication_prefactors(s, a1, a2, p);
    double c[K::NCONST], b[K::NFIELD * NB];
    K::set_consts(c, 1, p, a1, a2, s.g_max);
    for (int q = 0; q < 3; ++q) {
      b[(K::D0 + q) * NB] = -r * d[q];  // x_i - x_j, d from i to j
      b[(K::DV0 + q) * NB] = U[1][q] - U[0][q];
      b[(K::WI0 + q) * NB] = W[0][q], b[(K::WJ0 + q) * NB] = W[1][q];
    }
    const K kern = {s.g_min};
    kern.pair(c, 1, b);
    V3 Fk, Ti, Tj;
    for (int q = 0; q < 3; ++q)
      Fk[q] = b[(K::F0 + q) * NB], Ti[q] = b[(K::TI0 + q) * NB], Tj[q] = b[(K::TJ0 + q) * NB];
    const double xg = MR::reduced_gap(r, a1, a2);
    EXPECT_NEAR(xg, xi, 1e-12);
    if (xi >= s.g_max) {  // at the reach (rounding either side) and beyond: nothing
      if (xi > s.g_max) EXPECT_EQ(norm(Fk) + norm(Ti) + norm(Tj), 0.0);
      return;
    }
    jo_reference(Flags{true, true, true}, a1, a2, std::max(xg, s.g_min), d, U, W, F, T);
    // (1e-10: the gap from the centres carries the rounding of r - a_i - a_j, ~1e-16 r / h)
    EXPECT_LE(norm(Fk - F[0]), 1e-10 * norm(F[0])) << beta << " " << xi;
    EXPECT_LE(norm(Ti - T[0]), 1e-10 * norm(T[0])) << beta << " " << xi;
    EXPECT_LE(norm(Tj - T[1]), 1e-10 * norm(T[1])) << beta << " " << xi;
  });
  // the reach is the centre distance of reduced gap g_max
  for (double beta : BETAS)
    EXPECT_NEAR(MR::reduced_gap(MR::lubrication_reach(2e-6, 2e-6 * beta, 0.3), 2e-6, 2e-6 * beta),
                0.3, 1e-14);
  // r = 0 (a dummy lane: i with itself)
  MR::LubricationPrefactors p;
  MR::lubrication_prefactors(s, 2e-6, 2e-6, p);
  double c[K::NCONST], b[K::NFIELD * NB] = {};
  K::set_consts(c, 1, p, 2e-6, 2e-6, s.g_max);
  for (int q = 0; q < 3; ++q) b[(K::WI0 + q) * NB] = b[(K::WJ0 + q) * NB] = 1e4 * (q + 1);
  const K kern = {s.g_min};
  kern.pair(c, 1, b);
  for (int f = K::F0; f < K::NFIELD; ++f) EXPECT_EQ(b[f * NB], 0.0) << f;
}

// The stable-time-step bound: rate dt <= 1; smallest_stable_gmin inverts it.
TEST(Lubrication, StabilityRateAndSmallestGap)
{
  const double a = 2e-6, m = 7500 * 4.0 / 3 * PI * a * a * a, I = 0.4 * m * a * a;
  MR::LubricationSettings s = {1e-3, 0.5, 1e-3, true, true};
  MR::LubricationCoeffs c;
  MR::lubrication_coeffs(s, a, a, s.g_min, c);
  const double rate = MR::lubrication_rate(c, m, m, I, I);
  // normal squeeze dominates: c / m_eff with m_eff = m / 2
  EXPECT_NEAR(rate, c.cn * 2 / m, 1e-14 * rate);
  EXPECT_GT(1.0 / rate, 2e-10 * 10);  // water at the paper's step: far from the limit
  s.eta = 0.1;                         // oil: unstable at g_min 1e-3, dt 2e-10
  MR::lubrication_coeffs(s, a, a, s.g_min, c);
  EXPECT_GT(MR::lubrication_rate(c, m, m, I, I) * 2e-10, 1.0);
  const double gm = MR::smallest_stable_gmin(s, a, a, m, m, I, I, 2e-10);
  EXPECT_GT(gm, s.g_min);
  MR::LubricationSettings t = s;
  t.g_min = gm;
  MR::lubrication_coeffs(t, a, a, gm, c);
  EXPECT_LE(MR::lubrication_rate(c, m, m, I, I) * 2e-10, 1.0);
  t.g_min = gm * (1 - 1e-9);
  MR::lubrication_coeffs(t, a, a, t.g_min, c);
  EXPECT_GT(MR::lubrication_rate(c, m, m, I, I) * 2e-10, 1.0 - 1e-6);
}

// log_positive (the pair loop's vectorizable logarithm) against the x87 long-double log:
// within 1 ulp of the result over the reduced gaps a pair sees (1e-3 .. 1, densely, and
// min_gap values down to 1e-12) and over the whole normal range; exact where ln x is.
double ulp_error(double x)
{
  const long double ref = std::log(static_cast<long double>(x));
  const double got = MR::log_positive(x);
  const double r = static_cast<double>(ref);
  const double ulp = std::nextafter(std::fabs(r), INFINITY) - std::fabs(r);
  return static_cast<double>(std::fabs(static_cast<long double>(got) - ref) / ulp);
}

TEST(Lubrication, LogPositiveWithinOneUlp)
{
  double worst = 0.0;
  for (int k = 0; k <= 1000000; ++k) {  // [1e-3, 1], uniform in x
    const double x = 1e-3 + (1.0 - 1e-3) * k / 1e6;
    if (x == 1.0) continue;
    worst = std::max(worst, ulp_error(x));
  }
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> e(-1020.0, 1020.0), g(-12.0, 0.0);
  for (int k = 0; k < 200000; ++k) {  // log-uniform over the normal range, and 1e-12 .. 1
    worst = std::max(worst, ulp_error(std::pow(2.0, e(rng))));
    worst = std::max(worst, ulp_error(std::pow(10.0, g(rng))));
  }
  for (double x : {0.5, 0.70710678118654746, 0.70710678118654757, 1.4142135623730949,
                   1.4142135623730951, 1.0 - 1e-16, 1.0 + 2.2e-16, 2.2250738585072014e-308,
                   1.7976931348623157e308})
    worst = std::max(worst, ulp_error(x));
  EXPECT_LT(worst, 1.0);
  EXPECT_EQ(MR::log_positive(1.0), 0.0);
  for (int k = -1022; k <= 1023; ++k)  // ln 2^k = k ln 2, to the rounding of k ln 2
    EXPECT_LT(ulp_error(std::ldexp(1.0, k)), 1.0) << k;
}

// ---- the rigid-sphere stresslet (src_plugin/mr_stresslet.h) ----------------------------------
#include "mr_stresslet.h"

// S = (20/3) pi eta R^3 E: n S / (2 eta E) = (5/2) phi, Einstein's coefficient.
TEST(Stresslet, EinsteinCoefficientAndCouetteStrainRate)
{
  MR::CouetteFlow c = {-1e-5, 3e-5, {0.2, -0.1, 0.0}, {0.05, 0.3, 0.0}, 0.5};
  double E[6], S[6];
  MR::couette_strain_rate(c, E);
  const double L = 4e-5;
  EXPECT_NEAR(E[4], 0.5 * (0.05 - 0.2) / L, 1e-15 * std::fabs(E[4]));
  EXPECT_NEAR(E[5], 0.5 * (0.3 + 0.1) / L, 1e-15 * std::fabs(E[5]));
  for (int m = 0; m < 4; ++m) EXPECT_EQ(E[m], 0.0);
  const double R = 2e-6, phi = 0.28, n = phi / (4.0 / 3 * PI * R * R * R);
  MR::rigid_sphere_stresslet(ETA, R * R * R, E, S);
  for (int m = 4; m < 6; ++m) EXPECT_NEAR(n * S[m] / (2 * ETA * E[m]), 2.5 * phi, 1e-14);
}
