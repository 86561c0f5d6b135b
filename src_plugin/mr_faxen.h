/* liggghts-mr physics kernel: Faxen drag of a sphere in a linear Couette
   field (doc/model.md §4) and its step-exact exponential update.
   No LIGGGHTS dependency; equations and the scheme: doc/fix_mr_faxen.md. */

#ifndef MR_FAXEN_H
#define MR_FAXEN_H

#include <cmath>

#include "mr_constants.h"

namespace MR {

// v_f(z) = vlo + (vhi - vlo) (z - zlo) / (zhi - zlo);
// Omega_f = vort * curl v_f, vort = 1/2 (Faxen) or 1 (the paper's printed value).
struct CouetteFlow {
  double zlo, zhi;
  double vlo[3], vhi[3];
  double vort;

  void velocity(double z, double *v) const
  {
    const double s = (z - zlo) / (zhi - zlo);
    for (int k = 0; k < 3; ++k) v[k] = vlo[k] + (vhi[k] - vlo[k]) * s;
  }
  void omega(double *w) const
  {
    const double L = zhi - zlo;
    w[0] = -vort * (vhi[1] - vlo[1]) / L;
    w[1] = vort * (vhi[0] - vlo[0]) / L;
    w[2] = 0.0;
  }
};

inline double stokes_drag_coeff(double eta, double R) { return 6.0 * PI * eta * R; }
inline double rotational_drag_coeff(double eta, double R)
{
  return 8.0 * PI * eta * R * R * R;
}

// phi(h) = (1 - exp(-h)) / h, accurate for small h.
inline double etd_phi(double h)
{
  if (h < 1e-8) return 1.0 - 0.5 * h;
  return -std::expm1(-h) / h;
}

// Drag to add for one component set (translation or rotation), given the
// inertia m (mass or moment of inertia), drag coefficient gamma, current rate v,
// fluid rate vf, the other forces Fo already acting and the time step dt.
// explicit_scheme: F = gamma (vf - v). Otherwise the exponential scheme:
// F = phi(h) [gamma (vf - v) + Fo] - Fo, h = gamma dt / m, with which a
// velocity-Verlet step relaxes v towards the terminal value vf + Fo / gamma by
// exactly exp(-h), for any h.
// The same with phi = etd_phi(gamma dt / m) given (phi = 0 selects the explicit
// scheme): a loop over equal particles computes phi once.
inline void faxen_drag_phi(double phi, double gamma, const double *v, const double *vf,
                           const double *Fo, double *F)
{
  if (phi == 0.0) {
    for (int k = 0; k < 3; ++k) F[k] = gamma * (vf[k] - v[k]);
    return;
  }
  for (int k = 0; k < 3; ++k) F[k] = phi * (gamma * (vf[k] - v[k]) + Fo[k]) - Fo[k];
}

inline void faxen_drag(double m, double gamma, const double *v, const double *vf,
                       const double *Fo, double dt, bool explicit_scheme, double *F)
{
  faxen_drag_phi(explicit_scheme ? 0.0 : etd_phi(gamma * dt / m), gamma, v, vf, Fo, F);
}

}  // namespace MR

#endif
