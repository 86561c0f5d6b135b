"""Inputs the mr/ styles used to accept silently with wrong numbers or a crash (issue 11):
units other than SI (#10), a field variable that turns inf/NaN during a run (#4), a cutoff
that reaches millions of periodic images (#5), two mr/dipole sub-styles in one hybrid (#7).
Each must stop with an ERROR naming the style, the setting and the offending value."""
import math

import pytest

import mrharness
from test_bad_input import FAXEN, FIELD, granular

# not the granular pair: LIGGGHTS' own refuses metal units before the mr/ styles init
NO_PAIR = "pair_style none"


def run(script, tmp_path, np_=1):
    return mrharness.run_lmp(script, tmp_path, np_=np_, check=False, timeout=120)


def error_of(run_):
    msg = run_.error_message()
    assert run_.returncode != 0, run_.output[-2000:]
    assert msg, "no ERROR line:\n" + run_.output[-2000:]
    return msg


# ------------------------------------------------------------------ units (#10)

STYLES = {
    # (pair, fixes): the style named is the only mr/ style, or the first to init
    "Pair mr/dipole": ("pair_style mr/dipole\npair_coeff * *", (FIELD,)),
    "Fix mr/magnetize": (NO_PAIR, (FIELD,)),
    "Fix mr/faxen": (NO_PAIR, (FAXEN,)),
}


@pytest.mark.parametrize("units", ["metal", "cgs", "lj"])
@pytest.mark.parametrize("style", sorted(STYLES))
def test_non_si_units_are_refused(binary, tmp_path, style, units):
    pair, fixes = STYLES[style]
    script = granular(pair=pair, fixes=fixes).replace("units           si",
                                                      f"units           {units}")
    assert f"units           {units}" in script
    msg = error_of(run(script, tmp_path))
    assert style in msg and "units si" in msg and f"units {units}" in msg, msg


# ------------------------------------------------------------ field variable (#4)

# finite for steps 0..3, then exp(1000) = inf (LIGGGHTS' exp does not check overflow);
# inf - inf = NaN
BLOWUP = {"inf": "7957.747+exp(1000*(step-3))",
          "nan": "7957.747+exp(1000*(step-3))-exp(1000*(step-3))"}


@pytest.mark.parametrize("kind", sorted(BLOWUP))
def test_field_variable_going_non_finite_stops_the_run(binary, tmp_path, kind):
    script = granular(pre=f"variable Hz equal {BLOWUP[kind]}",
                      fixes=("fix mag all mr/magnetize field 0 0 v_Hz", FAXEN), nsteps=10)
    msg = error_of(run(script, tmp_path))
    assert "Fix mr/magnetize" in msg and "field (z)" in msg and "v_Hz" in msg, msg
    assert "at step 4" in msg, msg
    assert kind in msg.lower(), msg


def test_faxen_variable_going_non_finite_stops_the_run(binary, tmp_path):
    # a wall velocity variable that overflows: the drag would carry it into the velocities
    script = granular(pre=f"variable vx equal 0.1*exp(1000*(step-3))", fixes=(
        FIELD, "fix drag all mr/faxen viscosity 1e-3 couette zlo -20e-6 zhi 20e-6 "
        "vlo v_vx 0 0 vhi 0 0 0"), nsteps=10)
    msg = error_of(run(script, tmp_path))
    assert "Fix mr/faxen" in msg and "vlo (x)" in msg and "v_vx" in msg and "inf" in msg, msg
    assert "at step 4" in msg, msg


def test_finite_field_variable_runs(binary, tmp_path):
    # a varying field that stays finite runs to the end
    script = granular(pre="variable Hz equal 7957.747+exp(-1000*step)",
                      fixes=("fix mag all mr/magnetize field 0 0 v_Hz", FAXEN), nsteps=10)
    r = run(script, tmp_path)
    assert r.returncode == 0 and "ERROR" not in r.output, r.output[-2000:]


# ------------------------------------------------------------------ cutoff (#5)

def test_huge_cutoff_is_refused_at_init(binary, tmp_path):
    # 1e6 x 2 um = 2 m in a 40 um periodic box: 1e5 images per direction
    script = granular(pair=(
        "pair_style hybrid/overlay gran model hertz tangential history mr/dipole "
        "cutoff_factor 1e6 every 5\npair_coeff * * gran\npair_coeff * * mr/dipole"),
        pre="", nsteps=10).replace("boundary        p f f", "boundary        p p f")
    assert "boundary        p p f" in script
    msg = error_of(run(script, tmp_path))
    assert "Pair mr/dipole" in msg and "cutoff_factor 1e+06" in msg, msg
    # the numbers: the image count (2 ceil((2 m + 1 um) / 40 um) + 1)^2 and the bound
    images = (2 * math.ceil((2.0 + 1e-6) / 40e-6) + 1) ** 2
    assert f"{images:.4g}" in msg and "1000 images" in msg, msg


def test_cutoff_within_the_bound_runs(binary, tmp_path):
    # 12 R: 24 um in the 40 um box reaches the next image, a legal case
    script = granular(pair=(
        "pair_style hybrid/overlay gran model hertz tangential history mr/dipole "
        "cutoff_factor 12 every 5\npair_coeff * * gran\npair_coeff * * mr/dipole"),
        nsteps=10).replace("boundary        p f f", "boundary        p p f")
    r = run(script, tmp_path)
    assert r.returncode == 0 and "ERROR" not in r.output, r.output[-2000:]


# ------------------------------------------------------------ two sub-styles (#7)

def test_two_dipole_substyles_are_refused(binary, tmp_path):
    pair = ("pair_style hybrid/overlay gran model hertz tangential history mr/dipole "
            "mr/dipole\npair_coeff * * gran\npair_coeff * * mr/dipole 1\n"
            "pair_coeff * * mr/dipole 2")
    msg = error_of(run(granular(pair=pair), tmp_path))
    assert "Pair mr/dipole" in msg and "2 mr/dipole sub-styles" in msg, msg
