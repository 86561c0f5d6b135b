"""pytest fixtures of the plugin tests; the harness itself is tests/mrharness.py (import it
as `mrharness`: tests/postprocess has a conftest too)."""
from mrharness import binary, have_mpirun  # noqa: F401  (fixtures)
