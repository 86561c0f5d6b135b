#include "mr_magnetization.h"

#include <cfloat>
#include <cmath>

namespace MR {

ThreeDomainCurve::ThreeDomainCurve()
    : Ms(1.273e6), a1(200.0), a2(220.0), b0(-0.1427e6), b1(12.31e3), b2(-37.96),
      b3(0.03965), cm1(-20.42e6)
{
  set_limits();
}

void ThreeDomainCurve::scale_to(double Ms_new)
{
  const double k = Ms_new / Ms;
  Ms = Ms_new, a2 /= k, b0 *= k, b2 /= k, b3 /= k * k, cm1 *= k * k;
  set_limits();
}

void ThreeDomainCurve::set_limits()
{
  const double M1 = 0.1 * Ms;
  H1 = (-a1 + std::sqrt(a1 * a1 + 4.0 * a2 * M1)) / (2.0 * a2);
  H2 = -cm1 / (0.05 * Ms);
}

double ThreeDomainCurve::M(double H) const
{
  if (H <= 0.0) return 0.0;
  if (H < H1) return (a1 + a2 * H) * H;
  if (H < H2) {
    // The cubic is 0.04 % below 0.1 Ms at H1 and reaches it ~0.005 A/m later;
    // in between neither branch lies in its own domain, M = 0.1 Ms keeps the
    // curve continuous and monotonic (doc/model.md §5).
    const double Mc = b0 + H * (b1 + H * (b2 + H * b3));
    return Mc > 0.1 * Ms ? Mc : 0.1 * Ms;
  }
  return Ms + cm1 / H;
}

double ThreeDomainCurve::dMdH(double H) const
{
  if (H < 0.0) return 0.0;
  if (H < H1) return a1 + 2.0 * a2 * H;
  if (H < H2) {
    if (b0 + H * (b1 + H * (b2 + H * b3)) <= 0.1 * Ms) return 0.0;  // the plateau of M()
    return b1 + H * (2.0 * b2 + 3.0 * b3 * H);
  }
  return -cm1 / (H * H);
}

MagnetizationCurve MagnetizationCurve::three_domain(double Ms)
{
  MagnetizationCurve c;
  c.kind = CURVE_THREE_DOMAIN;
  if (Ms > 0.0) c.Ms = Ms, c.td.scale_to(Ms);  // Ms 0: the paper's (1.273e6 A/m)
  return c;
}

MagnetizationCurve MagnetizationCurve::linear(double chi)
{
  MagnetizationCurve c;
  c.kind = CURVE_LINEAR;
  c.chi = chi;
  return c;
}

MagnetizationCurve MagnetizationCurve::saturated(double Ms)
{
  MagnetizationCurve c;
  c.kind = CURVE_SATURATED;
  c.Ms = Ms;
  return c;
}

MagnetizationCurve MagnetizationCurve::tabulated(const CurveTable &t)
{
  MagnetizationCurve c;
  c.kind = CURVE_TABLE;
  c.table = std::make_shared<const CurveTable>(t);
  return c;
}

double MagnetizationCurve::M(double H) const
{
  if (H <= 0.0) return 0.0;
  switch (kind) {
    case CURVE_LINEAR: return chi * H;
    case CURVE_SATURATED: return Ms;
    case CURVE_TABLE: return table->M(H);
    default: return td.M(H);
  }
}

double MagnetizationCurve::dMdH(double H) const
{
  if (H < 0.0) return 0.0;
  switch (kind) {
    case CURVE_LINEAR: return chi;
    case CURVE_SATURATED: return 0.0;
    case CURVE_TABLE: return table->dMdH(H);
    default: return td.dMdH(H);
  }
}

double solve_demag(const MagnetizationCurve &curve, double H, double N, double tol,
                   int *iterations, double guess)
{
  if (iterations) *iterations = 0;
  if (H <= 0.0) return 0.0;
  if (curve.kind == CURVE_LINEAR) return curve.chi * H / (1.0 + N * curve.chi);

  // g(M) = M - f(H - N M) is increasing (f' >= 0); g(0) <= 0 < g(H/N) = H/N.
  double lo = 0.0, hi = H / N;
  if (curve.kind == CURVE_SATURATED) return curve.Ms < hi ? curve.Ms : hi;

  double M = guess > lo && guess < hi ? guess : (curve.M(H) < hi ? curve.M(H) : 0.5 * hi);
  const int max_iter = 200;
  int it = 0;
  for (; it < max_iter; ++it) {
    const double Hin = H - N * M, fp = curve.dMdH(Hin);
    const double g = M - curve.M(Hin);
    const double scale = M > 1.0 ? M : 1.0;
    // |g| cannot fall below the rounding of H - N M times f' (soft iron at low field:
    // f' ~ 5e3, far above tol M): stop there too instead of bisecting the bracket down
    const double floor = 4.0 * DBL_EPSILON * (fp * (H + N * M) + M);
    if (std::fabs(g) <= tol * scale || std::fabs(g) <= floor) break;
    if (g > 0.0) hi = M;
    else lo = M;
    const double dg = 1.0 + N * fp;
    double next = M - g / dg;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Newton left the bracket
    // Converged to round-off: the residual g carries the rounding of H - N M
    // times f', which can exceed tol * M, so also stop once the update is at
    // the last bits of M (or the bracket has collapsed).
    const bool done = std::fabs(next - M) <= 4e-16 * scale;
    M = next;
    if (done) break;
  }
  if (iterations) *iterations = it;
  return M;
}

}  // namespace MR
