// pair mr/dipole, its own halo (keyword halo, doc/pair_mr_dipole.md): the evaluation over
// the halo's partners, LIGGGHTS' processor grid for it, and its counts. The class is
// pair_mr_dipole.{h,cpp}'s.
#include "pair_mr_dipole.h"

#include <cmath>
#include <cstring>
#include <vector>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_property_atom.h"
#include "force.h"
#include "memory.h"
#include "neighbor.h"
#include "update.h"

#include "mr_args.h"
#include "mr_reach.h"
#include "mr_register.h"

using namespace LAMMPS_NS;

namespace {
const char *const STYLE = "Pair mr/dipole";
}

// keyword halo_stats (doc/pair_mr_dipole.md): the counts of this run, then reset
void PairMRDipole::print_halo_stats()
{
  char line[640];
  halo_list_.stats_line(world, line, sizeof(line));
  halo_list_.reset_stats();
  if (comm->me != 0) return;
  if (screen) fprintf(screen, "%s: %s\n", STYLE, line);
  if (logfile) fprintf(logfile, "%s: %s\n", STYLE, line);
}

// Own halo (keyword halo, mr_halo.h): the magnetic atoms and periodic images within
// reach of this subdomain, by the staged exchange; the partner list is rebuilt when
// LIGGGHTS reneighbors
// or an atom has moved skin/2. Rows 0..nlocal-1 of acc_ are the owned atoms, row
// nlocal takes the shares of other ranks' atoms (dropped).
void PairMRDipole::evaluate_halo(const double *h)
{
  const int nlocal = atom->nlocal;
  double **x = atom->x;
  double **mom = fix_moment_->array_atom;
  const double *radius = atom->radius;
  hsend_.clear();
  hlocal_.clear();
  for (int i = 0; i < nlocal; ++i) {
    if (mom[i][0] == 0.0 && mom[i][1] == 0.0 && mom[i][2] == 0.0) continue;
    const MR::HaloRecord r = {x[i][0], x[i][1], x[i][2], radius[i],
                              {mom[i][0], mom[i][1], mom[i][2]}, atom->tag[i], atom->type[i],
                              atom->mask[i], atom->molecule ? atom->molecule[i] : -1,
                              0, 0, {0, 0, 0}};  // owner, index, img: set by the halo
    hsend_.push_back(r);
    hlocal_.push_back(i);
  }
  if (hbuilt_ >= 0 && neighbor->lastcall <= hbuilt_ &&
      halo_list_.list_valid(world, hsend_, neighbor->skin)) {
    halo_list_.refresh(world, hsend_, h);
  } else {
    halo_list_.build(world, halo_grid(), hsend_, hlocal_, max_cutoff(), neighbor->skin,
                     0.5 * set_.cutoff_factor, nlocal, x, radius, &PairMRDipole::interacts, this,
                     h);
    if (!halo_list_.complete())
      MR_FAIL(lmp, "%s: halo exchange did not end within its bound of hops (a defect: please "
              "report it with the input)", STYLE);
    hbuilt_ = update->ntimestep;
  }
  const double *xs = halo_list_.xs(), *ms = halo_list_.ms(), *mh = halo_list_.mh();
  const int *row = halo_list_.rows();
  const double cutf = 0.5 * set_.cutoff_factor;
  for (int i = 0; i < nlocal; ++i) {
    if (halo_list_.record_index(i) < 0) continue;  // no moment
    const double xi[4] = {x[i][0], x[i][1], x[i][2], radius[i]};
    const int *jl = halo_list_.partners(i);
    const int jn = halo_list_.num_partners(i);
    const double mhi = h ? MR::dot3(mom[i], h) : 0.0;
    auto block = [&](int n) { add_batch(i, n, mom[i], mhi, h, 0); };
    double *ai = &acc_[6 * i];
    if (h) batch_.for_blocks<true, true>(xi, jl, jn, NEIGHMASK, xs, ms, mh, row, cutf, ai, block);
    else batch_.for_blocks<false, true>(xi, jl, jn, NEIGHMASK, xs, ms, mh, row, cutf, ai, block);
  }
  if (h) MR::rotate_torques(h, nlocal, &acc_[0]);
}

// LIGGGHTS' processor grid for the staged exchange (orthogonal box: own_halo).
MR::HaloGrid PairMRDipole::halo_grid() const
{
  MR::HaloGrid g;
  const double *split[3] = {comm->xsplit, comm->ysplit, comm->zsplit};
  for (int d = 0; d < 3; ++d) {
    g.procgrid[d] = comm->procgrid[d], g.myloc[d] = comm->myloc[d];
    g.procneigh[d][0] = comm->procneigh[d][0], g.procneigh[d][1] = comm->procneigh[d][1];
    g.periodic[d] = domain->periodicity[d];
    g.boxlo[d] = domain->boxlo[d], g.prd[d] = domain->prd[d];
    g.split[d].assign(split[d], split[d] + comm->procgrid[d] + 1);
  }
  return g;
}

// Owned atom i and record g are partners for this pair style: the type
// pair is ours (pair_coeff, under hybrid) and neigh_modify exclude keeps it, as
// in the neighbor lists LIGGGHTS builds for the ghost path.
bool PairMRDipole::interacts(const void *self, int i, const MR::HaloRecord &g)
{
  const PairMRDipole *p = static_cast<const PairMRDipole *>(self);
  const int it = p->atom->type[i], jt = g.type;
  if (!p->setflag[it < jt ? it : jt][it < jt ? jt : it]) return false;
  return !MR::excluded_pair(p->neighbor, it, jt, p->atom->mask[i], g.mask,
                            p->atom->molecule ? p->atom->molecule[i] : -1, g.molecule);
}

