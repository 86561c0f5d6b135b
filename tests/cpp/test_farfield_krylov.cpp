// Unit tests of the far-field and Krylov kernels (mr_farfield.h, mr_krylov.h,
// mr_moment_jacobian.h; doc/far_field.md). References are computed here independently:
// numerical quadrature of the dipole field over the cap and over the film outside the
// cutoff sphere, dense Gaussian elimination, damped fixed-point iteration, finite
// differences.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <vector>

#include "mr_farfield.h"
#include "mr_krylov.h"
#include "mr_magnetization.h"
#include "mr_moment_jacobian.h"

namespace {

const double PI = 3.14159265358979323846;

// ---- adaptive Gauss-Legendre (10 points, interval halving) --------------------------
const double GX[5] = {0.1488743389816312, 0.4333953941292472, 0.6794095682990244,
                      0.8650633666889845, 0.9739065285171717};
const double GW[5] = {0.2955242247147529, 0.2692667193099963, 0.2190863625159820,
                      0.1494513491505806, 0.0666713443086881};

double gl10(const std::function<double(double)> &f, double a, double b)
{
  const double c = 0.5 * (a + b), h = 0.5 * (b - a);
  double s = 0.0;
  for (int k = 0; k < 5; ++k) s += GW[k] * (f(c - h * GX[k]) + f(c + h * GX[k]));
  return s * h;
}

double adapt(const std::function<double(double)> &f, double a, double b, double whole,
             double tol, int depth)
{
  const double c = 0.5 * (a + b);
  const double left = gl10(f, a, c), right = gl10(f, c, b);
  // the estimate floor (1e-15 of the value) stops where round-off dominates
  if (depth <= 0 || std::fabs(left + right - whole) <= std::fmax(tol, 1e-15 * std::fabs(whole)))
    return left + right;
  return adapt(f, a, c, left, 0.5 * tol, depth - 1) + adapt(f, c, b, right, 0.5 * tol, depth - 1);
}

double integrate(const std::function<double(double)> &f, double a, double b, double tol)
{
  return adapt(f, a, b, gl10(f, a, b), tol, 30);
}

// z field at the origin, per unit magnetization, of a z dipole density at (rho, zp)
// integrated over the azimuth: (3 zp^2 - r^2) / (4 pi r^5) * 2 pi rho.
double ring(double rho, double zp)
{
  const double r2 = rho * rho + zp * zp;
  return (3.0 * zp * zp - r2) / (4.0 * PI * r2 * r2 * std::sqrt(r2)) * 2.0 * PI * rho;
}

// The cap {zp > d, r < rc} of a sphere of radius rc at the origin, by quadrature.
double cap_numeric(double u, double rc)
{
  const double d = u * rc;
  return integrate(
      [&](double zp) {
        const double rmax = std::sqrt(std::fmax(rc * rc - zp * zp, 0.0));
        return integrate([&](double rho) { return ring(rho, zp); }, 0.0, rmax, 1e-12);
      },
      d, rc, 1e-11);
}

// The film [zlo, zhi] outside the sphere of radius rc around (0, 0, z), laterally
// infinite: rho from the sphere (or 0) to a finite radius by quadrature, the rest mapped
// by rho = rho1 / t.
double film_minus_sphere_numeric(double z, double zlo, double zhi, double rc)
{
  auto layer = [&](double zp) {
    const double h = zp - z;
    const double rmin = std::sqrt(std::fmax(rc * rc - h * h, 0.0));
    const double rho1 = rmin + 10.0 * rc;
    const double near = integrate([&](double rho) { return ring(rho, h); }, rmin, rho1, 1e-12);
    const double far = integrate(
        [&](double t) { return t > 0.0 ? ring(rho1 / t, h) * rho1 / (t * t) : 0.0; }, 0.0, 1.0,
        1e-12);
    return near + far;
  };
  // split at the sphere's poles, where the integrand's rho range changes form
  std::vector<double> cuts = {zlo};
  for (double c : {z - rc, z + rc})
    if (c > zlo && c < zhi) cuts.push_back(c);
  cuts.push_back(zhi);
  std::sort(cuts.begin(), cuts.end());
  double s = 0.0;
  for (size_t k = 0; k + 1 < cuts.size(); ++k) s += integrate(layer, cuts[k], cuts[k + 1], 1e-11);
  return s;
}

}  // namespace

// ============================================================================
// Far field
// ============================================================================

TEST(FarField, CapFormulaMatchesQuadrature)
{
  const double rc = 1.7;
  for (double u : {0.02, 0.1, 0.3, 0.5, 0.75, 0.9, 0.99}) {
    const double num = cap_numeric(u, rc);
    EXPECT_NEAR(MR::farfield_cap(u), num, 1e-8) << "u = " << u;
    // the brief's form, typed in again
    EXPECT_NEAR(num, (1.0 - u) / 2.0 - (1.0 - u * u * u) / 6.0, 1e-8) << "u = " << u;
  }
  EXPECT_EQ(MR::farfield_cap(1.0), 0.0);
  EXPECT_EQ(MR::farfield_cap(3.0), 0.0);
  EXPECT_NEAR(MR::farfield_cap(0.0), 1.0 / 3.0, 1e-15);  // centre on the cut plane
}

