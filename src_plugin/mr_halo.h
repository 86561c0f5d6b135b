/* liggghts-mr: pair mr/dipole's own halo (keyword halo, doc/pair_mr_dipole.md).
   On a rebuild each rank gets, by the staged exchange of mr_halo_exchange.h, the
   magnetic atoms and periodic images that lie within reach of its subdomain, and
   lists the partners of each owned atom within cutoff + skin; between rebuilds the
   same records are resent with their current data. No LIGGGHTS here: the pair hands
   in plain arrays; the geometry rules are pure functions (tests/cpp). */

#ifndef MR_HALO_H
#define MR_HALO_H

#include <mpi.h>

#include <cmath>
#include <vector>

#include "mr_halo_exchange.h"

namespace MR {

// Code of the image shift (sx, sy, sz), |s| <= (base-1)/2: antisymmetric in the shift.
inline int image_code(int sx, int sy, int sz, int base) { return (sx * base + sy) * base + sz; }

// Which side lists a pair (owned atom of record index gi, entry of record index g with
// image code c): an entry of another rank's atom always (each rank keeps its own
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

// Counts of the exchanges of a run (halo_stats, doc/pair_mr_dipole.md).
struct HaloStats {
  double exchanges, builds, sent, recv, held_sum, held_max;
  HaloStats() : exchanges(0), builds(0), sent(0), recv(0), held_sum(0), held_max(0) {}
};

class Halo {
 public:
  Halo() : me_(0) {}
  // Owned atom i partners record g (pair_coeff types, neigh_modify exclude).
  typedef bool (*InteractsFn)(const void *ctx, int i, const HaloRecord &g);

  // The list of the last build serves the owned records mine: on every rank the same
  // atoms as then, none moved skin/2 or more (collective: all ranks decide alike).
  bool list_valid(MPI_Comm world, const std::vector<HaloRecord> &mine, double skin) const;
  // Rebuild: the staged exchange on grid of the owned records mine (local[p]: the owned
  // index of mine[p]), reaching rc + skin beyond the subdomains (and as far as owned atoms
  // have left theirs; rc: the largest pair reach), and the partners of each owned atom within
  // the pair's reach + skin, reach_per_sigma (R_i + R_j) + skin (reach_per_sigma:
  // MR::dipole_reach_per_sigma, mr_reach.h); h as in pack.
  void build(MPI_Comm world, const HaloGrid &grid, const std::vector<HaloRecord> &mine,
             const std::vector<int> &local, double rc, double skin, double reach_per_sigma,
             int nlocal,
             const double *const *x, const double *radius, InteractsFn interacts,
             const void *ctx, const double *h);
  bool complete() const { return exchange_.complete(); }  // see HaloExchange::complete
  // Between rebuilds: the records of the last build with the current data of mine.
  void refresh(MPI_Comm world, const std::vector<HaloRecord> &mine, const double *h);

  int record_index(int i) const { return gidx_[i]; }  // owned atom -> record, -1: none
  const int *partners(int i) const { return hlist_.data() + hfirst_[i]; }
  int num_partners(int i) const { return hfirst_[i + 1] - hfirst_[i]; }
  // packed entries (the records held, in the bin order of the last build: partners() are
  // slots of these) and each slot's accumulator row (owned atom, or nlocal: dropped)
  const double *xs() const { return xs_.data(); }
  const double *ms() const { return ms_.data(); }
  const double *mh() const { return mh_.data(); }
  const int *rows() const { return hrow_.data(); }

  const HaloStats &stats() const { return stats_; }
  void reset_stats() { stats_ = HaloStats(); }
  double memory_bytes() const;
  // One line of this run's counts, per rank and exchange, max and mean over the ranks,
  // with what the all-gather of every record to every rank would receive (collective;
  // the line is complete on rank 0).
  void stats_line(MPI_Comm world, char *buf, int n) const;

 private:
  // Positions, radii and moments of the records held, packed 4 per entry like the pair
  // packs its atoms (h: the moments' common direction, also m.h).
  void pack(const double *h);
  void count_exchange();

  HaloExchange exchange_;
  std::vector<HaloRecord> table_, built_;  // records held (owned first); owned at the build
  std::vector<int> gidx_;                  // owned atom -> record index
  std::vector<int> local_;                 // owned records' owned indices
  std::vector<int> order_;                 // slot (bin order) -> record index
  std::vector<int> hrow_, hfirst_, hlist_;  // slots' rows; CSR lists of slots
  std::vector<double> xs_, ms_, mh_;
  int me_;
  HaloStats stats_;
};

}  // namespace MR

#endif
