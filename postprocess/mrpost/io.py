"""Readers for LIGGGHTS output.

* :func:`iter_dump` / :func:`read_dump` — ``dump custom`` text files (LAMMPS layout), streamed
  frame by frame; any column order; a truncated last frame is reported with a
  :class:`TruncatedFrameWarning` and skipped; an empty file or a file that is not a dump
  raises :class:`DumpFormatError` with a clear message. ``.gz`` files are read transparently.
* :func:`read_vtk` — ``dump custom/vtk`` files (legacy ``.vtk``, XML ``.vtp``/``.vtu``/``.vtm``)
  through VTK's own Python module.
* :func:`read_ave_time` — ``fix ave/time`` tables (scalar mode), accessed by column name,
  with or without the ``v_``/``c_``/``f_`` prefix.
* :func:`read_sweep_csv`, :func:`read_run_folder`, :func:`find_run_folders` — the sweep
  runner's CSV and run folders (``params.json`` + ``stress.txt``).
"""

from __future__ import annotations

import csv
import gzip
import io as _io
import json
import os
import re
import warnings
from dataclasses import dataclass, field
from typing import Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np


class DumpFormatError(ValueError):
    """The file is empty, is not a LIGGGHTS/LAMMPS dump, or is corrupt before its last frame."""


class TruncatedFrameWarning(UserWarning):
    """The last frame of a dump is incomplete (run killed mid-write); it was skipped."""


class TableFormatError(ValueError):
    """A ``fix ave/time`` table could not be parsed."""


_PREFIX_RE = re.compile(r"^(v_|c_|f_)")


def strip_prefix(name: str) -> str:
    """``v_tau_up`` -> ``tau_up``; ``c_x[2]`` -> ``x[2]``; other names unchanged."""
    return _PREFIX_RE.sub("", name)


def _open_text(path):
    path = os.fspath(path)
    if path.endswith(".gz"):
        return gzip.open(path, "rt")
    return open(path, "r")


# --------------------------------------------------------------------------------------
# dump custom
# --------------------------------------------------------------------------------------


