#include "pair_mr_lubrication.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
    !defined(MR_NO_AVX512_GATHER)
#include <immintrin.h>
#define MR_AVX512_GATHER 1
#endif

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"

#include "mr_args.h"
#include "mr_pair_tables.h"

using namespace LAMMPS_NS;

namespace {
const char *const STYLE = "Pair mr/lubrication";
// compute()'s sub-list holds the pairs within the cutoff plus SUBSKIN neighbor skins
const double SUBSKIN = 0.05;
const int NB = 64;
// per pair, fixed between sub-list builds: one class's (a pair of types, each of one radius)
// or, for the other pairs, each pair's, in blocks of NB (C[block][field][k])
enum { C_RC2, C_ASUM, C_TWO_BY_ASUM, C_N1, C_N2, C_T, C_ALI, C_ALJ, C_R, NCONST };

// The constants of a pair of radii ai, aj with prefactors p, field q at c[q * stride].
void set_consts(double *c, int stride, const MR::LubricationPrefactors &p, double ai,
                double aj, double gcut)
{
  const double rc = (ai + aj) * gcut;
  c[C_RC2 * stride] = rc * rc, c[C_ASUM * stride] = ai + aj;
  c[C_TWO_BY_ASUM * stride] = 2.0 / (ai + aj);
  c[C_N1 * stride] = p.n1, c[C_N2 * stride] = p.n2, c[C_T * stride] = p.t;
  c[C_ALI * stride] = p.alpha_i, c[C_ALJ * stride] = p.alpha_j, c[C_R * stride] = p.r;
}
// per block and step: del = x_i - x_j, dv = v_j - v_i, angular velocities (the gather), then
// the force on i and the torques (block_forces)
enum {
  D0, D1, D2, DV0, DV1, DV2, WI0, WI1, WI2, WJ0, WJ1, WJ2,
  F0, F1, F2, TI0, TI1, TI2, TJ0, TJ1, TJ2, NFIELD
};

}

PairMRLubrication::PairMRLubrication(LAMMPS *lmp)
    : Pair(lmp), viscosity_set_(false), ai_c_(-1.0), aj_c_(-1.0), nsub_(0), sub_nall_(0),
      sub_valid_(false), sub_skin_(0.0), avx512_(false)
{
  s_.eta = 0.0;
  s_.g_max = 0.5;
  s_.g_min = 1e-3;
  s_.tangential = true;
  s_.rotation = true;
  single_enable = 0;
  restartinfo = 0;
  one_coeff = 1;
  // tallied per pair (ev_tally_xyz): the forces are not central
  no_virial_fdotr_compute = 1;
}

PairMRLubrication::~PairMRLubrication()
{
  MR::free_pair_tables(lmp, this);
}

