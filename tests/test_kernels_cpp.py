"""Runs the GoogleTest unit tests of the physics kernels (tests/cpp/test_kernels.cpp):
the M(H) curves and demag solve, the two-dipole force/field/energy and the Faxen
drag with its exponential update. CMake builds them as `mr_kernel_tests` next to
`liggghts-mr` (option MR_BUILD_TESTS, on by default)."""
import subprocess
from pathlib import Path

import pytest

import mrharness as conftest

KERNEL_TESTS = Path(conftest.BINARY).parent / "mr_kernel_tests"


def run_gtest(binary):
    """Runs a GoogleTest binary built next to liggghts-mr; fails with its output."""
    if not binary.exists():
        pytest.fail(f"{binary} not built: configure with -DMR_BUILD_TESTS=ON "
                    "(needs GoogleTest, Debian package googletest) and build")
    proc = subprocess.run([str(binary), "--gtest_brief=1", "--gtest_color=no"],
                          capture_output=True, text=True, timeout=120)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"{binary.name} failed ({proc.returncode}):\n{out[-20000:]}"
    assert "PASSED" in out, out[-5000:]
    return out


def test_kernel_unit_tests():
    run_gtest(KERNEL_TESTS)