@dataclass
class Frame:
    """One frame of a particle dump.

    ``columns`` lists the per-atom columns in file order; ``data[name]`` is a 1-D float array
    (rows sorted by ``id`` when the reader was asked to sort, the default).
    ``box`` is a (3, 2) array of lo/hi bounds, ``boundary`` the three boundary flags
    (e.g. ``("pp", "ff", "ff")``); ``periodic`` a bool per dimension.
    """

    timestep: int
    natoms: int
    box: np.ndarray
    boundary: tuple
    columns: List[str]
    data: Dict[str, np.ndarray]
    source: str = ""

    # ---- access -------------------------------------------------------------------
    def __getitem__(self, name: str) -> np.ndarray:
        if name in self.data:
            return self.data[name]
        # allow stripped names: 'mag[1]' for 'f_mag[1]'
        for col in self.columns:
            if strip_prefix(col) == name:
                return self.data[col]
        raise KeyError(f"column {name!r} not in frame (columns: {', '.join(self.columns)})")

    def __contains__(self, name: str) -> bool:
        try:
            self[name]
            return True
        except KeyError:
            return False

    @property
    def periodic(self) -> tuple:
        return tuple(b.startswith("p") for b in self.boundary)

    @property
    def lengths(self) -> np.ndarray:
        return self.box[:, 1] - self.box[:, 0]

    @property
    def positions(self) -> np.ndarray:
        """(N, 3) array of x, y, z (unscaled ``x y z``, else ``xu yu zu``, else scaled)."""
        for names in (("x", "y", "z"), ("xu", "yu", "zu")):
            if all(n in self.data for n in names):
                return np.column_stack([self.data[n] for n in names])
        if all(n in self.data for n in ("xs", "ys", "zs")):
            s = np.column_stack([self.data[n] for n in ("xs", "ys", "zs")])
            return self.box[:, 0] + s * self.lengths
        raise KeyError(f"no position columns in frame (columns: {', '.join(self.columns)})")

    @property
    def ids(self) -> np.ndarray:
        return self.data["id"].astype(np.int64) if "id" in self.data else np.arange(1, self.natoms + 1)

    @property
    def types(self) -> np.ndarray:
        return self.data["type"].astype(np.int64) if "type" in self.data else np.ones(self.natoms, np.int64)

    @property
    def radius(self) -> np.ndarray:
        if "radius" in self.data:
            return self.data["radius"]
        if "diameter" in self.data:
            return 0.5 * self.data["diameter"]
        raise KeyError("no radius/diameter column in frame")

    def vector(self, base: str) -> np.ndarray:
        """(N, 3) vector from ``base[1..3]`` columns (``f_mag`` or ``mag``) or ``<base>x/y/z``."""
        for b in (base, "f_" + base, "c_" + base, "v_" + base):
            names = [f"{b}[{k}]" for k in (1, 2, 3)]
            if all(n in self.data for n in names):
                return np.column_stack([self.data[n] for n in names])
        names = [base + c for c in "xyz"]
        if all(n in self.data for n in names):
            return np.column_stack([self.data[n] for n in names])
        raise KeyError(f"no vector columns for {base!r} (columns: {', '.join(self.columns)})")

    def moment_fix_ids(self) -> List[str]:
        """Names ``f_ID`` having three components ``f_ID[1..3]`` (candidate magnetic moments)."""
        out = []
        for col in self.columns:
            m = re.match(r"^(f_[^\[]+)\[1\]$", col)
            if m and all(f"{m.group(1)}[{k}]" in self.data for k in (2, 3)):
                out.append(m.group(1))
        return out

    def moments(self, fix: Optional[str] = None) -> np.ndarray:
        """(N, 3) magnetic moments from ``f_<fix>[1..3]`` (default: ``mag`` if present, else the
        first three-component fix column, else a ``mu``/``dipole`` vector)."""
        if fix is not None:
            return self.vector(fix)
        if "f_mag[1]" in self.data:
            return self.vector("f_mag")
        ids = self.moment_fix_ids()
        if ids:
            return self.vector(ids[0])
        for b in ("mu", "dipole"):
            try:
                return self.vector(b)
            except KeyError:
                pass
        raise KeyError(f"no moment columns in frame (columns: {', '.join(self.columns)})")

    def select(self, mask) -> "Frame":
        mask = np.asarray(mask)
        data = {k: v[mask] for k, v in self.data.items()}
        n = int(mask.sum()) if mask.dtype == bool else len(mask)
        return Frame(self.timestep, n, self.box.copy(), self.boundary, list(self.columns), data, self.source)

    def as_array(self, columns: Optional[Sequence[str]] = None) -> np.ndarray:
        cols = list(columns) if columns is not None else list(self.columns)
        return np.column_stack([self[c] for c in cols])


def _parse_box(lines, header):
    flags = header.split()[3:]  # after 'ITEM: BOX BOUNDS'
    tilt = False
    if flags[:3] == ["xy", "xz", "yz"]:
        tilt = True
        flags = flags[3:]
    if len(flags) < 3:
        flags = (flags + ["pp", "pp", "pp"])[:3]
    vals = np.array([[float(v) for v in ln.split()] for ln in lines])
    box = vals[:, :2].copy()
    if tilt and vals.shape[1] >= 3:
        # triclinic: convert bounding box to box bounds (LAMMPS doc, 'dump' command)
        xy, xz, yz = vals[0, 2], vals[1, 2], vals[2, 2]
        box[0, 0] -= min(0.0, xy, xz, xy + xz)
        box[0, 1] -= max(0.0, xy, xz, xy + xz)
        box[1, 0] -= min(0.0, yz)
        box[1, 1] -= max(0.0, yz)
    return box, tuple(flags[:3])


