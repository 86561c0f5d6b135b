/* liggghts-mr: what the mr/ pair styles share about per-type tables: LIGGGHTS'
   setflag/cutsq arrays, and the guard that no particle outgrew the radius its type's
   neighbor cutoff was set from at init. */

#ifndef MR_PAIR_TABLES_H
#define MR_PAIR_TABLES_H

#include <vector>

namespace LAMMPS_NS { class LAMMPS; class Pair; }

namespace MR {

// setflag (all 0) and cutsq for types 1..ntypes; sets pair->allocated.
void allocate_pair_tables(LAMMPS_NS::LAMMPS *lmp, LAMMPS_NS::Pair *pair);
// pair_coeff I J of a style without coefficients: marks the type pairs (allocating first)
void set_coeff_pairs(LAMMPS_NS::LAMMPS *lmp, LAMMPS_NS::Pair *pair, char **arg);
// frees them if allocated (the pair's destructor)
void free_pair_tables(LAMMPS_NS::LAMMPS *lmp, LAMMPS_NS::Pair *pair);
// error->all if any owned atom is larger than maxrad[its type] (all ranks agree)
void check_radii_not_grown(LAMMPS_NS::LAMMPS *lmp, const char *style,
                           const std::vector<double> &maxrad);

}  // namespace MR

#endif
