"""mrpost.psd: size distributions with exact answers (hand-built radii) and lognormal closed
forms (Hatch-Choate) within their sampling errors."""
import math

import numpy as np
import pytest

from mrpost.io import Frame
from mrpost.psd import (chain_membership, class_edges, class_stats, classify, frame_psd,
                        histogram, lognormal_fit, size_summary, weighted_percentile)

# 50 of 1 um, 30 of 2 um, 20 of 3 um
R3 = np.repeat([1e-6, 2e-6, 3e-6], [50, 30, 20])


def test_discrete_percentiles_and_means():
    s = size_summary(R3, volume=1e-12)
    assert s["n"] == 100 and s["r_min"] == 1e-6 and s["r_max"] == 3e-6
    # number: 50 % have d = 2 um, 80 % d <= 4 um
    assert (s["d10"], s["d50"], s["d90"]) == (2e-6, 2e-6, 6e-6)
    # volume weights 50 : 240 : 540 (in um^3 of d): cumulative 0.060, 0.349, 1
    assert (s["dv10"], s["dv50"], s["dv90"]) == (4e-6, 6e-6, 6e-6)
    d = 2 * R3
    assert s["d_mean"] == pytest.approx(d.mean(), rel=1e-15)
    assert s["d32"] == pytest.approx((50 * 8 + 30 * 64 + 20 * 216) / (50 * 4 + 30 * 16 + 20 * 36)
                                     * 1e-6, rel=1e-14)
    assert s["d43"] == pytest.approx((50 * 16 + 30 * 256 + 20 * 1296)
                                     / (50 * 8 + 30 * 64 + 20 * 216) * 1e-6, rel=1e-14)
    assert s["phi"] == pytest.approx(4 / 3 * math.pi * np.sum(R3 ** 3) / 1e-12, rel=1e-14)


def test_weighted_percentile_is_the_inverse_cdf():
    x = np.random.default_rng(1).random(101)
    q = np.array([0.0, 0.1, 0.37, 0.5, 0.99, 1.0])
    assert np.array_equal(weighted_percentile(x, q), np.percentile(x, 100 * q,
                                                                   method="inverted_cdf"))
    # integer weights = repeated values
    w = np.arange(1, 102)
    assert np.array_equal(weighted_percentile(x, q, w),
                          np.percentile(np.repeat(x, w), 100 * q, method="inverted_cdf"))


def test_lognormal_closed_forms():
    """N = 4e5 draws of ln r ~ N(ln r_g, s): fit, d50, volume median and d43 within 5
    standard errors of their closed forms."""
    rg, gsd = 1.5e-6, 1.6
    s = math.log(gsd)
    n = 400_000
    r = rg * np.exp(s * np.random.default_rng(7).standard_normal(n))
    fit = lognormal_fit(r)
    assert abs(fit["median"] - rg) < 5 * fit["se_median"]
    assert abs(fit["gsd"] - gsd) < 5 * fit["se_gsd"]
    assert fit["se_median"] == pytest.approx(rg * s / math.sqrt(n), rel=1e-2)
    out = size_summary(r)
    dg = 2 * rg
    se50 = 1.2533 * dg * s / math.sqrt(n)                 # sample median of a normal
    assert abs(out["d50"] - dg) < 5 * se50
    assert abs(out["d10"] / dg - math.exp(-1.2815516 * s)) < 5e-3
    # volume-weighted: ln d ~ N(ln d_g + 3 s^2, s), fewer effective samples: 2 % tolerance
    assert out["dv50"] == pytest.approx(dg * math.exp(3 * s * s), rel=2e-2)
    assert out["d_mean"] == pytest.approx(dg * math.exp(0.5 * s * s), rel=5e-3)
    assert out["d32"] == pytest.approx(dg * math.exp(2.5 * s * s), rel=2e-2)
    assert out["d43"] == pytest.approx(dg * math.exp(3.5 * s * s), rel=3e-2)
    assert out["fit_median_d"] == 2 * fit["median"] and out["fit_gsd"] == fit["gsd"]


def test_lognormal_fit_is_the_maximum_likelihood_one():
    """ln r = ln r_g -+ 1: the MLE sigma is the population one (1), not sqrt(2)."""
    fit = lognormal_fit(2e-6 * np.exp([-1.0, 1.0]))
    assert fit["median"] == pytest.approx(2e-6, rel=1e-15)
    assert fit["gsd"] == pytest.approx(math.e, rel=1e-15) and fit["n"] == 2


def test_histogram_number_and_volume():
    e, f = histogram(R3, bins=[0.5e-6, 1.5e-6, 2.5e-6, 3.5e-6])
    assert np.allclose(f, [0.5, 0.3, 0.2], rtol=0, atol=1e-15)
    e, f = histogram(R3, bins=[0.5e-6, 1.5e-6, 2.5e-6, 3.5e-6], weights="volume")
    assert np.allclose(f, np.array([50, 240, 540]) / 830, rtol=1e-14)
    e, f = histogram(R3, bins=10)
    assert len(e) == 11 and e[0] == 1e-6 and e[-1] == pytest.approx(3e-6, rel=1e-15)
    assert f.sum() == pytest.approx(1.0, rel=1e-15)


