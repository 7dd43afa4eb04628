"""Reading LAMMPS text dumps (per-atom ``custom`` and ``local``) into run-file frames.

The simulation layer writes its frames with exactly these dumps, and ``jamflow ingest`` reads a
user's own dumps with the same code. Column names expected (rename with ``dump_modify colname``
or with the ``colmap`` argument):

* per-atom (``dump custom``): ``id type radius x y ix iy`` required; ``mass vx vy omegaz fx fy
  tqz`` optional (mass defaults to ``rho * pi * radius**2``; the others to 0).
* contacts (``dump local``): ``id1 id2`` (``patom1 patom2`` of ``compute property/local``),
  ``fnx fny`` (``fx fy`` of ``compute pair/local``: the normal force on atom 1),
  ``ftx fty`` (``p1 p2`` of pair granular: the tangential force on atom 1),
  ``dx dy`` (``p10 p11``: x_1 - x_2, the separation to the touching image).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jamflow.io.network import Box
from jamflow.io.runfile import FrameData

ATOM_REQUIRED = ("id", "type", "radius", "x", "y", "ix", "iy")
ATOM_OPTIONAL = ("mass", "vx", "vy", "omegaz", "fx", "fy", "tqz")
LOCAL_REQUIRED = ("id1", "id2", "fnx", "fny", "ftx", "fty", "dx", "dy")


@dataclass
class DumpBlock:
    """One snapshot of a dump file: timestep, box, column names and the (rows, cols) data.

    Attributes
    ----------
    path : Path
        The dump file.
    timestep : int
        LAMMPS timestep of the snapshot.
    box : Box
        The cell of the snapshot.
    origin : tuple of float
        The box corner ``(xlo, ylo)`` (σ).
    columns : list of str
        Column names, in order.
    data : (rows, cols) float
        The values.
    first_line : int
        1-based line of the first data row in ``path`` (0: not from a file).
    """

    path: Path
    timestep: int
    box: Box
    origin: tuple[float, float]
    columns: list[str]
    data: np.ndarray
    #: 1-based line of the first data row in ``path`` (0: not from a file)
    first_line: int = 0

    def line(self, row: int) -> str:
        """``path:line`` of data row ``row`` (for error messages).

        Parameters
        ----------
        row : int
            Data row, from 0.

        Returns
        -------
        str
            ``path:line``, or the path alone when the block is not from a file.
        """
        return f"{self.path}:{self.first_line + row}" if self.first_line else str(self.path)

    def column(self, name: str) -> np.ndarray:
        """The values of one column.

        Parameters
        ----------
        name : str
            Column name.

        Returns
        -------
        (rows,) float
            The column.

        Raises
        ------
        ValueError
            If there is no such column.
        """
        return self.data[:, self.columns.index(name)]


class DumpError(ValueError):
    """A dump that cannot be read as it stands; the message names the file and the line."""


def _box_from_bounds(lines: list[str], header: str, path: Path, lineno: int):
    """Box from the BOX BOUNDS item (orthogonal or triclinic 'xy xz yz' form); ``lineno`` is
    the 1-based line of the first bound."""
    if len(lines) != 3:
        raise DumpError(f"{path}:{lineno}: BOX BOUNDS needs 3 lines, the file ends after "
                        f"{len(lines)}")
    triclinic = "xy" in header.split()
    rows = []
    for i, ln in enumerate(lines):
        try:
            row = [float(v) for v in ln.split()]
        except ValueError:
            raise DumpError(f"{path}:{lineno + i}: BOX BOUNDS line {ln!r} is not numbers"
                            ) from None
        if len(row) < (3 if triclinic else 2) or not all(map(math.isfinite, row)):
            raise DumpError(f"{path}:{lineno + i}: BOX BOUNDS line {ln!r} needs "
                            f"{3 if triclinic else 2} finite numbers")
        rows.append(row)
    if triclinic:
        (xlb, xhb, xy), (ylb, yhb, xz), (zlb, zhb, yz) = (r[:3] for r in rows)
        xlo = xlb - min(0.0, xy, xz, xy + xz)
        xhi = xhb - max(0.0, xy, xz, xy + xz)
        ylo = ylb - min(0.0, yz)
        yhi = yhb - max(0.0, yz)
    else:
        (xlo, xhi), (ylo, yhi) = rows[0][:2], rows[1][:2]
        xy = 0.0
    if not (xhi > xlo and yhi > ylo):
        raise DumpError(f"{path}:{lineno}: BOX BOUNDS give an empty box "
                        f"(x {xlo:g}..{xhi:g}, y {ylo:g}..{yhi:g})")
    return Box(xhi - xlo, yhi - ylo, xy), (xlo, ylo)


def _read_lines(path: Path) -> list[str]:
    """The file's lines; a file that is not text, or whose last line has no line end (cut
    while it was written: its last number may be short), is an error naming the line."""
    raw = path.read_bytes()
    try:
        text = raw.decode("ascii")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise DumpError(f"{path}:{line}: not a LAMMPS text dump (byte {raw[exc.start]:#04x} at "
                        f"offset {exc.start} is not text)") from None
    lines = text.splitlines()
    if text and not text.endswith("\n"):
        raise DumpError(f"{path}:{len(lines)}: the last line has no line end: the file was cut "
                        "while it was written (its last value may be short)")
    return lines


def _bad_row(path: Path, body: list[str], first_line: int, n_cols: int, timestep: int):
    """The error of the first row of a snapshot that is not ``n_cols`` numbers."""
    for i, ln in enumerate(body):
        words = ln.split()
        where = f"{path}:{first_line + i}: snapshot at timestep {timestep}"
        if len(words) != n_cols:
            raise DumpError(f"{where}: {len(words)} values where the header has {n_cols} "
                            f"columns: {ln[:80]!r}")
        for w in words:
            try:
                float(w)
            except ValueError:
                raise DumpError(f"{where}: {w[:40]!r} is not a number") from None
    raise DumpError(f"{path}:{first_line}: snapshot at timestep {timestep}: rows do not parse "
                    f"as {n_cols} numbers each")


def read_dump(path: str | Path) -> Iterator[DumpBlock]:
    """Iterate over the snapshots of a LAMMPS text dump (atom or local style).

    Every problem is a :class:`DumpError` naming the file and line: a header item that is
    missing or not a number, a row with the wrong number of values or a value that is not a
    number, NaN or inf anywhere, a snapshot with fewer rows than it announces, a file that is
    not text or was cut inside its last line.

    Parameters
    ----------
    path : str or Path
        The dump file.

    Yields
    ------
    DumpBlock
        Each snapshot, in file order.

    Raises
    ------
    FileNotFoundError
        If there is no file at ``path``.
    DumpError
        If the file cannot be read as a dump (above).
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"dump file {path} does not exist")
    lines = _read_lines(path)
    pos = 0
    n_lines = len(lines)

    def header_value(k: int, what: str, item_line: int) -> int:
        if k >= n_lines:
            raise DumpError(f"{path}:{item_line + 1}: the file ends before the {what} value")
        try:
            return int(lines[k].split()[0])
        except (ValueError, IndexError):
            raise DumpError(f"{path}:{k + 1}: {what} {lines[k][:40]!r} is not an integer"
                            ) from None

    while pos < n_lines:
        if not lines[pos].strip():
            pos += 1
            continue
        if not lines[pos].startswith("ITEM: TIMESTEP"):
            raise DumpError(f"{path}:{pos + 1}: expected 'ITEM: TIMESTEP', got "
                            f"{lines[pos][:80]!r}")
        timestep = header_value(pos + 1, "TIMESTEP", pos)
        ts_line = pos + 1
        pos += 2
        count = None
        box = origin = None
        columns = None
        while pos < n_lines:
            item = lines[pos]
            if item.startswith("ITEM: NUMBER OF"):
                count = header_value(pos + 1, item[6:].strip(), pos)
                if count < 0:
                    raise DumpError(f"{path}:{pos + 2}: {item[6:].strip()} is negative")
                pos += 2
            elif item.startswith("ITEM: BOX BOUNDS"):
                box, origin = _box_from_bounds(lines[pos + 1 : pos + 4], item, path, pos + 2)
                pos += 4
            elif item.startswith("ITEM: ATOMS") or item.startswith("ITEM: ENTRIES"):
                columns = item.split()[2:]
                pos += 1
                break
            elif item.startswith("ITEM:"):
                # other header items (TIME, UNITS, ...) carry one line each
                pos += 2
            else:
                raise DumpError(f"{path}:{pos + 1}: unexpected line {item[:80]!r}")
        if count is None or columns is None or box is None:
            missing = [name for name, v in (("NUMBER OF", count), ("BOX BOUNDS", box),
                                            ("ATOMS/ENTRIES", columns)) if v is None]
            raise DumpError(f"{path}:{ts_line}: snapshot at timestep {timestep} has an "
                            f"incomplete header (no ITEM: {', '.join(missing)})")
        if not columns:
            raise DumpError(f"{path}:{pos}: snapshot at timestep {timestep} names no columns")
        body = lines[pos : pos + count]
        first_line = pos + 1
        if len(body) < count:
            raise DumpError(
                f"{path}:{n_lines}: snapshot at timestep {timestep} is truncated "
                f"({len(body)} of {count} rows)"
            )
        if count:
            # numpy's C text parser (strtod: exact for %.17g) is ~25% faster than float()
            try:
                data = np.fromstring("\n".join(body), dtype=float, sep=" ")
            except ValueError:  # numpy >= 2.3: text that is not numbers
                data = np.zeros(0)
            if data.size != count * len(columns):
                _bad_row(path, body, first_line, len(columns), timestep)
            data = data.reshape(count, len(columns))
            finite = np.isfinite(data)
            if not finite.all():
                r, c = (int(v[0]) for v in np.nonzero(~finite))
                raise DumpError(
                    f"{path}:{first_line + r}: snapshot at timestep {timestep}: column "
                    f"{columns[c]} is {data[r, c]} (NaN or inf; the run blew up, or the "
                    f"dump is damaged)")
        else:
            data = np.zeros((0, len(columns)))
        pos += count
        yield DumpBlock(path, timestep, box, origin, columns, data, first_line)


