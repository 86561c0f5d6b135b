/* liggghts-mr: pair mr/dipole's own halo (keyword halo, doc/pair_mr_dipole.md).
   Every rank receives the magnetic atoms of all ranks (one MPI_Allgatherv of
   HaloRecords) and keeps the periodic images that can reach its subdomain, with
   a list of partners per owned atom within cutoff + skin. No LIGGGHTS here: the
   pair hands in plain arrays; the geometry rules are pure functions (tests/cpp). */

#ifndef MR_HALO_H
#define MR_HALO_H

#include <mpi.h>

#include <cmath>
#include <vector>

namespace MR {

// One magnetic atom as sent to every rank (MPI_BYTE: ranks of one machine type).
struct HaloRecord {
  double x, y, z;  // position
  double R;        // radius
  double m[3];     // moment, A m^2
  int tag, type, mask, molecule;  // molecule -1: none
};

// Periodic images along one dimension of period prd: the largest |s| of the shifts
// s*prd that can bring a coordinate in [gmin, gmax] into [lo, hi).
inline int image_range(double lo, double hi, double gmin, double gmax, double prd)
{
  const int smin = (int)std::floor((lo - gmax) / prd);
  const int smax = (int)std::ceil((hi - gmin) / prd);
  return -smin > smax ? -smin : smax;
}

// Code of the image shift (sx, sy, sz), |s| <= (base-1)/2: antisymmetric in the shift.
inline int image_code(int sx, int sy, int sz, int base) { return (sx * base + sy) * base + sz; }

// Which side lists a pair (owned atom of gathered index gi, entry of gathered atom g
// with image code c): an entry of another rank's atom always (each rank keeps its own
// atom's share); of two atoms owned here the higher index, of an atom and its own
// image the positive code, so that each such pair is listed once.
inline bool halo_lists_pair(bool other_rank, int g, int gi, int code)
{
  return other_rank || g > gi || (g == gi && code > 0);
}

// The list built from `built` still serves `now`: the same atoms in the same order
// (tags), none moved half the skin or more.
bool within_half_skin(const std::vector<HaloRecord> &now, const std::vector<HaloRecord> &built,
                      double skin);

// Upper bound of the periodic images per atom that a cutoff rc + skin reaches, in a box
// of periods prd (periodic[d] != 0): prod over periodic d of 2 ceil((rc + skin)/prd) + 1.
// The pair refuses, at init, a cutoff beyond MAX_IMAGES or natoms * images beyond
// MAX_ENTRIES (doc/pair_mr_dipole.md), instead of running out of memory.
double image_bound(double rc, double skin, const double *prd, const int *periodic);
const double HALO_MAX_IMAGES = 1000.0;
const double HALO_MAX_ENTRIES = 1.0e7;

class Halo {
 public:
  Halo() : mine0_(0), mine1_(0), maxn_(0) {}
  // Owned atom i partners gathered atom g (pair_coeff types, neigh_modify exclude).
  typedef bool (*InteractsFn)(const void *ctx, int i, const HaloRecord &g);

  // All ranks' records in rank order; local[p] is the owned index of mine[p].
  void gather(MPI_Comm world, const std::vector<HaloRecord> &mine,
              const std::vector<int> &local, int nlocal);
  // The list of the last build serves this gathering (no reneighboring since: checked
  // by the caller); every rank sees the same data, so all decide alike.
  bool list_valid(double skin) const { return within_half_skin(all_, built_, skin); }
  // Images of the gathered atoms within rc + skin of the subdomain [sublo, subhi) and of
  // the owned atoms x (which may have left it), and the partners of each owned atom
  // within cutf (R_i + R_j) + skin; h as in pack.
  void build(const double *sublo, const double *subhi, const double *prd, const int *periodic,
             double rc, double skin, double cutf, int nlocal, const double *const *x,
             const double *radius, InteractsFn interacts, const void *ctx, const double *h);
  // Positions, radii and moments of the entries from this gathering, packed 4 per entry
  // like the pair packs its atoms (h: the moments' common direction, also m.h).
  void pack(const double *h);

  int gathered_index(int i) const { return gidx_[i]; }  // owned atom -> gathered, -1: none
  const int *partners(int i) const { return hlist_.data() + hfirst_[i]; }
  int num_partners(int i) const { return hfirst_[i + 1] - hfirst_[i]; }
  int max_partners() const { return maxn_; }
  // packed entries and each entry's accumulator row (owned atom, or nlocal: dropped)
  const double *xs() const { return xs_.data(); }
  const double *ms() const { return ms_.data(); }
  const double *mh() const { return mh_.data(); }
  const int *rows() const { return hrow_.data(); }

 private:
  std::vector<HaloRecord> all_, built_;  // gathered now; at the list's build
  std::vector<int> gidx_;                // owned atom -> gathered index
  int mine0_, mine1_;                    // this rank's gathered indices [mine0_, mine1_)
  std::vector<int> local_;               // this rank's gathered atoms' owned indices
  std::vector<int> hg_, hrow_, hfirst_, hlist_;  // entry: gathered index, row; CSR lists
  std::vector<double> hshift_, xs_, ms_, mh_;
  int maxn_;
};

}  // namespace MR

#endif