def test_classes_and_per_class_statistics():
    edges = [0.5e-6, 1.5e-6, 2.5e-6, 3e-6]
    k = classify(R3, edges)
    assert np.array_equal(np.bincount(k), [50, 30, 20])          # 3 um in the closed last class
    M = 1.2e6
    V = 4 / 3 * math.pi * R3 ** 3
    mom = np.column_stack([np.zeros(100), np.zeros(100), M * V])
    inchain = np.zeros(100, bool)
    inchain[:10] = True            # 10 of the 1 um
    inchain[50:80] = True          # all of the 2 um
    rows = class_stats(R3, edges, moment=mom, chain=inchain)
    assert [r["n"] for r in rows] == [50, 30, 20]
    assert [r["number_fraction"] for r in rows] == [0.5, 0.3, 0.2]
    assert rows[2]["volume_fraction"] == pytest.approx(540 / 830, rel=1e-14)
    for r, R in zip(rows, (1e-6, 2e-6, 3e-6)):
        assert r["magnetization_mean"] == pytest.approx(M, rel=1e-14)
        assert r["moment_mean"] == pytest.approx(M * 4 / 3 * math.pi * R ** 3, rel=1e-14)
    assert [r["frac_in_chains"] for r in rows] == [0.2, 1.0, 0.0]
    # cluster ids: clusters {0..9} (10), {50..79} (30); the rest singletons
    ids = np.arange(100)
    ids[:10] = 1000
    ids[50:80] = 2000
    rows = class_stats(R3, edges, chain=ids)
    assert [r["frac_in_chains"] for r in rows] == [0.2, 1.0, 0.0]
    assert rows[0]["mean_cluster_size"] == pytest.approx((10 * 10 + 40) / 50)
    assert rows[1]["mean_cluster_size"] == 30.0
    assert np.array_equal(chain_membership(ids), inchain)
    # default classes: equal numbers
    r = np.linspace(1e-6, 3e-6, 400)
    assert [x["n"] for x in class_stats(r, n_classes=4)] == [100] * 4
    assert len(class_edges(r, 4)) == 5


def test_frame_psd():
    n = 100
    rng = np.random.default_rng(3)
    pos = rng.random((n + 4, 3)) * [40e-6, 10e-6, 30e-6]
    typ = np.r_[np.ones(n), [2, 2, 3, 3]]
    rad = np.r_[R3, [2.5e-6] * 4]
    V = 4 / 3 * math.pi * rad ** 3
    cols = ["id", "type", "x", "y", "z", "radius", "f_mag[1]", "f_mag[2]", "f_mag[3]"]
    vals = [np.arange(1, n + 5), typ, pos[:, 0], pos[:, 1], pos[:, 2], rad,
            np.zeros(n + 4), np.zeros(n + 4), 1e6 * V]
    fr = Frame(5, n + 4, np.array([[0, 40e-6], [0, 10e-6], [0, 30e-6]]), ("pp", "ff", "ff"),
               cols, dict(zip(cols, [np.asarray(v, float) for v in vals])))
    out = frame_psd(fr, edges=[0.5e-6, 1.5e-6, 2.5e-6, 3e-6], volume=40e-6 * 10e-6 * 30e-6)
    assert out["timestep"] == 5 and out["summary"]["n"] == 100
    assert out["summary"] == size_summary(R3, 40e-6 * 10e-6 * 30e-6)
    assert [r["n"] for r in out["classes"]] == [50, 30, 20]
    assert all(r["magnetization_mean"] == pytest.approx(1e6, rel=1e-14) for r in out["classes"])
    assert "frac_in_chains" not in out["classes"][0]
    # chains from contacts: a touching pair of 1 um spheres is the only cluster
    pos[0] = [5e-6, 5e-6, 15e-6]
    pos[1] = [7e-6, 5e-6, 15e-6]
    far = np.arange(2, n)
    pos[far] = np.column_stack([(far % 10) * 4e-6, np.full(n - 2, 5e-6), 30e-6 + far * 7e-6])
    fr.data["x"], fr.data["y"], fr.data["z"] = pos[:, 0], pos[:, 1], pos[:, 2]
    out = frame_psd(fr, edges=[0.5e-6, 1.5e-6, 2.5e-6, 3e-6], chain=True)
    assert [r["frac_in_chains"] for r in out["classes"]] == [2 / 50, 0.0, 0.0]


