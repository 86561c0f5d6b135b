/* liggghts-mr: the pair loop of a pair style, written once (the HOOMD-blue evaluator
   pattern): a kernel K holds the pair formula of one pair, this template the rest: the pair
   list in classes and blocks, the gather of the atoms' data into a block, the lanes and their
   padding, the vectorized loop over a block with its global virial, the scatter of the
   forces and torques, and the SIMD dispatch (AVX-512 gathers and the kernel's clones for
   AVX-512, AVX2+FMA and the baseline, chosen at run time). No LIGGGHTS: the pair style
   (the adapter) builds the candidate pairs from its neighbour list and calls run().
   Used by pair mr/lubrication (kernel MR::LubricationKernel, mr_lubrication.h; whole:
   doc/pair_mr_lubrication.md, "The pair loop") and pair mr/dipole (kernels
   MR::DipoleKernel, MR::DipoleAlignedKernel, mr_dipole_batch.h; the blocks only:
   doc/pair_mr_dipole.md, "Speed"). Tests: tests/cpp/test_pair_engine.cpp,
   tests/cpp/test_dipole_engine.cpp.

   The kernel K provides:
     FMA                compile its blocks with FMA contraction (block)
     NFIELD             fields of a block (NB doubles each): its inputs and outputs
     NCONST             constants of a pair (one set per class, or one per pair)
     DEL, FORCE, TI, TJ the first of 3 fields each: x_i - x_j (gathered), the force on i
                        (j gets -F), the torques on i and j (outputs)
     NGATHER            the number of gathered fields; static GatherField gather_field(g):
                        the gather's field g (a constexpr function, folded by the compiler);
                        (run only: a kernel used through block_uniform alone, as the dipole's,
                        has its block filled by its adapter)
     void pair(const double *c, int cs, double *b) const
                        one pair: constant q at c[q cs], field q at b[q NB]; writes FORCE,
                        TI, TJ, without branches; a pair outside its cutoff gives exact
                        zeros, a dummy lane (i = j, x_i - x_j = 0) finite values (it is not
                        scattered and weighs 0 in the virial).                        */

#ifndef MR_PAIR_ENGINE_H
#define MR_PAIR_ENGINE_H

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "mr_simd.h"

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
    !defined(MR_NO_AVX512_GATHER)
#include <immintrin.h>
#define MR_AVX512_GATHER 1
#endif

// The kernel's clones: MR_SIMD_CLONES (mr_simd.h)
#define MR_ENGINE_CLONES MR_SIMD_CLONES

