"""The per-run HDF5 file: run attributes, the particles' constants, and one group per frame.

Layout (``format = "jamflow-run"``, ``format_version = 2``, "lean frames")::

    /                      attrs: format, format_version, n_frames, status, frame_layout, and
                           the run attributes (parameter set as JSON, protocol, rate, seed,
                           versions, LAMMPS input text, store_every, ...)
    /particles             (N,) compound, written once with frame 0: id type (narrowest
                           integer types that hold them) radius mass (float64)
    /frames/000000/        attrs: index, strain, step, box = [Lx, Ly, xy, xlo, ylo], meta (JSON)
        particles          (N,) compound: x y vx vy omega (float64), ix iy (narrowest int)
        contacts           (C,) compound: ci cj (narrowest unsigned type that holds N - 1),
                           sx sy (narrowest int), fn ftx fty bx by (float64)
        forces             (N,) compound fx fy torque (float64): only when the run was
                           created with ``store_forces=True``
        constants          (N,) like /particles: only in a frame whose ids, types, radii or
                           masses differ from frame 0's (never in a LAMMPS run of jamflow)

    A thinned frame (``keep_arrays=False``, see ``store_every`` in :mod:`jamflow.simulate.frames`)
    has no datasets; its group has the attribute ``kept = 0`` and, in the JSON attribute
    ``rows``, the analysis rows computed while the frame was produced.

    Particles are sorted by LAMMPS id; x, y are wrapped positions and ix, iy image flags. For
    each contact, ci and cj are particle rows, fn is the normal force on ci, signed as LAMMPS
    gave it (> 0 repulsive; < 0 only in a fast-separating damped contact), (ftx, fty) the
    tangential force on ci, (bx, by) the branch vector from ci to the touching image of cj and
    (sx, sy) that image (network.py convention). Every float is stored as float64, bit for bit:
    mobilization compares |f_t|/|f_n| with mu - 1e-12.

    ``fx fy torque`` are LAMMPS's per-atom totals (contacts *and* global damping). The contacts
    determine their contact part, so unless they were stored, :class:`Frame` recomputes
    ``force`` and ``torque`` on demand as the sums of the stored contact forces and torques
    (``contact_sums``); they then lack the global damping ``-eta m v``, which vanishes at
    force balance.

Format version 1 (the layout before lean frames) is still read, and appended to when a v1
run is resumed: ``particles_f`` (N, 10) float64 ``radius mass x y vx vy omega fx fy torque``,
``particles_i`` (N, 4) int64 ``id type ix iy``, ``contacts_f`` (C, 5) float64
``fn ftx fty bx by`` and ``contacts_i`` (C, 4) int64 ``ci cj sx sy`` in every frame.

``Frame.__getitem__`` gives either version back as the arrays ``id type radius mass pos
image vel omega force torque ci cj fn ft branch shift`` (int64 / float64).

Frames are appended only when complete: the group is written, then ``n_frames`` is raised and
the file flushed. A reader sees exactly ``n_frames`` frames; a group beyond that is debris of an
interrupted write and is overwritten on resume. ``status`` is ``"complete"`` only when the run
reached its target strain.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from jamflow.io.forcebalance import frame_contact_sums as contact_sums
from jamflow.io.network import Box, ContactNetwork
from jamflow.io.runlock import RunLocked, lock_holder

FORMAT = "jamflow-run"
FORMAT_VERSION = 2

PARTICLE_FIELDS = ("id", "type", "radius", "mass", "pos", "image", "vel", "omega", "force",
                   "torque")
CONTACT_FIELDS = ("ci", "cj", "fn", "ft", "branch", "shift")
#: per-particle fields the contacts determine: stored only with ``store_forces``
FORCE_FIELDS = ("force", "torque")

# ---------------------------------------------------------------- version 2 (lean) layout
#: dataset -> [(array name, [column names], kind)]; kind "f" is float64, "i" a signed and "u"
#: an unsigned integer of the narrowest width that holds the values
_LEAN = {
    "constants": [("id", ["id"], "i"), ("type", ["type"], "i"), ("radius", ["radius"], "f"),
                  ("mass", ["mass"], "f")],
    "particles": [("pos", ["x", "y"], "f"), ("vel", ["vx", "vy"], "f"),
                  ("omega", ["omega"], "f"), ("image", ["ix", "iy"], "i")],
    "contacts": [("ci", ["ci"], "u"), ("cj", ["cj"], "u"), ("shift", ["sx", "sy"], "i"),
                 ("fn", ["fn"], "f"), ("ft", ["ftx", "fty"], "f"),
                 ("branch", ["bx", "by"], "f")],
    "forces": [("force", ["fx", "fy"], "f"), ("torque", ["torque"], "f")],
}
_SIGNED = (np.int8, np.int16, np.int32, np.int64)
_UNSIGNED = (np.uint8, np.uint16, np.uint32, np.uint64)


def narrowest_int(lo: int, hi: int, signed: bool = True) -> np.dtype:
    """The narrowest integer dtype that holds every value in [lo, hi].

    Parameters
    ----------
    lo : int
        Smallest value to hold.
    hi : int
        Largest value to hold.
    signed : bool
        Choose among int8..int64 (else uint8..uint64).

    Returns
    -------
    numpy.dtype
        The narrowest such type.

    Raises
    ------
    ValueError
        If no 64-bit type holds the range.
    """
    for t in (_SIGNED if signed else _UNSIGNED):
        info = np.iinfo(t)
        if info.min <= lo and hi <= info.max:
            return np.dtype(t)
    raise ValueError(f"integers in [{lo}, {hi}] fit no {'signed' if signed else 'unsigned'} "
                     "64-bit type")


def index_dtype(n_particles: int) -> np.dtype:
    """The type of the contact columns ci, cj: holds every particle row 0..N-1.

    Parameters
    ----------
    n_particles : int
        Number of particles N.

    Returns
    -------
    numpy.dtype
        The narrowest unsigned type that holds N - 1.
    """
    return narrowest_int(0, max(n_particles - 1, 0), signed=False)


def _lean_dtype(dataset: str, arrays: dict[str, np.ndarray], n_particles: int) -> np.dtype:
    fields = []
    for name, cols, kind in _LEAN[dataset]:
        if kind == "f":
            t = np.dtype(np.float64)
        elif kind == "u":
            t = index_dtype(n_particles)
        else:
            a = np.asarray(arrays[name])
            t = narrowest_int(int(a.min()), int(a.max())) if a.size else np.dtype(np.int8)
        fields += [(c, t) for c in cols]
    return np.dtype(fields)


def _lean_pack(dataset: str, arrays: dict[str, np.ndarray], n_particles: int) -> np.ndarray:
    dtype = _lean_dtype(dataset, arrays, n_particles)
    rows = np.asarray(arrays[_LEAN[dataset][0][0]]).shape[0]
    out = np.empty(rows, dtype=dtype)
    for name, cols, kind in _LEAN[dataset]:
        a = np.asarray(arrays[name]).reshape(rows, len(cols))
        if kind != "f" and a.dtype.kind == "f" and a.size and not np.array_equal(a, np.rint(a)):
            raise ValueError(f"array {name} must hold integers")
        if kind == "u" and a.size and (a.min() < 0 or a.max() >= n_particles):
            raise ValueError(f"array {name}: particle rows must be in 0..{n_particles - 1}, "
                             f"got {a.min()}..{a.max()}")
        for c, col in enumerate(cols):
            out[col] = a[:, c]
    return out


#: rows of a lean dataset unpacked at a time: a block of the packed rows (tens of bytes each)
#: stays in cache while each of its columns is copied out, so the packed array is read once
#: from memory, not once per column (14 columns: most of the read of a 10^6-disk frame)
_UNPACK_BLOCK = 8192


def _lean_unpack(data: np.ndarray, dataset: str) -> dict[str, np.ndarray]:
    rows = data.shape[0]
    out = {}
    plan = []
    for name, cols, kind in _LEAN[dataset]:
        t = np.float64 if kind == "f" else np.int64
        a = np.empty(rows if len(cols) == 1 else (rows, len(cols)), t)
        out[name] = a
        plan += [(a if len(cols) == 1 else a[:, c], col) for c, col in enumerate(cols)]
    for lo in range(0, rows, _UNPACK_BLOCK):
        block = data[lo:lo + _UNPACK_BLOCK]
        for target, col in plan:
            target[lo:lo + _UNPACK_BLOCK] = block[col]
    return out


def lean_bytes_per_row(dataset: str, n_particles: int, int_width: int = 1) -> int:
    """Bytes of one row of a lean dataset.

    Parameters
    ----------
    dataset : {"constants", "particles", "contacts", "forces"}
        The dataset of the version 2 layout.
    n_particles : int
        N, which sets the width of ``ci, cj``.
    int_width : int
        Bytes of each image flag and image shift.

    Returns
    -------
    int
        Bytes per row.
    """
    total = 0
    for _name, cols, kind in _LEAN[dataset]:
        width = 8 if kind == "f" else index_dtype(n_particles).itemsize if kind == "u" \
            else int_width
        total += width * len(cols)
    return total


# ---------------------------------------------------------------- version 1 layout
#: dataset -> (dtype, [(array name, number of columns)])
_LAYOUT_V1 = {
    "particles_f": (np.float64, [("radius", 1), ("mass", 1), ("pos", 2), ("vel", 2),
                                 ("omega", 1), ("force", 2), ("torque", 1)]),
    "particles_i": (np.int64, [("id", 1), ("type", 1), ("image", 2)]),
    "contacts_f": (np.float64, [("fn", 1), ("ft", 2), ("branch", 2)]),
    "contacts_i": (np.int64, [("ci", 1), ("cj", 1), ("shift", 2)]),
}
_COLUMNS_V1 = {
    "particles_f": ["radius", "mass", "x", "y", "vx", "vy", "omega", "fx", "fy", "torque"],
    "particles_i": ["id", "type", "ix", "iy"],
    "contacts_f": ["fn", "ftx", "fty", "bx", "by"],
    "contacts_i": ["ci", "cj", "sx", "sy"],
}


def _pack_v1(arrays: dict[str, np.ndarray], dataset: str) -> np.ndarray:
    dtype, parts = _LAYOUT_V1[dataset]
    cols = [np.asarray(arrays[name], dtype=dtype).reshape(-1, width) for name, width in parts]
    return np.concatenate(cols, axis=1) if cols[0].shape[0] else np.zeros((0, sum(
        w for _, w in parts)), dtype=dtype)


def _unpack_v1(data: np.ndarray, dataset: str) -> dict[str, np.ndarray]:
    out = {}
    col = 0
    for name, width in _LAYOUT_V1[dataset][1]:
        block = data[:, col : col + width]
        out[name] = np.ascontiguousarray(block[:, 0] if width == 1 else block)
        col += width
    return out


# ---------------------------------------------------------------- frames
class FrameArrays(dict):
    """The arrays of a stored frame; ``force`` and ``torque``, when not stored, are computed
    from the contacts on first access (``contact_sums``)."""

    def __missing__(self, key: str) -> np.ndarray:
        if key in FORCE_FIELDS and "fn" in self:
            self["force"], self["torque"] = contact_sums(self)
            return self[key]
        raise KeyError(key)


@dataclass
class FrameData:
    """Arrays of one frame before it is written (see the module docstring for shapes).

    Attributes
    ----------
    index : int
        Frame number in the run, from 0.
    strain : float
        Shear strain of the frame.
    step : int
        LAMMPS timestep of the frame.
    box : Box
        The cell.
    arrays : dict of str to numpy.ndarray
        ``id type radius mass pos image vel omega [force torque] ci cj fn ft branch shift``.
    meta : dict
        Frame data stored as JSON (relaxation steps, convergence, pressure...).
    origin : tuple of float
        The box corner ``(xlo, ylo)`` (σ).
    """

    index: int
    strain: float
    step: int
    box: Box
    arrays: dict[str, np.ndarray]
    meta: dict[str, Any] = field(default_factory=dict)
    origin: tuple[float, float] = (0.0, 0.0)

    def as_frame(self) -> Frame:
        """The frame as a reader would return it (e.g. for its :attr:`Frame.network`)."""
        return Frame(self.index, self.strain, self.step, self.box, FrameArrays(self.arrays),
                     dict(self.meta), self.origin)


@dataclass
class Frame:
    """One stored frame: ``.index``, ``.strain``, ``.box``, ``.network``, ``.meta``.

    ``frame["pos"]`` etc. give the stored arrays; ``.origin`` is the box corner (xlo, ylo).
    ``.kept`` is False for a frame thinned away by ``store_every``: it has the particles'
    constants but no positions or contacts, and ``.rows`` holds the analysis rows computed when
    it was produced (analysis key -> row).

    Attributes
    ----------
    index : int
        Frame number in the run, from 0.
    strain : float
        Shear strain of the frame.
    step : int
        LAMMPS timestep of the frame.
    box : Box
        The cell.
    arrays : dict of str to numpy.ndarray
        The stored arrays (module docstring), as ``frame[name]``.
    meta : dict
        Frame data stored with it (relaxation steps, convergence, pressure...).
    origin : tuple of float
        The box corner ``(xlo, ylo)`` (σ).
    kept : bool
        False for a frame thinned by ``store_every``.
    rows : dict of str to dict
        Analysis rows recorded for a thinned frame, by analysis key.
    forces_stored : bool
        ``force`` and ``torque`` were stored (else computed from the contacts).
    n_particles : int
        Number of particles N.
    """

    index: int
    strain: float
    step: int
    box: Box
    arrays: dict[str, np.ndarray]
    meta: dict[str, Any]
    origin: tuple[float, float] = (0.0, 0.0)
    kept: bool = True
    rows: dict[str, dict] = field(default_factory=dict)
    forces_stored: bool = True

    def __getitem__(self, key: str) -> np.ndarray:
        if not self.kept and key not in _CONSTANT_NAMES:
            raise KeyError(f"frame {self.index} was thinned (store_every): no {key!r} stored")
        return self.arrays[key]

    @property
    def n_particles(self) -> int:
        return int(self.arrays["id"].size)

    @property
    def network(self) -> ContactNetwork:
        """The frame as a :class:`~jamflow.io.network.ContactNetwork`.

        The normal force keeps its sign: a contact whose normal force came out attractive
        (possible only while a damped contact separates fast) has ``fn < 0``; how many there
        are is in ``meta["n_attractive"]``.
        """
        if not self.kept:
            raise ValueError(f"frame {self.index} (strain {self.strain:.6g}) was thinned by "
                             "store_every: its contacts were not kept; its analysis rows are "
                             "in frame.rows")
        a = self.arrays
        fn = a["fn"]
        meta = dict(self.meta)
        meta.update(index=self.index, strain=self.strain, step=self.step)
        meta["n_attractive"] = int(np.count_nonzero(fn < 0))
        return ContactNetwork.from_arrays(
            positions=a["pos"],
            radii=a["radius"],
            box=self.box,
            i=a["ci"],
            j=a["cj"],
            fn=fn,
            ft=a["ft"],
            branch=a["branch"],
            shift=a["shift"],
            masses=a["mass"],
            velocities=a["vel"],
            meta=meta,
        )


_CONSTANT_NAMES = tuple(name for name, _, _ in _LEAN["constants"])


def _json_attr(value: Any) -> Any:
    """HDF5 attributes hold scalars and strings; anything else is stored as JSON text."""
    if isinstance(value, str | int | float | bool | np.integer | np.floating):
        return value
    return json.dumps(value, sort_keys=True)


def _json_number(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not JSON serializable")


def parse_attrs(attrs: h5py.AttributeManager) -> dict[str, Any]:
    """HDF5 attributes as Python values; JSON text (lists, mappings) decoded.

    Parameters
    ----------
    attrs : h5py.AttributeManager
        The attributes of a file, group or dataset.

    Returns
    -------
    dict
        Name -> value (str, int, float, bool, list or dict).
    """
    out: dict[str, Any] = {}
    for k, v in attrs.items():
        if isinstance(v, bytes):
            v = v.decode()
        if isinstance(v, np.generic):
            v = v.item()
        if isinstance(v, str) and v[:1] in "{[":
            try:
                v = json.loads(v)
            except json.JSONDecodeError:
                pass
        out[k] = v
    return out


def _frame_layout() -> str:
    return json.dumps({name: [c for _, cols, _ in parts for c in cols]
                       for name, parts in _LEAN.items()})


class RunWriter:
    """Append-only writer of a run file. Use :meth:`create` or :meth:`open_append`.

    Parameters
    ----------
    h5 : h5py.File
        The open file (writable).
    """

    def __init__(self, h5: h5py.File):
        self.h5 = h5
        self.version = int(h5.attrs.get("format_version", 1))
        self.store_forces = self.version == 1 or bool(h5.attrs.get("store_forces", False))
        self._constants: dict[str, np.ndarray] | None = None  # the run's, once written

    @classmethod
    def create(cls, path: str | Path, attrs: dict[str, Any], store_forces: bool = False
               ) -> RunWriter:
        """A new run file, with no frames.

        Parameters
        ----------
        path : str or Path
            Where to create it (replaced if it exists).
        attrs : dict
            Run attributes; values other than scalars and strings are stored as JSON.
        store_forces : bool
            Keep LAMMPS's per-atom ``force`` and ``torque`` in every frame (otherwise they are
            recomputed from the contacts on load).

        Returns
        -------
        RunWriter
            The writer, a context manager.

        Raises
        ------
        ValueError
            If the file cannot be created.
        """
        # HDF5 1.8's object formats (compact groups) halve the per-frame overhead against the
        # default; not 1.10's, whose superblock marks a killed writer's file as still open
        # for writing (unreadable without h5clear), which would break resuming a killed run
        try:
            h5 = h5py.File(path, "w", libver=("v108", "v108"))
        except OSError as exc:  # e.g. held open by a process that is not jamflow
            raise ValueError(f"run file {path} cannot be created: {exc}") from None
        h5.attrs["format"] = FORMAT
        h5.attrs["format_version"] = FORMAT_VERSION
        h5.attrs["frame_layout"] = _frame_layout()
        h5.attrs["n_frames"] = 0
        h5.attrs["status"] = "running"
        h5.attrs["store_forces"] = bool(store_forces)
        for k, v in attrs.items():
            h5.attrs[k] = _json_attr(v)
        h5.create_group("frames")
        h5.flush()
        return cls(h5)

    @classmethod
    def open_append(cls, path: str | Path) -> RunWriter:
        """Open an existing run file to append frames (resume).

        Parameters
        ----------
        path : str or Path
            The run file.

        Returns
        -------
        RunWriter
            The writer.

        Raises
        ------
        RunLocked
            If another process writes the file.
        ValueError
            If the file cannot be opened or is not a jamflow run file.
        """
        path = Path(path)
        try:
            h5 = h5py.File(path, "r+", libver=("v108", "v108"))
        except OSError as exc:
            holder = lock_holder(path)
            if holder is not None or "unable to lock file" in str(exc):
                raise RunLocked(f"{path} is being written by another process "
                                f"({holder or 'pid unknown'})") from None
            raise ValueError(f"run file {path} cannot be opened for appending: {exc}") from None
        if h5.attrs.get("format") != FORMAT:
            h5.close()
            raise ValueError(f"{path} is not a jamflow run file (no format={FORMAT!r} attribute)")
        return cls(h5)

    @property
    def n_frames(self) -> int:
        """Frames written so far (the next frame's index)."""
        return int(self.h5.attrs["n_frames"])

    @property
    def attrs(self) -> dict[str, Any]:
        """The run attributes as a reader sees them (``attrs`` of :class:`RunReader`)."""
        return parse_attrs(self.h5.attrs)

    def set_attrs(self, **attrs: Any) -> None:
        """Set run attributes and flush.

        Parameters
        ----------
        **attrs
            Name -> value; values other than scalars and strings are stored as JSON.
        """
        for k, v in attrs.items():
            self.h5.attrs[k] = _json_attr(v)
        self.h5.flush()

    def append(self, frame: FrameData, keep_arrays: bool = True,
               rows: dict[str, dict] | None = None) -> None:
        """Write ``frame`` as frame number ``n_frames``; then count it and flush.

        Parameters
        ----------
        frame : FrameData
            The frame; ``frame.index`` must equal :attr:`n_frames`.
        keep_arrays : bool
            False thins the frame: only its strain, step, box, meta and ``rows`` are stored.
        rows : dict of str to dict, optional
            Analysis rows computed for the frame, by analysis key.

        Raises
        ------
        ValueError
            If the index is not the next one, an array is missing, or a version 1 file is
            thinned.
        """
        k = self.n_frames
        if frame.index != k:
            raise ValueError(f"frame index {frame.index} appended where frame {k} is due")
        needed = PARTICLE_FIELDS + CONTACT_FIELDS
        if self.version > 1 and not self.store_forces:
            needed = tuple(f for f in needed if f not in FORCE_FIELDS)
        missing = [f for f in needed if f not in frame.arrays]
        if missing:
            raise ValueError(f"frame {k}: missing arrays {', '.join(missing)}")
        if self.version == 1 and not keep_arrays:
            raise ValueError("thinning (store_every) needs a run file of format_version >= 2")
        frames = self.h5["frames"]
        name = f"{k:06d}"
        if name in frames:  # debris of an interrupted write: never counted, so replace it
            del frames[name]
        g = frames.create_group(name)
        if self.version == 1:
            for dataset in _LAYOUT_V1:
                g.create_dataset(dataset, data=_pack_v1(frame.arrays, dataset))
        else:
            self._write_lean(g, frame.arrays, keep_arrays)
        g.attrs["index"] = k
        g.attrs["strain"] = float(frame.strain)
        g.attrs["step"] = int(frame.step)
        g.attrs["box"] = np.array([frame.box.Lx, frame.box.Ly, frame.box.xy, *frame.origin])
        g.attrs["meta"] = json.dumps(frame.meta, sort_keys=True)
        if rows:
            # column order kept (it is the table's); numpy scalars as Python numbers
            g.attrs["rows"] = json.dumps(rows, default=_json_number)
        self.h5.flush()
        # only now does the frame count
        self.h5.attrs["n_frames"] = k + 1
        self.h5.flush()

    def _write_lean(self, g: h5py.Group, arrays: dict[str, np.ndarray], keep: bool) -> None:
        n = int(np.asarray(arrays["id"]).size)
        if self._constants is None and "particles" in self.h5:
            self._constants = _lean_unpack(self.h5["particles"][()], "constants")
        if self._constants is None:
            self.h5.create_dataset("particles", data=_lean_pack("constants", arrays, n))
            self._constants = _lean_unpack(self.h5["particles"][()], "constants")
        elif not all(np.array_equal(self._constants[name], arrays[name])
                     for name in _CONSTANT_NAMES):
            g.create_dataset("constants", data=_lean_pack("constants", arrays, n))
        g.attrs["kept"] = int(keep)
        if not keep:
            return
        g.create_dataset("particles", data=_lean_pack("particles", arrays, n))
        g.create_dataset("contacts", data=_lean_pack("contacts", arrays, n))
        if self.store_forces and all(f in arrays for f in FORCE_FIELDS):
            g.create_dataset("forces", data=_lean_pack("forces", arrays, n))

    def close(self) -> None:
        if self.h5.id.valid:
            self.h5.close()

    def __enter__(self) -> RunWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class RunReader:
    """Read access to a run file; see :func:`open_run`.

    A context manager; ``len(run)`` frames, iterated in order, ``run.frame(k)`` one of them.

    Parameters
    ----------
    path : str or Path
        The run file.

    Attributes
    ----------
    path : Path
        The run file.
    attrs : dict
        The run attributes (parameter set, protocol, rate, seed, status, versions...).
    version : int
        ``format_version`` of the file.
    n_frames : int
        Frames stored.
    complete : bool
        The run reached its target strain.
    strains : (n_frames,) float
        Strain of every frame.
    kept : (n_frames,) bool
        Whether each frame kept its arrays.

    Raises
    ------
    FileNotFoundError
        If there is no file at ``path``.
    RunLocked
        If another process is writing it.
    ValueError
        If it is not a readable jamflow run file, or of a newer format version.

    Examples
    --------
    >>> from jamflow.analysis.synthetic import write_lattice_run
    >>> path = write_lattice_run("run.h5", n_frames=3)
    >>> with RunReader(path) as run:
    ...     len(run), run.attrs["protocol"], run.strains.tolist()
    ...     frame = run.frame(-1)
    (3, 'quasistatic', [0.0, 0.01, 0.02])
    >>> frame.index, frame.network.n_particles, frame.network.n_contacts
    (2, 36, 108)
    """

    def __init__(self, path: str | Path):
        self.path = Path(path)
        if not self.path.exists():
            raise FileNotFoundError(f"run file {self.path} does not exist")
        try:
            self.h5 = h5py.File(self.path, "r")
        except OSError as exc:
            holder = lock_holder(self.path)
            if holder is not None or "unable to lock file" in str(exc):
                raise RunLocked(f"{self.path} is being written by another process "
                                f"({holder or 'pid unknown'}); read it once that run has "
                                "finished") from None
            raise ValueError(f"{self.path} is not a readable HDF5 file: {exc}") from None
        if self.h5.attrs.get("format") != FORMAT:
            self.h5.close()
            raise ValueError(f"{self.path} is not a jamflow run file")
        self.attrs: dict[str, Any] = parse_attrs(self.h5.attrs)
        self._n = int(self.attrs.get("n_frames", 0))
        self.version = int(self.attrs.get("format_version", 1))
        if self.version > FORMAT_VERSION:
            self.h5.close()
            raise ValueError(f"{self.path} has format_version {self.version}; this jamflow "
                             f"reads up to {FORMAT_VERSION} (update jamflow)")
        self._constants: dict[str, np.ndarray] | None = None

    @property
    def n_frames(self) -> int:
        return self._n

    @property
    def complete(self) -> bool:
        """True when the run reached its target strain (``status == "complete"``)."""
        return self.attrs.get("status") == "complete"

    @property
    def strains(self) -> np.ndarray:
        """Strain of every frame, (n_frames,)."""
        return np.array([self.h5["frames"][f"{k:06d}"].attrs["strain"] for k in range(self._n)])

    @property
    def kept(self) -> np.ndarray:
        """Whether each frame kept its arrays (False: thinned by store_every), (n_frames,)."""
        return np.array([bool(self.h5["frames"][f"{k:06d}"].attrs.get("kept", 1))
                         for k in range(self._n)], dtype=bool)

    def __len__(self) -> int:
        return self._n

    def _run_constants(self) -> dict[str, np.ndarray]:
        if self._constants is None:
            self._constants = _lean_unpack(self.h5["particles"][()], "constants")
        return self._constants

    def frame(self, k: int) -> Frame:
        """Frame ``k``.

        Parameters
        ----------
        k : int
            Frame number, ``0 <= k < n_frames``; negative counts from the end.

        Returns
        -------
        Frame
            The frame's arrays, box, strain and meta.

        Raises
        ------
        IndexError
            If ``k`` is out of range.
        """
        if k < 0:
            k += self._n
        if not 0 <= k < self._n:
            raise IndexError(f"{self.path}: frame {k} out of range (run has {self._n} frames)")
        g = self.h5["frames"][f"{k:06d}"]
        arrays = FrameArrays()
        kept, forces_stored = True, True
        if self.version == 1:
            for dataset in _LAYOUT_V1:
                arrays.update(_unpack_v1(g[dataset][()], dataset))
        else:
            arrays.update(_lean_unpack(g["constants"][()], "constants") if "constants" in g
                          else self._run_constants())
            kept = bool(g.attrs.get("kept", 1))
            if kept:
                arrays.update(_lean_unpack(g["particles"][()], "particles"))
                arrays.update(_lean_unpack(g["contacts"][()], "contacts"))
                forces_stored = "forces" in g
                if forces_stored:
                    arrays.update(_lean_unpack(g["forces"][()], "forces"))
        lx, ly, xy, xlo, ylo = (float(v) for v in g.attrs["box"])
        box = Box(lx, ly, xy)
        meta = json.loads(g.attrs["meta"])
        rows = json.loads(g.attrs["rows"]) if "rows" in g.attrs else {}
        return Frame(int(g.attrs["index"]), float(g.attrs["strain"]), int(g.attrs["step"]), box,
                     arrays, meta, (xlo, ylo), kept=kept, rows=rows,
                     forces_stored=forces_stored and kept)

    def __iter__(self) -> Iterator[Frame]:
        for k in range(self._n):
            yield self.frame(k)

    def close(self) -> None:
        if self.h5.id.valid:
            self.h5.close()

    def __enter__(self) -> RunReader:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def open_run(path: str | Path) -> RunReader:
    """Open a run file for reading (a context manager; iterate it for its frames).

    Parameters
    ----------
    path : str or Path
        The run file.

    Returns
    -------
    RunReader
        The reader (errors: :class:`RunReader`).

    Examples
    --------
    >>> from jamflow.analysis.synthetic import write_lattice_run
    >>> path = write_lattice_run("run.h5", n_frames=2)
    >>> with open_run(path) as run:
    ...     for frame in run:
    ...         print(frame.index, frame.strain, frame.network.n_contacts, frame.kept)
    0 0.0 108 True
    1 0.01 108 True
    """
    return RunReader(path)


def load_frame(path: str | Path, k: int) -> ContactNetwork:
    """Frame ``k`` of the run file at ``path`` as a :class:`~jamflow.io.network.ContactNetwork`.

    Parameters
    ----------
    path : str or Path
        The run file.
    k : int
        Frame number; negative counts from the end.

    Returns
    -------
    ContactNetwork
        The frame's network.

    Raises
    ------
    IndexError
        If ``k`` is out of range.
    ValueError
        If the frame was thinned (no contacts stored).
    """
    with open_run(path) as run:
        return run.frame(k).network