TEST(FarField, SphereInFilmLimits)
{
  const double rc = 1.0;
  // full sphere inside a thick film: the uniformly magnetized sphere's -Ms/3
  EXPECT_NEAR(MR::farfield_sphere_in_film(5.0, 0.0, 10.0, rc), -1.0 / 3.0, 1e-15);
  EXPECT_NEAR(MR::farfield_slab_coefficient(5.0, 0.0, 10.0, rc), -2.0 / 3.0, 1e-15);
  // touching a face (d = rc exactly): still the full sphere
  EXPECT_NEAR(MR::farfield_slab_coefficient(1.0, 0.0, 10.0, rc), -2.0 / 3.0, 1e-15);
  // centre on a face of a thick film: the half sphere -2Ms/3, coefficient -1/3
  EXPECT_NEAR(MR::farfield_sphere_in_film(0.0, 0.0, 10.0, rc), -2.0 / 3.0, 1e-15);
  EXPECT_NEAR(MR::farfield_slab_coefficient(10.0, 0.0, 10.0, rc), -1.0 / 3.0, 1e-15);
  // sphere much larger than the film: a thin disk, H_ts -> -Ms, the coefficient -> 0
  // as (t/rc) (3/4 - ...): t = 1e-4 rc in the middle
  const double t = 1e-4;
  EXPECT_NEAR(MR::farfield_sphere_in_film(0.5 * t, 0.0, t, rc), -1.0, 1e-4);
  EXPECT_NEAR(MR::farfield_slab_coefficient(0.5 * t, 0.0, t, rc), -0.5 * t, 1e-12);
  // continuous through d = rc and symmetric about the mid-plane
  const double a = MR::farfield_slab_coefficient(1.0 - 1e-9, 0.0, 10.0, rc);
  EXPECT_NEAR(a, -2.0 / 3.0, 1e-8);
  EXPECT_NEAR(MR::farfield_slab_coefficient(0.3, 0.0, 1.5, rc),
              MR::farfield_slab_coefficient(1.2, 0.0, 1.5, rc), 1e-15);
}

TEST(FarField, SlabTermMatchesQuadratureOfTheFilm)
{
  // The whole continuum term: the film outside the sphere, integrated numerically over
  // its (laterally infinite) volume, against -1 - H_ts; thick film, thin film (sphere
  // larger than the film, both caps), off-centre positions.
  struct Case { double z, zlo, zhi, rc; } cases[] = {
      {5.0, 0.0, 10.0, 1.0}, {0.4, 0.0, 10.0, 1.0}, {9.9, 0.0, 10.0, 1.0},
      {0.0, 0.0, 10.0, 1.0}, {0.5, 0.0, 1.0, 3.0},  {0.1, 0.0, 1.0, 3.0},
      {1.3, 0.0, 2.0, 1.1},  {0.7, 0.0, 2.0, 1.1}};
  for (const Case &c : cases) {
    const double num = film_minus_sphere_numeric(c.z, c.zlo, c.zhi, c.rc);
    EXPECT_NEAR(MR::farfield_slab_coefficient(c.z, c.zlo, c.zhi, c.rc), num, 1e-8)
        << "z " << c.z << " film [" << c.zlo << ", " << c.zhi << "] rc " << c.rc;
  }
}

TEST(FarField, AppliedHAndBAndMs)
{
  // interior: applied B -2Ms/3, applied H +Ms/3 (the slab's -Ms cancelled by the source)
  EXPECT_NEAR(MR::farfield_term(MR::APPLIED_B, 3.0, 5.0, 0.0, 10.0, 1.0), -2.0, 1e-14);
  EXPECT_NEAR(MR::farfield_term(MR::APPLIED_H, 3.0, 5.0, 0.0, 10.0, 1.0), 1.0, 1e-14);
  EXPECT_DOUBLE_EQ(MR::farfield_Ms(12.0, 2.0, 3.0, 1.0, 3.0), 1.0);
  EXPECT_TRUE(MR::farfield_inside(1.0, 1.0, 3.0));
  EXPECT_FALSE(MR::farfield_inside(3.0 + 1e-12, 1.0, 3.0));
}

