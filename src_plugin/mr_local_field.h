/* liggghts-mr physics kernel: the self-consistent local field of fix mr/magnetize
   mode local (doc/fix_mr_magnetize.md). H_i = H_ext + sum_j H_j(r_i) over the partners
   within the dipole cutoff; the moments follow M(|H_i|) along H_i. No LIGGGHTS: the
   fix hands in views on its per-atom arrays and neighbor list (tests: plain arrays). */

#ifndef MR_LOCAL_FIELD_H
#define MR_LOCAL_FIELD_H

#include "mr_magnetization.h"

namespace MR {

// Per-atom arrays indexed like the partner lists: positions, radii, moments.
struct DipoleAtoms {
  double *const *x;
  const double *radius;
  double *const *mom;
};

// Full partner lists (each pair in both atoms' lists); indices are jlist[k] & neighmask.
struct PartnerLists {
  int inum;
  const int *ilist;
  const int *numneigh;
  int *const *firstneigh;
  int neighmask;
};

// H (A/m) at atom i: H0 plus the field of every partner j with a moment within
// half_cutf (R_i + R_j) (half_cutf = cutoff_factor / 2), each guarded at contact.
void local_field(const DipoleAtoms &a, int i, const int *jlist, int jnum, int neighmask,
                 double half_cutf, const double *H0, double *H);

// The moment of a sphere of radius R in the field H: M(|H|) (4/3) pi R^3 along H
// (zero in zero field). Returns |m|.
double induced_moment(const MagnetizationCurve &curve, bool demag, double R, const double *H,
                      double *m);

// One Jacobi sweep: the target moments (3 per atom index, into target) of the atoms of
// the lists in the group (mask & groupbit), from the current moments. dmax: largest
// |target - m|, mmax: largest |target| (this rank's atoms).
// dHz (optional, per atom index): a z field added to H0 at each atom (the far-field term).
void local_targets(const DipoleAtoms &a, const PartnerLists &l, const int *mask, int groupbit,
                   double half_cutf, const MagnetizationCurve &curve, bool demag,
                   const double *H0, double *target, double &dmax, double &mmax,
                   const double *dHz = 0);

}  // namespace MR

#endif
