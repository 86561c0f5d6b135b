"""Fixtures for the mrpost tests; the synthetic data builders are in mrpost_synth.py."""

import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from mrpost_synth import make_sweep  # noqa: E402


@pytest.fixture
def sweep_dir(tmp_path):
    """A small synthetic sweep folder (run folders, sweep.csv, one dump); returns (root, points)."""
    root = tmp_path / "sweep"
    pts = make_sweep(str(root))
    return str(root), pts