def iter_dump(path, sort: bool = True, start: int = 0, stop: Optional[int] = None,
              every: int = 1, columns: Optional[Sequence[str]] = None) -> Iterator[Frame]:
    """Yield the frames of a LIGGGHTS ``dump custom`` text file one at a time (streamed).

    Parameters
    ----------
    path : file name (``.gz`` allowed)
    sort : sort atoms by ``id`` in every frame (LIGGGHTS writes them in processor order)
    start, stop, every : frame selection by index (frames not selected are skipped without
        converting their numbers)
    columns : keep only these columns (default: all)

    Raises :class:`DumpFormatError` for an empty file, a file that is not a dump, or a frame
    that is corrupt and not the last one. A truncated last frame raises a
    :class:`TruncatedFrameWarning` and is skipped.
    """
    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(path)
    with _open_text(path) as fh:
        lineno = 0
        first = True
        index = -1

        def nextline():
            nonlocal lineno
            ln = fh.readline()
            if ln:
                lineno += 1
            return ln

        def truncated(msg):
            warnings.warn(f"{path}: truncated last frame ({msg}); skipped", TruncatedFrameWarning,
                          stacklevel=3)

        while True:
            ln = nextline()
            if not ln:
                if first:
                    raise DumpFormatError(f"{path}: empty file, not a LIGGGHTS dump")
                return
            if not ln.strip():
                continue
            if first:
                if not ln.startswith("ITEM: TIMESTEP"):
                    snippet = ln.strip()[:60]
                    raise DumpFormatError(
                        f"{path}: not a LIGGGHTS/LAMMPS 'dump custom' text file "
                        f"(line 1 is {snippet!r}, expected 'ITEM: TIMESTEP')")
                first = False
            elif not ln.startswith("ITEM: TIMESTEP"):
                raise DumpFormatError(f"{path}:{lineno}: expected 'ITEM: TIMESTEP', got {ln.strip()[:60]!r}")

            # --- header ---
            header = {}
            ts_line = nextline()
            if not ts_line:
                truncated("no timestep")
                return
            try:
                timestep = int(ts_line.split()[0])
            except (ValueError, IndexError):
                raise DumpFormatError(f"{path}:{lineno}: bad timestep line {ts_line.strip()!r}")
            natoms = None
            box = np.zeros((3, 2))
            boundary = ("pp", "pp", "pp")
            atom_cols = None
            while atom_cols is None:
                item = nextline()
                if not item:
                    truncated(f"header of timestep {timestep} incomplete")
                    return
                if item.startswith("ITEM: NUMBER OF ATOMS"):
                    n_line = nextline()
                    if not n_line:
                        truncated(f"timestep {timestep}: no atom count")
                        return
                    natoms = int(n_line.split()[0])
                elif item.startswith("ITEM: BOX BOUNDS"):
                    blines = [nextline() for _ in range(3)]
                    if not all(blines):
                        truncated(f"timestep {timestep}: box incomplete")
                        return
                    try:
                        box, boundary = _parse_box(blines, item)
                    except ValueError:
                        raise DumpFormatError(f"{path}:{lineno}: bad box bounds")
                elif item.startswith("ITEM: ATOMS"):
                    atom_cols = item.split()[2:]
                elif item.startswith("ITEM: TIME"):
                    nextline()
                elif item.startswith("ITEM:"):
                    # unknown header item with one value line (e.g. ITEM: UNITS)
                    header[item.strip()[6:]] = nextline().strip()
                else:
                    raise DumpFormatError(f"{path}:{lineno}: unexpected header line {item.strip()[:60]!r}")
            if natoms is None:
                raise DumpFormatError(f"{path}:{lineno}: timestep {timestep} has no NUMBER OF ATOMS item")
            index += 1
            want = index >= start and (stop is None or index < stop) and (index - start) % every == 0
            ncol = len(atom_cols)
            if not want:
                got = 0
                for _ in range(natoms):
                    if not fh.readline():
                        break
                    got += 1
                lineno += got
                if got < natoms:
                    truncated(f"timestep {timestep}: {got} of {natoms} atom lines")
                    return
                if stop is not None and index >= stop - 1:
                    return
                continue
            lines = []
            for _ in range(natoms):
                a = fh.readline()
                if not a:
                    break
                lines.append(a)
            lineno += len(lines)
            if len(lines) < natoms:
                truncated(f"timestep {timestep}: {len(lines)} of {natoms} atom lines")
                return
            if natoms and not lines[-1].endswith("\n") and not fh.readline():
                truncated(f"timestep {timestep}: last atom line cut off")
                return
            tokens = "".join(lines).split()
            if len(tokens) != natoms * ncol:
                # a partial last line means the run was killed mid-write, if nothing follows
                rest = fh.readline()
                if not rest:
                    truncated(f"timestep {timestep}: {len(tokens)} values, expected {natoms * ncol}")
                    return
                raise DumpFormatError(
                    f"{path}: timestep {timestep} has {len(tokens)} values, expected "
                    f"{natoms} atoms x {ncol} columns")
            try:
                arr = np.array(tokens, dtype=float).reshape(natoms, ncol)
            except ValueError as exc:
                raise DumpFormatError(f"{path}: timestep {timestep}: non-numeric atom data ({exc})")
            if sort and "id" in atom_cols and natoms > 1:
                order = np.argsort(arr[:, atom_cols.index("id")], kind="stable")
                arr = arr[order]
            keep = atom_cols if columns is None else [c for c in atom_cols if c in columns]
            data = {c: arr[:, atom_cols.index(c)].copy() for c in keep}
            yield Frame(timestep, natoms, box, boundary, list(keep), data, path)
            if stop is not None and index >= stop - 1:
                return


