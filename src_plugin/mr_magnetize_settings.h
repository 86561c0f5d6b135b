/* liggghts-mr: the settings of fix mr/magnetize (doc/fix_mr_magnetize.md, doc/far_field.md):
   parsed from the fix command (the keywords after `field Hx Hy Hz`), saved in the fix's
   restart record and compared with the input that reads it back. */

#ifndef MR_MAGNETIZE_SETTINGS_H
#define MR_MAGNETIZE_SETTINGS_H

#include <cstdio>
#include <string>

#include "mr_farfield.h"
#include "mr_images.h"
#include "mr_magnetization.h"

namespace LAMMPS_NS { class LAMMPS; }

namespace MR {

class Record;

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
  PoleFaces faces;       // pole_faces (default none)
  std::string table_file;  // model table: the file (of this input; not in the record)
  // model table, read from a restart record: the table's point count and checksum (0: none)
  double record_points = 0.0, record_checksum = 0.0;
  double table_points() const
  {
    return curve.table ? (double)curve.table->size() : record_points;
  }
  double table_checksum() const { return curve.table ? curve.table->checksum() : record_checksum; }

  // the warnings check gives once per fix
  struct Warned {
    bool applied_B = false;   // applied B without far_field slab
    bool local_only = false;  // keywords of mode local set in mode external
  };

  MagnetizeSettings();
  // The keywords arg[0 .. narg-1] (after `field Hx Hy Hz`), against the keyword table;
  // errors name style, keyword, value.
  void parse(LAMMPS_NS::LAMMPS *lmp, const char *style, int narg, char **arg);
  bool local() const { return mode == MODE_LOCAL; }
  // At init: the combinations that need mode local, the box a film needs, one fix for a
  // film or solver krylov (nfixes: the mr/magnetize fixes); warns (rank 0, once each) where
  // applied B has no effect and where keywords of the local solve (solver, tolerance,
  // max_iter, relax, history, solve_every) are set to other than their defaults in mode
  // external (the deck passes them, at their defaults, in every mode).
  void check(LAMMPS_NS::LAMMPS *lmp, const char *style, const char *id, int nfixes,
             Warned &warned) const;
  // Restart record (written by rank 0): self-describing, each setting by name (mr_record.h),
  // then the fields of `state` (the fix's own, e.g. the steps of its last solve).
  void write(LAMMPS_NS::LAMMPS *lmp, FILE *fp, const Record &state) const;
  // From a record, also the older version-numbered ones (version 2: every setting; version 1:
  // model, chi, Ms, mode, demag). false if buf is none of these; full: the record holds more
  // than model, mode and demag (settings it does not hold keep their defaults).
  bool read(const char *buf, bool &full);
  // A warning naming both if `was` (read; full as read returned it) differs from these.
  void compare_with_restart(LAMMPS_NS::LAMMPS *lmp, const char *style, const char *id,
                            const MagnetizeSettings &was, bool full) const;
  // "model three_domain (chi 0, Ms 1.36e6), mode local, ..." (not full: the first three).
  void describe(char *buf, int n, bool full = true) const;

 private:
  int parse_model(LAMMPS_NS::LAMMPS *lmp, const char *style, int narg, char **arg, int iarg);
  int parse_far_field(LAMMPS_NS::LAMMPS *lmp, const char *style, int narg, char **arg,
                      int iarg);
  void check_film_box(LAMMPS_NS::LAMMPS *lmp, const char *style) const;
  int parse_pole_faces(LAMMPS_NS::LAMMPS *lmp, const char *style, int narg, char **arg,
                       int iarg);
  void check_pole_faces(LAMMPS_NS::LAMMPS *lmp, const char *style, int nfixes) const;
  bool local_only_set(char *buf, int n) const;
  bool read_versioned(const char *buf, bool &full);
  bool from_record(const Record &r);
};

}  // namespace MR

#endif