def _rename(block: DumpBlock, colmap: dict[str, str] | None) -> DumpBlock:
    if colmap:
        block.columns = [colmap.get(c, c) for c in block.columns]
    return block


def _require(block: DumpBlock, names, kind: str) -> None:
    missing = [c for c in names if c not in block.columns]
    if missing:
        raise DumpError(
            f"{block.path}: {kind} dump (timestep {block.timestep}) lacks column(s) "
            f"{', '.join(missing)}; it has {', '.join(block.columns)}"
        )


def _check_atoms(atoms: DumpBlock) -> None:
    """Ids that are whole, positive and unique, radii that are positive: else a
    :class:`DumpError` naming the line(s)."""
    where = f"per-atom dump (timestep {atoms.timestep})"
    if atoms.data.shape[0] == 0:
        raise DumpError(f"{atoms.path}: {where} holds no atoms")
    for name in ("id", "type", "ix", "iy"):
        v = atoms.column(name)
        bad = np.flatnonzero(v != np.rint(v))
        if bad.size:
            r = int(bad[0])
            raise DumpError(f"{atoms.line(r)}: {where}: {name} {float(v[r])!r} is not an "
                            "integer")
    ids = atoms.column("id")
    order = np.argsort(ids, kind="stable")
    dup = np.flatnonzero(np.diff(ids[order]) == 0)
    if dup.size:
        a, b = sorted((int(order[dup[0]]), int(order[dup[0] + 1])))
        raise DumpError(f"{atoms.line(b)}: {where}: atom id {int(ids[a])} appears twice "
                        f"(also on line {atoms.first_line + a}); every atom needs its own id")
    for name, plural in (("radius", "radii"), ("mass", "masses")):
        if name == "mass" and name not in atoms.columns:
            continue  # the mass column is optional (radius is required)
        values = atoms.column(name)
        bad = np.flatnonzero(~(values > 0))
        if bad.size:
            r = int(bad[0])
            raise DumpError(f"{atoms.line(r)}: {where}: atom id {int(ids[r])} has {name} "
                            f"{float(values[r])!r}; {plural} must be positive")