def read_dump(path, **kw) -> List[Frame]:
    """All (selected) frames of a dump as a list; see :func:`iter_dump`."""
    return list(iter_dump(path, **kw))


def dump_timesteps(path) -> List[int]:
    """Timesteps of all complete frames, without converting the atom data."""
    return [f.timestep for f in iter_dump(path, columns=["id"], sort=False)]


def write_dump(path, frames: Sequence[Frame], columns: Optional[Sequence[str]] = None) -> None:
    """Write frames as a LAMMPS ``dump custom`` text file (used by tests and for subsetting)."""
    with open(path, "w") as fh:
        for fr in frames:
            cols = list(columns) if columns is not None else list(fr.columns)
            fh.write(f"ITEM: TIMESTEP\n{fr.timestep}\nITEM: NUMBER OF ATOMS\n{fr.natoms}\n")
            fh.write("ITEM: BOX BOUNDS " + " ".join(fr.boundary) + "\n")
            for d in range(3):
                fh.write(f"{fr.box[d, 0]:.10e} {fr.box[d, 1]:.10e}\n")
            fh.write("ITEM: ATOMS " + " ".join(cols) + "\n")
            arr = fr.as_array(cols)
            intcols = {i for i, c in enumerate(cols) if c in ("id", "type", "mol")}
            for row in arr:
                fh.write(" ".join(str(int(v)) if i in intcols else repr(float(v)) for i, v in enumerate(row)) + "\n")


# --------------------------------------------------------------------------------------
# custom/vtk
# --------------------------------------------------------------------------------------

_VTK_VECTOR_NAMES = {"v": ("vx", "vy", "vz"), "f": ("fx", "fy", "fz"),
                     "omega": ("omegax", "omegay", "omegaz"), "tq": ("tqx", "tqy", "tqz"),
                     "x": ("x", "y", "z"), "mu": ("mux", "muy", "muz")}


def _vtk_dataset_with_points(obj):
    """First dataset with points in obj (descending into multiblock datasets)."""
    import vtk
    if isinstance(obj, vtk.vtkMultiBlockDataSet):
        for i in range(obj.GetNumberOfBlocks()):
            sub = _vtk_dataset_with_points(obj.GetBlock(i))
            if sub is not None:
                return sub
        return None
    if obj is not None and hasattr(obj, "GetNumberOfPoints") and obj.GetNumberOfPoints() > 0:
        return obj
    return None


