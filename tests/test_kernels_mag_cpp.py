"""Runs the GoogleTest unit tests of the far-field and Krylov kernels
(tests/cpp/test_farfield_krylov.cpp; src_plugin/mr_farfield.h, mr_krylov.h,
mr_moment_jacobian.h; doc/far_field.md): the cap and film-minus-sphere formulas against
quadrature, CG/GMRES against dense solves, warm starts, Newton-Krylov against a fixed
point. CMake builds them as `mr_farfield_krylov_tests` next to `liggghts-mr`."""
import subprocess
from pathlib import Path

import pytest

import mrharness as conftest

TESTS = Path(conftest.BINARY).parent / "mr_farfield_krylov_tests"


def test_farfield_krylov_unit_tests():
    if not TESTS.exists():
        pytest.fail(f"{TESTS} not built: configure with -DMR_BUILD_TESTS=ON "
                    "(needs GoogleTest, Debian package googletest) and build")
    proc = subprocess.run([str(TESTS), "--gtest_brief=1", "--gtest_color=no"],
                          capture_output=True, text=True, timeout=120)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"mr_farfield_krylov_tests failed ({proc.returncode}):\n{out[-20000:]}"
    assert "PASSED" in out and "13 tests" in out, out[-5000:]