TEST(FarField, AnnulusTail)
{
  // against quadrature of the two face sheets' fields outside rho
  const double zlo = 0.0, zhi = 2.0, z = 0.6;
  for (double rho : {0.1, 1.0, 5.0, 50.0}) {
    auto layer = [&](double zp) {
      const double h = zp - z, rho1 = rho + 100.0;
      return integrate([&](double r) { return ring(r, h); }, rho, rho1, 1e-12) +
             integrate([&](double t) { return t > 0 ? ring(rho1 / t, h) * rho1 / (t * t) : 0; },
                       0.0, 1.0, 1e-12);
    };
    const double num = integrate(layer, zlo, z, 1e-11) + integrate(layer, z, zhi, 1e-11);
    EXPECT_NEAR(MR::farfield_annulus_tail(z, zlo, zhi, rho), num, 1e-9) << rho;
  }
  EXPECT_NEAR(MR::farfield_annulus_tail(z, zlo, zhi, 0.0), -1.0, 1e-15);
}

// ============================================================================
// Krylov solvers
// ============================================================================

namespace {

typedef std::vector<double> Vec;

Vec dense_solve(std::vector<double> A, Vec b)
{
  const int n = (int)b.size();
  for (int c = 0; c < n; ++c) {
    int p = c;
    for (int r = c + 1; r < n; ++r)
      if (std::fabs(A[r * n + c]) > std::fabs(A[p * n + c])) p = r;
    for (int k = 0; k < n; ++k) std::swap(A[c * n + k], A[p * n + k]);
    std::swap(b[c], b[p]);
    for (int r = c + 1; r < n; ++r) {
      const double f = A[r * n + c] / A[c * n + c];
      for (int k = c; k < n; ++k) A[r * n + k] -= f * A[c * n + k];
      b[r] -= f * b[c];
    }
  }
  Vec x(n);
  for (int r = n - 1; r >= 0; --r) {
    double s = b[r];
    for (int k = r + 1; k < n; ++k) s -= A[r * n + k] * x[k];
    x[r] = s / A[r * n + r];
  }
  return x;
}

MR::LinearOperator matvec(const std::vector<double> &A, int n)
{
  return [&A, n](const Vec &x, Vec &y) {
    y.assign(n, 0.0);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) y[r] += A[r * n + c] * x[c];
  };
}

double max_rel(const Vec &a, const Vec &b)
{
  double d = 0.0, s = 0.0;
  for (size_t k = 0; k < a.size(); ++k) {
    d = std::fmax(d, std::fabs(a[k] - b[k]));
    s = std::fmax(s, std::fabs(b[k]));
  }
  return d / s;
}

// SPD: G^T G / n + 0.05 (eigenvalues 0.05 ... ~4: condition ~ 80, like 1/alpha - T of
// a suspension with demagnetization)
std::vector<double> random_spd(int n, std::mt19937 &gen)
{
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<double> G(n * n), A(n * n, 0.0);
  for (double &g : G) g = N(gen);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      double s = 0.0;
      for (int k = 0; k < n; ++k) s += G[k * n + r] * G[k * n + c];
      A[r * n + c] = s / n + (r == c ? 0.05 : 0.0);
    }
  return A;
}

const MR::DotProduct DOT = MR::serial_dot;

}  // namespace

TEST(Krylov, CGMatchesDenseSolve)
{
  std::mt19937 gen(11);
  const int n = 60;
  const std::vector<double> A = random_spd(n, gen);
  std::normal_distribution<double> N(0.0, 1.0);
  Vec b(n);
  for (double &v : b) v = N(gen);
  const Vec ref = dense_solve(A, b);
  Vec x(n, 0.0);
  const MR::KrylovResult r = MR::conjugate_gradient(matvec(A, n), b, x, 1e-13, 2000, DOT);
  EXPECT_TRUE(r.converged);
  EXPECT_FALSE(r.breakdown);
  EXPECT_LE(r.residual, 1e-13);
  EXPECT_LT(max_rel(x, ref), 1e-10);
  // Krylov, not steepest descent: about n applications (finite termination; steepest
  // descent needs ~ cond/2 ln(1e13) ~ 1200 here)
  EXPECT_LE(r.applications, 80);
  // preconditioned by the diagonal: same answer
  Vec inv(n), x2(n, 0.0);
  for (int k = 0; k < n; ++k) inv[k] = 1.0 / A[k * n + k];
  const MR::KrylovResult r2 = MR::conjugate_gradient(matvec(A, n), b, x2, 1e-13, 2000, DOT, &inv);
  EXPECT_TRUE(r2.converged);
  EXPECT_LT(max_rel(x2, ref), 1e-10);
}

TEST(Krylov, CGReportsIndefinite)
{
  const int n = 3;
  const std::vector<double> A = {2, 0, 0, 0, -1, 0, 0, 0, 1};
  Vec b = {0.0, 1.0, 0.0}, x(3, 0.0);
  const MR::KrylovResult r = MR::conjugate_gradient(matvec(A, n), b, x, 1e-12, 100, DOT);
  EXPECT_TRUE(r.breakdown);
  EXPECT_FALSE(r.converged);
}

