/* liggghts-mr: pair_style mr/dipole -- point-dipole forces and torques between
   magnetized spheres within a cutoff. Doc: doc/pair_mr_dipole.md */

#ifdef PAIR_CLASS

PairStyle(mr/dipole,PairMRDipole)

#else

#ifndef LMP_PAIR_MR_DIPOLE_H
#define LMP_PAIR_MR_DIPOLE_H

#include <string>
#include <vector>

#include "lmptype.h"
#include "pair.h"

#include "mr_dipole_batch.h"
#include "mr_dipole_settings.h"
#include "mr_halo.h"
#include "mr_near_field.h"
#include "mr_near_field_table.h"

namespace LAMMPS_NS {

class PairMRDipole : public Pair {
 public:
  PairMRDipole(class LAMMPS *);
  ~PairMRDipole();
  void compute(int, int);
  void settings(int, char **);
  void coeff(int, char **);
  void init_style();
  double init_one(int, int);
  void write_restart(FILE *);
  void read_restart(FILE *, const int major, const int minor);
  void write_restart_settings(FILE *);
  void read_restart_settings(FILE *, const int major, const int minor);
  int pack_reverse_comm(int, int, double *);
  void unpack_reverse_comm(int, int *, double *);

  double cutoff_factor() const { return set_.cutoff_factor; }
  bool torque() const { return set_.torque; }  // torque yes|no (fix mr/magnetize pole_faces)
  // largest pair cutoff, cutoff_factor * (largest radius); 0 before init
  double max_cutoff() const;
  // This run the pair finds its partners itself (`halo`): LIGGGHTS' ghost shell
  // need only reach contact range. Set by init_style.
  bool own_halo() const { return halo_; }
  // the step of the last full evaluation: steps after it replay its forces (every k; fix
  // mr/magnetize's pole_faces replays its image terms alike)
  bigint last_evaluation() const { return last_eval_; }
  // near_field table with ideal pole faces (fix mr/magnetize pole_faces, mu_w inf): the
  // correction of owned atom i against its own image across a face at distance s from its
  // centre, with unit normal n_z (+1: the face below i), from this evaluation's fields: the
  // mirror pair at centre distance 2 s in the field's normal part. The z force on i (N); 0
  // without a table, beyond near_range or without a moment (pair_mr_dipole_near.cpp).
  double near_face_force(int i, double s, double n_z) const;
  // compute mr/pair (its ID) reads the moment of the pair forces: tally it from now on and in
  // every run while that compute exists (init_style asks)
  void register_reader(const char *compute_id);

 private:
  MR::DipoleSettings set_;       // pair_style keywords
  bool halo_;                    // this run: own halo (see own_halo)
  bigint last_eval_;             // step of the last full evaluation
  std::vector<double> acc_;      // this evaluation's force and torque per atom
  std::vector<double> saved_;    // the last evaluation's, replayed (every_ > 1)
  double saved_eng_, saved_virial_[6];
  std::vector<double> maxrad_;   // largest radius per type, sets the neighbor cutoff
  class FixPropertyAtom *fix_moment_;
  std::vector<class FixMRMagnetize *> fix_magnetize_;

  // inner loop: packed atoms (x y z R; m flag; m.h) and one atom's partners
  std::vector<double> xs_, ms_, mh_;
  MR::DipoleBatch batch_;
  bool own_newton_;  // newton off: our list is newton on, ghosts reverse-communicated
  bool aligned_;     // at the last evaluation all moments lay along their fields' direction
  bool comm_eatom_, comm_vatom_;  // per-atom energy/virial tallied (and communicated) now
  bool moment_wanted_;  // a compute mr/pair reads pvector (registered_reader): tally the moment
  std::vector<std::string> readers_;  // IDs of the computes mr/pair that registered

  // near_field two_sphere (pair_mr_dipole_near.cpp): the distinct radii of the magnetic
  // atoms, a table per pair of them (p <= q at p + q (q + 1) / 2), the material and mode
  std::vector<double> near_radii_;
  std::vector<MR::NearFieldTable> near_tables_;
  std::vector<double> near_inv_alpha_;  // 1 / (4 pi R^3 beta) per radius
  std::vector<int> near_k_;              // one atom's near partners (columns of batch_)
  std::vector<double> near_fi_;          // one atom's near-field forces on it, 3 per pair
  std::vector<MR::NearPairs> near_pairs_;  // two_sphere: the close pairs, a batch per table
  std::vector<int> near_idx_;            // per atom: its radius' index (-1: no moment)
  std::vector<double> near_H_;           // per atom: m / alpha, the field that magnetized it
  double near_chi_;
  bool near_mutual_;
  // near_field table: the FE table (read at init from near_fe_file_), the one radius, and per
  // atom |m| / |H| (mode external: near_H_ holds its fix's applied field; mode local, near_mutual_:
  // the local field that magnetized it, MR::demag_field_of along m), the fixes' curve
  MR::NearFieldFETable near_fe_;
  std::string near_fe_file_;
  double near_R_;
  std::vector<double> near_alpha_;
  std::vector<double> near_hin_;  // mode local: per atom its internal field (the model's start)
  MR::MagnetizationCurve near_curve_;

  MR::Halo halo_list_;           // own halo (keyword halo)
  std::vector<MR::HaloRecord> hsend_;
  std::vector<int> hlocal_;
  bigint hbuilt_;  // step the halo list was built, -1: none

  void set_type_radii();
  void check_cutoff_bound();
  void publish_ghost_need();
  bool registered_reader();  // keeps the registrations whose compute exists
  void add_external_torque();
  void init_near_field();
  std::vector<double> near_field_radii(int max_radii) const;
  void init_near_table();
  int near_radius_index(double r) const;
  void prepare_near_field();
  void add_near_field(int i, int n);
  void flush_near_field(int t = -1);
  bool near_table_correction(int i, int j, double r, const double *H, const double *e,
                             MR::PairCoefficients &c) const;
  void add_near_pair(int i, int j, const double *F, const double *del, int nlocal,
                     bool i_later);
  bool evaluation_due() const;
  void pack_atoms(const double *h);
  void evaluate(const double *h);
  void evaluate_halo(const double *h);
  MR::HaloGrid halo_grid() const;
  void print_halo_stats();
  static bool interacts(const void *self, int i, const MR::HaloRecord &g);
  void add_batch(int i, int n, const double *mi, double mhi, const double *h, int newton);
};

}  // namespace LAMMPS_NS

#endif
#endif
