/* liggghts-mr physics kernel: pair mr/dipole's inner loop. One atom's partners are
   gathered into a block of the pair engine (mr_pair_engine.h: fields of NB pairs, structure
   of arrays) and run through the engine's block loop (lanes, padding, SIMD clones) with the
   kernels MR::DipoleKernel / MR::DipoleAlignedKernel (the formulas of mr_dipole.h). No
   LIGGGHTS: atoms come packed, 4 doubles each (x y z R, and m_x m_y m_z flag), as the pair
   and its halo pack them. Why the gather and the accumulation are the pair's own and not
   the engine's: doc/architecture.md, "One pair engine". */

#ifndef MR_DIPOLE_BATCH_H
#define MR_DIPOLE_BATCH_H

#include <cfloat>
#include <vector>

#include "mr_dipole.h"
#include "mr_pair_engine.h"

namespace MR {

// The kernels of the pair engine's blocks (mr_pair_engine.h): one pair of the gathered
// partners of atom i, whose data are the block's constants (uniform: one atom per call). No
// FMA contraction: every clone gives the bits of the scalar formulas of mr_dipole.h. A
// dummy lane (x_i - x_j = 0, R_i + R_j > 0) gives finite values: rsq + DBL_MIN, which is rsq
// to the bit for every r > 1e-146 (DBL_MIN is below half an ulp of rsq; a guard by max or
// ?: here keeps GCC from vectorizing the AVX2 and baseline clones).
struct DipoleFields {
  static const bool FMA = false;
  enum { DX, DY, DZ, SIG, MX, MY, MZ, FX, FY, FZ, TIX, TIY, TIZ, TJX, TJY, TJZ, U, NFIELD };
  enum { DEL = DX, FORCE = FX, TI = TIX, TJ = TJX };
  static inline __attribute__((always_inline)) double rsq_of(const double *b)
  {
    const int NB = engine::NB;
    const double r2 = b[DX * NB] * b[DX * NB] + b[DY * NB] * b[DY * NB] + b[DZ * NB] * b[DZ * NB];
    return r2 + DBL_MIN;
  }
};

// General moments: constants m_i; fields x_i - x_j, R_i + R_j, m_j; out F, T_i, T_j, U
// (dipole_pair_general).
struct DipoleKernel : DipoleFields {
  enum { NCONST = 3 };
  inline __attribute__((always_inline)) void pair(const double *c, int cs, double *b) const
  {
    const int NB = engine::NB;
    dipole_pair_general(b[DX * NB], b[DY * NB], b[DZ * NB], rsq_of(b), b[SIG * NB], c[0],
                        c[cs], c[2 * cs], b[MX * NB], b[MY * NB], b[MZ * NB], b[FX * NB],
                        b[FY * NB], b[FZ * NB], b[TIX * NB], b[TIY * NB], b[TIZ * NB],
                        b[TJX * NB], b[TJY * NB], b[TJZ * NB], b[U * NB]);
  }
};

// Moments along one h: constants mu0/(4 pi) m_i.h and h; fields x_i - x_j, R_i + R_j, m_j.h
// (in MX); out F, A (in TI; the torque of both is h x A), U (dipole_pair_aligned).
struct DipoleAlignedKernel : DipoleFields {
  enum { NCONST = 4 };
  inline __attribute__((always_inline)) void pair(const double *c, int cs, double *b) const
  {
    const int NB = engine::NB;
    dipole_pair_aligned(b[DX * NB], b[DY * NB], b[DZ * NB], rsq_of(b), b[SIG * NB],
                        c[0] * b[MX * NB], c[cs], c[2 * cs], c[3 * cs], b[FX * NB], b[FY * NB],
                        b[FZ * NB], b[TIX * NB], b[TIY * NB], b[TIZ * NB], b[U * NB]);
  }
};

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

// One atom's partners, a block of the pair engine at a time (at most engine::NB candidates
// of the list each): gathered with the cutoff test into the block's fields, the kernel over
// them (engine::block_uniform), the results into the accumulators.
class DipoleBatch {
 public:
  typedef DipoleFields C;  // the block's fields
  static const int NB = engine::NB;
  DipoleBatch() : cols_(C::NFIELD * NB, 0.0), rows_(NB, 0)
  {
    for (int k = 0; k < NB; ++k) cols_[C::SIG * NB + k] = 1.0;  // lanes never gathered: finite
  }
  double *col(int c) { return &cols_[(size_t)c * NB]; }
  const int *rows() const { return &rows_[0]; }

