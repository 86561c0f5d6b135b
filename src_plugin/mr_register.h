/* liggghts-mr: registration of the project's styles with a LIGGGHTS instance.
   LIGGGHTS 3.8 has no plugin loader, so the styles are added to the style maps
   of Force and Modify before the input script is read. */

#ifndef MR_REGISTER_H
#define MR_REGISTER_H

namespace LAMMPS_NS { class LAMMPS; class Neighbor; }

namespace MR {
// Adds every mr/ style to lmp's pair and fix maps. Call once, after the
// LAMMPS object is constructed and before any input is read.
void register_styles(LAMMPS_NS::LAMMPS *lmp);

// True if neigh_modify exclude removes the pair of atoms with these types, group
// masks and molecule IDs (-1: none) from neighbor lists (Neighbor::exclusion,
// protected in LIGGGHTS 3.8; pair mr/dipole's own halo list applies it too).
bool excluded_pair(const LAMMPS_NS::Neighbor *neighbor, int itype, int jtype, int imask,
                   int jmask, int imol, int jmol);
}

#endif
