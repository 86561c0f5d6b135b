#include "mr_pair_tables.h"

#include <mpi.h>

#include "atom.h"
#include "force.h"
#include "lammps.h"
#include "memory.h"
#include "pair.h"

#include "mr_args.h"

using namespace LAMMPS_NS;

namespace MR {

void allocate_pair_tables(LAMMPS *lmp, Pair *pair)
{
  pair->allocated = 1;
  const int n = lmp->atom->ntypes;
  lmp->memory->create(pair->setflag, n + 1, n + 1, "pair:setflag");
  lmp->memory->create(pair->cutsq, n + 1, n + 1, "pair:cutsq");
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) pair->setflag[i][j] = 0;
}

void set_coeff_pairs(LAMMPS *lmp, Pair *pair, char **arg)
{
  if (!pair->allocated) allocate_pair_tables(lmp, pair);
  const int n = lmp->atom->ntypes;
  int ilo, ihi, jlo, jhi;
  lmp->force->bounds(arg[0], n, ilo, ihi);
  lmp->force->bounds(arg[1], n, jlo, jhi);
  for (int i = ilo; i <= ihi; ++i)
    for (int j = (jlo > i ? jlo : i); j <= jhi; ++j) pair->setflag[i][j] = 1;
}

void free_pair_tables(LAMMPS *lmp, Pair *pair)
{
  if (!pair->allocated) return;
  lmp->memory->destroy(pair->setflag);
  lmp->memory->destroy(pair->cutsq);
}

// The neighbor cutoff was set from the radii at init; a larger atom since then
// (insertion, growth) would miss partners.
void check_radii_not_grown(LAMMPS *lmp, const char *style, const std::vector<double> &maxrad)
{
  const double *radius = lmp->atom->radius;
  const int *type = lmp->atom->type;
  int bad = 0, any = 0;
  for (int i = 0; i < lmp->atom->nlocal; ++i)
    if (radius[i] > maxrad[type[i]] * (1.0 + 1e-12)) bad = 1;
  MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, lmp->world);
  if (any)
    MR_FAIL(lmp, "%s: a particle is now larger than the radius its type's cutoff was set for; "
            "start a new 'run' after inserting or growing particles", style);
}

}  // namespace MR