void PairMRLubrication::settings(int narg, char **arg)
{
  int iarg = 0;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    if (strcmp(kw, "viscosity") == 0) {
      s_.eta = MR::parse_number(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      if (!(s_.eta > 0.0)) MR_FAIL(lmp, "%s: viscosity must be > 0, got %g", STYLE, s_.eta);
      viscosity_set_ = true;
      iarg += 2;
    } else if (strcmp(kw, "cutoff_gap") == 0) {
      s_.g_max = MR::parse_number(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      iarg += 2;
    } else if (strcmp(kw, "min_gap") == 0) {
      s_.g_min = MR::parse_number(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      if (!(s_.g_min > 0.0))
        MR_FAIL(lmp, "%s: min_gap must be > 0 (the resistance diverges at contact), got %g",
                STYLE, s_.g_min);
      iarg += 2;
    } else if (strcmp(kw, "tangential") == 0) {
      s_.tangential = MR::parse_yes_no(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      iarg += 2;
    } else if (strcmp(kw, "rotation") == 0) {
      s_.rotation = MR::parse_yes_no(lmp, STYLE, kw, MR::value_of(lmp, STYLE, narg, arg, iarg));
      iarg += 2;
    } else {
      MR_FAIL(lmp, "%s: unknown keyword '%s' (viscosity, cutoff_gap, min_gap, tangential, "
              "rotation)", STYLE, kw);
    }
  }
  if (!viscosity_set_) MR_FAIL(lmp, "%s: keyword 'viscosity' is required", STYLE);
  if (!(s_.g_max > s_.g_min))
    MR_FAIL(lmp, "%s: cutoff_gap must be > min_gap, got cutoff_gap %g, min_gap %g", STYLE,
            s_.g_max, s_.g_min);
}

void PairMRLubrication::coeff(int narg, char **arg)
{
  if (narg != 2)
    MR_FAIL(lmp, "%s: pair_coeff takes no parameters ('pair_coeff I J'), got %d extra ('%s'%s)",
            STYLE, narg - 2, narg > 2 ? arg[2] : "", narg > 3 ? " ..." : "");
  MR::set_coeff_pairs(lmp, this, arg);
}

void PairMRLubrication::init_style()
{
  MR::require_si_units(lmp, "pair_style mr/lubrication");
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    MR_FAIL(lmp, "%s requires per-atom radius, rmass, omega and torque "
            "(atom_style sphere or granular)", STYLE);
  if (!comm->ghost_velocity)
    MR_FAIL(lmp, "%s needs the velocities of ghost atoms: add 'communicate single vel yes'",
            STYLE);
  neighbor->request(this);
  // the AVX-512 gather where the CPU has it; MR_NO_AVX512 (environment) takes the
  // portable one instead, as on a CPU without (tests compare the two)
  avx512_ = false;
#ifdef MR_AVX512_GATHER
  avx512_ = __builtin_cpu_supports("avx512f") && !std::getenv("MR_NO_AVX512");
#endif
  set_type_properties();
  check_stability();
  widen_ghost_shell();
  set_type_prefactors();
}

// LIGGGHTS' granular communication sends as ghosts only the atoms j within
// cutghost/2 + skin/2 + r_j of a subdomain face (Comm::decide; see
// FixMRMagnetize::extend_cut_ghost), and a partner of an owned atom must be a ghost out
// to the pair cutoff rc(i,j) plus the skin: cutghost >= 2 (rc(i,j) - r_j) + skin for the
// smallest r_j of each type. Raised to that (comm->cutghostuser) where the default
// (the largest neighbor cutoff) falls short; never lowered.
void PairMRLubrication::widen_ghost_shell()
{
  const int n = atom->ntypes;
  double need = 0.0;
  for (int j = 1; j <= n; ++j) {
    if (minrad_[j] <= 0.0) continue;  // no atoms of this type
    for (int i = 1; i <= n; ++i) {
      const double c = 2.0 * (init_one(i, j) - minrad_[j]) + neighbor->skin;
      need = c > need ? c : need;
    }
  }
  if (comm->cutghostuser < need) comm->cutghostuser = need;
}

// Per type over the atoms now present: largest radius (cutoff), smallest radius (ghost
// shell), smallest mass and moment of inertia (stability). A type without atoms takes
// the largest radius for its cutoff.
void PairMRLubrication::set_type_properties()
{
  const int n = atom->ntypes;
  const double BIG = 1e300;
  std::vector<double> r(n + 1, 0.0), rmin(n + 1, BIG), m(n + 1, BIG), I(n + 1, BIG);
  const double *radius = atom->radius, *rmass = atom->rmass;
  const int *type = atom->type;
  for (int i = 0; i < atom->nlocal; ++i) {
    const int t = type[i];
    if (radius[i] > r[t]) r[t] = radius[i];
    if (radius[i] < rmin[t]) rmin[t] = radius[i];
    if (rmass[i] < m[t]) m[t] = rmass[i];
    const double Ii = 0.4 * rmass[i] * radius[i] * radius[i];
    if (Ii < I[t]) I[t] = Ii;
  }
  maxrad_.assign(n + 1, 0.0);
  minmass_.assign(n + 1, BIG);
  mininertia_.assign(n + 1, BIG);
  minrad_.assign(n + 1, BIG);
  MPI_Allreduce(&r[0], &maxrad_[0], n + 1, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(&rmin[0], &minrad_[0], n + 1, MPI_DOUBLE, MPI_MIN, world);
  MPI_Allreduce(&m[0], &minmass_[0], n + 1, MPI_DOUBLE, MPI_MIN, world);
  MPI_Allreduce(&I[0], &mininertia_[0], n + 1, MPI_DOUBLE, MPI_MIN, world);
  double all = 0.0;
  for (int t = 1; t <= n; ++t) all = maxrad_[t] > all ? maxrad_[t] : all;
  if (all == 0.0) MR_FAIL(lmp, "%s: no atoms with a radius > 0 to set the cutoff from", STYLE);
  for (int t = 1; t <= n; ++t) {
    if (maxrad_[t] == 0.0) maxrad_[t] = all;
    if (minrad_[t] >= BIG) minrad_[t] = 0.0;  // no atoms of this type
  }
}

// Explicit update of a resistance c: stable for rate * dt <= 1 (mr_lubrication.h). The
// worst pair of each pair of types: largest radii (largest c), smallest masses.
void PairMRLubrication::check_stability()
{
  const int n = atom->ntypes;
  const double dt = update->dt;
  double worst = 0.0, gmin_needed = 0.0;
  int ti = 0, tj = 0;
  for (int i = 1; i <= n; ++i)
    for (int j = i; j <= n; ++j) {
      if (!setflag[i][j] || minmass_[i] >= 1e300 || minmass_[j] >= 1e300) continue;
      MR::LubricationCoeffs c;
      MR::lubrication_coeffs(s_, maxrad_[i], maxrad_[j], s_.g_min, c);
      const double rate = MR::lubrication_rate(c, minmass_[i], minmass_[j], mininertia_[i],
                                               mininertia_[j]);
      if (rate > worst) {
        worst = rate, ti = i, tj = j;
        gmin_needed = MR::smallest_stable_gmin(s_, maxrad_[i], maxrad_[j], minmass_[i],
                                               minmass_[j], mininertia_[i], mininertia_[j], dt);
      }
    }
  if (worst * dt > 1.0) {
    if (gmin_needed >= s_.g_max)
      MR_FAIL(lmp, "%s: time step %g s exceeds the largest stable one, %g s (explicit "
              "resistance at min_gap %g, types %d %d, relaxation rate %g 1/s); no min_gap below "
              "cutoff_gap %g is stable at this time step: use timestep <= %g", STYLE, dt,
              1.0 / worst, s_.g_min, ti, tj, worst, s_.g_max, 1.0 / worst);
    MR_FAIL(lmp, "%s: time step %g s exceeds the largest stable one, %g s (explicit resistance "
            "at min_gap %g, types %d %d, relaxation rate %g 1/s): use timestep <= %g or "
            "min_gap >= %.4g (the smallest allowed at this time step)", STYLE, dt, 1.0 / worst,
            s_.g_min, ti, tj, worst, 1.0 / worst, gmin_needed);
  }
}

double PairMRLubrication::init_one(int i, int j)
{
  return (maxrad_[i] + maxrad_[j]) * (1.0 + 0.5 * s_.g_max);
}


// The constants of each pair of types whose atoms all have one radius (the usual case);
// trad_[t] is that radius, or -1.
void PairMRLubrication::set_type_prefactors()
{
  const int n = atom->ntypes;
  trad_.assign(n + 1, -1.0);
  for (int t = 1; t <= n; ++t)
    if (minrad_[t] > 0.0 && minrad_[t] == maxrad_[t]) trad_[t] = maxrad_[t];
  ctab_.assign((n + 1) * (n + 1) * NCONST, 0.0);
  tset_.assign((n + 1) * (n + 1), 0);
  for (int i = 1; i <= n; ++i)
    for (int j = 1; j <= n; ++j) tset_[i * (n + 1) + j] = setflag[i][j] || setflag[j][i];
  ai_c_ = aj_c_ = -1.0;
  sub_valid_ = false;
  sub_skin_ = SUBSKIN * neighbor->skin;
  for (int i = 1; i <= n; ++i)
    for (int j = 1; j <= n; ++j)
      if (trad_[i] > 0.0 && trad_[j] > 0.0) {
        MR::LubricationPrefactors p;
        MR::lubrication_prefactors(s_, trad_[i], trad_[j], p);
        set_consts(&ctab_[(i * (n + 1) + j) * NCONST], 1, p, trad_[i], trad_[j],
                   1.0 + 0.5 * s_.g_max);
      }
}

// compute() runs over a pair list of its own, a sub-list of LIGGGHTS' one: the pairs
// within the cutoff plus a thin shell (SUBSKIN of the neighbor skin). The deck's skin of
// 1 um makes LIGGGHTS' list hold twice the pairs in range, and it is rebuilt only every few
// thousand steps; the sub-list is rebuilt when LIGGGHTS reneighbors, when an atom (owned or
// ghost: ghosts keep their index until LIGGGHTS reneighbors) has moved more than half the
// shell since, or a radius has changed. Its pairs are grouped by class (a pair of types,
// each of one radius: one set of constants, so a step reads no radius, type or
// per-pair constant), in the list's order within a class, each class padded to whole
// groups of 8. A step runs over it in blocks of NB pairs: gather the positions and
// velocities, one vectorized loop of the arithmetic (pair_forces; pairs of the shell get
// zero forces there, no branch), then the forces added to the atoms.
// Measured: doc/pair_mr_lubrication.md, "Cost".
namespace {
// The forces and torques of n pairs (n a multiple of 8), and with VIRIAL their global
// virial: independent iterations without branches, one loop that GCC vectorizes
// (log_positive instead of std::log). The constants C are one class's
// (UNIFORM: one pair of types, each of one radius) or each pair's (C[field][k]). Built for
// AVX-512 and AVX2 as well as the baseline where GCC supports function multiversioning,
// with FMA contraction (13 % of the pair's time on the project's machine): the AVX2 and
// AVX-512 clones differ from the baseline's (no FMA) in the last bits, each is
// deterministic.
#pragma GCC push_options
#pragma GCC optimize("fp-contract=fast")
template <bool UNIFORM, bool VIRIAL>
inline __attribute__((always_inline)) void pair_forces(const double *__restrict C,
                                                       double *__restrict B, int n,
                                                       double g_min,
                                                       const double *__restrict W,
                                                       double (*__restrict acc)[8])
{
#define MR_C(F) (UNIFORM ? C[(F)] : C[(F) * NB + k])
#define MR_B(F) B[(F) * NB + k]
  for (int k0 = 0; k0 < n; k0 += 8)
  for (int l = 0; l < 8; ++l) {
    const int k = k0 + l;
    const double del[3] = {MR_B(D0), MR_B(D1), MR_B(D2)};
    const double rsq = del[0] * del[0] + del[1] * del[1] + del[2] * del[2];
    // a pair of the shell (or at r = 0) is computed at its cutoff and multiplied by 0
    const double rc2 = MR_C(C_RC2);
    const double keep = (rsq < rc2) & (rsq != 0.0) ? 1.0 : 0.0;
    const double r = std::sqrt(keep != 0.0 ? rsq : rc2);
    // the reduced gap 2 (r - a_i - a_j) / (a_i + a_j) with the pair's 2 / (a_i + a_j)
    const double xe = MR::regularised_gap((r - MR_C(C_ASUM)) * MR_C(C_TWO_BY_ASUM), g_min);
    const double inv = 1.0 / (r * xe);  // one division for 1/r and 1/xe
    const double rinv = xe * inv;
    const double nv[3] = {-del[0] * rinv, -del[1] * rinv, -del[2] * rinv};  // i to j
    const MR::LubricationPrefactors p = {MR_C(C_N1), MR_C(C_N2), MR_C(C_T), MR_C(C_ALI),
                                         MR_C(C_ALJ), MR_C(C_R), g_min};
    MR::LubricationCoeffs c;
    MR::lubrication_coeffs(p, r * inv, -MR::log_positive(xe), c);
    // keep is 0 or 1: scaling the three resistances by it zeroes all outputs of a pair of
    // the shell and leaves the others' bits as they are (6 multiplications fewer than
    // scaling the nine outputs)
    c.cn *= keep, c.ct *= keep, c.kr *= keep;
    // v_j - v_i and v_i - v_j are all the kernel takes of the velocities: with v_i = 0 and
    // v_j = dv = v_j - v_i they come out exactly the same
    const double vi[3] = {0.0, 0.0, 0.0};
    const double vj[3] = {MR_B(DV0), MR_B(DV1), MR_B(DV2)};
    const double wi[3] = {MR_B(WI0), MR_B(WI1), MR_B(WI2)};
    const double wj[3] = {MR_B(WJ0), MR_B(WJ1), MR_B(WJ2)};
    double Fi[3], Ti[3], Tj[3];
    MR::lubrication_pair(c, nv, vi, vj, wi, wj, Fi, Ti, Tj);
    for (int q = 0; q < 3; ++q)
      MR_B(F0 + q) = Fi[q], MR_B(TI0 + q) = Ti[q], MR_B(TJ0 + q) = Tj[q];
    if (VIRIAL) {
      // lane l of 8 partial sums per component (a single sum would not vectorize: no
      // reassociation)
      const double d0 = W[k] * del[0], d1 = W[k] * del[1], d2 = W[k] * del[2];
      acc[0][l] += d0 * Fi[0], acc[1][l] += d1 * Fi[1], acc[2][l] += d2 * Fi[2];
      acc[3][l] += d0 * Fi[1], acc[4][l] += d0 * Fi[2], acc[5][l] += d1 * Fi[2];
    }
  }
#undef MR_C
#undef MR_B
}

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__AVX2__) && \
    __GNUC__ >= 12
// (x86-64-v3: AVX2 with FMA; GCC's "avx2" target has no FMA; the arch= clone needs GCC 12)
#define MR_CLONES __attribute__((target_clones("avx512f", "arch=x86-64-v3", "default")))
#elif defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__AVX2__)
#define MR_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define MR_CLONES
#endif
// A block's forces, and its global virial into acc unless W is null (one call per block)
MR_CLONES void block_forces_uniform(const double *C, double *B, int n, double g_min,
                                    const double *W, double (*acc)[8])
{
  if (W) pair_forces<true, true>(C, B, n, g_min, W, acc);
  else pair_forces<true, false>(C, B, n, g_min, W, acc);
}
MR_CLONES void block_forces_pairwise(const double *C, double *B, int n, double g_min,
                                     const double *W, double (*acc)[8])
{
  if (W) pair_forces<false, true>(C, B, n, g_min, W, acc);
  else pair_forces<false, false>(C, B, n, g_min, W, acc);
}

#pragma GCC pop_options

// The gather of a block: del = x_i - x_j, dv = v_j - v_i, w_i, w_j of pairs [0, n) into B,
// for whole groups of 8 pairs (the indices past n must be valid atoms). AVX-512 gathers
// where the CPU has them (up to 18 gathers per 8 pairs instead of 144 scalar loads and 96
// stores; 9 where the i side comes from a window, rows_window); the same subtractions, so
// the same bits, as the scalar loop.
void gather_scalar(const int *bi, const int *bj, const double *x, const double *v,
                   const double *w, double *B, int n)
{
  for (int k = 0; k < n; ++k) {
    const int i = bi[k], j = bj[k];
    for (int q = 0; q < 3; ++q) {
      B[(D0 + q) * NB + k] = x[3 * i + q] - x[3 * j + q];
      B[(DV0 + q) * NB + k] = v[3 * j + q] - v[3 * i + q];
      B[(WI0 + q) * NB + k] = w[3 * i + q], B[(WJ0 + q) * NB + k] = w[3 * j + q];
    }
  }
}
#ifdef MR_AVX512_GATHER
// The 8 rows a[3 i_k + q] (q = 0, 1, 2) of 8 atoms i_k within i0..i0+7 from 3 loads of the
// 24 doubles from a[3 i0] and permutes: cheaper than 3 gathers (the list is sorted by i, so
// the i of 8 consecutive pairs are usually that close).
__attribute__((target("avx512f"), always_inline)) inline void rows_window(
    const double *a, const __m512i *idx, const __mmask8 *hi, __m512d *out)
{
  const __m512d z0 = _mm512_loadu_pd(a), z1 = _mm512_loadu_pd(a + 8),
                z2 = _mm512_loadu_pd(a + 16);
  for (int q = 0; q < 3; ++q) {
    const __m512d lo = _mm512_permutex2var_pd(z0, idx[q], z1);  // entries 0..15
    out[q] = _mm512_mask_permutexvar_pd(lo, hi[q], idx[q], z2);  // 16..23 (idx mod 8)
  }
}
__attribute__((target("avx512f"))) void gather_avx512(const int *bi, const int *bj,
                                                      const double *x, const double *v,
                                                      const double *w, double *B, int n,
                                                      int nall, bool sorted)
{
  for (int k = 0; k < n; k += 8) {
    __m256i ii = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(bi + k));
    __m256i jj = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(bj + k));
    // (the masked form with all lanes set: GCC 12 warns about the unmasked one's undefined
    // pass-through operand)
#define MR_GATHER(idx, base) _mm512_mask_i32gather_pd(zero, 0xff, idx, base, 8)
    const __m512d zero = _mm512_setzero_pd();
    __m512d xi[3], vi[3], wi[3];
    const int i0 = bi[k];
    if (sorted && bi[k + 7] >= i0 && bi[k + 7] - i0 < 8 && i0 + 8 <= nall) {
      // i does not decrease within the class (checked at the build; its dummy pairs repeat
      // its last i): lane l's row is i_l - i0 < 8 of the window
      const __m512i d = _mm512_maskz_cvtepi32_epi64(
          0xff, _mm256_sub_epi32(ii, _mm256_set1_epi32(i0)));
      const __m512i d3 = _mm512_add_epi64(d, _mm512_add_epi64(d, d));
      __m512i idx[3];
      __mmask8 hi[3];
      for (int q = 0; q < 3; ++q) {
        idx[q] = _mm512_add_epi64(d3, _mm512_set1_epi64(q));
        hi[q] = _mm512_cmpge_epi64_mask(idx[q], _mm512_set1_epi64(16));
      }
      rows_window(x + 3 * i0, idx, hi, xi);
      rows_window(v + 3 * i0, idx, hi, vi);
      rows_window(w + 3 * i0, idx, hi, wi);
    } else {
      const __m256i i3 = _mm256_add_epi32(ii, _mm256_add_epi32(ii, ii));  // x0[3 i + q]
      for (int q = 0; q < 3; ++q)
        xi[q] = MR_GATHER(i3, x + q), vi[q] = MR_GATHER(i3, v + q), wi[q] = MR_GATHER(i3, w + q);
    }
    jj = _mm256_add_epi32(jj, _mm256_add_epi32(jj, jj));
    for (int q = 0; q < 3; ++q) {
      _mm512_storeu_pd(B + (D0 + q) * NB + k, _mm512_sub_pd(xi[q], MR_GATHER(jj, x + q)));
      _mm512_storeu_pd(B + (DV0 + q) * NB + k, _mm512_sub_pd(MR_GATHER(jj, v + q), vi[q]));
      _mm512_storeu_pd(B + (WI0 + q) * NB + k, wi[q]);
      _mm512_storeu_pd(B + (WJ0 + q) * NB + k, MR_GATHER(jj, w + q));
    }
#undef MR_GATHER
  }
}
#endif
void gather(const int *bi, const int *bj, const double *x, const double *v, const double *w,
            double *B, int n, int nall, bool avx512, bool sorted)
{
#ifdef MR_AVX512_GATHER
  if (avx512) return gather_avx512(bi, bj, x, v, w, B, n, nall, sorted);
#endif
  gather_scalar(bi, bj, x, v, w, B, n);
}
}  // namespace

// Has a coordinate of an atom (owned or ghost) moved more than h = shell / (2 sqrt 3)
// since the sub-list was built (then |displacement| <= shell / 2 holds for all others), or
// a radius changed? Branch-free over the contiguous coordinates: the sign bit of h - |dx|
// and the changed bits of the radii, OR-ed as integers, a loop that GCC vectorizes.
namespace {
MR_CLONES bool moved_or_resized(const double *x, const double *xb, const double *radius,
                                const double *rb, int nall, double h)
{
  uint64_t moved = 0, changed = 0;
  for (int k = 0; k < 3 * nall; ++k) {
    const double room = h - std::fabs(x[k] - xb[k]);
    uint64_t u;
    std::memcpy(&u, &room, sizeof u);
    moved |= u;
  }
  for (int k = 0; k < nall; ++k) {
    uint64_t a, b;
    std::memcpy(&a, &radius[k], sizeof a);
    std::memcpy(&b, &rb[k], sizeof b);
    changed |= a ^ b;
  }
  return (moved >> 63) || changed;
}
}  // namespace

bool PairMRLubrication::sublist_stale() const
{
  const int nall = atom->nlocal + atom->nghost;
  if (!sub_valid_ || nall != sub_nall_) return true;
  return moved_or_resized(atom->x[0], subx_.data(), atom->radius, subrad_.data(), nall,
                          0.5 * sub_skin_ / std::sqrt(3.0));
}

// The pairs of LIGGGHTS' list of selected types within the cutoff plus the shell, grouped
// by class (a pair of types each of one radius: one set of constants), in the list's order
// within a class.
void PairMRLubrication::build_sublist()
{
  const double *x = atom->x[0], *radius = atom->radius;
  const int *type = atom->type;
  const int nall = atom->nlocal + atom->nghost, nt1 = atom->ntypes + 1;
  const double gcut = 1.0 + 0.5 * s_.g_max, shell = sub_skin_;
  const double *trad = &trad_[0];
  int m = 0;
  for (int ii = 0; ii < list->inum; ++ii) {
    const int i = list->ilist[ii];
    const int *jlist = list->firstneigh[i];
    const int jnum = list->numneigh[i];
    if (static_cast<int>(subi_.size()) < m + jnum) {
      const size_t cap = 2 * (m + jnum) + NB;
      subi_.resize(cap), subj_.resize(cap);
    }
    const int *set_i = &tset_[type[i] * nt1];
    const double ai = radius[i], xi0 = x[3 * i], xi1 = x[3 * i + 1], xi2 = x[3 * i + 2];
    for (int jj = 0; jj < jnum; ++jj) {
      const int j = jlist[jj] & NEIGHMASK;
      const double d0 = xi0 - x[3 * j], d1 = xi1 - x[3 * j + 1], d2 = xi2 - x[3 * j + 2];
      const double rc = (ai + radius[j]) * gcut + shell;
      subi_[m] = i, subj_[m] = j;
      m += (d0 * d0 + d1 * d1 + d2 * d2 < rc * rc) & set_i[type[j]];
    }
  }
  // Newton off: a pair across a periodic boundary whose two atoms are both owned here is in
  // the list twice (i with o's image, o with i's image). The copy whose i has the smaller
  // tag is kept and gives its j half to the owned o (subs_: the atom that takes j's force
  // and torque, or -1 for a ghost owned elsewhere); with newton on, j itself.
  const int nlocal = atom->nlocal, newton_pair = force->newton_pair;
  const bool by_tag = !newton_pair && atom->map_style && atom->tag_enable;
  const int *tag = atom->tag;
  subs_.resize(subi_.size());
  int kept = 0;
  for (int k = 0; k < m; ++k) {
    const int i = subi_[k], j = subj_[k];
    int js = j;
    if (!newton_pair && j >= nlocal) {
      js = -1;
      const int o = by_tag ? atom->map(tag[j]) : -1;
      if (o >= 0 && o < nlocal && o != i) {
        if (tag[i] > tag[j]) continue;  // o's copy is kept
        js = o;
      }
    }
    subi_[kept] = i, subj_[kept] = j, subs_[kept] = js, ++kept;
  }
  m = nsub_ = kept;
  // a stable counting sort by class: ti * nt1 + tj when both types have one radius, else
  // nt1 * nt1 (constants per pair). Each class starts at a multiple of 8, as a block is
  // computed in whole groups of 8: the lanes between classes are dummy pairs of the
  // class's last i with itself (r = 0: zero forces; virial weight 0; i stays sorted).
  const int nclass = nt1 * nt1 + 1, other = nt1 * nt1;
  std::vector<int> cls(m), count(nclass, 0), start(nclass, 0);
  for (int k = 0; k < m; ++k) {
    const int i = subi_[k], j = subj_[k], ti = type[i], tj = type[j];
    cls[k] = (radius[i] == trad[ti] && radius[j] == trad[tj]) ? ti * nt1 + tj : other;
    ++count[cls[k]];
  }
  segs_.clear();
  int mp = 0;
  for (int c = 0; c < nclass; ++c)
    if (count[c] > 0) {
      start[c] = mp;
      segs_.push_back(Segment{mp, mp + count[c], c, true});
      mp += (count[c] + 7) & ~7;
    }
  // the global virial's weight of each pair: 1/2 for a ghost j owned on another rank with
  // newton off (that rank tallies the other half)
  std::vector<int> si(mp, 0), sj(mp, 0), ss(mp, -1);
  std::vector<double> sw(mp, 0.0);
  for (int k = 0; k < m; ++k) {
    const int at = start[cls[k]]++;
    si[at] = subi_[k], sj[at] = subj_[k], ss[at] = subs_[k];
    sw[at] = subs_[k] >= 0 ? 1.0 : 0.5;
  }
  for (Segment &sg : segs_) {
    for (int k = sg.end; k < ((sg.end + 7) & ~7); ++k) si[k] = sj[k] = si[sg.end - 1];
    // (LIGGGHTS' lists run over i in order, so this holds; the window gather relies on it)
    for (int k = sg.begin + 1; k < sg.end; ++k) sg.sorted = sg.sorted && si[k] >= si[k - 1];
  }
  subi_.swap(si), subj_.swap(sj), subs_.swap(ss), subw_.swap(sw);
  // the pairs of no class, the last segment: constants per pair (prefactors computed once
  // per run of equal radii); its dummy lanes take the last pair's (finite forces, which
  // nothing reads)
  if (!segs_.empty() && segs_.back().cls == other) {
    const int k0 = segs_.back().begin, k1 = segs_.back().end;
    subc_.resize(((mp - k0 + NB - 1) / NB) * NCONST * NB);
    for (int k = k0; k < mp; ++k) {
      const int kr = k < k1 ? k : k1 - 1;
      const double ai = radius[subi_[kr]], aj = radius[subj_[kr]];
      if (ai != ai_c_ || aj != aj_c_) {
        MR::lubrication_prefactors(s_, ai, aj, pc_);
        ai_c_ = ai, aj_c_ = aj;
      }
      set_consts(&subc_[((k - k0) / NB) * NCONST * NB + (k - k0) % NB], NB, pc_, ai, aj,
                 gcut);
    }
  }
  subx_.assign(x, x + 3 * nall);
  subrad_.assign(radius, radius + nall);
  sub_nall_ = nall;
  sub_valid_ = true;
}

void PairMRLubrication::compute(int eflag, int vflag)
{
  if (eflag || vflag) ev_setup(eflag, vflag);
  else evflag = vflag_fdotr = 0;
  if (neighbor->ago == 0) {
    MR::check_radii_not_grown(lmp, STYLE, maxrad_);
    sub_valid_ = false;  // LIGGGHTS' list and the ghosts are new
  }
  if (sublist_stale()) build_sublist();

  // per-atom arrays are contiguous (Memory::create): x[j][q] = x0[3 j + q]
  const double *x = atom->x[0], *v = atom->v[0], *w = atom->omega[0];
  double *f = atom->f[0], *tq = atom->torque[0];
  const int nlocal = atom->nlocal, newton_pair = force->newton_pair, nt1 = atom->ntypes + 1;
  // no energy; the global virial is summed here (as ev_tally_xyz would), the per-atom one
  // goes through ev_tally_xyz
  const bool vatom = evflag && vflag_atom, vglobal = evflag && vflag_global && !vatom;
  double vir[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  if (static_cast<int>(blk_.size()) < NFIELD * NB) blk_.assign(NFIELD * NB, 0.0);
  double *B = blk_.data();

  double vacc[6][8] = {};  // the global virial in 8 partial sums (pair_forces)

  for (size_t sg = 0; sg < segs_.size(); ++sg) {
    const Segment &seg = segs_[sg];
    const bool uniform = seg.cls < nt1 * nt1;
    for (int k0 = seg.begin; k0 < seg.end; k0 += NB) {
      const int n = seg.end - k0 < NB ? seg.end - k0 : NB, n8 = (n + 7) & ~7;
      const int *bi = &subi_[k0], *bj = &subj_[k0], *bs = &subs_[k0];
      gather(bi, bj, x, v, w, B, n8, atom->nlocal + atom->nghost, avx512_, seg.sorted);
      const double *W = vglobal ? &subw_[k0] : nullptr;
      const double *C = uniform ? &ctab_[seg.cls * NCONST]
                                : subc_.data() + ((k0 - seg.begin) / NB) * NCONST * NB;
      if (uniform) block_forces_uniform(C, B, n8, s_.g_min, W, vacc);
      else block_forces_pairwise(C, B, n8, s_.g_min, W, vacc);
      // added pair by pair (a ghost j owned elsewhere writes to a sink), without a branch:
      // the runs of one i are 1-7 pairs long, a branch at their ends mispredicts often
      double sink[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
      for (int k = 0; k < n; ++k) {
        const int i = bi[k], js = bs[k];
        double *fi = f + 3 * i, *ti = tq + 3 * i;
        double *fj = js >= 0 ? f + 3 * js : sink, *tj = js >= 0 ? tq + 3 * js : sink + 3;
        const double F0v = B[F0 * NB + k], F1v = B[F1 * NB + k], F2v = B[F2 * NB + k];
        const double A0 = B[TI0 * NB + k], A1 = B[TI1 * NB + k], A2 = B[TI2 * NB + k];
        const double C0 = B[TJ0 * NB + k], C1 = B[TJ1 * NB + k], C2 = B[TJ2 * NB + k];
        fi[0] += F0v, fi[1] += F1v, fi[2] += F2v;
        ti[0] += A0, ti[1] += A1, ti[2] += A2;
        fj[0] -= F0v, fj[1] -= F1v, fj[2] -= F2v;
        tj[0] += C0, tj[1] += C1, tj[2] += C2;
      }
      if (vatom)
        for (int k = 0; k < n; ++k)
          ev_tally_xyz(bi[k], bs[k] >= 0 ? bs[k] : bj[k], nlocal, newton_pair, 0.0, 0.0,
                       B[F0 * NB + k], B[F1 * NB + k], B[F2 * NB + k], B[D0 * NB + k],
                       B[D1 * NB + k], B[D2 * NB + k]);
    }
  }
  for (int c = 0; c < 6; ++c)
    for (int l = 0; l < 8; ++l) vir[c] += vacc[c][l];
  if (vglobal)
    for (int k = 0; k < 6; ++k) virial[k] += vir[k];
}
