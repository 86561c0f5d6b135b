#include "mr_halo_exchange.h"

namespace MR {

namespace {
inline double coord(const HaloRecord &r, int d) { return d == 0 ? r.x : (d == 1 ? r.y : r.z); }
inline void shift(HaloRecord &r, int d, int dimg, double prd)
{
  if (!dimg) return;
  (d == 0 ? r.x : (d == 1 ? r.y : r.z)) += dimg * prd;
  r.img[d] += dimg;
}
}  // namespace

void subdomain_bounds(const HaloGrid &g, int d, int loc, double *lo, double *hi)
{
  *lo = g.boxlo[d] + g.split[d][loc] * g.prd[d];
  *hi = g.boxlo[d] + g.split[d][loc + 1] * g.prd[d];
}

int crossing_images(int loc, int n, int dir, bool periodic, bool *blocked)
{
  const bool cross = dir == 0 ? loc == 0 : loc == n - 1;
  *blocked = cross && !periodic;
  return cross ? (dir == 0 ? 1 : -1) : 0;
}

bool within_reach(const HaloRecord &r, int d, int dimg, double prd, double lo, double hi,
                  double reach)
{
  const double c = coord(r, d) + dimg * prd;
  return c >= lo - reach && c < hi + reach;
}

void HaloExchange::begin(const HaloGrid &g, const double *reach)
{
  complete_ = true;
  grid_ = g;
  for (int d = 0; d < 3; ++d) reach_[d] = reach[d];
  swaps_.clear();
}

void HaloExchange::begin_dim(const std::vector<HaloRecord> &table, int d)
{
  dim_ = d, hop_ = 0;
  for (int dir = 0; dir < 2; ++dir) src_[dir][0] = 0, src_[dir][1] = (int)table.size();
}

int HaloExchange::select(const std::vector<HaloRecord> &table, int dir,
                         std::vector<HaloRecord> &out)
{
  const int d = dim_, n = grid_.procgrid[d], loc = grid_.myloc[d];
  Swap s;
  s.dim = d, s.dir = dir;
  s.sendproc = grid_.procneigh[d][dir], s.recvproc = grid_.procneigh[d][1 - dir];
  bool blocked;
  s.dimg = crossing_images(loc, n, dir, grid_.periodic[d] != 0, &blocked);
  double lo, hi;
  subdomain_bounds(grid_, d, (loc + (dir ? 1 : n - 1)) % n, &lo, &hi);
  out.clear();
  for (int k = src_[dir][0]; k < src_[dir][1] && !blocked; ++k)
    if (within_reach(table[k], d, s.dimg, grid_.prd[d], lo, hi, reach_[d])) {
      s.send.push_back(k);
      out.push_back(table[k]);
      shift(out.back(), d, s.dimg, grid_.prd[d]);
    }
  s.first = s.last = (int)table.size();
  swaps_.push_back(s);
  return (int)out.size();
}

void HaloExchange::receive(std::vector<HaloRecord> &table, int dir, const HaloRecord *in, int n)
{
  Swap &s = swaps_.back();
  s.first = (int)table.size();
  table.insert(table.end(), in, in + n);
  s.last = (int)table.size();
  src_[dir][0] = s.first, src_[dir][1] = s.last;
}

bool HaloExchange::end_hop(bool any_sent)
{
  if (!any_sent) {  // nothing left to pass on: the hop's two empty swaps are dropped
    swaps_.resize(swaps_.size() - 2);
    return false;
  }
  // a record passes on while within reach: at most the ranks of reach + a period away
  const int maxhop = grid_.procgrid[dim_] * (2 + (int)(reach_[dim_] / grid_.prd[dim_]));
  if (++hop_ > maxhop) complete_ = false;
  return complete_;
}

void HaloExchange::pack(const std::vector<HaloRecord> &table, int s,
                        std::vector<HaloRecord> &out) const
{
  const Swap &w = swaps_[s];
  out.resize(w.send.size());
  for (size_t k = 0; k < w.send.size(); ++k) {
    out[k] = table[w.send[k]];
    shift(out[k], w.dim, w.dimg, grid_.prd[w.dim]);
  }
}

void HaloExchange::unpack(std::vector<HaloRecord> &table, int s, const HaloRecord *in) const
{
  const Swap &w = swaps_[s];
  for (int k = w.first; k < w.last; ++k) table[k] = in[k - w.first];
}

void HaloExchange::borders(MPI_Comm world, const HaloGrid &g, const double *reach,
                           std::vector<HaloRecord> &table)
{
  const int rec = (int)sizeof(HaloRecord);
  int me;
  MPI_Comm_rank(world, &me);
  begin(g, reach);
  bytes_sent_ = bytes_recv_ = 0.0;
  for (int d = 0; d < 3; ++d) {
    begin_dim(table, d);
    for (bool more = true; more;) {
      int sent = 0;
      for (int dir = 0; dir < 2; ++dir) {
        const int ns = select(table, dir, buf_);
        const Swap &s = swaps_.back();
        int nr = 0;
        MPI_Sendrecv(const_cast<int *>(&ns), 1, MPI_INT, s.sendproc, 0, &nr, 1, MPI_INT,
                     s.recvproc, 0, world, MPI_STATUS_IGNORE);
        rbuf_.resize(nr + 1);
        MPI_Sendrecv(buf_.empty() ? 0 : &buf_[0], rec * ns, MPI_BYTE, s.sendproc, 1, &rbuf_[0],
                     rec * nr, MPI_BYTE, s.recvproc, 1, world, MPI_STATUS_IGNORE);
        receive(table, dir, &rbuf_[0], nr);
        if (s.sendproc != me) bytes_sent_ += (double)rec * ns;  // not the copies to itself
        if (s.recvproc != me) bytes_recv_ += (double)rec * nr;
        sent += ns;
      }
      int any = 0;
      MPI_Allreduce(&sent, &any, 1, MPI_INT, MPI_MAX, world);
      more = end_hop(any != 0);
    }
  }
}

void HaloExchange::forward(MPI_Comm world, std::vector<HaloRecord> &table)
{
  const int rec = (int)sizeof(HaloRecord);
  int me;
  MPI_Comm_rank(world, &me);
  bytes_sent_ = bytes_recv_ = 0.0;
  for (int s = 0; s < num_swaps(); ++s) {
    pack(table, s, buf_);
    const int ns = (int)buf_.size(), nr = recv_count(s);
    rbuf_.resize(nr + 1);
    MPI_Sendrecv(buf_.empty() ? 0 : &buf_[0], rec * ns, MPI_BYTE, swaps_[s].sendproc, 2,
                 &rbuf_[0], rec * nr, MPI_BYTE, swaps_[s].recvproc, 2, world, MPI_STATUS_IGNORE);
    unpack(table, s, &rbuf_[0]);
    if (swaps_[s].sendproc != me) bytes_sent_ += (double)rec * ns;
    if (swaps_[s].recvproc != me) bytes_recv_ += (double)rec * nr;
  }
}

double HaloExchange::memory_bytes() const
{
  double b = (double)sizeof(HaloRecord) * (buf_.capacity() + rbuf_.capacity());
  for (size_t s = 0; s < swaps_.size(); ++s)
    b += sizeof(Swap) + sizeof(int) * swaps_[s].send.capacity();
  return b;
}

}  // namespace MR
