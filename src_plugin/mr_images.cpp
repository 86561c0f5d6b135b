#include "mr_images.h"

#include "mr_dipole.h"

namespace MR {

void add_image_terms(const PoleFaces &p, const double *xi, const double *mi, const double *xj,
                     const double *mj, double rc, double rmin, ImageTerms &out)
{
  for_each_image(p, xj, mj, xi[2], rc, [&](const double *x, const double *m) {
    const double del[3] = {xi[0] - x[0], xi[1] - x[1], xi[2] - x[2]};
    const double rsq = dot3(del, del);
    if (!(rsq < rc * rc) || rsq == 0.0) return;
    DipolePairResult r;
    dipole_pair(del, rsq, mi, m, rmin, r);
    for (int k = 0; k < 3; ++k) out.F[k] += r.F[k], out.B[k] += r.Bi[k];
    out.U += r.U;
    out.W[0] += del[0] * r.F[0], out.W[1] += del[1] * r.F[1], out.W[2] += del[2] * r.F[2];
    out.W[3] += del[0] * r.F[1], out.W[4] += del[0] * r.F[2], out.W[5] += del[1] * r.F[2];
  });
}

void add_image_H(const PoleFaces &p, const double *xi, const double *xj, const double *mj,
                 double rc, double rmin, double *H)
{
  for_each_image(p, xj, mj, xi[2], rc, [&](const double *x, const double *m) {
    const double del[3] = {xi[0] - x[0], xi[1] - x[1], xi[2] - x[2]};
    const double rsq = dot3(del, del);
    if (rsq < rc * rc && rsq != 0.0) add_dipole_H(del, rsq, m, rmin, H);
  });
}

void ImageTable::add_images_of(const PoleFaces &p, int j, const double *xi, const double *xj,
                               double rc, double rmin)
{
  const double one[3] = {1.0, 1.0, 1.0};  // the image of (1, 1, 1) is D's diagonal
  for_each_image(p, xj, one, xi[2], rc, [&](const double *x, const double *d) {
    const double del[3] = {xi[0] - x[0], xi[1] - x[1], xi[2] - x[2]};
    const double rsq = dot3(del, del);
    if (!(rsq < rc * rc && rsq != 0.0)) return;
    double e[3];
    const double pre = dipole_tensor(del, rsq, rmin, e);  // D = pre (3 e e^T - I)
    j_.push_back(j);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        M_.push_back(pre * (3.0 * e[a] * e[b] - (a == b ? 1.0 : 0.0)) * d[b]);
  });
}

void ImageTable::add_row(const PoleFaces &p, int i, const double *const *x, const double *radius,
                         const int *jlist, int jnum, int neighmask, double half_cutf)
{
  const double *xi = x[i], Ri = radius[i];
  add_images_of(p, i, xi, xi, half_cutf * 2.0 * Ri, 2.0 * Ri);
  for (int jj = 0; jj < jnum; ++jj) {
    const int j = jlist[jj] & neighmask;
    const double sigma = Ri + radius[j];
    add_images_of(p, j, xi, x[j], half_cutf * sigma, sigma);
  }
  if ((int)j_.size() == start_.back()) return;  // no image within reach
  row_.push_back(i);
  start_.push_back((int)j_.size());
}

void ImageTable::apply(const double *const *mom, double *H) const
{
  for (size_t r = 0; r < row_.size(); ++r) {
    double h[3] = {0.0, 0.0, 0.0};
    for (int k = start_[r]; k < start_[r + 1]; ++k) {
      const double *M = &M_[9 * (size_t)k], *m = mom[j_[k]];
      h[0] += M[0] * m[0] + M[1] * m[1] + M[2] * m[2];
      h[1] += M[3] * m[0] + M[4] * m[1] + M[5] * m[2];
      h[2] += M[6] * m[0] + M[7] * m[1] + M[8] * m[2];
    }
    double *Hi = H + 3 * (size_t)row_[r];
    Hi[0] += h[0], Hi[1] += h[1], Hi[2] += h[2];
  }
}

}  // namespace MR