TEST(Krylov, GMRESMatchesDenseSolveNonsymmetric)
{
  std::mt19937 gen(5);
  std::normal_distribution<double> N(0.0, 1.0);
  const int n = 80;
  // the structure of the far-field system: SPD plus a rank-1 coupling w 1^T
  std::vector<double> A = random_spd(n, gen);
  Vec w(n);
  for (double &v : w) v = 0.02 * N(gen);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) A[r * n + c] += w[r] + 0.05 * N(gen) / std::sqrt((double)n);
  Vec b(n);
  for (double &v : b) v = N(gen);
  const Vec ref = dense_solve(A, b);
  for (int restart : {n, 30, 10}) {
    Vec x(n, 0.0);
    const MR::KrylovResult r = MR::gmres(matvec(A, n), b, x, restart, 1e-13, 20000, DOT);
    EXPECT_TRUE(r.converged) << restart << " residual " << r.residual;
    EXPECT_LT(max_rel(x, ref), 1e-10) << restart;
    // the true residual, recomputed here
    Vec Ax;
    matvec(A, n)(x, Ax);
    double rr = 0.0, bb = 0.0;
    for (int k = 0; k < n; ++k) {
      rr += (b[k] - Ax[k]) * (b[k] - Ax[k]);
      bb += b[k] * b[k];
    }
    EXPECT_LT(std::sqrt(rr / bb), 1e-12) << restart;
  }
  // without restarts GMRES ends within n applications (exact arithmetic: n)
  Vec x(n, 0.0);
  const MR::KrylovResult r = MR::gmres(matvec(A, n), b, x, n, 1e-10, 20000, DOT);
  EXPECT_LE(r.applications, n + 1);
  // right diagonal preconditioning: same answer, monitored residual is the true one
  Vec inv(n), x2(n, 0.0);
  for (int k = 0; k < n; ++k) inv[k] = 1.0 / A[k * n + k];
  const MR::KrylovResult r2 = MR::gmres(matvec(A, n), b, x2, 20, 1e-13, 20000, DOT, &inv);
  EXPECT_TRUE(r2.converged);
  EXPECT_LT(max_rel(x2, ref), 1e-10);
}

TEST(Krylov, WarmStartNeedsFewerApplications)
{
  std::mt19937 gen(3);
  std::normal_distribution<double> N(0.0, 1.0);
  const int n = 60;
  const std::vector<double> A = random_spd(n, gen);
  Vec b(n);
  for (double &v : b) v = N(gen);
  Vec x(n, 0.0);
  const MR::KrylovResult cold = MR::conjugate_gradient(matvec(A, n), b, x, 1e-10, 2000, DOT);
  // the next "step": the right-hand side moves by 1e-4
  for (double &v : b) v *= 1.0 + 1e-4 * N(gen);
  Vec xc(n, 0.0), xw = x;
  const MR::KrylovResult rc = MR::conjugate_gradient(matvec(A, n), b, xc, 1e-10, 2000, DOT);
  const MR::KrylovResult rw = MR::conjugate_gradient(matvec(A, n), b, xw, 1e-10, 2000, DOT);
  EXPECT_TRUE(cold.converged && rc.converged && rw.converged);
  EXPECT_LT(rw.applications, 0.8 * rc.applications) << rw.applications << " " << rc.applications;
  EXPECT_LT(max_rel(xw, xc), 1e-8);
  Vec gc(n, 0.0), gw = x;
  const MR::KrylovResult sc = MR::gmres(matvec(A, n), b, gc, 20, 1e-10, 2000, DOT);
  const MR::KrylovResult sw = MR::gmres(matvec(A, n), b, gw, 20, 1e-10, 2000, DOT);
  EXPECT_LT(sw.applications, 0.8 * sc.applications) << sw.applications << " " << sc.applications;
  // a converged start costs one application
  Vec again = xw;
  const MR::KrylovResult one = MR::gmres(matvec(A, n), b, again, 20, 1e-10, 2000, DOT);
  EXPECT_EQ(one.applications, 1);
  EXPECT_TRUE(one.converged);
}

TEST(Krylov, ZeroRightHandSide)
{
  const std::vector<double> A = {1, 0, 0, 1};
  Vec b = {0.0, 0.0}, x = {3.0, 4.0};
  EXPECT_TRUE(MR::gmres(matvec(A, 2), b, x, 5, 1e-12, 10, DOT).converged);
  EXPECT_EQ(x[0], 0.0);
}

// ============================================================================
// Nonlinear: the moment Jacobian and Newton-Krylov
// ============================================================================

