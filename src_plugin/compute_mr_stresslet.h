/* liggghts-mr: compute mr/stresslet -- per-atom and summed rigid-sphere stresslet
   (20/3) pi eta R^3 E in the imposed flow of a fix mr/faxen. Doc:
   doc/compute_mr_stresslet.md */

#ifdef COMPUTE_CLASS

ComputeStyle(mr/stresslet,ComputeMRStresslet)

#else

#ifndef LMP_COMPUTE_MR_STRESSLET_H
#define LMP_COMPUTE_MR_STRESSLET_H

#include "compute.h"

namespace LAMMPS_NS {

class ComputeMRStresslet : public Compute {
 public:
  ComputeMRStresslet(class LAMMPS *, int &, int, char **);
  ~ComputeMRStresslet();
  void init();
  void compute_vector();
  void compute_peratom();
  double memory_usage();

 private:
  char *fix_id_;
  class FixMRFaxen *faxen_;
  int nmax_;
  double **stresslet_;
  void strain_rate(double &eta, double *E);
};

}  // namespace LAMMPS_NS

#endif
#endif
