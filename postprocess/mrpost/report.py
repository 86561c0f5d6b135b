"""Self-contained HTML report of a run folder or a sweep folder.

Everything is embedded: figures as base64 PNG, tables as HTML. Sections: flow curve
(Bingham fits on/off, off-state viscosity, tau* vs Ma) when there are several runs or a
sweep CSV; then per run its parameters (``params.json``), the steady stress with error bar
and the stress figure; and, when a run folder holds particle dumps, a snapshot and the chain
statistics.
"""

from __future__ import annotations

import datetime
import glob
import html
import json
import math
import os
import sys
import warnings
from typing import Callable, List, Optional, Sequence

import numpy as np

from . import __version__
from . import io as _io
from . import figures as _fig
from .chains import analyse_frame, chain_time_series
from .constants import ETA_WATER, M_SAT
from .rheology import collect_points, flow_curve, point_from_run_folder
from .stats import steady_state
from .tables import BULK_COLUMN, stress_columns
from .vtkdump import is_box_file

DUMP_PATTERNS = (
    "*.dump",
    "dump*.txt",
    "dump.*",
    "*.lammpstrj",
    "post/*.dump",
    "post/dump*",
    "*.vtk",
    "post/*.vtk",
)


def _stderr(msg):
    print(msg, file=sys.stderr, flush=True)


def fmt_pm(v, e, digits: int = 2) -> str:
    """'1.234(56)'-free plain form: value ± error with the value rounded to the error's digits."""
    if v is None or not np.isfinite(v):
        return "—"
    if e is None or not np.isfinite(e) or e <= 0:
        return f"{v:.4g}"
    exp = math.floor(math.log10(abs(e))) - (digits - 1)
    q = 10.0**exp
    vr, er = round(v / q) * q, round(e / q) * q
    nd = max(0, -exp)
    if abs(vr) >= 1e5 or (abs(vr) < 1e-3 and vr != 0):
        return f"{v:.{digits}e} ± {e:.{digits - 1}e}"
    return f"{vr:.{nd}f} ± {er:.{nd}f}"


def _table(headers, rows) -> str:
    h = "".join(f"<th>{html.escape(str(c))}</th>" for c in headers)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>" for r in rows
    )
    return f"<table><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>"


def _img(b64, alt) -> str:
    a = html.escape(alt)
    return (f'<figure><img alt="{a}" src="data:image/png;base64,{b64}"/>'
            f"<figcaption>{a}</figcaption></figure>")


CSS = """
body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
h1{border-bottom:2px solid #444}h2{border-bottom:1px solid #aaa;margin-top:2em}
table{border-collapse:collapse;margin:0.8em 0;font-size:0.9em}
td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}th{background:#eee}
figure{margin:1em 0}img{max-width:100%}figcaption{font-size:0.85em;color:#555}
.warn{color:#a40}.small{font-size:0.85em;color:#555}
"""


def find_dumps(folder, patterns: Sequence[str] = DUMP_PATTERNS) -> List[str]:
    out = []
    for p in patterns:
        out.extend(glob.glob(os.path.join(folder, p)))
    return sorted(set(f for f in out if os.path.isfile(f) and not is_box_file(f)))