def build_frame(
    atoms: DumpBlock,
    contacts: DumpBlock,
    index: int,
    strain: float,
    rho: float = 1.0,
    meta: dict | None = None,
    colmap: dict[str, str] | None = None,
    strain_per_step: float = 0.0,
) -> FrameData:
    """Combine one per-atom and one local snapshot of the same timestep into a frame.

    Converts LAMMPS's ``dx = x_i - x_j`` into the branch vector ``j - i`` and derives the image
    shift of every contact; a contact whose branch does not match the stored positions (modulo
    the lattice) is an error, which also catches id columns out of step with the forces.

    Parameters
    ----------
    atoms : DumpBlock
        The per-atom snapshot (columns: module docstring).
    contacts : DumpBlock
        The contact snapshot of the same timestep.
    index : int
        Frame number in the run.
    strain : float
        Shear strain of the frame.
    rho : float
        Mass density for atoms without a ``mass`` column.
    meta : dict, optional
        Frame meta to store.
    colmap : dict of str to str, optional
        Column name in the dumps -> the expected name.
    strain_per_step : float
        Box strain of one MD step (rate * dt; 0 at rest): the tolerance of the separation
        check of a contact across y, whose forces were computed before the step's box change.

    Returns
    -------
    FrameData
        The frame, particles sorted by id.

    Raises
    ------
    DumpError
        If the timesteps differ, a column is missing, a contact names no atom id, or a
        contact's separation does not match the positions.
    """
    atoms = _rename(atoms, colmap)
    contacts = _rename(contacts, colmap)
    _require(atoms, ATOM_REQUIRED, "per-atom")
    _require(contacts, LOCAL_REQUIRED, "local (contacts)")
    if atoms.timestep != contacts.timestep:
        raise DumpError(
            f"timestep mismatch: {atoms.path} is at {atoms.timestep}, "
            f"{contacts.path} at {contacts.timestep}"
        )
    _check_atoms(atoms)
    order = np.argsort(atoms.column("id"), kind="stable")
    A = atoms.data[order]
    col = {c: A[:, atoms.columns.index(c)] for c in atoms.columns}
    ids = col["id"].astype(np.int64)
    n = ids.size
    radius = col["radius"]
    mass = col["mass"] if "mass" in col else rho * math.pi * radius**2
    zeros = np.zeros(n)
    arrays = {
        "id": ids,
        "type": col["type"].astype(np.int64),
        "radius": radius,
        "mass": mass,
        "pos": np.stack([col["x"], col["y"]], axis=1),
        "image": np.stack([col["ix"], col["iy"]], axis=1).astype(np.int64),
        "vel": np.stack([col.get("vx", zeros), col.get("vy", zeros)], axis=1),
        "omega": col.get("omegaz", zeros),
        "force": np.stack([col.get("fx", zeros), col.get("fy", zeros)], axis=1),
        "torque": col.get("tqz", zeros),
    }
    C = contacts.data
    c = {name: C[:, contacts.columns.index(name)] for name in LOCAL_REQUIRED}
    id1 = c["id1"].astype(np.int64)
    id2 = c["id2"].astype(np.int64)
    ci = np.searchsorted(ids, id1)
    cj = np.searchsorted(ids, id2)
    for name, idx, want in (("id1", ci, id1), ("id2", cj, id2)):
        bad = (idx >= n) | (ids[np.minimum(idx, n - 1)] != want)
        if np.any(bad):
            k = int(np.flatnonzero(bad)[0])
            raise DumpError(f"{contacts.line(k)}: contact row {k}: {name}={want[k]} is no atom "
                            f"id of {atoms.path} (timestep {atoms.timestep})")
    branch = -np.stack([c["dx"], c["dy"]], axis=1)  # LAMMPS dx = x_i - x_j
    dist = np.linalg.norm(branch, axis=1)
    nrm = branch / np.where(dist > 0, dist, 1.0)[:, None]
    fvec = np.stack([c["fnx"], c["fny"]], axis=1)
    # normal force on i is -fn * n (repulsion pushes i away from j)
    fn = -np.einsum("ij,ij->i", fvec, nrm)
    ft = np.stack([c["ftx"], c["fty"]], axis=1)
    box = atoms.box
    delta = branch - (arrays["pos"][cj] - arrays["pos"][ci])
    sy = np.rint(delta[:, 1] / box.Ly)
    sx = np.rint((delta[:, 0] - sy * box.xy) / box.Lx)
    shift = np.stack([sx, sy], axis=1).astype(np.int64)
    # Under fix deform the forces (and dx) were computed before the step's box change, the dump
    # header holds the box after it: a contact across y is off in x by one step of tilt,
    # strain_per_step * Ly per image. Anything beyond that and a small fraction of a radius
    # means the id columns do not belong to the force rows.
    off = np.abs(delta - box.shift_vectors(shift))
    if len(delta):
        lag = np.abs(shift[:, 1]) * abs(strain_per_step) * box.Ly
        off[:, 0] = np.maximum(off[:, 0] - lag, 0.0)
    resid = off.max(axis=1) if len(delta) else np.zeros(0)
    tol = 0.01 * float(radius.min()) if n else 0.0
    if len(delta) and resid.max() > tol:
        k = int(np.argmax(resid))
        raise DumpError(
            f"{contacts.line(k)}: contact row {k} ({id1[k]}-{id2[k]}): separation "
            f"({c['dx'][k]:.6g}, {c['dy'][k]:.6g}) does not match the atom positions of "
            f"{atoms.path} modulo the box (off by {resid[k]:.3g})"
        )
    arrays.update(ci=ci, cj=cj, fn=fn, ft=ft, branch=branch, shift=shift)
    meta = dict(meta or {})
    meta["branch_residual"] = float(resid.max()) if len(resid) else 0.0
    return FrameData(index=index, strain=float(strain), step=atoms.timestep, box=box,
                     arrays=arrays, meta=meta, origin=atoms.origin)


def unwrap_strain(tilts: np.ndarray, Lx: np.ndarray, Ly: np.ndarray) -> np.ndarray:
    """Shear strain xy/Ly with LAMMPS's box flips (tilt jumps of +-Lx) undone, (F,) -> (F,).

    Each frame's tilt is shifted by the multiple of Lx that makes it closest to the previous
    unwrapped tilt, so frames must be closer in strain than half a flip (Lx / (2 Ly)).

    Parameters
    ----------
    tilts : (F,) float
        The box tilt ``xy`` of each frame (σ).
    Lx : (F,) float or float
        Box length along x of each frame (σ).
    Ly : (F,) float or float
        Box height of each frame (σ).

    Returns
    -------
    (F,) float
        The unwrapped strain.
    """
    tilts = np.asarray(tilts, dtype=float)
    out = np.empty_like(tilts)
    prev = 0.0
    for k, (t, lx) in enumerate(zip(tilts, np.broadcast_to(Lx, tilts.shape), strict=True)):
        t = t + lx * np.rint((prev - t) / lx) if k else t
        out[k] = prev = t
    return out / np.asarray(Ly, dtype=float)
