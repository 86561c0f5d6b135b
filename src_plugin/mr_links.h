/* liggghts-mr: how fix mr/magnetize and pair mr/dipole find and read each other.
   The fix publishes one MagneticState per step; the pair reads it (and the moments
   in the shared property/atom) and never recomputes it. The styles find each other
   here only, by type (no style-name strings). */

#ifndef MR_LINKS_H
#define MR_LINKS_H

#include <vector>

#include "lmptype.h"

namespace LAMMPS_NS { class LAMMPS; class FixMRMagnetize; class PairMRDipole; }

namespace MR {

// What one fix mr/magnetize tells pair mr/dipole about its atoms' moments.
struct MagneticState {
  double H[3];      // applied field this step, A/m
  double dir[3];    // aligned: the moments' common unit direction (0 0 0: no field)
  bool aligned;     // every moment of the group lies along dir (mode external)
  bool local;       // mode local: the local-field solve needs ghost moments to the cutoff
  LAMMPS_NS::bigint moments_step;  // step at which the moments last changed
  int groupbit;     // the fix's group
};

// All fixes mr/magnetize, in the order they are defined.
std::vector<LAMMPS_NS::FixMRMagnetize *> magnetize_fixes(LAMMPS_NS::LAMMPS *lmp);
// The pair mr/dipole (the pair style, or a sub-style of hybrid), NULL if none; count
// (if given) receives the number of mr/dipole instances (hybrid may hold several).
LAMMPS_NS::PairMRDipole *dipole_pair(LAMMPS_NS::LAMMPS *lmp, int *count = 0);

// The common unit direction h of the moments of all these fixes, if there is one (every
// fix aligned; fixes without field have zero moments and do not count; none: +z).
bool common_direction(const std::vector<LAMMPS_NS::FixMRMagnetize *> &fixes, double *h);

}  // namespace MR

#endif
