"""pytest fixtures of the plugin tests; the harness itself is tests/mrharness.py."""
from mrharness import *  # noqa: F401,F403  (fixtures `binary`, `have_mpirun`; old imports)
from mrharness import binary, have_mpirun  # noqa: F401
