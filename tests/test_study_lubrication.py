"""input_decks/study_lubrication.py: the steady sets' plan (strain, rows, every) and the
master-curve collapse test (tau* - 1 = A Mn^p through the magnetization levels), on points
made to lie on one curve and on two."""
import sys

import numpy as np
import pytest

from mrharness import ROOT

sys.path.insert(0, str(ROOT / "input_decks"))
import study_lubrication as sl  # noqa: E402


def test_steady_plan_strain_rows_every():
    cases = sl.plan(["steady", "steady_off"])
    on = [c for c in cases if c.field == "on"]
    off = [c for c in cases if c.field == "off"]
    assert len(on) == 2 * len(sl.STEADY_V) * len(sl.SEEDS) and len(off) == len(sl.SEEDS)
    for c in cases:
        strain = float(c.vars["t_run"]) * c.V / sl.LZ
        want = sl.STEADY_STRAIN if c.field == "on" else sl.STEADY_OFF_STRAIN
        assert want <= strain <= want * 1.05, (c.name, strain)
        nout = int(c.vars["nout"])
        assert nout % 50 == 0          # whole windows of every 50 / mag_every 50
        assert round(float(c.vars["t_run"]) / 2e-10 / nout) == sl.SAMPLES
    assert all(c.vars["every"] == "50" for c in on)
    assert {c.vars.get("H") for c in on} == {None, f"{sl.MASON_H[1]:.7g}"}


def test_eta_off_falls_back_to_the_stokes_line():
    v, e = sl.eta_off({}, "tau_bulk", 1.0, "yes")
    assert v == pytest.approx(3.632 + 0.085) and e == pytest.approx(0.026)


def _points(amp2):
    """Two levels, 3 rates each, Mn two decades apart: tau* - 1 = A Mn^p, the second level's
    amplitude times amp2, 2 % errors with a +-1 sigma pattern."""
    A, p = 0.015, -0.765
    pts = {}
    for lev, mns, f in (("paper 0.01 T, 1.5 strain", (1.4e-5, 2e-5, 2.8e-5), 1.0),
                        ("physical 0.04 T, 1.5 strain", (6.3e-4, 9.6e-4, 1.5e-3), amp2)):
        for k, mn in enumerate(mns):
            ts = 1 + f * A * mn ** p
            err = 0.02 * (ts - 1)
            ts += (1, -1, 0.5)[k] * err
            pts[f"{lev}{k}"] = dict(level=lev, n=3, Mn=mn,
                                    tau_star={c: (ts, err, 1.0) for c in ("tau_bulk", "wall")})
    return pts


def test_master_curve_one_curve_and_two(capsys):
    one = sl.master_curve(_points(1.0))["tau_bulk"]
    assert one.n == 6 and one.dof == 4
    assert one.exponent == pytest.approx(-0.765, abs=3 * one.exponent_err + 1e-3)
    assert one.chi2 < 9.5                     # p > 0.05 for 4 dof: one master curve
    two = sl.master_curve(_points(1.5))["tau_bulk"]
    assert two.chi2 > 13.3                    # 1.5x apart: p < 0.01, no collapse
    assert "all levels together" in capsys.readouterr().out