def run_section(
    folder,
    column="tau_up",
    time_column="time",
    bulk_column=BULK_COLUMN,
    eta_f=ETA_WATER,
    dumps=True,
    max_frames=40,
    tol=0.05,
    progress: Optional[Callable] = None,
) -> str:
    """HTML for one run folder: the steady wall stress (``column``) and, when the table has
    it, the bulk stress (``bulk_column``), by the one estimator each."""
    name = os.path.basename(os.path.normpath(folder))
    parts = [f'<h2 id="run-{html.escape(name)}">Run {html.escape(name)}</h2>']
    params = _io.read_params(folder)
    if params:
        parts.append(
            "<h3>Parameters</h3>"
            + _table(["parameter", "value"], sorted((k, v) for k, v in params.items()))
        )
    stress_path = os.path.join(folder, "stress.txt")
    if os.path.exists(stress_path):
        try:
            tab = _io.read_ave_time(stress_path)
            y = tab[column]
            t = tab[time_column] if time_column in tab else tab.data[:, 0]
            res = steady_state(y, t=t)
            bulk = stress_columns(tab, column, bulk_column)[1:]
            bres = {c: steady_state(tab[c], t=t) for c in bulk}
            pt = point_from_run_folder(folder, column=column, time_column=time_column)
            tr = res.trend
            why = [
                w
                for w, bad in (
                    ("MSER minimum not in the first half", not res.transient_ok),
                    ("blocking without plateau", not res.converged),
                    ("the kept part drifts", tr.significant),
                )
                if bad
            ]
            carrier = eta_f * pt.gamma_dot if np.isfinite(pt.gamma_dot) else None
            rows = [
                ("steady τ (Pa)", fmt_pm(res.mean, res.err)),
            ]
            for c, r in bres.items():
                rows += [
                    (f"steady bulk τ, {c} (Pa)", fmt_pm(r.mean, r.err)),
                    (f"{c}: steady state reached", "yes" if r.steady else "NO"),
                ]
            rows += [
                ("transient dropped (MSER-5)",
                 f"{res.n_transient} samples (t = {res.t_transient:.4g})"),
                ("samples used", res.n_samples),
                ("blocks at plateau", f"{res.n_blocks} of {res.block_size} samples"),
                ("blocking converged", "yes" if res.converged else "NO (series too short)"),
                ("MSER minimum in the first half", "yes" if res.transient_ok else "NO"),
                (
                    "trend of the kept part (slope t-test)",
                    f"{tr.slope:.3g} Pa per sample, p = {tr.p_value:.2g}"
                    + (" (significant)" if tr.significant else ""),
                ),
                ("steady state reached", "yes" if res.steady else "NO: " + "; ".join(why)),
                ("status", pt.status),
                ("γ̇ (1/s)", f"{pt.gamma_dot:.5g}"),
                ("carrier stress η_f γ̇ (Pa)", f"{carrier:.4g}" if carrier is not None else "—"),
                ("effective viscosity τ/γ̇ (Pa s)",
                 fmt_pm(res.mean / pt.gamma_dot, res.err / pt.gamma_dot) if pt.gamma_dot
                 else "—"),
            ]
            rows += [
                (f"paper-style mean of last {w} samples (Pa)", f"{v:.5g}")
                for w, v in res.paper.items()
            ]
            parts.append("<h3>Steady stress</h3>" + _table(["quantity", "value"], rows))
            parts.append(
                _img(
                    _fig.to_base64_png(
                        _fig.plot_stress(t, y, res, title=f"{name}: {', '.join([column, *bulk])}",
                                         carrier=carrier, name=column if bulk else "",
                                         extra=[(c, tab[c], r) for c, r in bres.items()])
                    ),
                    f"{name}: stress vs time, moving averages of the last 100/250/500 samples, "
                    "steady mean ± SE",
                )
            )
            parts.append(
                _img(
                    _fig.to_base64_png(_fig.plot_blocking(res.blocking, title=f"{name}: blocking")),
                    f"{name}: standard error vs block size (Flyvbjerg–Petersen)",
                )
            )
        except (KeyError, ValueError, _io.TableFormatError) as exc:
            parts.append(f'<p class="warn">stress table not analysed: {html.escape(str(exc))}</p>')
    if dumps:
        for dp in find_dumps(folder):
            if progress:
                progress(f"  dump {dp}")
            try:
                with warnings.catch_warnings(record=True) as wl:
                    warnings.simplefilter("always")
                    if dp.endswith((".vtk", ".vtp", ".vtu", ".vtm")):
                        frames = [_io.read_vtk(dp)]
                    else:
                        steps = _io.dump_timesteps(dp)
                        every = max(1, int(math.ceil(len(steps) / max_frames)))
                        frames = list(_io.iter_dump(dp, every=every))
                        if frames and frames[-1].timestep != steps[-1]:
                            frames += list(_io.iter_dump(dp, start=len(steps) - 1))
                for w in wl:
                    parts.append(f'<p class="warn">{html.escape(str(w.message))}</p>')
                if not frames:
                    continue
                rows = chain_time_series(frames, tol=tol)
                last = frames[-1]
                ca = analyse_frame(last, tol=tol)
                parts.append(f"<h3>Microstructure: {html.escape(os.path.basename(dp))}</h3>")
                s = rows[-1]
                parts.append(
                    _table(
                        ["quantity (last frame)", "value"],
                        [
                            (k, f"{v:.4g}" if isinstance(v, float) else v)
                            for k, v in s.items()
                            if k != "sizes"
                        ],
                    )
                )
                parts.append(
                    _img(
                        _fig.to_base64_png(_fig.plot_snapshot(last, clusters=ca)),
                        f"x–z snapshot at timestep {last.timestep}: particles to scale coloured "
                        "by cluster, moments as arrows, walls",
                    )
                )
                if len(rows) > 1:
                    parts.append(
                        _img(
                            _fig.to_base64_png(_fig.plot_chains(rows)),
                            "chain statistics vs timestep",
                        )
                    )
                parts.append(
                    _img(
                        _fig.to_base64_png(_fig.plot_size_distribution(s["sizes"])),
                        "cluster size distribution, last frame",
                    )
                )
            except (_io.DumpFormatError, KeyError, ValueError) as exc:
                parts.append(
                    f'<p class="warn">{html.escape(os.path.basename(dp))}: '
                    f"{html.escape(str(exc))}</p>"
                )
    return "\n".join(parts)


