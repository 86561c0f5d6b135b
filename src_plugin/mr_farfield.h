/* liggghts-mr physics kernel: the continuum far field of a film magnetized normal to
   its faces, for a dipole sum truncated at a sphere of radius rc around each particle
   (doc/far_field.md). The film is the slab zlo <= z <= zhi where the particle centres
   live, laterally infinite (x, y periodic), with mean magnetization Ms along z:
       H_loc,z = H_src,z + Hslab(z) + sum_{r < rc},   Hslab = -Ms - H_ts(z)
   (the field of the film minus that of the part of the film inside the cutoff sphere),
   H_src = H0 with `applied B` (B0 = mu0 H0 imposed outside: normal B continuous) and
   H0 + Ms with `applied H` (the macroscopic H in the film imposed). No LIGGGHTS. */

#ifndef MR_FARFIELD_H
#define MR_FARFIELD_H

#include <cmath>

namespace MR {

enum AppliedKind { APPLIED_H = 0, APPLIED_B = 1 };

// Field at the sphere centre, per unit Ms, of uniform magnetization Ms z in the cap of
// the sphere cut off by a plane at distance d = u rc from the centre (0 <= u <= 1; the
// cap is the side away from the centre). Surface charges: flat face -Ms gives (1-u)/2,
// the spherical part Ms cos(theta) gives -(1-u^3)/6. Zero for u >= 1 (no cap); at u = 0
// the limit from the film side (the centre on the face).
inline double farfield_cap(double u)
{
  if (u >= 1.0) return 0.0;
  if (u < 0.0) u = 0.0;
  return 0.5 * (1.0 - u) - (1.0 - u * u * u) / 6.0;
}

// H_ts / Ms: field at the centre of uniform Ms z in (sphere of radius rc at height z)
// intersected with the film [zlo, zhi]: the full sphere's -1/3 minus the caps outside
// the film. Needs zlo <= z <= zhi (the caller checks; see farfield_inside).
inline double farfield_sphere_in_film(double z, double zlo, double zhi, double rc)
{
  return -1.0 / 3.0 - farfield_cap((z - zlo) / rc) - farfield_cap((zhi - z) / rc);
}

// Hslab / Ms = -1 - H_ts / Ms: the field of the film outside the cutoff sphere, per Ms.
// -2/3 deep inside the film (Lorentz: -Ms + Ms/3), -1/3 on a face of a thick film,
// -> 0 for a film much thinner than rc (the part of the film beyond rc is then far).
inline double farfield_slab_coefficient(double z, double zlo, double zhi, double rc)
{
  return -1.0 - farfield_sphere_in_film(z, zlo, zhi, rc);
}

inline bool farfield_inside(double z, double zlo, double zhi) { return z >= zlo && z <= zhi; }

// The continuum term of one particle, added to H0 + sum_{r < rc} along z:
// Ms (coefficient) with applied B, Ms (1 + coefficient) with applied H.
inline double farfield_term(AppliedKind applied, double Ms, double z, double zlo, double zhi,
                            double rc)
{
  const double c = farfield_slab_coefficient(z, zlo, zhi, rc);
  return Ms * (applied == APPLIED_H ? 1.0 + c : c);
}

// Ms from the summed z moments of the magnetic particles (A m^2) over the film volume
// Lx Ly (zhi - zlo) (m^3).
inline double farfield_Ms(double sum_mz, double Lx, double Ly, double zlo, double zhi)
{
  return sum_mz / (Lx * Ly * (zhi - zlo));
}

// Field on the axis, per Ms, at height z of uniform Ms z in the film outside a coaxial
// cylinder of radius rho (the lateral tail of a disk sum: only the two face annuli carry
// charge): -(1/2) [h_hi / sqrt(rho^2 + h_hi^2) + h_lo / sqrt(rho^2 + h_lo^2)], h the
// distance to each face. -1 for rho -> 0 (the slab's own field), ~ -(zhi - zlo)/(2 rho) far.
inline double farfield_annulus_tail(double z, double zlo, double zhi, double rho)
{
  const double hh = zhi - z, hl = z - zlo;
  const double th = hh > 0.0 ? hh / std::sqrt(rho * rho + hh * hh) : 0.0;
  const double tl = hl > 0.0 ? hl / std::sqrt(rho * rho + hl * hl) : 0.0;
  return -0.5 * (th + tl);
}

}  // namespace MR

#endif
