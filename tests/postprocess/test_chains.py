"""Cluster analysis on hand-built configurations with exact answers."""

import re

import numpy as np
import pytest

from mrpost_synth import R_P, R_W, couette_frame
from mrpost.chains import analyse_clusters, analyse_frame, contact_pairs
from mrpost.io import Frame

R = 1e-6
BOX = np.array([[0.0, 40e-6], [0.0, 10e-6], [-20e-6, 60e-6]])
PX = (True, False, False)


def chain(n, tilt_deg=0.0, start=(10e-6, 5e-6, 0.0), spacing=2 * R, azimuth_deg=0.0):
    th, ph = np.radians(tilt_deg), np.radians(azimuth_deg)
    e = np.array([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)])
    return np.asarray(start) + spacing * np.arange(n)[:, None] * e


def test_vertical_chain():
    pos = np.vstack([chain(6), [[30e-6, 5e-6, 20e-6]]])
    res = analyse_clusters(pos, R, BOX, PX, tol=0.01)
    assert res.sizes.tolist() == [6, 1]
    c = res.clusters[0]
    assert c.tilt == pytest.approx(0.0, abs=1e-6)
    assert c.length == pytest.approx(12 * R)
    assert res.summary()["n_chains"] == 1 and res.summary()["n_single"] == 1
    assert res.size_distribution() == {1: 1, 6: 1}


@pytest.mark.parametrize("tilt", [15.0, 30.0, 60.0, -25.0])
def test_tilted_chain(tilt):
    res = analyse_clusters(chain(7, tilt), R, BOX, PX, tol=0.01)
    assert len(res.clusters) == 1
    c = res.clusters[0]
    assert c.tilt == pytest.approx(abs(tilt), abs=1e-6)
    assert c.tilt_xz == pytest.approx(tilt, abs=1e-6)


def test_tilt_out_of_plane_azimuth():
    c = analyse_clusters(chain(5, 40.0, azimuth_deg=90.0), R, BOX, PX, tol=0.01).clusters[0]
    assert c.tilt == pytest.approx(40.0, abs=1e-6)
    assert c.tilt_xz == pytest.approx(0.0, abs=1e-6)  # no x component


def test_two_touching_chains_are_one_cluster():
    a = chain(5, start=(10e-6, 5e-6, 0.0))
    b = chain(5, start=(10e-6 + 2 * R, 5e-6, 0.0))
    res = analyse_clusters(np.vstack([a, b]), R, BOX, PX, tol=0.01)
    assert res.sizes.tolist() == [10]
    # separated by more than the tolerance: two clusters of 5
    b2 = chain(5, start=(10e-6 + 2 * R * 1.05, 5e-6, 0.0))
    res2 = analyse_clusters(np.vstack([a, b2]), R, BOX, PX, tol=0.01)
    assert res2.sizes.tolist() == [5, 5]
    assert all(c.tilt == pytest.approx(0.0, abs=1e-6) for c in res2.clusters)


def test_contact_tolerance():
    pos = np.array([[10e-6, 5e-6, 0.0], [10e-6, 5e-6, 2 * R * 1.04]])
    assert len(contact_pairs(pos, R, BOX, PX, tol=0.05)) == 1
    assert len(contact_pairs(pos, R, BOX, PX, tol=0.03)) == 0


def test_polydisperse_contact():
    pos = np.array([[10e-6, 5e-6, 0.0], [10e-6, 5e-6, 3.0e-6]])
    assert len(contact_pairs(pos, [1e-6, 2e-6], BOX, PX, tol=0.0)) == 1
    assert len(contact_pairs(pos, [0.9e-6, 2e-6], BOX, PX, tol=0.0)) == 0