def _chain_frame():
    """A gap-spanning chain of three 3 um spheres between a lower and an upper wall sphere
    (2.5 um), a touching pair of 1 um spheres, and single 1 um and 3 um spheres."""
    mr = [(10e-6, 5.5e-6, 3e-6), (10e-6, 11.5e-6, 3e-6), (10e-6, 17.5e-6, 3e-6),  # chain
          (30e-6, 12e-6, 1e-6), (32e-6, 12e-6, 1e-6),                            # pair
          (20e-6, 8e-6, 1e-6), (24e-6, 14e-6, 1e-6), (36e-6, 19e-6, 3e-6)]       # singles
    walls = [(10e-6, 0.0, 2.5e-6, 2), (10e-6, 23e-6, 2.5e-6, 3)]
    x = np.array([p[0] for p in mr] + [w[0] for w in walls])
    z = np.array([p[1] for p in mr] + [w[1] for w in walls])
    rad = np.array([p[2] for p in mr] + [w[2] for w in walls])
    typ = np.array([1.0] * len(mr) + [w[3] for w in walls])
    n = len(x)
    cols = ["id", "type", "x", "y", "z", "radius"]
    vals = [np.arange(1, n + 1.0), typ, x, np.full(n, 5e-6), z, rad]
    return Frame(0, n, np.array([[0, 40e-6], [0, 10e-6], [-2.5e-6, 25.5e-6]]),
                 ("pp", "ff", "ff"), cols, dict(zip(cols, vals)))


def test_per_class_spanning_and_contacts():
    """Classes 1 um and 3 um: in chains 2/4 and 3/4, in spanning clusters 0 and 3/4, mean
    contacts (1 + 1 + 0 + 0)/4 and (1 + 2 + 1 + 0)/4."""
    from mrpost.chains import analyse_frame

    fr = _chain_frame()
    res = analyse_frame(fr)
    assert np.array_equal(res.spanning_members(), [1, 1, 1, 0, 0, 0, 0, 0])
    assert np.array_equal(res.contacts_per_particle(), [1, 2, 1, 1, 1, 0, 0, 0])
    edges = [0.5e-6, 2e-6, 3.5e-6]
    for chain in (True, res):
        rows = frame_psd(fr, edges=edges, chain=chain)["classes"]
        assert [r["n"] for r in rows] == [4, 4]
        assert [r["frac_in_chains"] for r in rows] == [0.5, 0.75]
        assert [r["frac_spanning"] for r in rows] == [0.0, 0.75]
        assert [r["mean_contacts"] for r in rows] == [0.5, 1.0]
    # plain arrays: the same numbers from class_stats
    rows = class_stats(fr.radius[:8], edges, spanning=res.spanning_members(),
                       contacts=res.contacts_per_particle())
    assert [r["frac_spanning"] for r in rows] == [0.0, 0.75]
    assert "frac_in_chains" not in rows[0]
    with pytest.raises(ValueError, match="frac_spanning: 3 entries for 8 radii"):
        class_stats(fr.radius[:8], edges, spanning=[True] * 3)
    with pytest.raises(ValueError, match="the cluster analysis has 8 particles"):
        frame_psd(fr, edges=edges, chain=res, particle_types=(1, 2))


@pytest.mark.parametrize("bad", [[], [1e-6, -1e-6], [np.nan]])
def test_bad_radii_rejected(bad):
    with pytest.raises(ValueError):
        size_summary(bad)


def test_psd_command(tmp_path, capsys):
    """`mrpost psd` reports the frame it is asked for, as frame_psd computes it."""
    import json

    import mrpost_synth as C
    from mrpost import cli

    rng = np.random.default_rng(7)
    n = 60
    box = [[0, 40e-6], [0, 10e-6], [0, 30e-6]]
    cols = ["id", "type", "x", "y", "z", "radius", "f_mag[1]", "f_mag[2]", "f_mag[3]"]
    frames = []
    for ts, scale in ((0, 1.0), (1000, 2.0)):
        rad = rng.choice([1e-6, 2e-6, 3e-6], n) * scale
        vals = [np.arange(1, n + 1), np.ones(n), rng.random(n) * 40e-6, rng.random(n) * 10e-6,
                rng.random(n) * 30e-6, rad, np.zeros(n), np.zeros(n), 4e-12 * rad / 1e-6]
        frames.append((ts, box, dict(zip(cols, vals))))
    path = tmp_path / "poly.dump"
    path.write_text(C.dump_text(frames, cols))
    assert cli.main(["psd", str(path), "--json", "--edges", "0.5e-6", "2.5e-6", "6.5e-6"]) == 0
    got = json.loads(capsys.readouterr().out)
    ref = [f for f in mio_frames(path)][-1]
    want = frame_psd(ref, edges=[0.5e-6, 2.5e-6, 6.5e-6])
    assert got["timestep"] == 1000
    assert got["summary"]["d50"] == pytest.approx(want["summary"]["d50"], rel=1e-12)
    assert [c["n"] for c in got["classes"]] == [c["n"] for c in want["classes"]]
    assert cli.main(["psd", str(path), "--frame", "0"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("timestep 0: 60 particles")
    assert cli.main(["psd", str(path), "--frame", "5"]) == 2
    assert "--frame 5: the dumps hold 2 frames" in capsys.readouterr().err


def mio_frames(path):
    from mrpost import io as mio

    return mio.iter_frames([str(path)])
