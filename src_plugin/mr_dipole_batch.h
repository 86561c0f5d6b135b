/* liggghts-mr physics kernel: pair mr/dipole's inner loop. One atom's partners are
   gathered into columns (structure of arrays) and run through the dipole kernels of
   mr_dipole.h in loops the compiler vectorizes. No LIGGGHTS: atoms come packed, 4
   doubles each (x y z R, and m_x m_y m_z flag), as the pair and its halo pack them.
   Header-only so that it is compiled with the pair's options (-fno-math-errno, native). */

#ifndef MR_DIPOLE_BATCH_H
#define MR_DIPOLE_BATCH_H

#include <vector>

#include "mr_dipole.h"

namespace MR {

// The kernels over one atom's gathered partners (restrict: the columns do not alias,
// so the loops vectorize; noinline: inlined into the caller, GCC loses that).
__attribute__((noinline)) inline void aligned_block(
    int n, const double *__restrict__ dx, const double *__restrict__ dy,
    const double *__restrict__ dz, const double *__restrict__ sig, const double *__restrict__ muj,
    double kmi, const double *h, double *__restrict__ Fx, double *__restrict__ Fy,
    double *__restrict__ Fz, double *__restrict__ Ax, double *__restrict__ Ay,
    double *__restrict__ Az, double *__restrict__ U)
{
  const double hx = h[0], hy = h[1], hz = h[2];
  for (int k = 0; k < n; ++k) {
    const double rsq = dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k];
    dipole_pair_aligned(dx[k], dy[k], dz[k], rsq, sig[k], kmi * muj[k], hx, hy, hz, Fx[k], Fy[k],
                        Fz[k], Ax[k], Ay[k], Az[k], U[k]);
  }
}

__attribute__((noinline)) inline void general_block(
    int n, const double *__restrict__ dx, const double *__restrict__ dy,
    const double *__restrict__ dz, const double *__restrict__ sig, const double *__restrict__ mjx,
    const double *__restrict__ mjy, const double *__restrict__ mjz, const double *mi,
    double *__restrict__ Fx, double *__restrict__ Fy, double *__restrict__ Fz,
    double *__restrict__ Tix, double *__restrict__ Tiy, double *__restrict__ Tiz,
    double *__restrict__ Tjx, double *__restrict__ Tjy, double *__restrict__ Tjz,
    double *__restrict__ U)
{
  const double mx = mi[0], my = mi[1], mz = mi[2];
  for (int k = 0; k < n; ++k) {
    const double rsq = dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k];
    dipole_pair_general(dx[k], dy[k], dz[k], rsq, sig[k], mx, my, mz, mjx[k], mjy[k], mjz[k],
                        Fx[k], Fy[k], Fz[k], Tix[k], Tiy[k], Tiz[k], Tjx[k], Tjy[k], Tjz[k], U[k]);
  }
}

// One atom packed for the inner loop: xk = x y z R, mk = m and a flag (nonzero moment),
// and with a common direction h of all moments the projection m.h (the aligned
// kernel's only moment input).
inline void pack_atom(const double *x, double R, const double *m, const double *h, double *xk,
                      double *mk, double *mhk)
{
  xk[0] = x[0], xk[1] = x[1], xk[2] = x[2], xk[3] = R;
  mk[0] = m[0], mk[1] = m[1], mk[2] = m[2];
  mk[3] = (m[0] != 0.0 || m[1] != 0.0 || m[2] != 0.0) ? 1.0 : 0.0;
  if (h) *mhk = dot3(m, h);
}

// The aligned kernel's torque columns sum A; the torque of each row is h x A.
inline void rotate_torques(const double *h, int nrows, double *acc)
{
  for (int i = 0; i < nrows; ++i) {
    double *ai = acc + 6 * i, t[3];
    cross3(h, ai + 3, t);
    ai[3] = t[0], ai[4] = t[1], ai[5] = t[2];
  }
}

class DipoleBatch {
 public:
  // columns: gathered partner data, then the kernel's results
  enum { DX, DY, DZ, SIG, MX, MY, MZ, FX, FY, FZ, TIX, TIY, TIZ, TJX, TJY, TJZ, U, NCOL };
  DipoleBatch() : stride_(0) {}
  void reserve(int maxn)
  {
    stride_ = maxn + 8;
    cols_.resize(NCOL * (size_t)stride_);
    rows_.resize(stride_);
  }
  double *col(int c) { return &cols_[(size_t)c * stride_]; }
  const int *rows() const { return &rows_[0]; }