def read_vtk(path, timestep: Optional[int] = None, sort: bool = True) -> Frame:
    """Read one ``dump custom/vtk`` file (``.vtk`` legacy, ``.vtp``, ``.vtu``, ``.vtm``) with VTK.

    Point arrays become columns: scalars keep their name; a 3-component array ``NAME``
    becomes ``NAME[1] NAME[2] NAME[3]`` (and ``v``/``f``/``omega`` also ``vx``… as in text dumps).
    Points give ``x y z``. The box is the bounding box of a second (box) block if present,
    else of the points. The timestep is taken from the field data (``TIMESTEP``/``TIME``) or
    the digits of the file name.
    """
    try:
        import vtk
        from vtk.util.numpy_support import vtk_to_numpy
    except ImportError as exc:  # pragma: no cover
        raise ImportError("reading VTK dumps needs the 'vtk' Python module "
                          "(Debian: python3-vtk9, PyPI: vtk)") from exc
    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(path)
    ext = os.path.splitext(path)[1].lower()
    if ext == ".vtk":
        reader = vtk.vtkGenericDataObjectReader()
    elif ext == ".vtp":
        reader = vtk.vtkXMLPolyDataReader()
    elif ext == ".vtu":
        reader = vtk.vtkXMLUnstructuredGridReader()
    elif ext == ".vtm":
        reader = vtk.vtkXMLMultiBlockDataReader()
    else:
        raise DumpFormatError(f"{path}: unknown VTK extension {ext!r}")
    reader.SetFileName(path)
    if ext == ".vtk":
        reader.ReadAllScalarsOn()
        reader.ReadAllVectorsOn()
        reader.ReadAllFieldsOn()
    reader.Update()
    out = reader.GetOutput() if ext != ".vtk" else reader.GetOutput()
    ds = _vtk_dataset_with_points(out)
    if ds is None:
        raise DumpFormatError(f"{path}: no points in VTK file (not a particle dump?)")
    pts = vtk_to_numpy(ds.GetPoints().GetData()).astype(float)
    n = pts.shape[0]
    data = {"x": pts[:, 0].copy(), "y": pts[:, 1].copy(), "z": pts[:, 2].copy()}
    cols = ["x", "y", "z"]
    pd = ds.GetPointData()
    for i in range(pd.GetNumberOfArrays()):
        arr = pd.GetArray(i)
        if arr is None:
            continue
        name = arr.GetName() or f"array{i}"
        a = vtk_to_numpy(arr).astype(float)
        if a.ndim == 1:
            data[name] = a
            cols.append(name)
        else:
            for k in range(a.shape[1]):
                nm = f"{name}[{k + 1}]"
                data[nm] = a[:, k].copy()
                cols.append(nm)
            if a.shape[1] == 3 and name in _VTK_VECTOR_NAMES and name != "x":
                for k, nm in enumerate(_VTK_VECTOR_NAMES[name]):
                    data[nm] = a[:, k].copy()
                    cols.append(nm)
    # box: from a block without point data (LIGGGHTS writes the box as a second block) or bounds
    box = None
    if isinstance(out, vtk.vtkMultiBlockDataSet) and out.GetNumberOfBlocks() > 1:
        for i in range(out.GetNumberOfBlocks()):
            b = out.GetBlock(i)
            if b is not None and b is not ds and hasattr(b, "GetBounds"):
                bb = b.GetBounds()
                box = np.array(bb, float).reshape(3, 2)
                break
    if box is None:
        box = np.array(ds.GetBounds(), float).reshape(3, 2)
    if timestep is None:
        fd = ds.GetFieldData()
        for nm in ("TIMESTEP", "timestep", "TIME", "time"):
            a = fd.GetArray(nm) if fd is not None else None
            if a is not None:
                timestep = int(vtk_to_numpy(a).ravel()[0])
                break
    if timestep is None:
        digits = re.findall(r"\d+", os.path.basename(path))
        timestep = int(digits[-1]) if digits else 0
    fr = Frame(int(timestep), n, box, ("pp", "pp", "pp"), cols, data, path)
    if sort and "id" in data and n > 1:
        order = np.argsort(data["id"], kind="stable")
        fr = fr.select(order)
    return fr


