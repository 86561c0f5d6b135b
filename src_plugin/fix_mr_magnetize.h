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
#include "mr_film_solve.h"
#include "mr_links.h"
#include "mr_magnetization.h"
#include "mr_magnetize_settings.h"

namespace LAMMPS_NS {

class FixMRMagnetize : public Fix {
 public:
  FixMRMagnetize(class LAMMPS *, int, char **);
  ~FixMRMagnetize() {}
  int setmask()
  {
    return FixConst::PRE_FORCE | FixConst::MIN_PRE_FORCE |
           (set_.faces.on ? FixConst::POST_FORCE : 0);
  }
  void post_create();
  void init();
  void init_list(int, class NeighList *ptr) { list_ = ptr; }
  void setup_pre_force(int);
  void pre_force(int);
  void setup(int vflag) { if (set_.faces.on) post_force(vflag); }
  void post_force(int);  // pole_faces: the images' forces and torques (fix_mr_magnetize_images.cpp)
  double compute_vector(int);
  void write_restart(FILE *);
  void restart(char *);

  // name of the fix property/atom (3-vector, A m^2) all mr/magnetize fixes share
  static const char *const MOMENT_PROPERTY;
  // What pair mr/dipole reads: field, the moments' direction, when they changed.
  const MR::MagneticState &state() const { return st_; }
  // The keywords (pair mr/dipole's near_field checks the material).
  const MR::MagnetizeSettings &settings() const { return set_; }

 private:
  MR::MagnetizeSettings set_;    // the keywords (mr_magnetize_settings.h)
  MR::MagnetizeSettings::Warned warned_;

  MR::ScalarArg Harg_[3];
  MR::MagneticState st_;  // published: field this step, direction, moments' step
  double Hlast_[3]; // field the moments were last computed for
  bool have_moments_;
  bool list_stale_;    // mode local: reneighbored since the local list was built
  bool new_lists_;     // solver krylov: the list was rebuilt since the table last saw it

  class FixPropertyAtom *fix_moment_;
  // solver krylov: each atom's record of the solve before the last (MR::warm_start_moments,
  // 5 per atom, migrating with the atom) for the extrapolated warm start; the steps of the
  // last solve and of these records (-1: none; a run starts without, from the external-field
  // moments)
  class FixPropertyAtom *fix_prev_;
  bigint solved_step_, prev_step_;
  // the solve's state in the restart file read (step: the one it was written on; -1: none;
  // H: the field its moments were computed for)
  struct RestartSolve {
    bigint step = -1, moments_step = -1, solved_step = -1, prev_step = -1;
    double H[3] = {0.0, 0.0, 0.0};
  } from_restart_;
  bool resume_solve();
  class NeighList *list_;
  class PairMRDipole *pair_;

  std::vector<double> newmom_;  // targets of the last sweep
  MR::AndersonMixer mixer_;     // solver anderson: its history (owned atoms, 3 per atom)
  MR::DipoleTensors tensors_;   // solver krylov: the pairs' field tensors of this solve
  MR::NewtonKrylovWork krylov_work_;  // solver krylov: the solver's vectors, kept
  std::vector<double> krylov_m_;      // and the moments being solved for
  int last_iterations_;
  double last_residual_;
  int n_unconverged_;
  int n_diverged_;
  double image_energy_;  // pole_faces: the particles' energy in the faces' field (J, all ranks)
  bigint list_step_;     // the step the list was last built
  // pole_faces: the image terms of the pair's last evaluation, 12 per owned atom (F, T, the
  // virial W), replayed on the steps the pair replays its own (every k)
  std::vector<double> img_saved_;
  bigint img_step_;
  MR::ImageTable img_table_;  // solver krylov: the images' field of a solve, tabulated once
  bool img_table_pending_;    //   (set when a solve starts)

  void evaluate_field();
  void update_moments(bool force);
  void set_external_moments();
  void solve_local();
  double local_sweep(double &scale);
  void apply_sweep();
  void check_group_overlap();
  bool reset_diverged();
  bool count_unconverged();
  // far field and solver krylov (mr_film_solve.h): the group's atoms, the film, its checks
  MR::GroupAtoms group_atoms() const;
  MR::FilmSlab film() const;
  double global_sum(double v) const;
  void check_film();
  // solver krylov: T v (the truncated sum and the far-field term, no H0; the ghost
  // communication inside)
  void apply_T(const std::vector<double> &v, std::vector<double> &Tv);
  bool krylov() const;  // mode local, solver krylov
  void solve_krylov();
  void vector_to_moments(const std::vector<double> &v);
  void build_list();  // neighbor->build_one of the fix's list, and list_step_
  void init_pole_faces();
  // solver krylov: adds the images' field of the moments (and ghosts) to H (3 per atom)
  void add_images_to(std::vector<double> &H);
  void check_inside_faces();
};

}  // namespace LAMMPS_NS

#endif
#endif