def flow_section(fc) -> str:
    parts = ["<h2>Flow curve</h2>"]
    rows = []
    for lab, fit in (("on", fc.fit_on), ("off", fc.fit_off)):
        if fit is None:
            continue
        rows.append(
            (
                lab,
                fmt_pm(fit.tau0, fit.tau0_err),
                fmt_pm(fit.eta0, fit.eta0_err),
                fit.n,
                f"{fit.chi2:.3g}/{fit.dof}",
                f"{fit.p_value:.3g}" if np.isfinite(fit.p_value) else "—",
            )
        )
    if rows:
        parts.append(
            "<h3>Bingham fit τ = τ0 + η0 γ̇ (weighted least squares)</h3>"
            + _table(["field", "τ0 (Pa)", "η0 (Pa s)", "points", "χ²/dof", "p"], rows)
        )
    if fc.newton_off is not None:
        parts.append(
            "<p>Off-state viscosity (fit τ = η γ̇ through 0): η_off = "
            f"{fmt_pm(fc.newton_off.eta, fc.newton_off.eta_err)} Pa s (carrier η_f = {fc.eta_f:g} "
            f"Pa s, so η_off/η_f = {fc.newton_off.eta / fc.eta_f:.4g}).</p>"
        )
    pts = sorted(fc.on + fc.off, key=lambda p: (p.field, p.gamma_dot))
    parts.append(
        "<h3>Steady points</h3>"
        + _table(
            [
                "run",
                "field",
                "V (m/s)",
                "Lz (m)",
                "γ̇ (1/s)",
                "τ (Pa)",
                "τ/γ̇ (Pa s)",
                "blocks",
                "t_transient",
                "status",
            ],
            [
                (
                    p.run,
                    p.field,
                    f"{p.V:.4g}",
                    f"{p.Lz:.4g}",
                    f"{p.gamma_dot:.5g}",
                    fmt_pm(p.tau, p.tau_err),
                    fmt_pm(p.tau / p.gamma_dot, p.tau_err / p.gamma_dot) if p.gamma_dot else "—",
                    f"{p.n_blocks:g}",
                    f"{p.t_transient:.4g}",
                    p.status,
                )
                for p in pts
            ],
        )
    )
    if fc.skipped:
        parts.append(
            '<p class="warn">Skipped (status or missing τ): '
            + html.escape(", ".join(f"{p.run} ({p.status})" for p in fc.skipped))
            + "</p>"
        )
    parts.append(
        _img(
            _fig.to_base64_png(_fig.plot_flowcurve(fc)),
            "flow curves on/off with Bingham fits (±1σ band) and carrier stress",
        )
    )
    if fc.pairs:
        parts.append(
            f"<h3>Relative stress vs Mason number (M = {fc.M:.5g} A/m, μ_r = {fc.mu_r:g})</h3>"
            + _table(
                ["γ̇ (1/s)", "Ma", "τ_on (Pa)", "τ_off (Pa)", "τ*"],
                [
                    (
                        f"{p['gamma_dot']:.5g}",
                        f"{p['Ma']:.4g}",
                        fmt_pm(p["tau_on"], p["tau_on_err"]),
                        fmt_pm(p["tau_off"], p["tau_off_err"]),
                        fmt_pm(p["tau_star"], p["tau_star_err"]),
                    )
                    for p in fc.pairs
                ],
            )
        )
        parts.append(
            _img(
                _fig.to_base64_png(_fig.plot_mason(fc)), "τ* = τ_on/τ_off vs Mason number (log–log)"
            )
        )
    return "\n".join(parts)


