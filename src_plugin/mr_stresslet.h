/* liggghts-mr physics kernel: the stresslet of a rigid, force- and torque-free sphere
   in an imposed linear flow, S = (20/3) pi eta R^3 E (Batchelor 1970, J. Fluid Mech.
   41, 545; Einstein's 1 + 5/2 phi). No LIGGGHTS dependency. Doc:
   doc/compute_mr_stresslet.md */

#ifndef MR_STRESSLET_H
#define MR_STRESSLET_H

#include "mr_constants.h"
#include "mr_faxen.h"

namespace MR {

// E = (grad v + grad v^T)/2 of the Couette field, Voigt order xx yy zz xy xz yz.
// Only d v / d z is nonzero: E_xz = (vhi_x - vlo_x) / (2 Lz), E_yz likewise.
inline void couette_strain_rate(const CouetteFlow &c, double *E)
{
  const double L = c.zhi - c.zlo;
  E[0] = E[1] = E[2] = E[3] = 0.0;
  E[4] = 0.5 * (c.vhi[0] - c.vlo[0]) / L;
  E[5] = 0.5 * (c.vhi[1] - c.vlo[1]) / L;
}

// S = (20/3) pi eta R^3 E, given R3 = R^3 (or a sum of R^3: S adds up); stress x volume
// with the sign of a stress (compute stress/atom's).
inline void rigid_sphere_stresslet(double eta, double R3, const double *E, double *S)
{
  const double k = 20.0 / 3.0 * PI * eta * R3;
  for (int m = 0; m < 6; ++m) S[m] = k * E[m];
}

}  // namespace MR

#endif
