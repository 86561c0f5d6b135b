/* liggghts-mr physics kernel: the finite-element force table of two equal spheres of a
   nonlinear material (doc/near_field_fe.md, "The table"), read for pair mr/dipole's
   `near_field table FILE` (doc/pair_mr_dipole.md, "Near field"). No LIGGGHTS.

   The interpolation is mrpost.near_field_table.interpolate's: F_a, F_t from the rows at 0 and
   90 degrees and X = 2 Fperp(45 degrees), each bilinear in (ln gap/R, ln H0/Ms) of ln|F| with
   its sign (linear in F where a cell's four corners change sign), recombined at the field's
   angle by the table's superposition F2 = (F_a cos^2 + F_t sin^2) e + X sin cos t. Outside the
   grid (unlike the Python, which extrapolates the nearest cell): a gap below the smallest is
   clamped to it (contacts and overlaps get the smallest gap's force), a gap above the largest
   to it (pair mr/dipole keeps near_range within the table); a field below the lowest follows
   F ~ H0^2 from the lowest (the linear response), one above the highest keeps the highest's
   force (saturation). */

#ifndef MR_NEAR_FIELD_TABLE_H
#define MR_NEAR_FIELD_TABLE_H

#include <string>
#include <vector>

#include "mr_near_field.h"

namespace MR {

class NearFieldFETable {
 public:
  static const char *const HEADER;  // the first line of a version-1 table
  // Reads FILE; false with *err = "FILE:LINE: what" (or "FILE: what") if it cannot be opened,
  // the first line is not HEADER, a row is not 5 numbers, there is no '# Ms' line, or the
  // rows are not the full grid of their gaps x fields x angles sorted by gap, field, angle
  // with angles 0, 45 and 90.
  bool read(const char *path, std::string *err);
  double Ms() const { return Ms_; }
  // the table of a curve f at Ms read as that of s f(H / s) at s Ms: forces in units of
  // mu0 Ms^2 R^2 against H0/Ms are the same for the whole family (magnetostatics has no
  // scale of its own)
  void rescale_Ms(double Ms) { Ms_ = Ms; }
  const std::string &curve() const { return curve_; }  // the text of '# curve'
  double min_gap() const { return gap_.front(); }      // over R
  double max_gap() const { return gap_.back(); }
  int gaps() const { return (int)gap_.size(); }
  int fields() const { return (int)field_.size(); }
  // (F_a, F_t, X) in units of mu0 Ms^2 R^2 at gap g (over R) and field x = H0/Ms inside the
  // table (clamped to it)
  PairCoefficients hat(double g, double x) const;
  // The force coefficients per |H|^2 (N m^2/A^2, as two_sphere_force takes them) of two
  // spheres of radius R at gap g R in the field of magnitude H (A/m), with the clamping above.
  PairCoefficients coefficients(double R, double g, double H) const;

 private:
  double Ms_ = 0.0;
  std::string curve_;
  std::vector<double> gap_, field_, lgap_, lfield_;
  std::vector<double> c_[3], lc_[3];  // F_a, F_t, X at node (i, j) = i * fields + j; ln|.|
};

}  // namespace MR

#endif
