/* liggghts-mr: the staged exchange of pair mr/dipole's own halo (mr_halo.h), as
   LIGGGHTS' Comm::borders: along x, then y, then z, each rank sends to its left and
   right neighbours the records it holds (owned and received in earlier dimensions or
   hops) that lie within reach of the neighbour's subdomain, hop after hop until no
   rank has anything left to pass on (a reach longer than a subdomain, or the box:
   several hops). A record crossing a periodic boundary takes the shift of one period
   and counts it in its image vector. The swaps are kept: later exchanges without a
   rebuild resend the same records (forward), so the list's entry indices stay valid.
   The per-swap steps (select, receive, pack, unpack) are pure, tested in tests/cpp by
   driving a grid of ranks in one process; borders/forward only add MPI_Sendrecv. */

#ifndef MR_HALO_EXCHANGE_H
#define MR_HALO_EXCHANGE_H

#include <mpi.h>

#include <vector>

namespace MR {

// One magnetic atom as exchanged between ranks (MPI_BYTE: ranks of one machine type).
struct HaloRecord {
  double x, y, z;  // position (of this image)
  double R;        // radius
  double m[3];     // moment, A m^2
  int tag, type, mask, molecule;  // molecule -1: none
  int owner, index;  // rank that owns the atom, its index among that rank's records
  int img[3];        // periods this image is shifted by
};

// The processor grid (LIGGGHTS' Comm and Domain, orthogonal box): split[d] holds the
// procgrid[d] + 1 fractional bounds of the subdomains along d (comm->xsplit, ...).
struct HaloGrid {
  int procgrid[3], myloc[3], procneigh[3][2], periodic[3];
  double boxlo[3], prd[3];
  std::vector<double> split[3];
};

// Bounds [lo, hi) along d of the subdomain at grid position loc.
void subdomain_bounds(const HaloGrid &g, int d, int loc, double *lo, double *hi);

// Periods added to a record sent from grid position loc (of n) to the neighbour on side
// dir (0: left, 1: right): +1 from the first position leftwards, -1 from the last
// rightwards, else 0. *blocked: the boundary crossed is not periodic (nothing is sent).
int crossing_images(int loc, int n, int dir, bool periodic, bool *blocked);

// The record's coordinate d, shifted by dimg periods prd, lies within reach of [lo, hi).
bool within_reach(const HaloRecord &r, int d, int dimg, double prd, double lo, double hi,
                  double reach);

class HaloExchange {
 public:
  HaloExchange() : dim_(0), hop_(0), bytes_sent_(0), bytes_recv_(0), complete_(true) {}

  // Starts a build on table (the owned records: owner, index and img set); reach[d]: how
  // far beyond a subdomain along d its rank needs records.
  void begin(const HaloGrid &g, const double *reach);
  // Starts dimension d: the records held now are the sources of its first hop.
  void begin_dim(const std::vector<HaloRecord> &table, int d);
  // One swap of a hop towards side dir: the records of the source that the neighbour
  // needs, shifted, into out (the swap and its list are kept). Returns their number.
  int select(const std::vector<HaloRecord> &table, int dir, std::vector<HaloRecord> &out);
  // The records that came in from the other side in the swap just selected: appended to
  // table; they are the sources of the next hop towards dir.
  void receive(std::vector<HaloRecord> &table, int dir, const HaloRecord *in, int n);
  // After a hop's two swaps, whether any rank sent a record in them (all ranks alike):
  // whether to go on with another hop in this dimension.
  bool end_hop(bool any_sent);

  // A later exchange: swap s's records from table into out, and what came in into table.
  int num_swaps() const { return (int)swaps_.size(); }
  void pack(const std::vector<HaloRecord> &table, int s, std::vector<HaloRecord> &out) const;
  void unpack(std::vector<HaloRecord> &table, int s, const HaloRecord *in) const;
  int recv_count(int s) const { return swaps_[s].last - swaps_[s].first; }

  // MPI drivers of the steps above, on the grid's neighbours (procneigh).
  void borders(MPI_Comm world, const HaloGrid &g, const double *reach,
               std::vector<HaloRecord> &table);
  void forward(MPI_Comm world, std::vector<HaloRecord> &table);
  // false: borders stopped at its bound of hops (a defect, never geometry: the pair fails)
  bool complete() const { return complete_; }

  // bytes of records this rank sent to and received from other ranks in the last borders
  // or forward (a periodic dimension of one rank: copies to itself, not counted)
  double bytes_sent() const { return bytes_sent_; }
  double bytes_recv() const { return bytes_recv_; }
  double memory_bytes() const;

 private:
  struct Swap {
    int dim, dir, sendproc, recvproc, dimg;
    std::vector<int> send;  // table indices sent
    int first, last;        // table block received
  };
  HaloGrid grid_;
  double reach_[3];
  int dim_, hop_;
  int src_[2][2];  // per side: the source block [first, last) of the next hop
  std::vector<Swap> swaps_;
  std::vector<HaloRecord> buf_, rbuf_;
  double bytes_sent_, bytes_recv_;
  bool complete_;
};

}  // namespace MR

#endif