def build_report(
    root,
    out: Optional[str] = None,
    column: str = "tau_up",
    time_column: str = "time",
    bulk_column: str = BULK_COLUMN,
    eta_f: float = ETA_WATER,
    M: float = M_SAT,
    mu_r: float = 1.0,
    carrier: bool = False,
    dumps: bool = True,
    max_frames: int = 40,
    tol: float = 0.05,
    progress: Optional[Callable] = _stderr,
) -> str:
    """Write the HTML report of ``root`` (a run folder or a sweep folder) to ``out``
    (default ``root/report.html``); returns the path."""
    root = os.fspath(root)
    out = out or os.path.join(root if os.path.isdir(root) else os.path.dirname(root), "report.html")
    folders = _io.find_run_folders(root) if os.path.isdir(root) else []
    csvp = _io.find_sweep_csv(root)
    title = f"MR fluid DEM report: {os.path.basename(os.path.abspath(root))}"
    body = [
        f"<h1>{html.escape(title)}</h1>",
        f'<p class="small">generated {datetime.datetime.now().isoformat(timespec="seconds")} '
        f"by mrpost {__version__} from {html.escape(os.path.abspath(root))}. Steady values: "
        "transient removed by MSER-5, standard error by Flyvbjerg–Petersen blocking with "
        "Jonsson's automatic plateau choice, trend test on the kept part; errors are 1σ.</p>",
    ]
    n_steps = len(folders) + 1
    step = 0

    def prog(msg):
        if progress:
            progress(msg)

    fc = None
    if csvp is not None or len(folders) > 1:
        step += 1
        prog(
            f"[{step}/{n_steps}] flow curve from "
            f"{'CSV ' + csvp if csvp else f'{len(folders)} run folders'}"
        )
        try:
            # a sweep folder: the CSV is the plan, the values come from the run folders' tables
            src = [root] if csvp and os.path.isdir(root) else ([csvp] if csvp else folders)
            pts = collect_points(src, column=column, time_column=time_column)
            for p in pts:
                d = os.path.join(root, p.run)
                if not p.params and p.run and os.path.isdir(d):
                    p.params = _io.read_params(d)
            with warnings.catch_warnings(record=True) as wl:
                warnings.simplefilter("always")
                fc = flow_curve(pts, eta_f=eta_f, M=M, mu_r=mu_r, carrier=carrier)
            body.append(flow_section(fc))
            for w in wl:
                body.append(f'<p class="warn">{html.escape(str(w.message))}</p>')
        except (ValueError, FileNotFoundError) as exc:
            body.append(f'<p class="warn">flow curve not built: {html.escape(str(exc))}</p>')
    if folders:
        body.append(
            "<h2>Runs</h2><ul>"
            + "".join(
                f'<li><a href="#run-{n}">{n}</a></li>'
                for n in (html.escape(os.path.basename(os.path.normpath(f))) for f in folders)
            )
            + "</ul>"
        )
    for f in folders:
        step += 1
        prog(f"[{step}/{n_steps}] run {f}")
        body.append(
            run_section(
                f,
                column=column,
                time_column=time_column,
                bulk_column=bulk_column,
                eta_f=eta_f,
                dumps=dumps,
                max_frames=max_frames,
                tol=tol,
                progress=prog,
            )
        )
    if fc is not None:
        body.append(
            "<h2>Data (JSON)</h2><details><summary>flow-curve analysis</summary><pre>"
            + html.escape(json.dumps(fc.to_dict(), indent=1, default=float))
            + "</pre></details>"
        )
    doc = (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(title)}</title>"
        f"<style>{CSS}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n"
    )
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    with open(out, "w", encoding="utf-8") as fh:
        fh.write(doc)
    prog(f"report written: {out}")
    return out