  // The partners j (jlist & mask) of atom i (xi4: x y z R) inside the cutoff
  // cutf (R_i + R_j) with a nonzero moment, gathered into the columns with their
  // accumulator rows (j, or row[j] if MAPPED). ALIGNED: all moments along one h,
  // the column holds m_j.h (mh), and m_j.h = 0 means m_j = 0, adding exact zeros,
  // so it needs no test. Branch-free: every candidate is written, the count advances
  // only for real ones; r2 > 0 drops coincident atoms. Returns the count.
  template <bool ALIGNED, bool MAPPED>
  int gather(const double *xi4, const int *jlist, int jnum, int mask, const double *xs,
             const double *ms, const double *mh, const int *row, double cutf)
  {
    const double xi = xi4[0], yi = xi4[1], zi = xi4[2], ri = xi4[3];
    double *dx = col(DX), *dy = col(DY), *dz = col(DZ), *sig = col(SIG);
    double *m0 = col(MX), *m1 = col(MY), *m2 = col(MZ);
    int *bj = &rows_[0];
    int n = 0;
    for (int jj = 0; jj < jnum; ++jj) {
      const int j = jlist[jj] & mask;
      const double *xj = xs + 4 * j;
      const double ddx = xi - xj[0], ddy = yi - xj[1], ddz = zi - xj[2];
      const double r2 = ddx * ddx + ddy * ddy + ddz * ddz;
      const double sigma = ri + xj[3];
      const double rc = cutf * sigma;
      bj[n] = MAPPED ? row[j] : j;
      dx[n] = ddx, dy[n] = ddy, dz[n] = ddz, sig[n] = sigma;
      if (ALIGNED) {
        m0[n] = mh[j];
        n += (r2 < rc * rc) & (r2 > 0.0);
      } else {
        const double *mj = ms + 4 * j;
        m0[n] = mj[0], m1[n] = mj[1], m2[n] = mj[2];
        n += (r2 < rc * rc) & (r2 > 0.0) & (mj[3] > 0.0);
      }
    }
    return n;
  }

  // The kernel over the n gathered partners of an atom of moment mi (h: aligned, with
  // mhi = m_i.h; the torque columns then hold A, T = h x A, and TJ* alias TI*).
  void run(int n, const double *mi, double mhi, const double *h)
  {
    if (h)
      aligned_block(n, col(DX), col(DY), col(DZ), col(SIG), col(MX), MU0_OVER_4PI * mhi, h,
                    col(FX), col(FY), col(FZ), col(TIX), col(TIY), col(TIZ), col(U));
    else
      general_block(n, col(DX), col(DY), col(DZ), col(SIG), col(MX), col(MY), col(MZ), mi,
                    col(FX), col(FY), col(FZ), col(TIX), col(TIY), col(TIZ), col(TJX), col(TJY),
                    col(TJZ), col(U));
  }

  // The n results into the accumulators (6 per row: force, torque): row i gets F and
  // T_i, the partners' rows -F and T_j (aligned: T_j = T_i, both h x A).
  void accumulate(int n, int i, bool aligned, double *acc)
  {
    const double *Fx = col(FX), *Fy = col(FY), *Fz = col(FZ);
    const double *Tix = col(TIX), *Tiy = col(TIY), *Tiz = col(TIZ);
    const double *Tjx = aligned ? Tix : col(TJX), *Tjy = aligned ? Tiy : col(TJY);
    const double *Tjz = aligned ? Tiz : col(TJZ);
    const int *bj = &rows_[0];
    double ai[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    for (int k = 0; k < n; ++k) {
      double *aj = acc + 6 * bj[k];
      ai[0] += Fx[k], ai[1] += Fy[k], ai[2] += Fz[k];
      ai[3] += Tix[k], ai[4] += Tiy[k], ai[5] += Tiz[k];
      aj[0] -= Fx[k], aj[1] -= Fy[k], aj[2] -= Fz[k];
      aj[3] += Tjx[k], aj[4] += Tjy[k], aj[5] += Tjz[k];
    }
    for (int c = 0; c < 6; ++c) acc[6 * i + c] += ai[c];
  }

 private:
  int stride_;
  std::vector<double> cols_;
  std::vector<int> rows_;
};

}  // namespace MR

#endif
