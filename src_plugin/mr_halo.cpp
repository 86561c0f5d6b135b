#include "mr_halo.h"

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

void Halo::gather(MPI_Comm world, const std::vector<HaloRecord> &mine,
                  const std::vector<int> &local, int nlocal)
{
  int nprocs, me;
  MPI_Comm_size(world, &nprocs);
  MPI_Comm_rank(world, &me);
  const int nsend = (int)mine.size();
  const int rec = (int)sizeof(HaloRecord);
  std::vector<int> counts(nprocs), cr(nprocs), dr(nprocs);
  MPI_Allgather(const_cast<int *>(&nsend), 1, MPI_INT, &counts[0], 1, MPI_INT, world);
  int ntotal = 0;
  for (int p = 0; p < nprocs; ++p) {
    if (p == me) mine0_ = ntotal;
    dr[p] = rec * ntotal, cr[p] = rec * counts[p];
    ntotal += counts[p];
  }
  mine1_ = mine0_ + nsend;
  all_.resize(ntotal + 1);
  MPI_Allgatherv(nsend ? const_cast<HaloRecord *>(&mine[0]) : 0, rec * nsend, MPI_BYTE,
                 &all_[0], &cr[0], &dr[0], MPI_BYTE, world);
  all_.resize(ntotal);
  local_ = local;
  gidx_.assign(nlocal, -1);
  for (int p = 0; p < nsend; ++p) gidx_[local[p]] = mine0_ + p;
}

void Halo::build(const double *sublo, const double *subhi, const double *prd,
                 const int *periodic, double rc, double skin, double cutf, int nlocal,
                 const double *const *x, const double *radius, InteractsFn interacts,
                 const void *ctx, const double *h)
{
  const int ntotal = (int)all_.size();
  const double pad = rc + skin;
  int nimg[3], base = 1;
  double lo[3], hi[3];
  Bins bins;
  for (int d = 0; d < 3; ++d) {
    lo[d] = sublo[d], hi[d] = subhi[d];
    for (int i = 0; i < nlocal; ++i) {
      lo[d] = x[i][d] < lo[d] ? x[i][d] : lo[d];
      hi[d] = x[i][d] > hi[d] ? x[i][d] : hi[d];
    }
    lo[d] -= pad, hi[d] += pad;
    nimg[d] = 0;
    if (periodic[d] && ntotal > 0) {
      double gmin = pos(all_[0], d), gmax = gmin;
      for (int g = 1; g < ntotal; ++g) {
        const double v = pos(all_[g], d);
        gmin = v < gmin ? v : gmin, gmax = v > gmax ? v : gmax;
      }
      nimg[d] = image_range(lo[d], hi[d], gmin, gmax, prd[d]);
    }
    if (2 * nimg[d] + 1 > base) base = 2 * nimg[d] + 1;
    bins.n[d] = (int)((hi[d] - lo[d]) / (0.5 * (rc + skin)));
    if (bins.n[d] < 1) bins.n[d] = 1;
    bins.lo[d] = lo[d];
    bins.inv[d] = bins.n[d] / (hi[d] - lo[d]);
  }
  const int *nbin = bins.n;
  const int nbins = nbin[0] * nbin[1] * nbin[2];

  hg_.clear(), hshift_.clear();
  std::vector<int> ebin, hcode;
  for (int g = 0; g < ntotal; ++g) {
    const HaloRecord &r = all_[g];
    for (int sx = -nimg[0]; sx <= nimg[0]; ++sx)
      for (int sy = -nimg[1]; sy <= nimg[1]; ++sy)
        for (int sz = -nimg[2]; sz <= nimg[2]; ++sz) {
          const double s[3] = {sx * prd[0], sy * prd[1], sz * prd[2]};
          const double p[3] = {r.x + s[0], r.y + s[1], r.z + s[2]};
          if (p[0] < lo[0] || p[0] >= hi[0] || p[1] < lo[1] || p[1] >= hi[1] || p[2] < lo[2] ||
              p[2] >= hi[2])
            continue;
          int b[3];
          hg_.push_back(g);
          hshift_.insert(hshift_.end(), s, s + 3);
          hcode.push_back(image_code(sx, sy, sz, base));
          ebin.push_back(bins.of(p, b));
        }
  }
  const int nh = (int)hg_.size();
  hrow_.resize(nh);
  for (int e = 0; e < nh; ++e)
    hrow_[e] = (hg_[e] >= mine0_ && hg_[e] < mine1_) ? local_[hg_[e] - mine0_] : nlocal;
  pack(h);

  // entries sorted by bin
  std::vector<int> start(nbins + 1, 0), order(nh);
  for (int e = 0; e < nh; ++e) ++start[ebin[e] + 1];
  for (int c = 0; c < nbins; ++c) start[c + 1] += start[c];
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int e = 0; e < nh; ++e) order[fill[ebin[e]]++] = e;

  const double *xs = &xs_[0];
  hfirst_.assign(nlocal + 1, 0);
  hlist_.clear();
  maxn_ = 0;
  for (int i = 0; i < nlocal; ++i) {
    hfirst_[i] = (int)hlist_.size();
    const int gi = gidx_[i];
    if (gi >= 0) {
      int b[3];
      bins.of(x[i], b);
      for (int z = b[2] - 2; z <= b[2] + 2; ++z)
        for (int y = b[1] - 2; y <= b[1] + 2; ++y) {
          if (z < 0 || z >= nbin[2] || y < 0 || y >= nbin[1]) continue;
          const int row = (z * nbin[1] + y) * nbin[0];
          const int x0 = b[0] - 2 < 0 ? 0 : b[0] - 2;
          const int x1 = b[0] + 2 >= nbin[0] ? nbin[0] - 1 : b[0] + 2;
          for (int k = start[row + x0]; k < start[row + x1 + 1]; ++k) {
            const int e = order[k];
            const double *xj = xs + 4 * e;
            const double dx = x[i][0] - xj[0], dy = x[i][1] - xj[1], dz = x[i][2] - xj[2];
            const double rl = cutf * (radius[i] + xj[3]) + skin;
            if (halo_lists_pair(hrow_[e] == nlocal, hg_[e], gi, hcode[e]) &&
                dx * dx + dy * dy + dz * dz < rl * rl && interacts(ctx, i, all_[hg_[e]]))
              hlist_.push_back(e);
          }
        }
    }
    const int n = (int)hlist_.size() - hfirst_[i];
    maxn_ = n > maxn_ ? n : maxn_;
  }
  hfirst_[nlocal] = (int)hlist_.size();
  built_ = all_;
}

void Halo::pack(const double *h)
{
  const int nh = (int)hg_.size();
  xs_.resize(4 * (size_t)nh + 4);
  ms_.resize(4 * (size_t)nh + 4);
  mh_.resize(nh + 1);
  for (int e = 0; e < nh; ++e) {
    const HaloRecord &r = all_[hg_[e]];
    const double *s = &hshift_[3 * (size_t)e];
    const double p[3] = {r.x + s[0], r.y + s[1], r.z + s[2]};
    pack_atom(p, r.R, r.m, h, &xs_[4 * e], &ms_[4 * e], &mh_[e]);  // flag 1: all have moments
  }
}

}  // namespace MR
