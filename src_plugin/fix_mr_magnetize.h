/* liggghts-mr: fix mr/magnetize -- induced dipole moments of the particles in
   the group from a magnetization curve. Doc: doc/fix_mr_magnetize.md */

#ifdef FIX_CLASS

FixStyle(mr/magnetize,FixMRMagnetize)

#else

#ifndef LMP_FIX_MR_MAGNETIZE_H
#define LMP_FIX_MR_MAGNETIZE_H

#include <vector>

#include "fix.h"
#include "mr_anderson.h"
#include "mr_args.h"
#include "mr_farfield.h"
#include "mr_links.h"
#include "mr_magnetization.h"

namespace LAMMPS_NS {

class FixMRMagnetize : public Fix {
 public:
  FixMRMagnetize(class LAMMPS *, int, char **);
  ~FixMRMagnetize();
  int setmask();
  void post_create();
  void init();
  void init_list(int, class NeighList *);
  void setup_pre_force(int);
  void pre_force(int);
  double compute_vector(int);
  double extend_cut_ghost();
  void write_restart(FILE *);
  void restart(char *);

  // name of the fix property/atom (3-vector, A m^2) all mr/magnetize fixes share
  static const char *const MOMENT_PROPERTY;
  // What pair mr/dipole reads: field, the moments' direction, when they changed.
  const MR::MagneticState &state() const { return st_; }

 private:
  enum Mode { MODE_EXTERNAL = 0, MODE_LOCAL = 1 };
  enum Solver { SOLVER_JACOBI = 0, SOLVER_ANDERSON = 1, SOLVER_KRYLOV = 2 };

  MR::MagnetizationCurve curve_;
  int mode_;
  bool demag_;
  double tolerance_;
  int max_iter_;
  double relax_;
  int solver_;
  int solve_every_;              // mode local: solve every this many steps
  bool far_slab_;                // far_field slab (doc/far_field.md)
  double ff_zlo_, ff_zhi_;       // the film's faces
  MR::AppliedKind applied_;      // applied H (default) or B
  bool warned_applied_;

  MR::ScalarArg Harg_[3];
  MR::MagneticState st_;  // published: field this step, direction, moments' step
  double Hlast_[3]; // field the moments were last computed for
  bool have_moments_;
  bool list_stale_;    // mode local: reneighbored since the local list was built

  class FixPropertyAtom *fix_moment_;
  class NeighList *list_;
  class PairMRDipole *pair_;

  std::vector<double> newmom_;  // targets of the last sweep
  MR::AndersonMixer mixer_;     // solver anderson: its history (owned atoms, 3 per atom)
  double target_scale_;         // largest target of the last sweep
  int last_iterations_;
  double last_residual_;
  int n_unconverged_;
  int n_diverged_;

  void evaluate_field();
  void update_moments(bool force);
  void set_external_moments();
  void solve_local();
  double local_sweep();
  void apply_sweep();
  void check_group_overlap();
  // far field: Ms of the moments v (3 per local atom; all ranks), the film's checks
  double film_Ms(const std::vector<double> &v) const;
  double far_rc() const;
  void check_film();
  void far_field_offsets(double Ms, std::vector<double> &dHz) const;
  // solver krylov: T v (the truncated sum and the far-field term, no H0; ghost
  // communication inside), the global dot product and the solve
  void apply_T(const std::vector<double> &v, std::vector<double> &Tv);
  double global_dot(const std::vector<double> &a, const std::vector<double> &b) const;
  void solve_krylov();
  void moments_to_vector(std::vector<double> &v) const;
  void vector_to_moments(const std::vector<double> &v);
};

}  // namespace LAMMPS_NS

#endif
#endif
