/* liggghts-mr: fix mr/faxen -- Faxen drag force and torque of the carrier fluid
   in an imposed plane Couette flow. Doc: doc/fix_mr_faxen.md */

#ifdef FIX_CLASS

FixStyle(mr/faxen,FixMRFaxen)

#else

#ifndef LMP_FIX_MR_FAXEN_H
#define LMP_FIX_MR_FAXEN_H

#include "fix.h"
#include "mr_args.h"
#include "mr_faxen.h"

namespace LAMMPS_NS {

class FixMRFaxen : public Fix {
 public:
  FixMRFaxen(class LAMMPS *, int, char **);
  ~FixMRFaxen();
  int setmask();
  void init();
  void setup(int);
  void post_force(int);
  double compute_vector(int);
  void write_restart(FILE *);
  void restart(char *);
  // per atom: the step's total force and torque, so that a resumed run starts from them
  void grow_arrays(int);
  void copy_arrays(int, int, int);
  int pack_exchange(int, double *);
  int unpack_exchange(int, double *);
  int pack_restart(int, double *);
  void unpack_restart(int, int);
  int size_restart(int);
  int maxsize_restart();
  double memory_usage();
  // the imposed flow and viscosity of this step (computes mr/stresslet and mr/stress read
  // them): the drag's own, evaluated once per step (its variables may be group reductions)
  void current_flow(MR::CouetteFlow &c, double &eta);
  // the fix mr/faxen of ID id, for the style `style` that names it (computes mr/stresslet and
  // mr/stress): a LIGGGHTS error naming the ID when there is none or it is another fix
  static FixMRFaxen *find(class LAMMPS *lmp, const char *style, const char *id);

 private:
  MR::ScalarArg eta_, zlo_, zhi_, vlo_[3], vhi_[3];
  double vort_;          // 1/2 (Faxen) or 1 (the paper)
  bool explicit_;        // plain explicit drag instead of the exponential scheme
  bool viscosity_set_, couette_set_;
  bool walls_;           // couette walls LOWER UPPER: the flow from the groups' motion
  int wall_group_[2];
  double total_[6];      // drag force and torque on the group, this step (all ranks)
  double local_[6];      // this rank's share
  bool total_done_;      // total_ is the sum of this step's local_
  MR::CouetteFlow flow_now_;  // the flow and viscosity of step flow_step_
  double eta_now_;
  bigint flow_step_;
  bool in_flow_;         // evaluating the flow (a circular variable is an error)

  double **saved_;        // force and torque of step saved_step_ (from a restart file)
  bigint saved_step_;     // -1: none
  int nsaved_;            // rows of saved_
  void restore_forces();
  void contact_history_for_restart();
  void flow(MR::CouetteFlow &c, double &eta);
  void wall_flow(MR::CouetteFlow &c);
  int parse_couette(int narg, char **arg, int iarg);
};

}  // namespace LAMMPS_NS

#endif
#endif
