/* liggghts-mr physics kernel: the moment of a sphere in the field H, m = M(|H|) V H/|H|,
   with its Jacobian dm/dH, the per-particle curve of MR::newton_krylov (mr_krylov.h).
   No LIGGGHTS. */

#ifndef MR_MOMENT_JACOBIAN_H
#define MR_MOMENT_JACOBIAN_H

#include <cmath>

#include "mr_constants.h"
#include "mr_magnetization.h"

namespace MR {

// dM/dH of the particle's law: the curve, or with demag the sphere's M = f(H - M/3),
// whose derivative is f'(H_in) / (1 + f'(H_in)/3) at the internal field H_in.
inline double magnetization_slope(const MagnetizationCurve &curve, double H, double M, bool demag)
{
  if (!demag) return curve.dMdH(H);
  const double fp = curve.dMdH(H - M / 3.0);
  return fp / (1.0 + fp / 3.0);
}

// m (A m^2) of a sphere of radius R in H (A/m) and J = dm/dH (row major, m^3):
// V [ (M/h) (1 - e e^T) + M'(h) e e^T ], e = H/h; V M'(0) 1 in zero field.
// Mlast (optional, in and out): the particle's M of its previous evaluation, where the demag
// solve starts (solve_demag's guess; <= 0: none), then this evaluation's M.
inline void moment_and_jacobian(const MagnetizationCurve &curve, bool demag, double R,
                                const double *H, double *m, double *J, double *Mlast = 0)
{
  const double V = FOUR_THIRDS_PI * R * R * R;
  const double h = std::sqrt(H[0] * H[0] + H[1] * H[1] + H[2] * H[2]);
  if (h == 0.0) {
    const double s = V * magnetization_slope(curve, 0.0, 0.0, demag);
    for (int a = 0; a < 3; ++a) {
      m[a] = 0.0;
      for (int b = 0; b < 3; ++b) J[3 * a + b] = a == b ? s : 0.0;
    }
    if (Mlast) *Mlast = 0.0;
    return;
  }
  const double M = magnetization(curve, h, demag, Mlast ? *Mlast : -1.0);
  if (Mlast) *Mlast = M;
  const double secant = V * M / h, slope = V * magnetization_slope(curve, h, M, demag);
  const double e[3] = {H[0] / h, H[1] / h, H[2] / h};
  for (int a = 0; a < 3; ++a) {
    m[a] = V * M * e[a];
    for (int b = 0; b < 3; ++b)
      J[3 * a + b] = (slope - secant) * e[a] * e[b] + (a == b ? secant : 0.0);
  }
}

}  // namespace MR

#endif
