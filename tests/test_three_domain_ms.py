"""fix mr/magnetize `model three_domain Ms MS` (doc/fix_mr_magnetize.md): the paper's curve
scaled to the saturation MS, M(H) = s f(H/s), s = MS / 1.273e6 A/m. Magnetostatics has no scale
of its own, so two spheres of the scaled material in the field s H carry s times the moments
and feel s^2 times the force of the paper's material in H -- with point dipoles and with the
near-field table (read in the scaled material's units), in mode external and mode local."""
import math
from pathlib import Path

import numpy as np
import pytest

from mrharness import assert_fails_naming, granular_header
from mrtest_util import data_header, dipole_run0, write_data

TABLE = Path(__file__).resolve().parents[1] / "input_decks" / "near_field" / "three_domain.table"
R = 2e-6
BOX = (-20e-6, 20e-6, -20e-6, 20e-6, -20e-6, 20e-6)
MS0 = 1.273e6


def pair(tmp, s, H, gap, angle, mode, near):
    d = (2.0 + gap) * R
    a = math.radians(angle)
    Hv = (s * H * math.sin(a), 0.0, s * H * math.cos(a))
    pos = np.array([[0.0, 0.0, -0.5 * d], [0.0, 0.0, 0.5 * d]])
    model = "three_domain" if s == 1.0 else f"three_domain Ms {s * MS0!r}"
    tmp.mkdir(parents=True, exist_ok=True)
    _, m, f, _, _ = dipole_run0(tmp, BOX, pos, np.array([R, R]), Hv, boundary="f f f",
                                fix_args=f"model {model} mode {mode} demag sphere",
                                pair_args=f"near_field table {TABLE} near_range 2" if near
                                else "")
    return m, f


@pytest.mark.parametrize("mode", ["external", "local"])
@pytest.mark.parametrize("near", [False, True])
def test_scaled_material_scales_moments_and_forces(tmp_path, mode, near):
    """s = 2.1 T / 1.6 T: m_s = s m_1 and F_s = s^2 F_1 to 1e-9, below the knee, at it and
    near saturation, along and oblique to the line of centres."""
    s = 2.1 / 1.6
    for k, (H, gap, angle) in enumerate([(2e4, 0.01, 0.0), (4e5, 0.05, 40.0),
                                         (3e6, 0.3, 90.0)]):
        m1, f1 = pair(tmp_path / f"a{k}", 1.0, H, gap, angle, mode, near)
        ms, fs = pair(tmp_path / f"b{k}", s, H, gap, angle, mode, near)
        assert np.abs(ms - s * m1).max() <= 1e-9 * np.abs(s * m1).max(), (H, ms, m1)
        assert np.abs(fs - s * s * f1).max() <= 1e-9 * np.abs(s * s * f1).max(), (H, fs, f1)
        assert np.linalg.norm(f1[0]) > 0


@pytest.mark.parametrize("value,words", [
    ("-1.7e6", ["model three_domain Ms needs Ms > 0", "-1.7e+06"]),
    ("iron", ["model three_domain Ms", "iron"]),
])
def test_bad_ms_is_named(tmp_path, value, words):
    script = (granular_header() + "create_atoms 1 single 0 0 0\n"
              + f"fix mag all mr/magnetize field 0 0 1e5 model three_domain Ms {value}\n"
              + "run 0\n")
    assert_fails_naming(script, tmp_path, words)


def test_near_table_needs_one_ms_in_all_fixes(tmp_path):
    pos = np.array([[0.0, 0.0, -2.1 * R], [0.0, 0.0, 2.1 * R]])
    write_data(tmp_path / "d.data", BOX, pos, np.array([R, R]), types=[1, 2], ntypes=2)
    script = (data_header("d.data", boundary="f f f", ntypes=2)
              + "group a type 1\ngroup b type 2\n"
              + "fix maga a mr/magnetize field 0 0 1e5 model three_domain demag sphere\n"
              + "fix magb b mr/magnetize field 0 0 1e5 model three_domain Ms 1.7e6 demag sphere\n"
              + f"pair_style mr/dipole near_field table {TABLE}\npair_coeff * *\nrun 0\n")
    assert_fails_naming(script, tmp_path, ["near_field table needs one material", "magb"])
