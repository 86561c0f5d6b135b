"""pair_style mr/dipole `every k`: the magnetic forces, torques, energy and virial are
evaluated every k steps (and whenever atoms are re-indexed or moments change) and replayed
in between. Checked: exact replay on a frozen configuration, re-evaluation when the field
(and so the moments) changes, and the trajectory error against every 1 staying small."""
import numpy as np

from mrharness import granular_header, read_dump, run_lmp, vec

ATOMS = "\n".join(f"create_atoms 1 single {x:.3e} {y:.3e} {z:.3e} units box"
                  for x, y, z in [(0, 0, -5e-6), (0.5e-6, 0.3e-6, 0.2e-6), (-0.4e-6, 0, 5.4e-6),
                                  (6e-6, 0, 0), (-6.5e-6, 1e-6, -1e-6), (0, 7e-6, 3e-6)])


def script(every, integrate, field="0 0 7957.747", steps=6, extra=""):
    s = granular_header() + ATOMS + "\nset atom * diameter 4e-6 density 7500\n"
    s += ("pair_style hybrid/overlay gran model hertz tangential history "
          f"mr/dipole cutoff_factor 6 every {every}\n"
          "pair_coeff * * gran\npair_coeff * * mr/dipole\n" + extra +
          f"fix mag all mr/magnetize field {field}\n"
          "timestep 2e-10\ncompute e all pe pair\ncompute t all temp\ncompute p all pressure t virial\n"
          "thermo_style custom step c_e c_p\nthermo_modify format float %.17g\nthermo 1\n"
          "dump d all custom 1 dump.f id fx fy fz tqx tqy tqz\n"
          "dump_modify d sort id format \"%d %.17g %.17g %.17g %.17g %.17g %.17g\"\n")
    if integrate:
        s += "fix drag all mr/faxen viscosity 1e-3 couette zlo -20e-6 zhi 20e-6 " \
             "vlo 0.3 0 0 vhi 0 0 0\nfix nve all nve/sphere\n"
    return s + f"run {steps}\n"


def forces(run):
    return [np.hstack([vec(fr, "f"), vec(fr, "tq")]) for _, fr in read_dump(run.dir / "dump.f")]


def test_replay_is_exact_on_a_frozen_configuration(tmp_path):
    ref = run_lmp(script(1, False), tmp_path / "e1")
    rep = run_lmp(script(4, False), tmp_path / "e4")
    for a, b in zip(forces(ref), forces(rep)):
        assert np.abs(a - b).max() <= 1e-12 * np.abs(a).max()
    for col in ("e", "p"):
        np.testing.assert_allclose(rep.thermo()[col], ref.thermo()[col], rtol=1e-12, atol=0)


def test_field_change_forces_a_new_evaluation(tmp_path):
    # the field doubles at step 3: the moments (linear curve) double, the forces must
    # follow at once
    extra = "variable Hz equal 7957.747*(1+(step>=3))\n"
    field = "0 0 v_Hz model linear 1.0"
    ref = run_lmp(script(1, False, field=field, extra=extra), tmp_path / "e1")
    rep = run_lmp(script(100, False, field=field, extra=extra), tmp_path / "e100")
    fa, fb = forces(ref), forces(rep)
    assert np.abs(fa[4]).max() > 1.5 * np.abs(fa[2]).max()  # the change is visible
    for a, b in zip(fa, fb):
        assert np.abs(a - b).max() <= 1e-12 * np.abs(a).max()


def test_trajectory_error_is_small_and_grows_with_k(tmp_path):
    ref = forces(run_lmp(script(1, True, steps=200), tmp_path / "e1"))[-1]
    errs = []
    for k in (5, 20):
        f = forces(run_lmp(script(k, True, steps=200), tmp_path / f"e{k}"))[-1]
        errs.append(np.abs(f - ref).max() / np.abs(ref).max())
    assert 0 < errs[0] < errs[1] < 1e-2, errs
