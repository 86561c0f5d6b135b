/* liggghts-mr: the physical and mathematical constants of every mr/ style and
   kernel, in SI units (doc/model.md). The one place they are defined. */

#ifndef MR_CONSTANTS_H
#define MR_CONSTANTS_H

namespace MR {

const double PI = 3.14159265358979323846;
const double MU0 = 4.0e-7 * PI;               // vacuum permeability, T m / A
const double MU0_OVER_4PI = 1.0e-7;           // mu0 / (4 pi), exact, T m / A
const double FOUR_THIRDS_PI = 4.0 / 3.0 * PI; // sphere volume / R^3

}  // namespace MR

#endif