def iter_frames(paths, **kw) -> Iterator[Frame]:
    """Frames of one or more files: text dumps streamed, VTK files one frame each."""
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    for p in paths:
        ext = os.path.splitext(os.fspath(p))[1].lower()
        if ext in (".vtk", ".vtp", ".vtu", ".vtm"):
            yield read_vtk(p)
        else:
            yield from iter_dump(p, **kw)


# --------------------------------------------------------------------------------------
# fix ave/time tables
# --------------------------------------------------------------------------------------


class Table:
    """Columns of a ``fix ave/time`` (or similar whitespace) table, by name.

    ``t["v_tau_up"]`` and ``t["tau_up"]`` return the same array. ``names`` keeps the file's
    names, ``short`` the names without ``v_``/``c_``/``f_`` prefix. ``fix_id`` is the ID from
    the ``# Time-averaged data for fix ID`` line (or None).
    """

    def __init__(self, names: Sequence[str], data: np.ndarray, fix_id: Optional[str] = None, source: str = ""):
        self.names = list(names)
        self.short = [strip_prefix(n) for n in self.names]
        self.data = np.asarray(data, float).reshape(-1, len(self.names))
        self.fix_id = fix_id
        self.source = source

    def __len__(self):
        return self.data.shape[0]

    def index(self, name: str) -> int:
        if name in self.names:
            return self.names.index(name)
        if name in self.short:
            return self.short.index(name)
        s = strip_prefix(name)
        if s in self.short:
            return self.short.index(s)
        low = [n.lower() for n in self.short]
        if s.lower() in low:
            return low.index(s.lower())
        raise KeyError(f"column {name!r} not in table {self.source} (columns: {', '.join(self.names)})")

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[:, self.index(name)]

    def __contains__(self, name: str) -> bool:
        try:
            self.index(name)
            return True
        except KeyError:
            return False

    def get(self, name, default=None):
        return self[name] if name in self else default

    def as_dict(self, short: bool = True) -> Dict[str, np.ndarray]:
        keys = self.short if short else self.names
        return {k: self.data[:, i] for i, k in enumerate(keys)}


_SEGMENT = re.compile(r"^(?P<stem>.+)\.seg(?P<step>\d+)(?P<ext>\.[^./]+)$")


def table_segments(path) -> List[Tuple[int, str]]:
    """The segments that resumed runs wrote beside the table ``path``: a deck resumed from a
    restart at step S writes ``stress.segS.txt`` next to ``stress.txt``. Sorted by S."""
    path = os.fspath(path)
    folder, name = os.path.split(path)
    stem, ext = os.path.splitext(name)
    out = []
    for f in os.listdir(folder or "."):
        m = _SEGMENT.match(f)
        if m and m.group("stem") == stem and m.group("ext") == ext:
            out.append((int(m.group("step")), os.path.join(folder, f)))
    return sorted(out)


def _merged_lines(path) -> List[str]:
    """Lines of ``path`` continued by its segments: each file contributes its rows up to the
    step at which the next segment starts (later rows belong to a trajectory that was
    interrupted and rerun from the restart), so no row is lost or repeated. Incomplete last
    lines (a run killed while writing) are dropped."""
    files = [(None, os.fspath(path))] + table_segments(path)
    lines: List[str] = []
    for k, (_, f) in enumerate(files):
        upto = files[k + 1][0] if k + 1 < len(files) else None
        with _open_text(f) as fh:
            text = fh.read()
        body = text.splitlines(keepends=True)
        if body and not body[-1].endswith("\n"):
            body = body[:-1]
        for ln in body:
            if ln.lstrip().startswith("#"):
                if k == 0:
                    lines.append(ln)
                continue
            tok = ln.split(None, 1)
            if not tok:
                continue
            try:
                step = int(float(tok[0]))
            except ValueError:
                lines.append(ln)
                continue
            if upto is None or step <= upto:
                lines.append(ln)
    return lines


def merge_table_segments(path) -> int:
    """Fold the segments of a resumed run into ``path`` (written atomically) and delete them.
    Returns the number of segments merged."""
    segs = table_segments(path)
    if not segs:
        return 0
    lines = _merged_lines(path)
    tmp = os.fspath(path) + ".tmp"
    with open(tmp, "w") as fh:
        fh.writelines(lines)
    os.replace(tmp, path)
    for _, f in segs:
        os.unlink(f)
    return len(segs)