TEST(MomentJacobian, MatchesFiniteDifferences)
{
  for (bool demag : {false, true}) {
    for (const MR::MagnetizationCurve &c :
         {MR::MagnetizationCurve::three_domain(), MR::MagnetizationCurve::linear(4.0)}) {
      for (double scale : {10.0, 150.0, 5e3, 2e5}) {
        const double H[3] = {0.3 * scale, -0.2 * scale, scale}, R = 2e-6;
        double m[3], J[9];
        MR::moment_and_jacobian(c, demag, R, H, m, J);
        const double V = 4.0 / 3.0 * PI * R * R * R, h = std::sqrt(H[0] * H[0] + H[1] * H[1] +
                                                                   H[2] * H[2]);
        const double M = demag ? MR::solve_demag(c, h) : c.M(h);
        for (int a = 0; a < 3; ++a) EXPECT_NEAR(m[a], V * M * H[a] / h, 1e-14 * V * M);
        for (int b = 0; b < 3; ++b) {
          double Hp[3] = {H[0], H[1], H[2]}, Hm[3] = {H[0], H[1], H[2]}, mp[3], mm[3], Jd[9];
          const double eps = 1e-6 * h;
          Hp[b] += eps;
          Hm[b] -= eps;
          MR::moment_and_jacobian(c, demag, R, Hp, mp, Jd);
          MR::moment_and_jacobian(c, demag, R, Hm, mm, Jd);
          for (int a = 0; a < 3; ++a)
            EXPECT_NEAR(J[3 * a + b], (mp[a] - mm[a]) / (2 * eps), 1e-5 * V * (M / h + 1.0))
                << "demag " << demag << " H " << h << " a " << a << " b " << b;
        }
      }
    }
  }
}

// With the previous M as the demag solve's start (Mlast): the same moment and Jacobian,
// and Mlast becomes this evaluation's M
TEST(MomentJacobian, StartingFromThePreviousMagnetizationChangesNothing)
{
  const MR::MagnetizationCurve c = MR::MagnetizationCurve::three_domain();
  const double R = 2e-6, V = 4.0 / 3.0 * PI * R * R * R;
  for (double scale : {150.0, 7958.0, 2e5}) {
    const double H[3] = {0.3 * scale, -0.2 * scale, scale};
    double m0[3], J0[9], m1[3], J1[9];
    MR::moment_and_jacobian(c, true, R, H, m0, J0);
    const double M0 = std::sqrt(m0[0] * m0[0] + m0[1] * m0[1] + m0[2] * m0[2]) / V;
    double Mlast = 1.001 * M0;
    MR::moment_and_jacobian(c, true, R, H, m1, J1, &Mlast);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(m1[a], m0[a], 1e-13 * V * M0) << scale;
    for (int a = 0; a < 9; ++a) EXPECT_NEAR(J1[a], J0[a], 1e-11 * std::fabs(J0[8])) << scale;
    EXPECT_NEAR(Mlast, M0, 1e-13 * M0);
    const double H0[3] = {0.0, 0.0, 0.0};
    MR::moment_and_jacobian(c, true, R, H0, m1, J1, &Mlast);
    EXPECT_EQ(Mlast, 0.0);
  }
}

namespace {

// A frozen cluster: n spheres of radius R on a jittered chain lattice, the dipole tensor
// T (A/m per A m^2) within all pairs, written here from the closed form.
struct Cluster {
  int n;
  double R;
  std::vector<double> T;  // 3n x 3n
};

Cluster make_cluster(int nchain, int per_chain, double R, unsigned seed)
{
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(-0.05, 0.05);
  std::vector<double> x;
  for (int c = 0; c < nchain; ++c)
    for (int k = 0; k < per_chain; ++k) {
      x.push_back((3.0 * c + U(gen)) * R);
      x.push_back((0.5 * (c % 2) + U(gen)) * R);
      x.push_back((2.02 * k + U(gen)) * R);
    }
  Cluster cl;
  cl.n = nchain * per_chain;
  cl.R = R;
  const int n3 = 3 * cl.n;
  cl.T.assign(n3 * n3, 0.0);
  for (int i = 0; i < cl.n; ++i)
    for (int j = 0; j < cl.n; ++j) {
      if (i == j) continue;
      double d[3], r2 = 0.0;
      for (int a = 0; a < 3; ++a) {
        d[a] = x[3 * i + a] - x[3 * j + a];
        r2 += d[a] * d[a];
      }
      const double r = std::sqrt(r2);
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          cl.T[(3 * i + a) * n3 + 3 * j + b] =
              (3.0 * d[a] * d[b] / r2 - (a == b ? 1.0 : 0.0)) / (4.0 * PI * r * r2);
    }
  return cl;
}

}  // namespace