@pytest.mark.parametrize("tilt", [0.0, 35.0])
def test_periodic_x_wrap(tilt):
    # a chain crossing x = Lx: starts near the right edge and continues through x = 0
    pos = chain(8, tilt, start=(39.5e-6, 5e-6, 0.0))
    wrapped = pos.copy()
    wrapped[:, 0] = np.mod(wrapped[:, 0], 40e-6)
    if tilt == 0.0:  # touch across the boundary with a horizontal pair
        wrapped = np.array([[39.5e-6, 5e-6, 0.0], [1.5e-6, 5e-6, 0.0]])  # distance 2 um via wrap
    res = analyse_clusters(wrapped, R, BOX, PX, tol=0.01)
    assert len(res.clusters) == 1
    c = res.clusters[0]
    expect = 90.0 if tilt == 0.0 else tilt
    assert c.tilt == pytest.approx(expect, abs=1e-6)
    assert not c.wraps
    assert BOX[0, 0] <= c.centre[0] < BOX[0, 1]
    # without periodicity the chain falls apart
    res_np = analyse_clusters(wrapped, R, BOX, (False, False, False), tol=0.01)
    assert len(res_np.clusters) == 2


def test_nonperiodic_dims_never_wrap():
    # two particles at the extremes of z and y: a wrong boxsize would make them neighbours
    pos = np.array([[10e-6, 0.0, -19e-6], [10e-6, 10e-6, 59e-6], [10e-6, 0.0, 59e-6]])
    assert len(contact_pairs(pos, R, BOX, PX, tol=0.5)) == 0


def test_ring_around_periodic_box_is_flagged():
    lx = 20e-6
    box = np.array([[0.0, lx], [0.0, 10e-6], [0.0, 10e-6]])
    pos = np.column_stack([np.arange(10) * 2e-6 + 1e-6, np.full(10, 5e-6), np.full(10, 5e-6)])
    res = analyse_clusters(pos, R, box, PX, tol=0.01)
    assert len(res.clusters) == 1 and res.clusters[0].wraps


def frame_from(box, data):
    cols = list(data)
    return Frame(
        0,
        len(data["id"]),
        box,
        ("pp", "ff", "ff"),
        cols,
        {k: np.asarray(v, float) for k, v in data.items()},
    )


def test_spanning_with_wall_spheres():
    n = 8
    lz = 2 * R_W + 2 * R_P * n + 0.1e-6
    box, data = couette_frame(n_chain=n, tilt_deg=0.0, lz=lz)
    res = analyse_frame(frame_from(box, data), tol=0.05)
    s = res.summary()
    assert s["n_chains"] == 1 and s["max_size"] == n and s["n_single"] == 3
    assert s["n_spanning"] == 1 and s["frac_spanning"] == 1.0
    assert s["frac_particles_spanning"] == pytest.approx(n / (n + 3))
    # a shorter chain touches only the lower wall
    box, data = couette_frame(n_chain=n - 2, tilt_deg=0.0, lz=lz)
    res = analyse_frame(frame_from(box, data), tol=0.05)
    c = res.clusters[0]
    assert c.touches_lower and not c.touches_upper
    assert res.summary()["frac_spanning"] == 0.0


def test_spanning_with_planes_only():
    pos = chain(5, start=(10e-6, 5e-6, R))
    res = analyse_clusters(pos, R, BOX, PX, tol=0.01, z_lo=0.0, z_hi=10 * R)
    assert res.clusters[0].spanning
    res = analyse_clusters(pos, R, BOX, PX, tol=0.01, z_lo=0.0, z_hi=11 * R)
    assert not res.clusters[0].spanning


