"""studies/study_yield.py's plan: what each set runs, and its bad arguments (one line, exit 2)."""
import subprocess
import sys

import pytest

from mrharness import ROOT

import study_yield


def test_full_set_is_the_curves_points_with_near_field_and_faces():
    full = study_yield.plan(["full"], [0.32])["full"]
    assert len(full) == len(study_yield.FIELDS) * len(study_yield.CURVE_RATES)
    for name, gdot, v in full:
        assert name.endswith("_nfp") and v["near_field"] == "table" and v["pole_faces"] == "yes"
        assert float(v["phi"]) == 0.32


@pytest.mark.parametrize("args,words", [
    (["plan", "--sets", "curves", "--phis", "0.3"], "--phis 0.3: not a volume fraction"),
    (["plan", "--sets", "curvs"], "--sets curvs: unknown set"),
])
def test_bad_arguments_are_one_line_exit_2(args, words):
    p = subprocess.run([sys.executable, str(ROOT / "studies" / "study_yield.py")] + args,
                       capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], p.stderr
