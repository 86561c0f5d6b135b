"""mrpost — post-processing for LIGGGHTS DEM simulations of magnetorheological fluids.

Modules
-------
io         readers: ``dump custom`` text (streamed), ``custom/vtk`` (via VTK), ``fix ave/time``,
           sweep CSV and run folders
stats      transient detection (MSER-5), Flyvbjerg–Petersen blocking, moving averages
rheology   Bingham fit, off-state viscosity, Mason number, relative stress tau*
chains     clusters of touching particles, size distribution, tilt, gap spanning
figures    matplotlib figures (PNG and SVG)
report     self-contained HTML report
cli        the ``mrpost`` command
"""

__version__ = "0.1.0"

from .constants import MU0, M_SAT  # noqa: F401
