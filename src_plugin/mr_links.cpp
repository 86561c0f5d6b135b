#include "mr_links.h"

#include "force.h"
#include "lammps.h"
#include "modify.h"
#include "pair_hybrid.h"

#include "fix_mr_magnetize.h"
#include "pair_mr_dipole.h"

using namespace LAMMPS_NS;

std::vector<FixMRMagnetize *> MR::magnetize_fixes(LAMMPS *lmp)
{
  std::vector<FixMRMagnetize *> out;
  for (int i = 0; i < lmp->modify->nfix; ++i)
    if (FixMRMagnetize *f = dynamic_cast<FixMRMagnetize *>(lmp->modify->fix[i])) out.push_back(f);
  return out;
}

PairMRDipole *MR::dipole_pair(LAMMPS *lmp, int *count)
{
  PairMRDipole *first = 0;
  int n = 0;
  Pair *pair = lmp->force->pair;
  if (PairMRDipole *p = dynamic_cast<PairMRDipole *>(pair)) first = p, n = 1;
  if (PairHybrid *h = dynamic_cast<PairHybrid *>(pair))
    for (int m = 0; m < h->nstyles; ++m)
      if (PairMRDipole *p = dynamic_cast<PairMRDipole *>(h->styles[m])) {
        if (!first) first = p;
        ++n;
      }
  if (count) *count = n;
  return first;
}

bool MR::common_direction(const std::vector<FixMRMagnetize *> &fixes, double *h)
{
  bool have = false;
  for (size_t k = 0; k < fixes.size(); ++k) {
    const MagneticState &s = fixes[k]->state();
    if (!s.aligned) return false;
    const double *d = s.dir;
    if (d[0] == 0.0 && d[1] == 0.0 && d[2] == 0.0) continue;
    if (!have) {
      h[0] = d[0], h[1] = d[1], h[2] = d[2];
      have = true;
    } else if (d[0] != h[0] || d[1] != h[1] || d[2] != h[2]) {
      return false;
    }
  }
  if (!have) h[0] = h[1] = 0.0, h[2] = 1.0;
  return true;
}