namespace MR {
namespace engine {

const int NB = 64;    // pairs per block
const int LANES = 8;  // pairs per group: one 512-bit vector of doubles; classes are padded to it

// A gathered field: 3 block fields from `field` on, from a per-atom array a[3 n + q]
enum GatherMode { I_MINUS_J, J_MINUS_I, OF_I, OF_J };
struct GatherField {
  int field, mode;
};

// Pairs [begin, end) of the list, all of class cls (end - begin padded up to a multiple of
// LANES with dummy pairs)
struct Segment {
  int begin, end, cls;
  bool sorted;  // i does not decrease over them (the window gather needs it)
};

// The pair list: pairs (i, j), the atom s that takes j's share (-1: none, a sink), the
// global virial's weight w of each pair, grouped by class. A class below nuniform has one
// set of constants (the adapter's table, NCONST per class); the pairs of the other classes
// have their own, in blocks (pair_consts, filled by set_pair_consts).
struct PairList {
  std::vector<int> i, j, s;
  std::vector<double> w, pair_consts;
  std::vector<Segment> segs;
  int nuniform;
  PairList() : nuniform(0) {}
  int size() const { return static_cast<int>(i.size()); }
  // the slot of pair k's constant 0 in pair_consts (stride NB) within segment sg
  static int const_slot(const Segment &sg, int k, int nconst)
  {
    return ((k - sg.begin) / NB) * nconst * NB + (k - sg.begin) % NB;
  }
};

// The m pairs (pi, pj, ps, pw) of classes cls[k] in [0, nclass) into L: a stable counting
// sort by class, each class starting at a multiple of LANES; the lanes between classes are
// dummy pairs of the class's last i with itself (x_i - x_j = 0: zero forces; weight 0; i
// stays sorted).
inline void sort_by_class(const int *pi, const int *pj, const int *ps, const double *pw,
                          const int *cls, int m, int nclass, int nuniform, PairList &L)
{
  std::vector<int> count(nclass, 0), start(nclass, 0);
  for (int k = 0; k < m; ++k) ++count[cls[k]];
  L.segs.clear();
  L.nuniform = nuniform;
  int mp = 0;
  for (int c = 0; c < nclass; ++c)
    if (count[c] > 0) {
      start[c] = mp;
      L.segs.push_back(Segment{mp, mp + count[c], c, true});
      mp += (count[c] + LANES - 1) & ~(LANES - 1);
    }
  L.i.assign(mp, 0), L.j.assign(mp, 0), L.s.assign(mp, -1), L.w.assign(mp, 0.0);
  for (int k = 0; k < m; ++k) {
    const int at = start[cls[k]]++;
    L.i[at] = pi[k], L.j[at] = pj[k], L.s[at] = ps[k], L.w[at] = pw[k];
  }
  for (Segment &sg : L.segs) {
    const int pad = (sg.end + LANES - 1) & ~(LANES - 1);
    for (int k = sg.end; k < pad; ++k) L.i[k] = L.j[k] = L.i[sg.end - 1];
    for (int k = sg.begin + 1; k < sg.end; ++k) sg.sorted = sg.sorted && L.i[k] >= L.i[k - 1];
  }
}

// The constants of the pairs of the classes >= nuniform: set(k, c, NB) writes pair k's at
// c[q NB]; the dummy lanes take their segment's last pair's (finite forces, zeroed by x_i -
// x_j = 0). set is called in list order within each segment.
template <class SET>
void set_pair_consts(PairList &L, int nconst, SET set)
{
  int total = 0;
  for (const Segment &sg : L.segs)
    if (sg.cls >= L.nuniform) total += ((sg.end - sg.begin + NB - 1) / NB) * nconst * NB;
  L.pair_consts.assign(total, 0.0);
  int base = 0;
  for (const Segment &sg : L.segs) {
    if (sg.cls < L.nuniform) continue;
    const int pad = (sg.end + LANES - 1) & ~(LANES - 1);
    for (int k = sg.begin; k < pad; ++k)
      set(k < sg.end ? k : sg.end - 1, &L.pair_consts[base + PairList::const_slot(sg, k, nconst)],
          NB);
    base += ((sg.end - sg.begin + NB - 1) / NB) * nconst * NB;
  }
}

// Has a coordinate of an atom moved more than h since x0 (then |displacement| <= sqrt(3) h),
// or a radius changed since r0? Branch-free (the sign bit of h - |dx| and the changed bits of
// the radii, OR-ed as integers), a loop that GCC vectorizes.
template <class T>
MR_ENGINE_CLONES bool moved_or_resized(const T *x, const T *x0, const T *radius, const T *r0,
                                       int n, T h)
{
  static_assert(sizeof(T) == sizeof(uint64_t), "doubles");
  uint64_t moved = 0, changed = 0;
  for (int k = 0; k < 3 * n; ++k) {
    const T room = h - std::fabs(x[k] - x0[k]);
    uint64_t u;
    std::memcpy(&u, &room, sizeof u);
    moved |= u;
  }
  for (int k = 0; k < n; ++k) {
    uint64_t a, b;
    std::memcpy(&a, &radius[k], sizeof a);
    std::memcpy(&b, &r0[k], sizeof b);
    changed |= a ^ b;
  }
  return (moved >> 63) || changed;
}

// ---- the gather: the kernel's gathered fields of n pairs (a multiple of LANES) into B ----
// src[g]: the per-atom array of gathered field g (3 doubles an atom, contiguous).
// Component q of field G of one pair (i, j), then of the next field: unrolled at compile
// time, so that each field loads only the sides its mode needs.
template <class K, int G, bool END = (G == K::NGATHER)>
struct GatherPair {
  static inline __attribute__((always_inline)) void run(int i, int j, int q,
                                                        const double *const *src, double *b)
  {
    constexpr GatherField gf = K::gather_field(G);
    const double *a = src[G];
    const double ai = gf.mode == OF_J ? 0.0 : a[3 * i + q];
    const double aj = gf.mode == OF_I ? 0.0 : a[3 * j + q];
    b[(gf.field + q) * NB] = gf.mode == I_MINUS_J ? ai - aj
                             : gf.mode == J_MINUS_I ? aj - ai
                             : gf.mode == OF_I      ? ai
                                                    : aj;
    GatherPair<K, G + 1>::run(i, j, q, src, b);
  }
};
template <class K, int G>
struct GatherPair<K, G, true> {
  static inline void run(int, int, int, const double *const *, double *) {}
};

template <class K>
inline __attribute__((always_inline)) void gather_scalar(const int *bi, const int *bj,
                                                         const double *const *src, double *B,
                                                         int n)
{
  for (int k = 0; k < n; ++k)
    for (int q = 0; q < 3; ++q) GatherPair<K, 0>::run(bi[k], bj[k], q, src, B + k);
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
// The same loads and subtractions as gather_scalar, so the same bits: AVX-512 gathers (up to
// 6 per field and 8 pairs instead of 48 scalar loads), the i side from a window where the
// segment is sorted and the 8 pairs' i lie within 8 consecutive atoms (nall: atoms in the
// arrays, so that the window stays inside them).
template <class K>
__attribute__((target("avx512f"))) void gather_avx512(const int *bi, const int *bj,
                                                      const double *const *src, double *B,
                                                      int n, int nall, bool sorted)
{
  // (the masked form with all lanes set: GCC 12 warns about the unmasked one's undefined
  // pass-through operand)
#define MR_GATHER(idx, base) _mm512_mask_i32gather_pd(zero, 0xff, idx, base, 8)
  const __m512d zero = _mm512_setzero_pd();
  for (int k = 0; k < n; k += LANES) {
    const __m256i ii = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(bi + k));
    __m256i jj = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(bj + k));
    jj = _mm256_add_epi32(jj, _mm256_add_epi32(jj, jj));
    const int i0 = bi[k];
    const bool window = sorted && bi[k + 7] >= i0 && bi[k + 7] - i0 < 8 && i0 + 8 <= nall;
    __m512i idx[3];
    __mmask8 hi[3];
    __m256i i3 = _mm256_add_epi32(ii, _mm256_add_epi32(ii, ii));  // a[3 i + q]
    if (window) {
      // lane l's row is i_l - i0 < 8 of the window
      const __m512i d =
          _mm512_maskz_cvtepi32_epi64(0xff, _mm256_sub_epi32(ii, _mm256_set1_epi32(i0)));
      const __m512i d3 = _mm512_add_epi64(d, _mm512_add_epi64(d, d));
      for (int q = 0; q < 3; ++q) {
        idx[q] = _mm512_add_epi64(d3, _mm512_set1_epi64(q));
        hi[q] = _mm512_cmpge_epi64_mask(idx[q], _mm512_set1_epi64(16));
      }
    }
    for (int g = 0; g < K::NGATHER; ++g) {
      const GatherField gf = K::gather_field(g);
      const double *a = src[g];
      __m512d ai[3], aj[3];
      if (gf.mode != OF_J) {
        if (window) rows_window(a + 3 * i0, idx, hi, ai);
        else
          for (int q = 0; q < 3; ++q) ai[q] = MR_GATHER(i3, a + q);
      }
      if (gf.mode != OF_I)
        for (int q = 0; q < 3; ++q) aj[q] = MR_GATHER(jj, a + q);
      for (int q = 0; q < 3; ++q) {
        const __m512d r = gf.mode == I_MINUS_J ? _mm512_sub_pd(ai[q], aj[q])
                          : gf.mode == J_MINUS_I ? _mm512_sub_pd(aj[q], ai[q])
                          : gf.mode == OF_I      ? ai[q]
                                                 : aj[q];
        _mm512_storeu_pd(B + (gf.field + q) * NB + k, r);
      }
    }
  }
#undef MR_GATHER
}
#endif

// Does this CPU take the AVX-512 gather? (false where it is not built)
inline bool avx512_gather_available()
{
#ifdef MR_AVX512_GATHER
  return __builtin_cpu_supports("avx512f");
#else
  return false;
#endif
}

template <class K>
inline void gather(const int *bi, const int *bj, const double *const *src, double *B, int n,
                   int nall, bool avx512, bool sorted)
{
#ifdef MR_AVX512_GATHER
  if (avx512) return gather_avx512<K>(bi, bj, src, B, n, nall, sorted);
#else
  (void)nall, (void)avx512, (void)sorted;
#endif
  gather_scalar<K>(bi, bj, src, B, n);
}

// ---- the block: the kernel over n pairs (a multiple of LANES), with VIRIAL the global
// virial sum_pairs w (x_i - x_j) F_i in LANES partial sums per component (a single sum would
// not vectorize: no reassociation). Independent iterations without branches: one loop that
// GCC vectorizes. Constants: one class's (UNIFORM, c[q]) or each pair's (c[q NB + k]).
// Inlined into the block functions below, it takes their floating-point contraction.
template <class K, bool UNIFORM, bool VIRIAL>
inline __attribute__((always_inline)) void block_lanes(const K &kern, const double *__restrict C,
                                                       double *__restrict B, int n,
                                                       const double *__restrict W,
                                                       double (*__restrict acc)[LANES])
{
  const K kl = kern;  // (its parameters in registers: no reload after the stores into B)
  for (int k0 = 0; k0 < n; k0 += LANES)
    for (int l = 0; l < LANES; ++l) {
      const int k = k0 + l;
      kl.pair(UNIFORM ? C : C + k, UNIFORM ? 1 : NB, B + k);
      if (VIRIAL) {
        const double *d = B + K::DEL * NB + k, *F = B + K::FORCE * NB + k;
        const double d0 = W[k] * d[0], d1 = W[k] * d[NB], d2 = W[k] * d[2 * NB];
        acc[0][l] += d0 * F[0], acc[1][l] += d1 * F[NB], acc[2][l] += d2 * F[2 * NB];
        acc[3][l] += d0 * F[NB], acc[4][l] += d0 * F[2 * NB], acc[5][l] += d1 * F[2 * NB];
      }
    }
}

// A block's forces, and its global virial into acc unless W is null (one call per block), in
// the kernel's clones, with one class's constants (UNIFORM) or each pair's. Two sets, chosen
// by the kernel's K::FMA: block_fma compiled with FMA contraction (the AVX2 and AVX-512
// clones then differ from the baseline's, which has no FMA, in the last bits; each is
// deterministic), block_exact without (every clone the same bits as a scalar loop of the
// kernel's formula without FMA).
#define MR_ENGINE_BLOCK(NAME)                                                                  \
  template <class K, bool UNIFORM>                                                            \
  MR_ENGINE_CLONES void NAME(const K &kern, const double *C, double *B, int n, const double *W, \
                             double(*acc)[LANES])                                             \
  {                                                                                           \
    if (W) block_lanes<K, UNIFORM, true>(kern, C, B, n, W, acc);                              \
    else block_lanes<K, UNIFORM, false>(kern, C, B, n, W, acc);                               \
  }
#pragma GCC push_options
#pragma GCC optimize("fp-contract=fast")
MR_ENGINE_BLOCK(block_fma)
#pragma GCC pop_options
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")
MR_ENGINE_BLOCK(block_exact)
#pragma GCC pop_options
#undef MR_ENGINE_BLOCK

template <class K, bool UNIFORM>
inline void block(const K &kern, const double *C, double *B, int n, const double *W,
                  double (*acc)[LANES])
{
  if (K::FMA) block_fma<K, UNIFORM>(kern, C, B, n, W, acc);
  else block_exact<K, UNIFORM>(kern, C, B, n, W, acc);
}
template <class K>
inline void block_uniform(const K &kern, const double *C, double *B, int n, const double *W,
                          double (*acc)[LANES])
{
  block<K, true>(kern, C, B, n, W, acc);
}

// The n pairs' forces and torques added to the atoms (f, tq: 3 doubles an atom) pair by pair:
// F to i, -F and T_j to s (a pair with s < 0 writes to a sink), T_i to i. Without a branch:
// the runs of one i are 1-7 pairs long, a branch at their ends mispredicts often. (noinline:
// with registers of its own; inlined into run, f, tq and bs are reloaded from the stack per
// pair.)
template <class K>
__attribute__((noinline)) void scatter(const int *bi, const int *bs, const double *B, int n, double *f, double *tq)
{
  double sink[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const double *Fb = B + K::FORCE * NB, *Ib = B + K::TI * NB, *Jb = B + K::TJ * NB;
  for (int k = 0; k < n; ++k) {
    const int i = bi[k], js = bs[k];
    double *fi = f + 3 * i, *ti = tq + 3 * i;
    double *fj = js >= 0 ? f + 3 * js : sink, *tj = js >= 0 ? tq + 3 * js : sink + 3;
    const double F0 = Fb[k], F1 = Fb[NB + k], F2 = Fb[2 * NB + k];
    const double A0 = Ib[k], A1 = Ib[NB + k], A2 = Ib[2 * NB + k];
    const double C0 = Jb[k], C1 = Jb[NB + k], C2 = Jb[2 * NB + k];
    fi[0] += F0, fi[1] += F1, fi[2] += F2;
    ti[0] += A0, ti[1] += A1, ti[2] += A2;
    fj[0] -= F0, fj[1] -= F1, fj[2] -= F2;
    tj[0] += C0, tj[1] += C1, tj[2] += C2;
  }
}

// No per-pair tally (run's default)
struct NoTally {
  void operator()(const int *, const int *, const int *, const double *, int) const {}
};

// One step over the list: per block gather, the kernel (with the global virial where vir is
// not null: added to vir[6]), scatter, and tally(bi, bj, bs, B, n) of each block's real pairs
// where TALLY (the adapter's per-atom virial). uniform: NCONST constants per class below
// L.nuniform. B: a block's fields, NFIELD * NB doubles. nall: atoms in src.
template <class K, class TALLY>
void run(const K &kern, const PairList &L, const double *uniform, const double *const *src,
         int nall, bool avx512, double *f, double *tq, double *B, double *vir, bool tally_on,
         const TALLY &tally)
{
  double acc[6][LANES] = {};
  int pbase = 0;  // the current segment's first block in L.pair_consts
  for (const Segment &sg : L.segs) {
    const bool uni = sg.cls < L.nuniform;
    for (int k0 = sg.begin; k0 < sg.end; k0 += NB) {
      const int n = sg.end - k0 < NB ? sg.end - k0 : NB, n8 = (n + LANES - 1) & ~(LANES - 1);
      const int *bi = &L.i[k0], *bj = &L.j[k0], *bs = &L.s[k0];
      gather<K>(bi, bj, src, B, n8, nall, avx512, sg.sorted);
      const double *W = vir ? &L.w[k0] : nullptr;
      if (uni) block<K, true>(kern, uniform + sg.cls * K::NCONST, B, n8, W, acc);
      else
        block<K, false>(kern, L.pair_consts.data() + pbase + ((k0 - sg.begin) / NB) * K::NCONST * NB,
                          B, n8, W, acc);
      scatter<K>(bi, bs, B, n, f, tq);
      if (tally_on) tally(bi, bj, bs, B, n);
    }
    if (!uni) pbase += ((sg.end - sg.begin + NB - 1) / NB) * K::NCONST * NB;
  }
  if (!vir) return;
  double v[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  for (int c = 0; c < 6; ++c)
    for (int l = 0; l < LANES; ++l) v[c] += acc[c][l];
  for (int c = 0; c < 6; ++c) vir[c] += v[c];
}

}  // namespace engine
}  // namespace MR

#endif
