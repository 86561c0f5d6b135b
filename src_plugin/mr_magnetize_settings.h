/* liggghts-mr: the settings of fix mr/magnetize (doc/fix_mr_magnetize.md, doc/far_field.md):
   parsed from the fix command (the keywords after `field Hx Hy Hz`), saved in the fix's
   restart record and compared with the input that reads it back. */

#ifndef MR_MAGNETIZE_SETTINGS_H
#define MR_MAGNETIZE_SETTINGS_H

#include <cstdio>

#include "mr_farfield.h"
#include "mr_magnetization.h"

namespace LAMMPS_NS { class LAMMPS; }

namespace MR {

struct MagnetizeSettings {
  enum Mode { MODE_EXTERNAL = 0, MODE_LOCAL = 1 };
  enum Solver { SOLVER_JACOBI = 0, SOLVER_ANDERSON = 1, SOLVER_KRYLOV = 2 };
  static const int DEFAULT_HISTORY = 5;  // solver anderson (MR::AndersonMixer's default)

  MagnetizationCurve curve;
  int mode;              // Mode
  bool demag;            // demag sphere
  double tolerance;      // mode local: the solve stops below it
  int max_iter;          // sweeps (jacobi, anderson) or field evaluations (krylov) per solve
  double relax;          // jacobi, anderson: w in (0, 1]
  int solver;            // Solver
  int history;           // solver anderson: depth
  int solve_every;       // mode local: solve every this many steps
  bool far_slab;         // far_field slab
  double zlo, zhi;       // the film's faces (far_field slab)
  AppliedKind applied;   // applied H (default) or B

  MagnetizeSettings();
  // The keywords arg[0 .. narg-1] (after `field Hx Hy Hz`); errors name style, keyword, value.
  void parse(LAMMPS_NS::LAMMPS *lmp, const char *style, int narg, char **arg);
  bool local() const { return mode == MODE_LOCAL; }
  // At init: the combinations that need mode local, the box a film needs, one fix for a
  // film or solver krylov (nfixes: the mr/magnetize fixes); warns once (warned) where
  // applied B has no effect.
  void check(LAMMPS_NS::LAMMPS *lmp, const char *style, const char *id, int nfixes,
             bool &warned) const;
  // Restart record (doubles, written by rank 0). Version 2 holds every setting; version 1
  // (model, chi, Ms, mode, demag) is still read.
  void write(LAMMPS_NS::LAMMPS *lmp, FILE *fp) const;
  // From a record: returns its version (1 or 2; 0 if not a record of this fix). A version 1
  // record sets only the model, mode and demag.
  int read(const double *list, int n);
  // A warning naming both if `was` (read, of `version`) differs from these settings.
  void compare_with_restart(LAMMPS_NS::LAMMPS *lmp, const char *style, const char *id,
                            const MagnetizeSettings &was, int version) const;
  // "model three_domain (chi 0, Ms 1.36e6), mode local, ..." (version 1: the first three).
  void describe(char *buf, int n, int version = 2) const;
};

}  // namespace MR

#endif
