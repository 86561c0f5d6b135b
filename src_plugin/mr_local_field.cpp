#include "mr_local_field.h"

#include <cmath>

#include "mr_dipole.h"

namespace MR {

void local_field(const DipoleAtoms &a, int i, const int *jlist, int jnum, int neighmask,
                 double half_cutf, const double *H0, double *H)
{
  const double *xi = a.x[i];
  H[0] = H0[0], H[1] = H0[1], H[2] = H0[2];
  for (int jj = 0; jj < jnum; ++jj) {
    const int j = jlist[jj] & neighmask;
    const double *mj = a.mom[j];
    if (mj[0] == 0.0 && mj[1] == 0.0 && mj[2] == 0.0) continue;
    const double *xj = a.x[j];
    const double del[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
    const double rsq = dot3(del, del);
    const double sigma = a.radius[i] + a.radius[j];
    const double rc = half_cutf * sigma;
    if (rsq >= rc * rc || rsq == 0.0) continue;
    add_dipole_H(del, rsq, mj, sigma, H);
  }
}

double induced_moment(const MagnetizationCurve &curve, bool demag, double r, const double *H,
                      double *m)
{
  const double Hmag = std::sqrt(dot3(H, H));
  const double mu = magnetization(curve, Hmag, demag) * FOUR_THIRDS_PI * r * r * r;
  for (int k = 0; k < 3; ++k) m[k] = Hmag > 0.0 ? mu * (H[k] / Hmag) : 0.0;
  return mu;
}

void local_targets(const DipoleAtoms &a, const PartnerLists &l, const int *mask, int groupbit,
                   double half_cutf, const MagnetizationCurve &curve, bool demag,
                   const double *H0, double *target, double &dmax, double &mmax,
                   const double *dHz)
{
  dmax = mmax = 0.0;
  for (int ii = 0; ii < l.inum; ++ii) {
    const int i = l.ilist[ii];
    if (!(mask[i] & groupbit)) continue;
    double H[3];
    const double H0i[3] = {H0[0], H0[1], H0[2] + (dHz ? dHz[i] : 0.0)};
    local_field(a, i, l.firstneigh[i], l.numneigh[i], l.neighmask, half_cutf, H0i, H);
    double *t = target + 3 * i;
    const double mu = induced_moment(curve, demag, a.radius[i], H, t);
    const double *mi = a.mom[i];
    double diff = 0.0;
    for (int k = 0; k < 3; ++k) diff += (t[k] - mi[k]) * (t[k] - mi[k]);
    if (diff > dmax * dmax) dmax = std::sqrt(diff);
    if (mu > mmax) mmax = mu;
  }
}

}  // namespace MR
