/* liggghts-mr numerical kernel: Krylov solvers for the self-consistent moments of
   fix mr/magnetize mode local (doc/far_field.md, "Solvers").
   Linear model: m_i = alpha_i H_i, H = H0 + T m (T: the truncated dipole sum plus the
   far-field term), i.e. A m = H0 with A = diag(1/alpha) - T. Without the far field A is
   symmetric (CG; positive definite unless the point dipoles polarize without bound);
   the far-field term couples every moment to the film's mean, A is then nonsymmetric
   (GMRES). Nonlinear curves: Newton-Krylov on m = g(H0 + T m).
   The operator and the dot product are callbacks: a parallel caller applies T with its
   ghost communication and sums the dot products over all ranks, so the iterates do not
   depend on the rank count beyond round-off. Every count below is of applications of
   the operator = field evaluations. No LIGGGHTS. */

#ifndef MR_KRYLOV_H
#define MR_KRYLOV_H

#include <cmath>
#include <functional>
#include <vector>

namespace MR {

typedef std::vector<double> Vec;
typedef std::function<void(const Vec &x, Vec &y)> LinearOperator;      // y = A x
typedef std::function<double(const Vec &a, const Vec &b)> DotProduct;  // global a . b

inline double serial_dot(const Vec &a, const Vec &b)
{
  double s = 0.0;
  for (size_t k = 0; k < a.size(); ++k) s += a[k] * b[k];
  return s;
}

struct KrylovResult {
  int applications;  // operator applications (field evaluations)
  double residual;   // |b - A x| / |b| (2-norm) at return
  bool converged;    // residual <= tol
  bool breakdown;    // CG: p.Ap <= 0 (A not positive definite); GMRES: never set
  KrylovResult() : applications(0), residual(0.0), converged(false), breakdown(false) {}
};

// Shared start of the solvers: sizes x to b and returns |b|; b = 0 gives x = 0, converged.
inline double krylov_start(const Vec &b, Vec &x, const DotProduct &dot, KrylovResult &res)
{
  x.resize(b.size(), 0.0);
  const double bnorm = std::sqrt(dot(b, b));
  if (bnorm == 0.0) {
    x.assign(b.size(), 0.0);
    res.converged = true;
  }
  return bnorm;
}

// Preconditioned CG for symmetric positive definite A: A x = b from the start x
// (warm start; x = 0 costs no application). inv_diag: diagonal preconditioner
// (nullptr or empty: none). Stops at |r| <= tol |b| or after max_apply applications.
inline KrylovResult conjugate_gradient(const LinearOperator &A, const Vec &b, Vec &x,
                                       double tol, int max_apply, const DotProduct &dot,
                                       const Vec *inv_diag = nullptr)
{
  KrylovResult res;
  const size_t n = b.size();
  const bool pre = inv_diag && !inv_diag->empty();
  const double bnorm = krylov_start(b, x, dot, res);
  if (res.converged) return res;
  Vec r(b), z(n), p(n), Ap(n);
  if (dot(x, x) != 0.0) {
    A(x, Ap);
    ++res.applications;
    for (size_t k = 0; k < n; ++k) r[k] = b[k] - Ap[k];
  }
  double rnorm = std::sqrt(dot(r, r));
  res.residual = rnorm / bnorm;
  if (res.residual <= tol) {
    res.converged = true;
    return res;
  }
  for (size_t k = 0; k < n; ++k) z[k] = pre ? (*inv_diag)[k] * r[k] : r[k];
  p = z;
  double rz = dot(r, z);
  while (res.applications < max_apply) {
    A(p, Ap);
    ++res.applications;
    const double pAp = dot(p, Ap);
    if (!(pAp > 0.0)) {
      res.breakdown = true;
      break;
    }
    const double alpha = rz / pAp;
    for (size_t k = 0; k < n; ++k) {
      x[k] += alpha * p[k];
      r[k] -= alpha * Ap[k];
    }
    rnorm = std::sqrt(dot(r, r));
    res.residual = rnorm / bnorm;
    if (res.residual <= tol) {
      res.converged = true;
      break;
    }
    for (size_t k = 0; k < n; ++k) z[k] = pre ? (*inv_diag)[k] * r[k] : r[k];
    const double rz_new = dot(r, z);
    const double beta = rz_new / rz;
    rz = rz_new;
    for (size_t k = 0; k < n; ++k) p[k] = z[k] + beta * p[k];
  }
  return res;
}

// One GMRES cycle: at most k Arnoldi steps on A x = r0 from x = 0, right-preconditioned
// by inv_diag (may be null), modified Gram-Schmidt with Givens rotations. beta = |r0|;
// stops when the estimated residual is <= target (absolute) or after max_apply
// applications. The correction is x = sum_i y[i] P V[i] (P = diag(inv_diag)); V receives
// the basis, so a caller that recorded A's images of the P V[i] can combine them too.
struct GmresCycle {
  int steps;             // Arnoldi steps = applications of A
  double residual_norm;  // estimated |r0 - A x|
  std::vector<double> y;
};

inline GmresCycle gmres_cycle(const LinearOperator &A, const Vec &r0, double beta, int k,
                              double target, int max_apply, const DotProduct &dot,
                              const Vec *inv_diag, std::vector<Vec> &V, Vec *wz = nullptr)
{
  GmresCycle cyc;
  cyc.steps = 0;
  cyc.residual_norm = beta;
  const size_t n = r0.size();
  const bool pre = inv_diag && !inv_diag->empty();
  if (k < 1) k = 1;
  // the basis grows with the steps taken (a warm-started solve takes one or two of k)
  if (V.empty()) V.resize(1);
  for (Vec &v : V) v.resize(n);
  if (!(beta > 0.0) || max_apply < 1) return cyc;
  std::vector<double> H((k + 1) * k, 0.0), cs(k), sn(k), g(k + 1, 0.0);
  Vec w_own, z_own;  // the caller's (wz: two vectors kept between calls) or these
  Vec &w = wz ? wz[0] : w_own, &z = wz ? wz[1] : z_own;
  w.resize(n), z.resize(n);
  for (size_t q = 0; q < n; ++q) V[0][q] = r0[q] / beta;
  g[0] = beta;
  int j = 0;
  while (j < k && j < max_apply) {
    for (size_t q = 0; q < n; ++q) z[q] = pre ? (*inv_diag)[q] * V[j][q] : V[j][q];
    A(z, w);
    for (int i = 0; i <= j; ++i) {
      const double h = dot(w, V[i]);
      H[i * k + j] = h;
      for (size_t q = 0; q < n; ++q) w[q] -= h * V[i][q];
    }
    const double hn = std::sqrt(dot(w, w));
    if ((int)V.size() < j + 2) V.push_back(Vec(n, 0.0));
    if (hn > 0.0)
      for (size_t q = 0; q < n; ++q) V[j + 1][q] = w[q] / hn;
    for (int i = 0; i < j; ++i) {  // the earlier rotations on the new column
      const double a = H[i * k + j], c = H[(i + 1) * k + j];
      H[i * k + j] = cs[i] * a + sn[i] * c;
      H[(i + 1) * k + j] = -sn[i] * a + cs[i] * c;
    }
    const double a = H[j * k + j];
    const double d = std::sqrt(a * a + hn * hn);
    cs[j] = d > 0.0 ? a / d : 1.0;
    sn[j] = d > 0.0 ? hn / d : 0.0;
    H[j * k + j] = d;
    g[j + 1] = -sn[j] * g[j];
    g[j] = cs[j] * g[j];
    ++j;
    cyc.residual_norm = std::fabs(g[j]);
    if (cyc.residual_norm <= target || hn == 0.0) break;
  }
  cyc.steps = j;
  cyc.y.assign(j, 0.0);  // back substitution, H upper triangular j x j
  for (int i = j - 1; i >= 0; --i) {
    double s = g[i];
    for (int l = i + 1; l < j; ++l) s -= H[i * k + l] * cyc.y[l];
    cyc.y[i] = H[i * k + i] != 0.0 ? s / H[i * k + i] : 0.0;
  }
  return cyc;
}

// Restarted GMRES(restart): A x = b from the start x (warm start; x = 0 costs no
// application); right preconditioning by inv_diag keeps the monitored residual the true
// one; every restart recomputes the true residual (one application).
inline KrylovResult gmres(const LinearOperator &A, const Vec &b, Vec &x, int restart,
                          double tol, int max_apply, const DotProduct &dot,
                          const Vec *inv_diag = nullptr)
{
  KrylovResult res;
  const size_t n = b.size();
  const bool pre = inv_diag && !inv_diag->empty();
  const double bnorm = krylov_start(b, x, dot, res);
  if (res.converged) return res;
  Vec r(b), w(n);
  std::vector<Vec> V;
  bool zero_start = dot(x, x) == 0.0;
  for (;;) {
    if (!zero_start) {
      if (res.applications >= max_apply) break;
      A(x, w);
      ++res.applications;
      for (size_t q = 0; q < n; ++q) r[q] = b[q] - w[q];
    }
    zero_start = false;
    const double beta = std::sqrt(dot(r, r));
    res.residual = beta / bnorm;
    if (res.residual <= tol) {
      res.converged = true;
      return res;
    }
    if (res.applications >= max_apply) break;
    const GmresCycle cyc = gmres_cycle(A, r, beta, restart, tol * bnorm,
                                       max_apply - res.applications, dot, inv_diag, V);
    res.applications += cyc.steps;
    for (int i = 0; i < cyc.steps; ++i)
      for (size_t q = 0; q < n; ++q) x[q] += cyc.y[i] * (pre ? (*inv_diag)[q] * V[i][q] : V[i][q]);
    res.residual = cyc.residual_norm / bnorm;
    if (res.residual <= tol) {
      res.converged = true;
      return res;
    }
  }
  return res;
}

// The per-particle curve of the nonlinear solve: the moment m (3) of particle i in the
// field H (3) and its Jacobian J = dm/dH (3 x 3, row major).
typedef std::function<void(int i, const double *H, double *m, double *J)> MomentCurve;

struct NewtonKrylovResult {
  int applications;  // field evaluations (applications of T)
  int newton_steps;
  double residual;  // |m - g(H0 + T m)| / |g| (2-norm) at return
  bool converged;
  NewtonKrylovResult() : applications(0), newton_steps(0), residual(0.0), converged(false) {}
};

// Newton-Krylov for m = g(H0 + T m), g the curve of every particle (3 components each).
// T is applied matrix-free; the Newton system (I - D T) dm = -(m - g), D the particles'
// 3x3 Jacobians, is solved by one GMRES cycle of at most `restart` steps to the relative
// tolerance max(min(0.1, res), 0.6 tol / res) (inexact Newton: no further than the
// Newton step needs; near the tolerance a step that ends at ~0.6 tol, not ~0.3 tol: on the
// paper's cell 1.66 instead of 1.99 warm evaluations per step at 0.01 T, 3.05 instead of 3.38
// at 0.2 T). The cycle's images T V_i are kept, so T dm is their combination
// and the field of every point m + lambda dm is H + lambda T dm: the backtracking line
// search on the residual costs no field evaluation, and a Newton step costs exactly its
// GMRES steps. m is the warm start; a converged start costs one field evaluation.
// Stops at res <= tol or after max_apply evaluations. work (optional): the vectors, kept
// by a caller that solves every step (a solve's ~1 MB then is not allocated, faulted in and
// zeroed each time).
struct NewtonKrylovWork {
  Vec H, g, D, R, rhs, dm, Tdm, mt, Ht, gt, Dt, Rt, wz[2];
  std::vector<Vec> V, TV;  // TV grows with the cycle's steps, like V
};

inline NewtonKrylovResult newton_krylov(const LinearOperator &T, const Vec &H0,
                                        const MomentCurve &curve, Vec &m, double tol,
                                        int max_apply, int restart, const DotProduct &dot,
                                        NewtonKrylovWork *work = nullptr)
{
  NewtonKrylovResult res;
  const size_t n = H0.size();
  const int np = (int)(n / 3);
  if (restart < 1) restart = 1;
  m.resize(n, 0.0);
  NewtonKrylovWork own;
  NewtonKrylovWork &w = work ? *work : own;
  // every entry is written before it is read (dm, Tdm cleared per step)
  for (Vec *v : {&w.H, &w.g, &w.R, &w.rhs, &w.dm, &w.Tdm, &w.mt, &w.Ht, &w.gt, &w.Rt})
    v->resize(n);
  w.D.resize(9 * np), w.Dt.resize(9 * np);
  Vec &H = w.H, &g = w.g, &D = w.D, &R = w.R, &rhs = w.rhs, &dm = w.dm, &Tdm = w.Tdm;
  Vec &mt = w.mt, &Ht = w.Ht, &gt = w.gt, &Dt = w.Dt, &Rt = w.Rt;
  std::vector<Vec> &V = w.V, &TV = w.TV;
  T(m, H);
  ++res.applications;
  for (size_t k = 0; k < n; ++k) H[k] += H0[k];
  auto evaluate = [&](const Vec &mm, const Vec &HH, Vec &gg, Vec &DD, Vec &RR) {
    for (int i = 0; i < np; ++i) curve(i, &HH[3 * i], &gg[3 * i], &DD[9 * i]);
    for (size_t k = 0; k < n; ++k) RR[k] = mm[k] - gg[k];
    const double gn = std::sqrt(dot(gg, gg));
    const double rn = std::sqrt(dot(RR, RR));
    return gn > 0.0 ? rn / gn : (rn > 0.0 ? INFINITY : 0.0);
  };
  res.residual = evaluate(m, H, g, D, R);
  int ncall = 0;  // applications within the current cycle: TV[ncall] = T v
  const LinearOperator J = [&](const Vec &v, Vec &y) {
    if ((int)TV.size() <= ncall) TV.push_back(Vec(n));
    Vec &tv = TV[ncall++];
    T(v, tv);
    for (int i = 0; i < np; ++i) {
      const double *Di = &D[9 * i];
      const double t0 = tv[3 * i], t1 = tv[3 * i + 1], t2 = tv[3 * i + 2];
      for (int a = 0; a < 3; ++a)
        y[3 * i + a] = v[3 * i + a] - (Di[3 * a] * t0 + Di[3 * a + 1] * t1 + Di[3 * a + 2] * t2);
    }
  };
  while (!(res.residual <= tol) && res.applications < max_apply) {
    for (size_t k = 0; k < n; ++k) rhs[k] = -R[k];
    const double r0 = std::sqrt(dot(R, R));
    const double forcing = std::fmax(std::fmin(0.1, res.residual), 0.6 * tol / res.residual);
    ncall = 0;
    const GmresCycle cyc = gmres_cycle(J, rhs, r0, restart, forcing * r0,
                                       max_apply - res.applications, dot, nullptr, V, w.wz);
    res.applications += cyc.steps;
    if (cyc.steps == 0) break;
    ++res.newton_steps;
    std::fill(dm.begin(), dm.end(), 0.0);
    std::fill(Tdm.begin(), Tdm.end(), 0.0);
    for (int i = 0; i < cyc.steps; ++i)
      for (size_t k = 0; k < n; ++k) {
        dm[k] += cyc.y[i] * V[i][k];
        Tdm[k] += cyc.y[i] * TV[i][k];
      }
    double lambda = 1.0, rel = 0.0;
    for (int back = 0; back < 12; ++back, lambda *= 0.5) {
      for (size_t k = 0; k < n; ++k) {
        mt[k] = m[k] + lambda * dm[k];
        Ht[k] = H[k] + lambda * Tdm[k];
      }
      rel = evaluate(mt, Ht, gt, Dt, Rt);
      if (std::sqrt(dot(Rt, Rt)) <= (1.0 - 1e-4 * lambda) * r0) break;
    }
    m.swap(mt);
    H.swap(Ht);
    g.swap(gt);
    D.swap(Dt);
    R.swap(Rt);
    res.residual = rel;
  }
  res.converged = res.residual <= tol;
  return res;
}

}  // namespace MR

#endif
