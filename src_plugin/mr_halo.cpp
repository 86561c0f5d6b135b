#include "mr_halo.h"

#include <cmath>
#include <cstddef>
#include <cstdio>

#include "mr_dipole_batch.h"

namespace MR {

namespace {
inline double pos(const HaloRecord &r, int d) { return d == 0 ? r.x : (d == 1 ? r.y : r.z); }

// bins of side >= (rc + skin)/2 over a box: the partners of an atom lie within two bins
struct Bins {
  int n[3];
  double lo[3], inv[3];
  int of(const double *p, int *b) const
  {
    for (int d = 0; d < 3; ++d) {
      b[d] = (int)((p[d] - lo[d]) * inv[d]);
      b[d] = b[d] < 0 ? 0 : (b[d] >= n[d] ? n[d] - 1 : b[d]);
    }
    return (b[2] * n[1] + b[1]) * n[0] + b[0];
  }
  // a lower bound on the distance along d from coordinate c to any entry of bin k: the bin's
  // nominal extent widened by a margin of 1e-6 of a bin (of() rounds at the edges); 0 for
  // the edge bins, which also take the clamped entries
  double gap(int d, int k, double c) const
  {
    if (inv[d] <= 0.0) return 0.0;
    const double w = 1.0 / inv[d], m = 1e-6 * w;
    const double a = k > 0 ? lo[d] + k * w - m : -HUGE_VAL;
    const double e = k < n[d] - 1 ? lo[d] + (k + 1) * w + m : HUGE_VAL;
    return c < a ? a - c : (c > e ? c - e : 0.0);
  }
};
}  // namespace

bool within_half_skin(const std::vector<HaloRecord> &now, const std::vector<HaloRecord> &built,
                      double skin)
{
  if (now.size() != built.size()) return false;
  const double lim = 0.25 * skin * skin;
  for (size_t g = 0; g < now.size(); ++g) {
    const HaloRecord &r = now[g], &r0 = built[g];
    if (r.tag != r0.tag) return false;
    const double dx = r.x - r0.x, dy = r.y - r0.y, dz = r.z - r0.z;
    if (dx * dx + dy * dy + dz * dz > lim) return false;
  }
  return true;
}

double image_bound(double rc, double skin, const double *prd, const int *periodic)
{
  double n = 1.0;
  for (int d = 0; d < 3; ++d)
    if (periodic[d]) n *= 2.0 * std::ceil((rc + skin) / prd[d]) + 1.0;
  return n;
}

bool Halo::list_valid(MPI_Comm world, const std::vector<HaloRecord> &mine, double skin) const
{
  int ok = within_half_skin(mine, built_, skin) ? 1 : 0, all = 0;
  MPI_Allreduce(&ok, &all, 1, MPI_INT, MPI_MIN, world);
  return all != 0;
}

void Halo::build(MPI_Comm world, const HaloGrid &grid, const std::vector<HaloRecord> &mine,
                 const std::vector<int> &local, double rc, double skin, double reach_per_sigma,
                 int nlocal, const double *const *x, const double *radius,
                 InteractsFn interacts, const void *ctx, const double *h)
{
  MPI_Comm_rank(world, &me_);
  const int nmine = (int)mine.size();
  // how far owned atoms have left their subdomains (since LIGGGHTS' last exchange),
  // the most on any rank: every rank's reach includes it
  double over[3] = {0.0, 0.0, 0.0}, reach[3];
  for (int d = 0; d < 3; ++d) {
    double lo, hi;
    subdomain_bounds(grid, d, grid.myloc[d], &lo, &hi);
    for (int p = 0; p < nmine; ++p) {
      const double c = pos(mine[p], d), o = c < lo ? lo - c : (c > hi ? c - hi : 0.0);
      over[d] = o > over[d] ? o : over[d];
    }
  }
  MPI_Allreduce(over, reach, 3, MPI_DOUBLE, MPI_MAX, world);
  for (int d = 0; d < 3; ++d) reach[d] += rc + skin;

  table_ = mine;
  for (int p = 0; p < nmine; ++p) {
    HaloRecord &r = table_[p];
    r.owner = me_, r.index = p, r.img[0] = r.img[1] = r.img[2] = 0;
  }
  exchange_.borders(world, grid, reach, table_);
  built_ = mine;
  local_ = local;
  gidx_.assign(nlocal, -1);
  for (int p = 0; p < nmine; ++p) gidx_[local[p]] = p;

  const int nh = (int)table_.size();
  int base = 1;
  Bins bins;
  for (int d = 0; d < 3; ++d) {
    double lo = nh ? pos(table_[0], d) : 0.0, hi = lo;
    for (int e = 0; e < nh; ++e) {
      const double v = pos(table_[e], d);
      lo = v < lo ? v : lo, hi = v > hi ? v : hi;
      const int a = table_[e].img[d] < 0 ? -table_[e].img[d] : table_[e].img[d];
      base = 2 * a + 1 > base ? 2 * a + 1 : base;
    }
    bins.n[d] = (int)((hi - lo) / (0.5 * (rc + skin)));
    if (bins.n[d] < 1) bins.n[d] = 1;
    bins.lo[d] = lo;
    bins.inv[d] = hi > lo ? bins.n[d] / (hi - lo) : 0.0;
  }
  const int *nbin = bins.n;
  const int nbins = nbin[0] * nbin[1] * nbin[2];

  // entries sorted by bin (stable): the packed arrays, rows and lists are in this order, so
  // the partner search and the evaluation read the bins' entries from contiguous memory;
  // each atom's partners are the same entries in the same order as in table_'s order
  std::vector<int> ebin(nh);
  for (int e = 0; e < nh; ++e) {
    const HaloRecord &r = table_[e];
    const double p[3] = {r.x, r.y, r.z};
    int b[3];
    ebin[e] = bins.of(p, b);
  }
  std::vector<int> start(nbins + 1, 0);
  for (int e = 0; e < nh; ++e) ++start[ebin[e] + 1];
  for (int c = 0; c < nbins; ++c) start[c + 1] += start[c];
  std::vector<int> fill(start.begin(), start.end() - 1);
  order_.resize(nh);
  for (int e = 0; e < nh; ++e) order_[fill[ebin[e]]++] = e;
  // the records in slot order too (for this build only): the candidates within reach read
  // them from contiguous memory
  hrow_.resize(nh);
  std::vector<HaloRecord> slot(nh);
  for (int k = 0; k < nh; ++k) {
    const HaloRecord &r = slot[k] = table_[order_[k]];
    hrow_[k] = r.owner == me_ ? local_[r.index] : nlocal;
  }
  pack(h);

  const double *xs = &xs_[0];
  double rmax = 0.0;  // the largest record radius: no partner of i lies beyond reach_i
  for (int e = 0; e < nh; ++e) rmax = table_[e].R > rmax ? table_[e].R : rmax;
  hfirst_.assign(nlocal + 1, 0);
  hlist_.clear();
  for (int i = 0; i < nlocal; ++i) {
    hfirst_[i] = (int)hlist_.size();
    const int gi = gidx_[i];  // the owned records come first: record index = mine index
    if (gi >= 0) {
      int b[3];
      bins.of(x[i], b);
      // the stencil's bins (and x-runs of bins) wholly beyond reach_i are skipped: they hold
      // no partner, and the partners found keep their order (bit-identical lists)
      const double reach_i = reach_per_sigma * (radius[i] + rmax) + skin;
      for (int z = b[2] - 2; z <= b[2] + 2; ++z)
        for (int y = b[1] - 2; y <= b[1] + 2; ++y) {
          if (z < 0 || z >= nbin[2] || y < 0 || y >= nbin[1]) continue;
          const double gz = bins.gap(2, z, x[i][2]), gy = bins.gap(1, y, x[i][1]);
          const double rem2 = reach_i * reach_i - gz * gz - gy * gy;
          if (rem2 < 0.0) continue;
          const int row = (z * nbin[1] + y) * nbin[0];
          int x0 = b[0] - 2 < 0 ? 0 : b[0] - 2;
          int x1 = b[0] + 2 >= nbin[0] ? nbin[0] - 1 : b[0] + 2;
          const double rem = std::sqrt(rem2);
          while (x0 < b[0] && bins.gap(0, x0, x[i][0]) > rem) ++x0;
          while (x1 > b[0] && bins.gap(0, x1, x[i][0]) > rem) --x1;
          for (int k = start[row + x0]; k < start[row + x1 + 1]; ++k) {
            const double *xj = xs + 4 * k;
            const double dx = x[i][0] - xj[0], dy = x[i][1] - xj[1], dz = x[i][2] - xj[2];
            const double rl = reach_per_sigma * (radius[i] + xj[3]) + skin;
            if (dx * dx + dy * dy + dz * dz >= rl * rl) continue;
            const HaloRecord &r = slot[k];
            if (halo_lists_pair(r.owner != me_, r.index, gi,
                                image_code(r.img[0], r.img[1], r.img[2], base)) &&
                interacts(ctx, i, r))
              hlist_.push_back(k);
          }
        }
    }
  }
  hfirst_[nlocal] = (int)hlist_.size();
  stats_.builds += 1;
  count_exchange();
}

void Halo::refresh(MPI_Comm world, const std::vector<HaloRecord> &mine, const double *h)
{
  for (size_t p = 0; p < mine.size(); ++p) {
    HaloRecord &r = table_[p];
    const int owner = r.owner, index = r.index;
    r = mine[p];
    r.owner = owner, r.index = index, r.img[0] = r.img[1] = r.img[2] = 0;
  }
  exchange_.forward(world, table_);
  pack(h);
  count_exchange();
}

void Halo::count_exchange()
{
  const double held = (double)table_.size();
  stats_.exchanges += 1;
  stats_.sent += exchange_.bytes_sent(), stats_.recv += exchange_.bytes_recv();
  stats_.held_sum += held;
  stats_.held_max = held > stats_.held_max ? held : stats_.held_max;
}

double Halo::memory_bytes() const
{
  const double rec = sizeof(HaloRecord);
  return rec * (table_.capacity() + built_.capacity()) +
         sizeof(int) * (gidx_.capacity() + local_.capacity() + order_.capacity() +
                        hrow_.capacity() + hfirst_.capacity() + hlist_.capacity()) +
         sizeof(double) * (xs_.capacity() + ms_.capacity() + mh_.capacity()) +
         exchange_.memory_bytes();
}

void Halo::stats_line(MPI_Comm world, char *buf, int n) const
{
  int nprocs;
  MPI_Comm_size(world, &nprocs);
  const double ex = stats_.exchanges > 0 ? stats_.exchanges : 1.0;
  // the all-gather received every other rank's records, without the exchange's fields
  const double nmine = (double)built_.size();
  double ntot = 0.0;
  MPI_Allreduce(const_cast<double *>(&nmine), &ntot, 1, MPI_DOUBLE, MPI_SUM, world);
  const double v[6] = {stats_.held_sum / ex, stats_.held_max, stats_.sent / ex,
                       stats_.recv / ex, (ntot - nmine) * offsetof(HaloRecord, owner),
                       memory_bytes()};
  double vmax[6], vsum[6];
  MPI_Allreduce(const_cast<double *>(v), vmax, 6, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(const_cast<double *>(v), vsum, 6, MPI_DOUBLE, MPI_SUM, world);
  snprintf(buf, n,
           "halo_stats ranks %d records %.0f exchanges %.0f builds %.0f | per rank and exchange, "
           "max mean: held %.0f %.1f held_peak %.0f %.1f sent_bytes %.0f %.1f recv_bytes %.0f "
           "%.1f allgather_recv_bytes %.0f %.1f | memory_bytes %.0f %.1f",
           nprocs, ntot, stats_.exchanges, stats_.builds, vmax[0], vsum[0] / nprocs, vmax[1],
           vsum[1] / nprocs, vmax[2], vsum[2] / nprocs, vmax[3], vsum[3] / nprocs, vmax[4],
           vsum[4] / nprocs, vmax[5], vsum[5] / nprocs);
}

void Halo::pack(const double *h)
{
  const int nh = (int)table_.size();
  xs_.resize(4 * (size_t)nh + 4);
  ms_.resize(4 * (size_t)nh + 4);
  mh_.resize(nh + 1);
  for (int k = 0; k < nh; ++k) {  // in bin order (build)
    const HaloRecord &r = table_[order_[k]];
    const double p[3] = {r.x, r.y, r.z};
    pack_atom(p, r.R, r.m, h, &xs_[4 * k], &ms_[4 * k], &mh_[k]);  // flag 1: all have moments
  }
}

}  // namespace MR
