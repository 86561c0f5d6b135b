/* liggghts-mr: pair_style mr/lubrication -- near-field hydrodynamic lubrication
   (Jeffrey-Onishi leading terms) between spheres in the carrier fluid.
   Doc: doc/pair_mr_lubrication.md */

#ifdef PAIR_CLASS

PairStyle(mr/lubrication,PairMRLubrication)

#else

#ifndef LMP_PAIR_MR_LUBRICATION_H
#define LMP_PAIR_MR_LUBRICATION_H

#include <vector>

#include "pair.h"

#include "mr_lubrication.h"

namespace LAMMPS_NS {

class PairMRLubrication : public Pair {
 public:
  PairMRLubrication(class LAMMPS *);
  ~PairMRLubrication();
  void compute(int, int);
  void settings(int, char **);
  void coeff(int, char **);
  void init_style();
  double init_one(int, int);

 private:
  MR::LubricationSettings s_;
  bool viscosity_set_;
  std::vector<double> maxrad_;  // largest radius per type: the neighbor cutoff
  std::vector<double> minrad_;  // smallest radius per type (0: none): the ghost shell
  std::vector<double> minmass_, mininertia_;  // per type, for the stability check
  std::vector<double> trad_;  // the radius of all atoms of a type, or -1
  std::vector<MR::LubricationPrefactors> ptab_;  // per pair of types with a trad_ radius
  // per atom i: its partners in range, r^2, 1/r, 1/xe, ln(1/xe) (compute())
  std::vector<int> bj_;
  std::vector<double> brsq_, binv_r_, binv_xe_, bL_;

  void set_type_properties();
  void check_stability();
  void widen_ghost_shell();
  void set_type_prefactors();
};

}  // namespace LAMMPS_NS

#endif
#endif