TEST(NewtonKrylov, ThreeDomainDemagMatchesFixedPoint)
{
  const Cluster cl = make_cluster(4, 5, 2e-6, 9);
  const int n3 = 3 * cl.n;
  const MR::MagnetizationCurve curve = MR::MagnetizationCurve::three_domain();
  for (double Hz : {7957.747, 1.6e5}) {
    Vec H0(n3, 0.0);
    for (int i = 0; i < cl.n; ++i) {
      H0[3 * i] = 0.1 * Hz;
      H0[3 * i + 2] = Hz;
    }
    int evaluations = 0;
    const MR::LinearOperator Top = [&](const Vec &v, Vec &y) {
      ++evaluations;
      matvec(cl.T, n3)(v, y);
    };
    const MR::MomentCurve g = [&](int, const double *H, double *m, double *J) {
      MR::moment_and_jacobian(curve, true, cl.R, H, m, J);
    };
    // reference: damped fixed point m <- (1-w) m + w g(H0 + T m) to 1e-14
    Vec ref(n3, 0.0), H(n3), J(9);
    for (int it = 0; it < 20000; ++it) {
      matvec(cl.T, n3)(ref, H);
      double dmax = 0.0, mmax = 0.0;
      for (int i = 0; i < cl.n; ++i) {
        double Hi[3], mi[3];
        for (int a = 0; a < 3; ++a) Hi[a] = H0[3 * i + a] + H[3 * i + a];
        MR::moment_and_jacobian(curve, true, cl.R, Hi, mi, &J[0]);
        for (int a = 0; a < 3; ++a) {
          const double nw = 0.5 * ref[3 * i + a] + 0.5 * mi[a];
          dmax = std::fmax(dmax, std::fabs(nw - ref[3 * i + a]));
          mmax = std::fmax(mmax, std::fabs(nw));
          ref[3 * i + a] = nw;
        }
      }
      if (dmax <= 1e-15 * mmax) break;
    }
    Vec m(n3, 0.0);
    const MR::NewtonKrylovResult r = MR::newton_krylov(Top, H0, g, m, 1e-12, 400, 30, DOT);
    EXPECT_TRUE(r.converged) << "H " << Hz << " residual " << r.residual;
    EXPECT_EQ(r.applications, evaluations);
    EXPECT_LT(max_rel(m, ref), 1e-10) << "H " << Hz;
    EXPECT_LT(r.applications, 60) << "H " << Hz;
    // warm start from the solution of a slightly different field: few evaluations
    Vec H1 = H0;
    for (double &v : H1) v *= 1.001;
    evaluations = 0;
    const MR::NewtonKrylovResult w = MR::newton_krylov(Top, H1, g, m, 1e-6, 400, 30, DOT);
    EXPECT_TRUE(w.converged);
    std::printf("newton_krylov H %.0f A/m: cold %d evaluations (%d Newton steps) to 1e-12, "
                "warm (field +0.1 %%) %d to 1e-6\n", Hz, r.applications, r.newton_steps,
                w.applications);
    EXPECT_LE(w.applications, 6) << "H " << Hz;
    // a converged start: one evaluation
    const MR::NewtonKrylovResult again = MR::newton_krylov(Top, H1, g, m, 1e-6, 400, 30, DOT);
    EXPECT_EQ(again.applications, 1) << "start residual " << w.residual << " -> " << again.residual;
    // the vectors kept in a work struct, used by a solve of another size in between: the
    // same iterates bit for bit
    MR::NewtonKrylovWork work;
    Vec small(6, 0.0), Hs(H0.begin(), H0.begin() + 6);
    const MR::LinearOperator Tsmall = [](const Vec &v, Vec &y) { y.assign(v.size(), 0.0); };
    MR::newton_krylov(Tsmall, Hs, g, small, 1e-12, 400, 30, DOT, &work);
    Vec mw(n3, 0.0), mo(n3, 0.0);
    for (int pass = 0; pass < 2; ++pass) {
      const MR::NewtonKrylovResult a = MR::newton_krylov(Top, H0, g, mw, 1e-12, 400, 30, DOT,
                                                         &work);
      const MR::NewtonKrylovResult b = MR::newton_krylov(Top, H0, g, mo, 1e-12, 400, 30, DOT);
      EXPECT_EQ(a.applications, b.applications);
      EXPECT_EQ(mw, mo);
      for (double &v : mw) v *= 0.99;  // another start for the second pass
      mo = mw;
    }
  }
}

TEST(NewtonKrylov, LinearCurveMatchesDenseSolve)
{
  // linear M = chi_eff H: each Newton step is one inexact GMRES solve of the linear system
  const Cluster cl = make_cluster(3, 4, 2e-6, 4);
  const int n3 = 3 * cl.n;
  const MR::MagnetizationCurve curve = MR::MagnetizationCurve::linear(1000.0);
  Vec H0(n3, 0.0);
  for (int i = 0; i < cl.n; ++i) H0[3 * i + 2] = 1e4;
  const MR::MomentCurve g = [&](int, const double *H, double *m, double *J) {
    MR::moment_and_jacobian(curve, true, cl.R, H, m, J);
  };
  // dense reference: (1/alpha - T) m = H0
  const double alpha = 1000.0 / (1.0 + 1000.0 / 3.0) * 4.0 / 3.0 * PI * std::pow(cl.R, 3);
  std::vector<double> A(n3 * n3);
  for (int k = 0; k < n3 * n3; ++k) A[k] = -cl.T[k];
  for (int k = 0; k < n3; ++k) A[k * n3 + k] += 1.0 / alpha;
  const Vec ref = dense_solve(A, H0);
  Vec m(n3, 0.0);
  const MR::NewtonKrylovResult r =
      MR::newton_krylov(matvec(cl.T, n3), H0, g, m, 1e-11, 400, 60, DOT);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(max_rel(m, ref), 1e-10);
  EXPECT_LE(r.newton_steps, 6);
  // CG on the symmetric system gives the same moments
  Vec mc(n3, 0.0);
  const MR::KrylovResult c = MR::conjugate_gradient(matvec(A, n3), H0, mc, 1e-13, 1000, DOT);
  EXPECT_TRUE(c.converged);
  EXPECT_LT(max_rel(mc, ref), 1e-10);
}

