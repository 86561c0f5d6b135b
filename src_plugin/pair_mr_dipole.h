/* liggghts-mr: pair_style mr/dipole -- point-dipole forces and torques between
   magnetized spheres within a cutoff. Doc: doc/pair_mr_dipole.md */

#ifdef PAIR_CLASS

PairStyle(mr/dipole,PairMRDipole)

#else

#ifndef LMP_PAIR_MR_DIPOLE_H
#define LMP_PAIR_MR_DIPOLE_H

#include <vector>

#include "lmptype.h"
#include "pair.h"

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

  double cutoff_factor() const { return cutoff_factor_; }
  bool torque_on() const { return torque_; }
  // largest pair cutoff, cutoff_factor * (largest radius); 0 before init
  double max_cutoff() const;
  // This run the pair finds its partners itself (`halo`): LIGGGHTS' ghost shell
  // need only reach contact range. Set by init_style.
  bool own_halo() const { return halo_; }

 private:
  double cutoff_factor_;
  bool torque_;
  int every_;                    // full evaluation every this many steps
  enum { HALO_AUTO, HALO_YES, HALO_NO };
  int halo_mode_;                // keyword halo
  bool halo_;                    // this run: own halo (see own_halo)
  bigint last_eval_;             // step of the last full evaluation
  std::vector<double> acc_;      // this evaluation's force and torque per atom
  std::vector<double> saved_;    // the last evaluation's, replayed (every_ > 1)
  double saved_eng_, saved_virial_[6];
  std::vector<double> maxrad_;   // largest radius per type, sets the neighbor cutoff
  class FixPropertyAtom *fix_moment_;
  std::vector<class FixMRMagnetize *> fix_magnetize_;

  // inner-loop work space: packed atoms, one batch of partners (columns)
  // batch columns: gathered partner data, then the kernel's results
  enum { C_DX, C_DY, C_DZ, C_SIG, C_MX, C_MY, C_MZ, C_FX, C_FY, C_FZ, C_TIX, C_TIY, C_TIZ,
         C_TJX, C_TJY, C_TJZ, C_U, NBATCH };
  std::vector<double> xs_, ms_, mh_, batch_;
  std::vector<int> bj_;
  int stride_;
  bool own_newton_;  // newton off: our list is newton on, ghosts reverse-communicated
  bool aligned_;     // at the last evaluation all moments lay along their fields' direction
  bool comm_eatom_, comm_vatom_;  // per-atom energy/virial tallied (and communicated) now
  double *col(int c) { return &batch_[(size_t)c * stride_]; }

  // own halo: the gathered magnetic atoms of all ranks (HREC doubles each: x y z
  // R m tag type mask molecule) and their periodic images within reach of this
  // rank's atoms (entries: gathered index, shift, accumulator row), with each
  // owned atom's partner entries (CSR) and the gathered positions and tags at
  // the list's build
  enum { HREC = 11 };
  std::vector<double> sendbuf_, recvbuf_, hshift_, hx0_;
  std::vector<int> counts_, displs_, sent_local_, gidx_;  // gidx_: owned atom -> gathered index
  std::vector<int> hg_, hrow_, hfirst_, hlist_;
  int ntotal_;
  bigint hbuilt_;  // step the halo list was built, -1: none

  void allocate();
  void set_type_radii();
  void check_radii();
  void add_external_torque();
  bool aligned_direction(double *h) const;
  bool evaluation_due() const;
  void pack_atoms(const double *h);
  template <bool ALIGNED, bool MAPPED> int gather(const double *xi4, const int *jlist, int jnum);
  void evaluate(const double *h);
  void gather_all();
  bool halo_list_valid() const;
  void build_halo_list(const double *h);
  bool interacts(int i, int g) const;
  void update_halo(const double *h);
  void evaluate_halo(const double *h);
  void add_batch(int i, int n, const double *mi, double mhi, const double *h, int newton);
  void rotate_torques(const double *h, int nrows);
};

}  // namespace LAMMPS_NS

#endif
#endif
