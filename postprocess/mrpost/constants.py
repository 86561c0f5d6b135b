"""Physical constants and project defaults (SI units, see doc/model.md)."""

import math

#: vacuum permeability, T m / A
MU0 = 4.0e-7 * math.pi
#: saturation magnetization of the iron particles, A/m (doc/model.md §5). The paper's field
#: (mu0 H_ext = 0.01 T, no demagnetization) gives M = 0.998 M_SAT.
M_SAT = 1.273e6
#: carrier viscosity (water), Pa s
ETA_WATER = 1.0e-3

#: atom types used by the decks
TYPE_PARTICLE = 1
TYPE_WALL_LOWER = 2
TYPE_WALL_UPPER = 3
