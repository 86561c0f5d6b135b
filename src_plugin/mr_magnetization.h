/* liggghts-mr physics kernel: magnetization curves M(H) and the
   demagnetization solve. No LIGGGHTS dependency; see doc/fix_mr_magnetize.md. */

#ifndef MR_MAGNETIZATION_H
#define MR_MAGNETIZATION_H

#include <memory>

#include "mr_constants.h"
#include "mr_curve_table.h"

namespace MR {

// The three-domain initial magnetization curve of doc/model.md §5, with the
// corrected signs of b0, b2 and c_-1. Domain limits H1, H2 are computed once.
struct ThreeDomainCurve {
  double Ms, a1, a2, b0, b1, b2, b3, cm1;
  double H1;  // a1 H + a2 H^2 = 0.1 Ms
  double H2;  // Ms + cm1 / H = 0.95 Ms

  ThreeDomainCurve();  // the paper's carbonyl-iron constants
  // the curve scaled to the saturation Ms_new: M(H) = s f(H / s), s = Ms_new / Ms (the same
  // initial slope, and the same M/Ms against H/Ms: a near-field table holds for every s)
  void scale_to(double Ms_new);
  void set_limits();
  double M(double H) const;
  double dMdH(double H) const;
};

enum CurveKind { CURVE_THREE_DOMAIN = 0, CURVE_LINEAR = 1, CURVE_SATURATED = 2, CURVE_TABLE = 3 };

// A material curve M = f(H), H >= 0 (H < 0 is treated as 0).
struct MagnetizationCurve {
  CurveKind kind;
  double chi;  // CURVE_LINEAR
  double Ms;   // CURVE_SATURATED
  ThreeDomainCurve td;
  std::shared_ptr<const CurveTable> table;  // CURVE_TABLE (shared by the copies)

  MagnetizationCurve() : kind(CURVE_THREE_DOMAIN), chi(0.0), Ms(0.0) {}
  static MagnetizationCurve three_domain(double Ms = 0.0);  // Ms > 0: scaled to it
  static MagnetizationCurve linear(double chi);
  static MagnetizationCurve saturated(double Ms);
  static MagnetizationCurve tabulated(const CurveTable &t);

  double M(double H) const;
  double dMdH(double H) const;  // right derivative
};

// Solves M = f(H - N M) for the magnetization of a body with demagnetizing
// factor N (1/3 for a sphere) in the applied field H >= 0. The root is
// bracketed in [0, H/N]; safeguarded Newton, |M - f(H - N M)| <= tol * max(M, 1).
// guess: where Newton starts if inside the bracket (a particle's M of the previous field
// evaluation: 2-3 iterations instead of ~12 from f(H)); otherwise from f(H) or H/(2N).
// Returns M; *iterations (optional) receives the iteration count.
double solve_demag(const MagnetizationCurve &curve, double H, double N = 1.0 / 3.0,
                   double tol = 1e-14, int *iterations = 0, double guess = -1.0);

// M of a particle: the curve itself (demag = false) or the sphere's demag solve (from
// guess, see solve_demag).
inline double magnetization(const MagnetizationCurve &curve, double H, bool demag,
                            double guess = -1.0)
{
  return demag ? solve_demag(curve, H, 1.0 / 3.0, 1e-14, 0, guess) : curve.M(H);
}

}  // namespace MR

#endif
