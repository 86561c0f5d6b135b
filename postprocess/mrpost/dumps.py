"""``dump custom`` text files (LAMMPS layout) and the :class:`Frame` every particle reader
returns.

* :func:`iter_dump` / :func:`read_dump` stream the frames; any column order; a truncated last
  frame is reported with a :class:`TruncatedFrameWarning` and skipped; an empty file or a file
  that is not a dump raises :class:`DumpFormatError` with a clear message. ``.gz`` files are
  read transparently.
* :func:`iter_frames` reads text dumps and VTK dumps (:mod:`mrpost.vtkdump`) alike.
"""

from __future__ import annotations

import gzip
import os
import re
import warnings
from dataclasses import dataclass
from typing import Dict, Iterator, List, Optional, Sequence

import numpy as np


class DumpFormatError(ValueError):
    """The file is empty, is not a LIGGGHTS/LAMMPS dump, or is corrupt before its last frame."""


class TruncatedFrameWarning(UserWarning):
    """The last frame of a dump is incomplete (run killed mid-write); it was skipped."""


_PREFIX_RE = re.compile(r"^(v_|c_|f_)")


def strip_prefix(name: str) -> str:
    """``v_tau_up`` -> ``tau_up``; ``c_x[2]`` -> ``x[2]``; other names unchanged."""
    return _PREFIX_RE.sub("", name)


def _open_text(path):
    path = os.fspath(path)
    if path.endswith(".gz"):
        return gzip.open(path, "rt")
    return open(path, "r")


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


VTK_EXTENSIONS = (".vtk", ".vtp", ".vtu", ".vtm")


def iter_frames(paths, box=None, boundary=None, **kw) -> Iterator[Frame]:
    """Frames of one or more files: text dumps streamed (``kw`` as :func:`iter_dump`), VTK
    files one frame each (:func:`mrpost.vtkdump.read_vtk` with ``box``/``boundary``; the
    bounding-box files LIGGGHTS writes beside them are skipped)."""
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    for p in paths:
        ext = os.path.splitext(os.fspath(p))[1].lower()
        if ext in VTK_EXTENSIONS:
            from .vtkdump import is_box_file, read_vtk
            if not is_box_file(p):
                yield read_vtk(p, box=box, boundary=boundary)
        else:
            yield from iter_dump(p, **kw)