// ============================================================================
// A film: 200 spheres at phi 0.2, laterally periodic, truncated sum + far-field term
// ============================================================================

namespace {

struct Film {
  int n;
  double R, L, Lz, rc;
  std::vector<double> x;  // 3n
};

// random sequential addition, centres in [R, Lz - R], minimum image in x and y
Film make_film(int n, double phi, double Lz, unsigned seed)
{
  Film f;
  f.n = n;
  f.R = 2e-6;
  f.Lz = Lz;
  f.rc = 6.0 * f.R;
  f.L = std::sqrt(n * 4.0 / 3.0 * PI * f.R * f.R * f.R / (phi * Lz));
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  while ((int)f.x.size() < 3 * n) {
    const double p[3] = {U(gen) * f.L, U(gen) * f.L, f.R + U(gen) * (Lz - 2 * f.R)};
    bool ok = true;
    for (size_t j = 0; ok && j < f.x.size(); j += 3) {
      double d[3] = {p[0] - f.x[j], p[1] - f.x[j + 1], p[2] - f.x[j + 2]};
      for (int a = 0; a < 2; ++a) d[a] -= f.L * std::round(d[a] / f.L);
      ok = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] >= 4.0 * f.R * f.R;
    }
    if (ok) f.x.insert(f.x.end(), p, p + 3);
  }
  return f;
}

// T (3n x 3n): the dipole sum within rc over the lateral images, plus (slab) the far-field
// term Ms c(z_i) along z with Ms = sum m_z / (L^2 Lz) (applied B, the film [0, Lz]).
std::vector<double> film_matrix(const Film &f, bool slab)
{
  const int n3 = 3 * f.n;
  std::vector<double> T(n3 * n3, 0.0);
  for (int i = 0; i < f.n; ++i)
    for (int j = 0; j < f.n; ++j)
      for (int sx = -1; sx <= 1; ++sx)
        for (int sy = -1; sy <= 1; ++sy) {
          if (i == j && sx == 0 && sy == 0) continue;
          const double d[3] = {f.x[3 * i] - f.x[3 * j] - sx * f.L,
                               f.x[3 * i + 1] - f.x[3 * j + 1] - sy * f.L,
                               f.x[3 * i + 2] - f.x[3 * j + 2]};
          const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
          if (r2 >= f.rc * f.rc) continue;
          const double r = std::sqrt(r2);
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
              T[(3 * i + a) * n3 + 3 * j + b] +=
                  (3.0 * d[a] * d[b] / r2 - (a == b ? 1.0 : 0.0)) / (4.0 * PI * r * r2);
        }
  if (slab) {
    const double vol = f.L * f.L * f.Lz;
    for (int i = 0; i < f.n; ++i) {
      const double c = MR::farfield_term(MR::APPLIED_B, 1.0 / vol, f.x[3 * i + 2], 0.0, f.Lz,
                                         f.rc);
      for (int j = 0; j < f.n; ++j) T[(3 * i + 2) * n3 + 3 * j + 2] += c;
    }
  }
  return T;
}

}  // namespace