def test_max_bond_angle_splits_a_network_into_field_aligned_chains():
    """A zig-zag of bonds at 0, 40 and 0 degrees from z, and a pair at 25 degrees across the
    periodic x boundary: every contact joins them into 4 + 2; theta_c 30 keeps the 0 and 25
    degree bonds only (2 + 2 + 2), theta_c 45 all, theta_c 10 the vertical bonds only."""
    a = np.array([10e-6, 5e-6, 0.0])
    e40 = np.array([np.sin(np.radians(40)), 0.0, np.cos(np.radians(40))])
    zig = np.array([a, a + [0, 0, 2 * R], a + [0, 0, 2 * R] + 2 * R * e40,
                    a + [0, 0, 4 * R] + 2 * R * e40])
    e25 = np.array([np.sin(np.radians(25)), 0.0, np.cos(np.radians(25))])
    p = np.array([39.5e-6, 5e-6, 20e-6])
    q = p + 2 * R * e25
    q[0] -= 40e-6                                  # wrapped through x = 0
    pos = np.vstack([zig, q, p])                   # the bond points down from 4 to 5
    assert analyse_clusters(pos, R, BOX, PX, tol=0.01).sizes.tolist() == [4, 2]
    res = analyse_clusters(pos, R, BOX, PX, tol=0.01, max_bond_angle=30)
    assert res.sizes.tolist() == [2, 2, 2]
    assert res.contacts_per_particle().tolist() == [1, 1, 1, 1, 1, 1]
    assert res.labels[4] == res.labels[5] and res.labels[0] == res.labels[1]
    assert analyse_clusters(pos, R, BOX, PX, tol=0.01, max_bond_angle=45).sizes.tolist() == [4, 2]
    assert analyse_clusters(pos, R, BOX, PX, tol=0.01, max_bond_angle=10).sizes.tolist() == \
        [2, 2, 1, 1]
    with pytest.raises(ValueError, match="max_bond_angle must lie in"):
        analyse_clusters(pos, R, BOX, PX, max_bond_angle=95)


def test_chains_command_max_bond_angle(tmp_path, capsys):
    """`mrpost chains --max-bond-angle` passes the angle to the analysis: an L of three
    spheres (bonds at 0 and 90 degrees) is one chain of 3, with 30 degrees one of 2."""
    import json

    import mrpost_synth as C
    from mrpost import cli

    pos = np.array([[10e-6, 5e-6, 0.0], [10e-6, 5e-6, 2 * R], [10e-6 + 2 * R, 5e-6, 2 * R]])
    cols = ["id", "type", "x", "y", "z", "radius"]
    data = dict(zip(cols, [np.arange(1, 4), np.ones(3), pos[:, 0], pos[:, 1], pos[:, 2],
                           np.full(3, R)]))
    path = tmp_path / "l.dump"
    path.write_text(C.dump_text([(0, BOX, data)], cols))
    for extra, size in (([], 3), (["--max-bond-angle", "30"], 2)):
        assert cli.main(["chains", str(path), "--json", "--tol", "0.01", *extra]) == 0
        assert json.loads(capsys.readouterr().out)[0]["max_size"] == size


@pytest.mark.parametrize("angle", [95, -1, float("nan"), "x", [30]])
def test_max_bond_angle_checked_without_contacts(angle):
    """A bad max_bond_angle is an error on every path: no particle, one particle and two that
    do not touch (no contacts to filter), as with contacts, and in analyse_frame."""
    far = np.array([[10e-6, 5e-6, 0.0], [10e-6, 5e-6, 10e-6]])
    for pos in (np.zeros((0, 3)), far[:1], far, chain(3)):
        with pytest.raises(ValueError, match=r"max_bond_angle must lie in \[0, 90\] degrees, "
                                             r"got " + re.escape(repr(angle))):
            analyse_clusters(pos, R, BOX, PX, max_bond_angle=angle)
    frame = frame_from(*couette_frame())
    for types in ((1,), (9,)):              # the frame's particles, and none of that type
        with pytest.raises(ValueError, match="max_bond_angle must lie in"):
            analyse_frame(frame, particle_types=types, max_bond_angle=angle)
    for ok in (0, 90, "30", None):          # the bounds, a number as text, no test
        analyse_clusters(far, R, BOX, PX, max_bond_angle=ok)
