"""The ``mrpost`` command (also ``python3 -m mrpost``).

Subcommands: ``info``, ``stress``, ``flowcurve``, ``chains``, ``figures``, ``report``.
Run ``mrpost SUBCOMMAND --help`` for the options.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import warnings
from typing import List, Optional

import numpy as np

from . import __version__
from . import io as _io
from .constants import ETA_WATER, M_SAT, TYPE_PARTICLE, TYPE_WALL_LOWER, TYPE_WALL_UPPER


def _err(msg):
    print(msg, file=sys.stderr, flush=True)


def _jsonable(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, float) and not math.isfinite(o):
        return None
    raise TypeError(type(o))


def _dump_json(obj):
    print(json.dumps(obj, indent=1, default=_jsonable))


def _add_physics(p):
    p.add_argument("--eta-f", type=float, default=ETA_WATER, help="carrier viscosity, Pa s (default %(default)g, water)")
    p.add_argument("--M", type=float, default=M_SAT,
                   help="particle magnetization for the Mason number, A/m (default M_sat = %(default)g; "
                        "the paper's field gives 0.998 M_sat)")
    p.add_argument("--mu-r", type=float, default=1.0, help="relative permeability of the carrier (default 1)")
    p.add_argument("--carrier", action="store_true", help="add the carrier stress eta_f*gamma_dot to every tau before fitting")


def _add_stress_cols(p):
    p.add_argument("--column", default="tau_up", help="stress column of the ave/time table (prefix v_ optional; default tau_up)")
    p.add_argument("--time-column", default="time", help="time column (default time; falls back to TimeStep)")


def _add_vtk_opts(p):
    p.add_argument("--box", type=float, nargs=6, metavar=("XLO", "XHI", "YLO", "YHI", "ZLO", "ZHI"),
                   default=None, help="VTK input: box bounds (m) when the boundingBox file is missing")
    p.add_argument("--boundary", default=None,
                   help="VTK input: boundary flags, e.g. 'p f f' (default: the run's log.liggghts)")


def _vtk_kw(a) -> dict:
    box = getattr(a, "box", None)
    return dict(box=np.reshape(box, (3, 2)) if box is not None else None,
                boundary=getattr(a, "boundary", None))


def _add_chain_opts(p):
    p.add_argument("--tol", type=float, default=0.05, help="contact tolerance: |r_ij| <= (R_i+R_j)(1+tol) (default 0.05)")
    p.add_argument("--types", type=int, nargs="+", default=[TYPE_PARTICLE], help="MR particle atom types (default 1)")
    p.add_argument("--lower-type", type=int, default=TYPE_WALL_LOWER, help="lower wall atom type (default 2)")
    p.add_argument("--upper-type", type=int, default=TYPE_WALL_UPPER, help="upper wall atom type (default 3)")
    p.add_argument("--z-lo", type=float, default=None, help="lower wall plane z (m) when the dump has no wall spheres (default: box z lo)")
    p.add_argument("--z-hi", type=float, default=None, help="upper wall plane z (m) when the dump has no wall spheres (default: box z hi)")
    p.add_argument("--start", type=int, default=0, help="first frame index")
    p.add_argument("--stop", type=int, default=None, help="stop before this frame index")
    p.add_argument("--every", type=int, default=1, help="use every n-th frame")
    _add_vtk_opts(p)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="mrpost", description="Post-processing of LIGGGHTS DEM simulations of MR fluids.")
    ap.add_argument("--version", action="version", version=f"mrpost {__version__}")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress messages")
    sub = ap.add_subparsers(dest="cmd", metavar="COMMAND")

    p = sub.add_parser("info", help="frames, columns and box of a dump; columns of an ave/time table")
    p.add_argument("files", nargs="+")
    _add_vtk_opts(p)

    p = sub.add_parser("stress", help="stress time series -> steady value with error bar (MSER-5 + blocking)")
    p.add_argument("table", help="fix ave/time file (e.g. stress.txt) or a run folder")
    _add_stress_cols(p)
    p.add_argument("--batch", type=int, default=5, help="MSER batch size (default 5: MSER-5)")
    p.add_argument("--transient", type=int, default=None, help="drop this many samples instead of MSER")
    p.add_argument("--min-blocks", type=int, default=8, help="fewest blocks used in blocking (default 8)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--plot", metavar="BASE", help="write BASE.png/BASE.svg (stress vs time)")

    p = sub.add_parser("flowcurve", help="sweep CSV or run folders -> Bingham fits, off-state viscosity, Ma, tau*")
    p.add_argument("sources", nargs="+", help="sweep CSV files, run folders or folders of runs")
    _add_stress_cols(p)
    _add_physics(p)
    p.add_argument("--scale-errors", action="store_true", help="scale the fit covariance by chi2/dof")
    p.add_argument("--json", action="store_true", help="print the analysis as JSON")
    p.add_argument("--csv", metavar="FILE", help="write the steady points as a sweep CSV")
    p.add_argument("--plot", metavar="DIR", help="write flowcurve and mason figures to DIR")

    p = sub.add_parser("chains", help="dump -> cluster/chain statistics per frame")
    p.add_argument("dumps", nargs="+", help="dump custom text files (streamed) or custom/vtk files")
    _add_chain_opts(p)
    p.add_argument("--csv", metavar="FILE", help="write per-frame statistics to FILE")
    p.add_argument("--json", action="store_true", help="print per-frame statistics as JSON")
    p.add_argument("--plot", metavar="BASE", help="write BASE.png/BASE.svg (chain statistics vs time)")

    p = sub.add_parser("figures", help="figures (PNG and SVG)")
    p.add_argument("kind", choices=["stress", "flowcurve", "mason", "snapshot", "chains", "all"],
                   help="stress: table; flowcurve/mason: sweep sources; snapshot/chains: dump; all: a run or sweep folder")
    p.add_argument("inputs", nargs="+")
    p.add_argument("-o", "--outdir", default="figures", help="output folder (default ./figures)")
    p.add_argument("--formats", default="png,svg", help="comma list of formats (default png,svg)")
    p.add_argument("--frame", type=int, default=-1, help="snapshot: frame index (default -1, the last)")
    p.add_argument("--y-slab", type=float, default=None, help="snapshot: only particles with |y-y_mid| <= slab/2 (m)")
    p.add_argument("--moment-fix", default=None, help="snapshot: fix ID of the moment columns (default: mag or first f_ID[1..3])")
    _add_stress_cols(p)
    _add_physics(p)
    _add_chain_opts(p)

    p = sub.add_parser("report", help="self-contained HTML report of a run or sweep folder")
    p.add_argument("root", help="run folder (params.json + stress.txt) or sweep folder (CSV and/or run folders)")
    p.add_argument("-o", "--output", default=None, help="HTML file (default ROOT/report.html)")
    _add_stress_cols(p)
    _add_physics(p)
    p.add_argument("--tol", type=float, default=0.05, help="contact tolerance for chains")
    p.add_argument("--no-dumps", action="store_true", help="skip particle dumps")
    p.add_argument("--max-frames", type=int, default=40, help="frames per dump used for chain statistics")
    return ap


# ------------------------------------------------------------------------------------------


def _stress_table(path):
    if os.path.isdir(path):
        path = os.path.join(path, "stress.txt")
    return _io.read_ave_time(path), path


def _time(tab, name):
    return (tab[name], False) if name in tab else (tab.data[:, 0], True)


def cmd_info(a):
    for f in a.files:
        ext = os.path.splitext(f)[1].lower()
        if ext in _io.VTK_EXTENSIONS:
            if _io.is_box_file(f):
                print(f"{f}: VTK bounding-box file: {_io.read_box_file(f).tolist()}")
                continue
            fr = _io.read_vtk(f, **_vtk_kw(a))
            print(f"{f}: VTK, {fr.natoms} points, timestep {fr.timestep}, boundary "
                  f"{' '.join(fr.boundary)}\n  box: {fr.box.tolist()}\n  columns: {' '.join(fr.columns)}")
            continue
        try:
            frames = _io.iter_dump(f, columns=["id"], sort=False)
            first = next(frames)
        except _io.DumpFormatError:
            tab = _io.read_ave_time(f)
            print(f"{f}: table (fix {tab.fix_id}), {len(tab)} rows\n  columns: {' '.join(tab.names)}")
            continue
        full = next(_io.iter_dump(f, stop=1))
        n = 1 + sum(1 for _ in frames)
        print(f"{f}: dump, {n} frames, first timestep {first.timestep}, {full.natoms} atoms, "
              f"boundary {' '.join(full.boundary)}\n  box: {full.box.tolist()}\n  columns: {' '.join(full.columns)}")
    return 0


def cmd_stress(a):
    from .stats import steady_state
    tab, path = _stress_table(a.table)
    y = tab[a.column]
    t, is_step = _time(tab, a.time_column)
    res = steady_state(y, t=t, batch=a.batch, transient=a.transient, min_blocks=a.min_blocks)
    if a.json:
        d = res.to_dict()
        d.update(file=path, column=a.column)
        _dump_json(d)
    else:
        print(f"{path}: {a.column}")
        print(f"  steady mean      {res.mean:.6g} ± {res.err:.2g}  (1 sigma, {res.n_blocks} blocks of {res.block_size} samples"
              f"{'' if res.converged else ', NOT converged: series too short'})")
        print(f"  transient        {res.n_transient} samples dropped (MSER-{a.batch}), t = {res.t_transient:.6g}"
              f"{'' if res.transient_ok else '  WARNING: no steady state in the first half'}")
        print(f"  samples used     {res.n_samples}, tau_int ≈ {res.tau_int:.3g} samples")
        tr = res.trend
        print(f"  trend            slope {tr.slope:.3g} per sample, p = {tr.p_value:.2g}"
              f"{'  WARNING: the kept part drifts' if tr.significant else ''}")
        print(f"  steady state     {'yes' if res.steady else 'NO'}")
        for w, v in res.paper.items():
            print(f"  last {w:>4d} mean   {v:.6g}")
    if a.plot:
        from . import figures as F
        paths = F.save(F.plot_stress(t, y, res, title=f"{os.path.basename(path)}: {a.column}", time_is_step=is_step), a.plot)
        _err("wrote " + ", ".join(paths))
    return 0


def _flowcurve(a, progress):
    from .rheology import collect_points, flow_curve
    pts = collect_points(a.sources, column=a.column, time_column=a.time_column, progress=progress)
    return flow_curve(pts, eta_f=a.eta_f, M=a.M, mu_r=a.mu_r, carrier=a.carrier,
                      absolute_sigma=not getattr(a, "scale_errors", False))


def cmd_flowcurve(a, progress):
    fc = _flowcurve(a, progress)
    if a.json:
        _dump_json(fc.to_dict())
    else:
        from .report import fmt_pm
        for lab, fit in (("on", fc.fit_on), ("off", fc.fit_off)):
            if fit is None:
                print(f"field {lab}: fewer than 2 shear rates, no Bingham fit")
                continue
            print(f"field {lab}: Bingham fit over {fit.n} points: tau0 = {fmt_pm(fit.tau0, fit.tau0_err)} Pa, "
                  f"eta0 = {fmt_pm(fit.eta0, fit.eta0_err)} Pa s, chi2/dof = {fit.chi2:.3g}/{fit.dof}")
        if fc.newton_off is not None:
            print(f"off-state viscosity: eta_off = {fmt_pm(fc.newton_off.eta, fc.newton_off.eta_err)} Pa s "
                  f"(eta_off/eta_f = {fc.newton_off.eta / fc.eta_f:.4g})")
        if fc.pairs:
            print(f"{'gamma_dot':>12s} {'Ma':>11s} {'tau*':>20s}")
            for p in fc.pairs:
                print(f"{p['gamma_dot']:12.5g} {p['Ma']:11.4g} {fmt_pm(p['tau_star'], p['tau_star_err']):>20s}")
        if fc.skipped:
            print("skipped: " + ", ".join(f"{p.run} ({p.status})" for p in fc.skipped))
    if a.csv:
        _io.write_sweep_csv(a.csv, fc.on + fc.off)
    if a.plot:
        from . import figures as F
        paths = F.save(F.plot_flowcurve(fc), os.path.join(a.plot, "flowcurve"))
        paths += F.save(F.plot_mason(fc), os.path.join(a.plot, "mason"))
        _err("wrote " + ", ".join(paths))
    return 0


def _chain_rows(a, files, progress):
    from .chains import chain_time_series
    frames = _io.iter_frames(files, start=a.start, stop=a.stop, every=a.every, **_vtk_kw(a))
    return chain_time_series(frames, progress=progress, tol=a.tol, particle_types=a.types,
                             lower_type=a.lower_type, upper_type=a.upper_type, z_lo=a.z_lo, z_hi=a.z_hi)


def cmd_chains(a, progress):
    from .chains import write_chain_csv
    rows = _chain_rows(a, a.dumps, progress)
    if a.json:
        _dump_json(rows)
    elif not a.csv:
        cols = ["timestep", "n_chains", "n_single", "max_size", "mean_chain_size", "mean_tilt", "frac_spanning"]
        print(" ".join(f"{c:>15s}" for c in cols))
        for r in rows:
            print(" ".join(f"{r[c]:15.5g}" if isinstance(r[c], float) else f"{r[c]:15d}" for c in cols))
    if a.csv:
        write_chain_csv(a.csv, rows)
        _err(f"wrote {a.csv} ({len(rows)} frames)")
    if a.plot:
        from . import figures as F
        _err("wrote " + ", ".join(F.save(F.plot_chains(rows), a.plot)))
    return 0


def cmd_figures(a, progress):
    from . import figures as F
    fmts = tuple(s.strip() for s in a.formats.split(",") if s.strip())
    out = a.outdir
    written = []
    kind = a.kind
    if kind == "all":
        root = a.inputs[0]
        folders = _io.find_run_folders(root) if os.path.isdir(root) else []
        csvp = _io.find_sweep_csv(root) if os.path.exists(root) else None
        for i, f in enumerate(folders):
            progress(f"[{i + 1}/{len(folders)}] {f}")
            written += _fig_stress(a, os.path.join(f, "stress.txt"), os.path.join(out, os.path.basename(os.path.normpath(f)) + "_stress"), fmts)
        if csvp or len(folders) > 1:
            a.sources = [csvp] if csvp else folders
            fc = _flowcurve(a, progress)
            written += F.save(F.plot_flowcurve(fc), os.path.join(out, "flowcurve"), fmts)
            written += F.save(F.plot_mason(fc), os.path.join(out, "mason"), fmts)
    elif kind == "stress":
        for f in a.inputs:
            tab_path = os.path.join(f, "stress.txt") if os.path.isdir(f) else f
            name = os.path.basename(os.path.normpath(f if os.path.isdir(f) else os.path.dirname(os.path.abspath(f)) or f))
            written += _fig_stress(a, tab_path, os.path.join(out, f"{name}_stress"), fmts)
    elif kind in ("flowcurve", "mason"):
        a.sources = a.inputs
        fc = _flowcurve(a, progress)
        if kind == "flowcurve":
            written += F.save(F.plot_flowcurve(fc), os.path.join(out, "flowcurve"), fmts)
        written += F.save(F.plot_mason(fc), os.path.join(out, "mason"), fmts)
    elif kind == "snapshot":
        from .chains import analyse_frame
        for f in a.inputs:
            ext = os.path.splitext(f)[1].lower()
            if ext in _io.VTK_EXTENSIONS:
                fr = _io.read_vtk(f, **_vtk_kw(a))
            elif a.frame < 0:
                from collections import deque
                dq = deque(_io.iter_dump(f), maxlen=-a.frame)
                if len(dq) < -a.frame:
                    raise SystemExit(f"{f}: fewer than {-a.frame} frames")
                fr = dq[0]
            else:
                got = list(_io.iter_dump(f, start=a.frame, stop=a.frame + 1))
                if not got:
                    raise SystemExit(f"{f}: no frame {a.frame}")
                fr = got[0]
            ca = analyse_frame(fr, tol=a.tol, particle_types=a.types, lower_type=a.lower_type, upper_type=a.upper_type,
                               z_lo=a.z_lo, z_hi=a.z_hi)
            base = os.path.join(out, f"{os.path.splitext(os.path.basename(f))[0]}_snapshot_{fr.timestep}")
            written += F.save(F.plot_snapshot(fr, particle_types=a.types, lower_type=a.lower_type, upper_type=a.upper_type,
                                              y_slab=a.y_slab, moment_fix=a.moment_fix, clusters=ca), base, fmts)
    elif kind == "chains":
        from .chains import read_chain_csv
        for f in a.inputs:
            rows = read_chain_csv(f) if f.endswith(".csv") else _chain_rows(a, [f], progress)
            written += F.save(F.plot_chains(rows), os.path.join(out, f"{os.path.splitext(os.path.basename(f))[0]}_chains"), fmts)
    for w in written:
        print(w)
    return 0


def _fig_stress(a, tab_path, base, fmts):
    from . import figures as F
    from .stats import steady_state
    tab = _io.read_ave_time(tab_path)
    y = tab[a.column]
    t, is_step = _time(tab, a.time_column)
    res = steady_state(y, t=t)
    return F.save(F.plot_stress(t, y, res, title=f"{tab_path}: {a.column}", time_is_step=is_step), base, fmts)


def cmd_report(a, progress):
    from .report import build_report
    out = build_report(a.root, a.output, column=a.column, time_column=a.time_column, eta_f=a.eta_f, M=a.M,
                       mu_r=a.mu_r, carrier=a.carrier, dumps=not a.no_dumps, max_frames=a.max_frames, tol=a.tol,
                       progress=progress)
    print(out)
    return 0


def main(argv: Optional[List[str]] = None) -> int:
    ap = build_parser()
    a = ap.parse_args(argv)
    if not a.cmd:
        ap.print_help()
        return 1
    progress = (lambda m: None) if a.quiet else _err
    warnings.simplefilter("default")
    try:
        if a.cmd == "info":
            return cmd_info(a)
        if a.cmd == "stress":
            return cmd_stress(a)
        if a.cmd == "flowcurve":
            return cmd_flowcurve(a, progress)
        if a.cmd == "chains":
            return cmd_chains(a, progress)
        if a.cmd == "figures":
            return cmd_figures(a, progress)
        if a.cmd == "report":
            return cmd_report(a, progress)
    except (_io.DumpFormatError, _io.TableFormatError, FileNotFoundError, KeyError, ValueError) as exc:
        msg = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        _err(f"mrpost {a.cmd}: error: {msg}")
        return 2
    return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