def read_ave_time(path, columns: Optional[Sequence[str]] = None) -> Table:
    """Read a ``fix ave/time`` file in scalar mode.

    Layout::

        # Time-averaged data for fix ID
        # TimeStep v_time v_Fx_up ...
        1000 1e-06 ...

    The column names are the last comment line before the first data row (the ``#`` is
    dropped). Comment lines inside the data (restarts appending a new header) are skipped.
    A truncated last row is reported with a warning and skipped. ``columns``: optional
    names to use when the file has no header line.
    """
    path = os.fspath(path)
    fix_id = None
    names = None
    last_comment = None
    rows = []
    bad = []
    if table_segments(path):  # a resumed run not merged yet
        lines = _merged_lines(path)
    else:
        with _open_text(path) as fh:
            lines = fh.readlines()
    if not lines or not any(ln.strip() for ln in lines):
        raise TableFormatError(f"{path}: empty file")
    for lineno, ln in enumerate(lines, 1):
        s = ln.strip()
        if not s:
            continue
        if s.startswith("#"):
            body = s.lstrip("#").strip()
            m = re.match(r"Time-averaged data for fix (\S+)", body)
            if m:
                fix_id = m.group(1)
                continue
            last_comment = body
            continue
        if names is None:
            if last_comment is not None:
                names = last_comment.split()
            elif columns is not None:
                names = list(columns)
            else:
                raise TableFormatError(f"{path}: no header line ('# TimeStep ...') before data; "
                                       "not a fix ave/time file?")
        toks = s.split()
        try:
            vals = [float(t) for t in toks]
        except ValueError:
            if not rows:
                raise TableFormatError(f"{path}:{lineno}: non-numeric data {s[:60]!r}; not a fix ave/time file?")
            bad.append(lineno)
            continue
        if len(vals) != len(names):
            bad.append(lineno)
            continue
        rows.append(vals)
    if names is None:
        raise TableFormatError(f"{path}: no data rows")
    if bad:
        if bad == [max(i for i, ln in enumerate(lines, 1) if ln.strip())]:
            warnings.warn(f"{path}: truncated last row (line {bad[0]}) skipped", TruncatedFrameWarning, stacklevel=2)
        else:
            warnings.warn(f"{path}: {len(bad)} malformed rows skipped (lines {bad[:5]}...)", UserWarning, stacklevel=2)
    return Table(names, np.array(rows, float).reshape(-1, len(names)), fix_id, path)


def write_ave_time(path, names: Sequence[str], data, fix_id: str = "stress") -> None:
    """Write a table in ``fix ave/time`` layout (tests, synthetic data)."""
    data = np.asarray(data, float)
    with open(path, "w") as fh:
        fh.write(f"# Time-averaged data for fix {fix_id}\n")
        fh.write("# " + " ".join(names) + "\n")
        for row in data:
            fh.write(" ".join(str(int(v)) if i == 0 and names[0].lower() == "timestep" else f"{v:.10g}"
                              for i, v in enumerate(row)) + "\n")


# --------------------------------------------------------------------------------------
# sweep CSV and run folders
# --------------------------------------------------------------------------------------

SWEEP_COLUMNS = ["run", "field", "V", "Lz", "gamma_dot", "tau", "tau_err", "n_blocks", "t_transient", "status"]
#: statuses that exclude a sweep row from fits (case-insensitive prefixes)
BAD_STATUS = ("fail", "error", "crash", "kill", "timeout", "running", "pending", "queued", "abort")