  // The partners j (jlist & mask, jnum <= NB) of atom i (xi4: x y z R) inside the cutoff
  // cutf (R_i + R_j) with a nonzero moment, gathered into the fields with their
  // accumulator rows (j, or row[j] if MAPPED). ALIGNED: all moments along one h,
  // the field MX holds m_j.h (mh), and m_j.h = 0 means m_j = 0, adding exact zeros,
  // so it needs no test. Branch-free: every candidate is written, the count advances
  // only for real ones; r2 > 0 drops coincident atoms. Returns the count.
  template <bool ALIGNED, bool MAPPED>
  int gather(const double *xi4, const int *jlist, int jnum, int mask, const double *xs,
             const double *ms, const double *mh, const int *row, double cutf)
  {
    const double xi = xi4[0], yi = xi4[1], zi = xi4[2], ri = xi4[3];
    double *dx = col(C::DX), *dy = col(C::DY), *dz = col(C::DZ), *sig = col(C::SIG);
    double *m0 = col(C::MX), *m1 = col(C::MY), *m2 = col(C::MZ);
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

  // The partners of atom i, at most NB candidates at a time: gather, then block(n) for each
  // block with n > 0 partners in reach (which calls run and accumulate); i's sums go to its
  // accumulator row acc_i after the last block (each partner's terms added in list order,
  // as in one block).
  template <bool ALIGNED, bool MAPPED, class BLOCK>
  void for_blocks(const double *xi4, const int *jlist, int jnum, int mask, const double *xs,
                  const double *ms, const double *mh, const int *row, double cutf,
                  double *acc_i, const BLOCK &block)
  {
    for (int c = 0; c < 6; ++c) ai_[c] = 0.0;
    for (int j0 = 0; j0 < jnum; j0 += NB) {
      const int n = gather<ALIGNED, MAPPED>(xi4, jlist + j0, jnum - j0 < NB ? jnum - j0 : NB,
                                            mask, xs, ms, mh, row, cutf);
      if (n) block(n);
    }
    flush(acc_i);
  }

  // The kernel over the n gathered partners of an atom of moment mi (h: aligned, with
  // mhi = m_i.h; the torque fields then hold A, T = h x A, and TJ* alias TI*), in lanes up
  // to the next multiple of engine::LANES (the lanes past n hold earlier candidates and are
  // not read).
  void run(int n, const double *mi, double mhi, const double *h)
  {
    const int n8 = (n + engine::LANES - 1) & ~(engine::LANES - 1);
    if (h) {
      const double c[4] = {MU0_OVER_4PI * mhi, h[0], h[1], h[2]};
      engine::block_uniform(DipoleAlignedKernel(), c, &cols_[0], n8, nullptr, nullptr);
    } else {
      engine::block_uniform(DipoleKernel(), mi, &cols_[0], n8, nullptr, nullptr);
    }
  }

  // The n results into the accumulators (6 per row: force, torque): atom i's sums (for
  // its row, for_blocks) get F and T_i, the partners' rows -F and T_j (aligned: T_j = T_i,
  // both h x A).
  void accumulate(int n, bool aligned, double *acc)
  {
    const double *Fx = col(C::FX), *Fy = col(C::FY), *Fz = col(C::FZ);
    const double *Tix = col(C::TIX), *Tiy = col(C::TIY), *Tiz = col(C::TIZ);
    const double *Tjx = aligned ? Tix : col(C::TJX), *Tjy = aligned ? Tiy : col(C::TJY);
    const double *Tjz = aligned ? Tiz : col(C::TJZ);
    const int *bj = &rows_[0];
    double ai[6] = {ai_[0], ai_[1], ai_[2], ai_[3], ai_[4], ai_[5]};
    for (int k = 0; k < n; ++k) {
      double *aj = acc + 6 * bj[k];
      ai[0] += Fx[k], ai[1] += Fy[k], ai[2] += Fz[k];
      ai[3] += Tix[k], ai[4] += Tiy[k], ai[5] += Tiz[k];
      aj[0] -= Fx[k], aj[1] -= Fy[k], aj[2] -= Fz[k];
      aj[3] += Tjx[k], aj[4] += Tjy[k], aj[5] += Tjz[k];
    }
    for (int c = 0; c < 6; ++c) ai_[c] = ai[c];
  }

 private:
  void flush(double *acc_i)
  {
    for (int c = 0; c < 6; ++c) acc_i[c] += ai_[c], ai_[c] = 0.0;
  }

  std::vector<double> cols_;
  std::vector<int> rows_;
  double ai_[6];  // atom i's sums over its blocks so far
};

}  // namespace MR

#endif