TEST(FilmSolve, LinearGMRESandCGMatchDense)
{
  const Film f = make_film(200, 0.2, 16e-6, 1);
  const int n3 = 3 * f.n;
  const double chi = 1000.0, alpha = chi / (1.0 + chi / 3.0) * 4.0 / 3.0 * PI * std::pow(f.R, 3);
  Vec H0(n3, 0.0), inv(n3, alpha);
  for (int i = 0; i < f.n; ++i) H0[3 * i + 2] = 1e4;
  for (bool slab : {false, true}) {
    const std::vector<double> T = film_matrix(f, slab);
    std::vector<double> A(n3 * n3);
    for (int k = 0; k < n3 * n3; ++k) A[k] = -T[k];
    for (int k = 0; k < n3; ++k) A[k * n3 + k] += 1.0 / alpha;
    const Vec ref = dense_solve(A, H0);
    Vec m(n3, 0.0);
    const MR::KrylovResult g = MR::gmres(matvec(A, n3), H0, m, 30, 1e-12, 1000, DOT, &inv);
    EXPECT_TRUE(g.converged);
    EXPECT_LT(max_rel(m, ref), 1e-10) << "slab " << slab;
    Vec m6(n3, 0.0);
    const MR::KrylovResult g6 = MR::gmres(matvec(A, n3), H0, m6, 30, 1e-6, 1000, DOT, &inv);
    std::printf("film 200 spheres linear chi_eff 2.99, slab %d: GMRES %d applications to 1e-12, "
                "%d to 1e-6", slab, g.applications, g6.applications);
    EXPECT_LE(g6.applications, 40);
    if (!slab) {  // symmetric: CG
      Vec mc(n3, 0.0);
      const MR::KrylovResult c =
          MR::conjugate_gradient(matvec(A, n3), H0, mc, 1e-12, 1000, DOT, &inv);
      EXPECT_TRUE(c.converged);
      EXPECT_LT(max_rel(mc, ref), 1e-10);
      std::printf(", CG %d", c.applications);
    }
    std::printf("\n");
  }
}

TEST(FilmSolve, NewtonKrylovThreeDomainDemagColdAndWarm)
{
  Film f = make_film(200, 0.2, 16e-6, 2);
  const int n3 = 3 * f.n;
  const MR::MagnetizationCurve curve = MR::MagnetizationCurve::three_domain();
  const MR::MomentCurve g = [&](int, const double *H, double *m, double *J) {
    MR::moment_and_jacobian(curve, true, f.R, H, m, J);
  };
  for (double Hz : {7957.747, 8e5}) {
    Vec H0(n3, 0.0);
    for (int i = 0; i < f.n; ++i) H0[3 * i + 2] = Hz;
    std::vector<double> T = film_matrix(f, true);
    Vec m(n3, 0.0);
    const MR::NewtonKrylovResult cold = MR::newton_krylov(matvec(T, n3), H0, g, m, 1e-6, 400,
                                                          30, DOT);
    EXPECT_TRUE(cold.converged) << Hz;
    EXPECT_LE(cold.applications, 40) << Hz;
    // the relaxed Jacobi sweeps of solver jacobi (w = 0.5, largest change relative to the
    // largest moment < 1e-6) from the same start, for comparison, and the same moments
    Vec mj(n3, 0.0), Hj(n3), J(9);
    int sweeps = 0;
    for (; sweeps < 2000; ++sweeps) {
      matvec(T, n3)(mj, Hj);
      double dmax = 0.0, mmax = 0.0;
      for (int i = 0; i < f.n; ++i) {
        double Hi[3], mi[3];
        for (int a = 0; a < 3; ++a) Hi[a] = H0[3 * i + a] + Hj[3 * i + a];
        MR::moment_and_jacobian(curve, true, f.R, Hi, mi, &J[0]);
        double d2 = 0.0, m2 = 0.0;
        for (int a = 0; a < 3; ++a) {
          d2 += (mi[a] - mj[3 * i + a]) * (mi[a] - mj[3 * i + a]);
          m2 += mi[a] * mi[a];
          mj[3 * i + a] += 0.5 * (mi[a] - mj[3 * i + a]);
        }
        dmax = std::fmax(dmax, std::sqrt(d2));
        mmax = std::fmax(mmax, std::sqrt(m2));
      }
      if (dmax < 1e-6 * mmax) break;
    }
    EXPECT_LT(max_rel(m, mj), 1e-4) << Hz;
    std::printf("film 200 spheres three_domain demag H %.0f A/m: Jacobi w 0.5 %d sweeps from "
                "zero to 1e-6\n", Hz, sweeps + 1);
    // ten "steps": every sphere moves by delta R in a random direction, delta 1e-5 (about
    // the motion of a few MD steps of the shear cell: 0.1 m/s x 1e-10 s = 5e-6 R per step)
    // and 1e-3
    for (double delta : {1e-5, 1e-3}) {
      Film moved = f;
      Vec mw = m;
      std::mt19937 gen(7);
      std::normal_distribution<double> N(0.0, delta * f.R / std::sqrt(3.0));
      int total = 0;
      for (int step = 0; step < 10; ++step) {
        for (double &v : moved.x) v += N(gen);
        T = film_matrix(moved, true);
        const MR::NewtonKrylovResult w =
            MR::newton_krylov(matvec(T, n3), H0, g, mw, 1e-6, 400, 30, DOT);
        EXPECT_TRUE(w.converged);
        total += w.applications;
      }
      std::printf("film 200 spheres three_domain demag H %.0f A/m, slab: cold %d evaluations "
                  "(%d Newton steps) to 1e-6; warm, moves of %.0e R: %.1f per step\n", Hz,
                  cold.applications, cold.newton_steps, delta, total / 10.0);
      EXPECT_LE(total, delta < 1e-4 ? 50 : 80) << Hz << " " << delta;
    }
  }
}
