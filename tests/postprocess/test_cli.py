"""Commands: stress, flowcurve, chains, figures and report on a small synthetic sweep."""

import csv
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from mrpost import cli
from mrpost import io as mio
from mrpost.report import fmt_pm
from mrpost.rheology import collect_points, flow_curve

import mrpost_synth as C


def nontrivial(path, min_bytes=2000):
    return os.path.isfile(path) and os.path.getsize(path) >= min_bytes


def test_python_m_help():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.abspath(C.PKG) + os.pathsep + env.get("PYTHONPATH", "")
    r = subprocess.run(
        [sys.executable, "-m", "mrpost", "--help"],
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
    )
    assert r.returncode == 0
    for sub in ("stress", "flowcurve", "chains", "figures", "report"):
        assert sub in r.stdout


def test_stress_json(sweep_dir, capsys):
    root, pts = sweep_dir
    run = os.path.join(root, pts[0].run)
    assert cli.main(["stress", run, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    exact = C.TAU0_ON + C.ETA0_ON * pts[0].gamma_dot
    assert abs(d["mean"] - exact) < 4 * d["err"]
    assert d["n_transient"] > 0 and set(d["paper"]) == {"100", "250", "500"}


def test_flowcurve_text_and_csv(sweep_dir, capsys, tmp_path):
    root, _ = sweep_dir
    out_csv = tmp_path / "points.csv"
    assert cli.main(["flowcurve", root, "--csv", str(out_csv), "--plot", str(tmp_path / "fc")]) == 0
    out = capsys.readouterr().out
    assert "field on: Bingham fit over 4 points" in out
    assert "off-state viscosity" in out and "run_broken" in out
    assert len(mio.read_sweep_csv(out_csv)) == 8
    assert nontrivial(str(tmp_path / "fc" / "flowcurve.png")) and nontrivial(
        str(tmp_path / "fc" / "mason.svg")
    )


def test_chains_command(sweep_dir, tmp_path, capsys):
    root, pts = sweep_dir
    dump = os.path.join(root, pts[0].run, "particles.dump")
    csvp = tmp_path / "chains.csv"
    assert cli.main(["-q", "chains", dump, "--csv", str(csvp), "--plot", str(tmp_path / "ch")]) == 0
    with open(csvp, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [int(float(r["timestep"])) for r in rows] == [0, 1000, 2000]
    assert [float(r["mean_tilt"]) for r in rows] == pytest.approx([0.0, 10.0, 20.0], abs=1e-6)
    assert [float(r["frac_spanning"]) for r in rows] == [1.0, 0.0, 0.0]
    assert rows[0]["sizes"] == "1:3;8:1"
    assert nontrivial(str(tmp_path / "ch.png"))


def test_bad_input_gives_clear_error(tmp_path, capsys):
    p = tmp_path / "empty.dump"
    p.write_text("")
    assert cli.main(["chains", str(p)]) == 2
    assert "empty file" in capsys.readouterr().err


def test_figures_all_kinds(sweep_dir, tmp_path):
    root, pts = sweep_dir
    out = tmp_path / "figs"
    assert cli.main(["-q", "figures", "all", root, "-o", str(out)]) == 0
    for name in ("flowcurve", "mason", f"{pts[0].run}_stress"):
        for ext in ("png", "svg"):
            assert nontrivial(str(out / f"{name}.{ext}")), name + ext
    dump = os.path.join(root, pts[0].run, "particles.dump")
    assert cli.main(["-q", "figures", "snapshot", dump, "-o", str(out)]) == 0
    assert nontrivial(str(out / "particles_snapshot_2000.png"))
    assert nontrivial(str(out / "particles_snapshot_2000.svg"))
    assert cli.main(["-q", "figures", "chains", dump, "-o", str(out), "--formats", "png"]) == 0
    assert nontrivial(str(out / "particles_chains.png"))
    assert (
        cli.main(
            [
                "-q",
                "figures",
                "stress",
                os.path.join(root, pts[1].run, "stress.txt"),
                "-o",
                str(out),
            ]
        )
        == 0
    )


def test_report(sweep_dir, tmp_path, capsys):
    root, pts = sweep_dir
    html_path = tmp_path / "report.html"
    assert cli.main(["report", root, "-o", str(html_path)]) == 0
    err = capsys.readouterr().err
    assert "[1/" in err and "report written" in err  # progress
    text = html_path.read_text()
    assert nontrivial(str(html_path), 50_000)
    assert (
        text.count("data:image/png;base64,") >= 2 + 2 * 8
    )  # flow + mason + stress/blocking per run
    assert "<img" in text and "src=\"http" not in text  # self-contained
    fc = flow_curve(collect_points([root]))  # a sweep folder: values from its run folders
    assert fmt_pm(fc.fit_on.tau0, fc.fit_on.tau0_err) in text
    assert fmt_pm(fc.fit_on.eta0, fc.fit_on.eta0_err) in text
    assert "Run run_off_V0.49" in text and "Parameters" in text and "run_broken" in text
    assert "Microstructure" in text and "τ*" in text


def test_report_single_run(sweep_dir, tmp_path):
    root, pts = sweep_dir
    run = os.path.join(root, pts[4].run)
    out = cli.main(["-q", "report", run, "-o", str(tmp_path / "r.html")])
    assert out == 0
    text = (tmp_path / "r.html").read_text()
    assert "Steady stress" in text and "Bingham" not in text