def _num(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


@dataclass
class RunPoint:
    """One steady-state point of a flow curve."""
    run: str
    field: str  # 'on' or 'off'
    V: float
    Lz: float
    gamma_dot: float
    tau: float
    tau_err: float
    n_blocks: float = float("nan")
    t_transient: float = float("nan")
    status: str = ""
    params: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        st = (self.status or "").strip().lower()
        return np.isfinite(self.tau) and np.isfinite(self.gamma_dot) and not st.startswith(BAD_STATUS)


def read_sweep_csv(path) -> List[RunPoint]:
    """Read the sweep runner's CSV (``run,field,V,Lz,gamma_dot,tau,tau_err,n_blocks,t_transient,status``).
    Missing ``gamma_dot`` is computed as V/Lz. Columns are matched by name."""
    path = os.fspath(path)
    with open(path, newline="") as fh:
        text = fh.read()
    if not text.strip():
        raise ValueError(f"{path}: empty sweep CSV")
    reader = csv.DictReader(_io.StringIO(text))
    if reader.fieldnames is None or "tau" not in [f.strip() for f in reader.fieldnames]:
        raise ValueError(f"{path}: not a sweep CSV (need a 'tau' column; header: {reader.fieldnames})")
    pts = []
    for row in reader:
        row = {(k or "").strip(): (v.strip() if isinstance(v, str) else v) for k, v in row.items()}
        V, Lz = _num(row.get("V")), _num(row.get("Lz"))
        gd = _num(row.get("gamma_dot"))
        if not np.isfinite(gd) and np.isfinite(V) and np.isfinite(Lz) and Lz != 0:
            gd = V / Lz
        pts.append(RunPoint(run=row.get("run", ""), field=_field_label(row.get("field", "")), V=V, Lz=Lz,
                            gamma_dot=gd, tau=_num(row.get("tau")), tau_err=_num(row.get("tau_err")),
                            n_blocks=_num(row.get("n_blocks")), t_transient=_num(row.get("t_transient")),
                            status=row.get("status", "") or ""))
    return pts


def write_sweep_csv(path, points: Sequence[RunPoint]) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(SWEEP_COLUMNS)
        for p in points:
            w.writerow([p.run, p.field, p.V, p.Lz, p.gamma_dot, p.tau, p.tau_err, p.n_blocks, p.t_transient, p.status])


def _field_label(v) -> str:
    if v is None:
        return ""
    s = str(v).strip().lower()
    if s in ("on", "1", "true", "yes"):
        return "on"
    if s in ("off", "0", "false", "no", "none"):
        return "off"
    try:
        return "on" if float(s) != 0.0 else "off"
    except ValueError:
        return s


def read_params(folder) -> dict:
    p = os.path.join(os.fspath(folder), "params.json")
    if not os.path.exists(p):
        return {}
    with open(p) as fh:
        return json.load(fh)


def is_run_folder(folder, stress_name: str = "stress.txt") -> bool:
    folder = os.fspath(folder)
    return os.path.isdir(folder) and os.path.exists(os.path.join(folder, stress_name))


def find_run_folders(root, stress_name: str = "stress.txt") -> List[str]:
    """``root`` itself if it is a run folder, else its sub-folders (recursively) that are."""
    root = os.fspath(root)
    if is_run_folder(root, stress_name):
        return [root]
    out = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames.sort()
        if stress_name in filenames:
            out.append(dirpath)
    return out


def find_sweep_csv(root) -> Optional[str]:
    """A CSV in ``root`` whose header has the sweep columns (``sweep.csv`` preferred)."""
    root = os.fspath(root)
    if os.path.isfile(root):
        return root if root.endswith(".csv") else None
    cands = sorted(f for f in os.listdir(root) if f.endswith(".csv"))
    cands.sort(key=lambda f: (f != "sweep.csv", f))
    for f in cands:
        p = os.path.join(root, f)
        with open(p) as fh:
            head = fh.readline()
        cols = [c.strip() for c in head.split(",")]
        if "tau" in cols and ("gamma_dot" in cols or "V" in cols):
            return p
    return None


def param_lookup(params: dict, *names, default=float("nan")):
    """First of ``names`` found in params (case-insensitive), as float if possible."""
    low = {k.lower(): v for k, v in params.items()}
    for n in names:
        if n.lower() in low:
            v = low[n.lower()]
            try:
                return float(v)
            except (TypeError, ValueError):
                return v
    return default
