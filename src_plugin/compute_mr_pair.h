/* liggghts-mr: compute mr/pair -- the extra global quantities of a pair style
   (Pair::nextra, pvector), summed over the ranks: LAMMPS' compute pair vector, which
   LIGGGHTS 3.8 lacks. Doc: doc/compute_mr_pair.md */

#ifdef COMPUTE_CLASS

ComputeStyle(mr/pair,ComputeMRPair)

#else

#ifndef LMP_COMPUTE_MR_PAIR_H
#define LMP_COMPUTE_MR_PAIR_H

#include "compute.h"

namespace LAMMPS_NS {

class ComputeMRPair : public Compute {
 public:
  ComputeMRPair(class LAMMPS *, int &, int, char **);
  ~ComputeMRPair();
  void init();
  void compute_vector();

 private:
  char *pstyle_;
  class Pair *pair_;
  class Pair *find_pair();
};

}  // namespace LAMMPS_NS

#endif
#endif
