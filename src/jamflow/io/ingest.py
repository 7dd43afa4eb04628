"""``jamflow ingest``: a user's own LAMMPS dumps -> the per-run HDF5 format.

Input: per-atom ``dump custom`` file(s) and contact ``dump local`` file(s) (one or many snapshots
per file, file names may be globs). Snapshots are paired by timestep. The expected columns are
listed in :mod:`jamflow.io.dumps`; a missing column is an error that names it.

The strain of each frame is ``rate * dt * (step - first step)`` when ``strain_rate`` and ``dt``
are given, and otherwise the box tilt ``xy / Ly`` with LAMMPS's flips undone
(:func:`jamflow.io.dumps.unwrap_strain`).
"""

from __future__ import annotations

import glob
import sys
from pathlib import Path
from typing import Any

import numpy as np

from jamflow import __version__
from jamflow.io.dumps import DumpBlock, DumpError, build_frame, read_dump, unwrap_strain
from jamflow.io.runfile import RunWriter
from jamflow.io.runlock import WriterLock
from jamflow.params import ParameterSet


def expand(patterns: list[str] | str) -> list[Path]:
    """Files named by paths or glob patterns, in natural order (``2`` before ``10``).

    Parameters
    ----------
    patterns : str, Path or list of str
        Paths or glob patterns.

    Returns
    -------
    list of Path
        The files, pattern by pattern.

    Raises
    ------
    FileNotFoundError
        If a pattern matches nothing (the message names it).
    """
    if isinstance(patterns, str | Path):
        patterns = [str(patterns)]
    files: list[Path] = []
    for pat in patterns:
        hits = sorted(glob.glob(str(pat)), key=_natural_key)
        if not hits:
            raise FileNotFoundError(f"no file matches {pat!r}")
        files += [Path(h) for h in hits]
    return files


def _natural_key(name: str):
    import re

    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name)]


def _by_timestep(files: list[Path]) -> dict[int, DumpBlock]:
    out: dict[int, DumpBlock] = {}
    for f in files:
        for block in read_dump(f):
            if block.timestep in out:
                raise ValueError(f"timestep {block.timestep} appears twice "
                                 f"({out[block.timestep].path} and {f})")
            out[block.timestep] = block
    return out


def ingest(
    atom_files: list[str] | str,
    contact_files: list[str] | str,
    out: str | Path,
    params: ParameterSet | None = None,
    rho: float | None = None,
    strain_rate: float | None = None,
    dt: float | None = None,
    colmap: dict[str, str] | None = None,
    input_file: str | Path | None = None,
    overwrite: bool = False,
    progress: bool = True,
    store_forces: bool = False,
) -> Path:
    r"""Convert the dumps into a run file at ``out``; return its path.

    Parameters
    ----------
    atom_files : str or list of str
        Per-atom ``dump custom`` files or glob patterns (columns: :mod:`jamflow.io.dumps`).
    contact_files : str or list of str
        Contact ``dump local`` files or glob patterns, one snapshot per per-atom timestep.
    out : str or Path
        The run file to write.
    params : ParameterSet, optional
        The parameters of the simulation, stored with the run (its ``rho`` is the default
        density).
    rho : float, optional
        Mass density for disks without a ``mass`` column (mass ``rho pi r^2``); default
        ``params.rho``, or 1.
    strain_rate : float, optional
        Shear rate (1/τ); with ``dt`` the strain is ``strain_rate * dt * (step - first
        step)``, else the box tilt with LAMMPS's flips undone.
    dt : float, optional
        MD timestep (τ), with ``strain_rate``.
    colmap : dict of str to str, optional
        Column name in the dumps -> the expected name (``{"c_pp[1]": "id1"}``).
    input_file : str or Path, optional
        The LAMMPS input script, stored as text with the run.
    overwrite : bool
        Replace an existing ``out``.
    progress : bool
        Show a progress bar.
    store_forces : bool
        Keep the dumps' per-atom forces and torques; otherwise the run file recomputes them
        from the contacts on load (:mod:`jamflow.io.runfile`).

    Returns
    -------
    Path
        ``out``.

    Raises
    ------
    ValueError
        If ``out`` exists without ``overwrite``, only one of ``strain_rate`` and ``dt`` is
        given, the dumps hold no snapshot, or a timestep lacks one of its two dumps.
    jamflow.io.dumps.DumpError
        If a dump cannot be read (a missing column, a bad line); the message names the file
        and line.
    FileNotFoundError
        If a file pattern matches nothing.

    Examples
    --------
    Two snapshots of two touching disks in a 4 x 4 box, the second with a tilt of 0.04:

    >>> from pathlib import Path
    >>> from jamflow.io.runfile import open_run
    >>> def snapshots(head, rows):
    ...     item = "ATOMS" if head.startswith("ATOMS") else "ENTRIES"
    ...     return "".join(
    ...         f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF {item}\n{len(rows)}\n"
    ...         f"ITEM: BOX BOUNDS xy xz yz pp pp pp\n0 4 {xy}\n0 4 0\n-0.5 0.5 0\n"
    ...         f"ITEM: {head}\n" + "".join(r + "\n" for r in rows)
    ...         for step, xy in ((0, 0.0), (100, 0.04)))
    >>> _ = Path("atoms.dump").write_text(snapshots(
    ...     "ATOMS id type radius x y ix iy", ["1 1 0.5 1.0 2.0 0 0", "2 1 0.5 1.95 2.0 0 0"]))
    >>> _ = Path("contacts.dump").write_text(snapshots(
    ...     "ENTRIES id1 id2 fnx fny ftx fty dx dy", ["1 2 -0.05 0 0 0.01 -0.95 0"]))
    >>> path = ingest("atoms.dump", "contacts.dump", "ingested.h5", progress=False)
    >>> with open_run(path) as run:
    ...     len(run), run.attrs["protocol"], run.strains.tolist()
    ...     net = run.frame(1).network
    (2, 'ingested', [0.0, 0.01])
    >>> net.n_contacts, net.fn.tolist(), net.ft.tolist()
    (1, [0.05], [[0.0, 0.01]])
    """
    out = Path(out)
    if out.exists() and not overwrite:
        raise ValueError(f"{out} exists (pass overwrite=True / --overwrite to replace it)")
    if (strain_rate is None) != (dt is None):
        raise ValueError("give both strain_rate and dt, or neither (then the tilt is used)")
    if rho is None:
        rho = params.rho if params is not None else 1.0
    with WriterLock(out, purpose="jamflow ingest"):
        return _ingest(atom_files, contact_files, out, params, rho, strain_rate, dt, colmap,
                       input_file, progress, store_forces)


def _unpaired(have: dict[int, DumpBlock], other: dict[int, DumpBlock], have_kind: str,
              other_kind: str) -> None:
    missing = [s for s in sorted(have) if s not in other]
    if missing:
        shown = ", ".join(f"{s} ({have[s].path})" for s in missing[:5])
        more = f" and {len(missing) - 5} more" if len(missing) > 5 else ""
        raise ValueError(f"timestep(s) {shown}{more} of the {have_kind} dumps have no "
                         f"{other_kind} snapshot: every timestep needs both dumps (a frame "
                         "left out would jump in strain); add the missing dump, or leave "
                         "that timestep out of both")


def _ingest(atom_files, contact_files, out: Path, params, rho, strain_rate, dt, colmap,
            input_file, progress, store_forces) -> Path:
    atoms = _by_timestep(expand(atom_files))
    contacts = _by_timestep(expand(contact_files))
    if not atoms:
        raise ValueError("the per-atom dumps hold no snapshot")
    _unpaired(atoms, contacts, "per-atom", "contact (local)")
    _unpaired(contacts, atoms, "contact (local)", "per-atom")
    steps = sorted(atoms)
    if strain_rate is not None:
        strains = strain_rate * dt * (np.array(steps, dtype=float) - steps[0])
        how = f"strain_rate * dt * (step - {steps[0]}) with rate {strain_rate!r}, dt {dt!r}"
    else:
        boxes = [atoms[s].box for s in steps]
        strains = unwrap_strain(np.array([b.xy for b in boxes]), np.array([b.Lx for b in boxes]),
                                np.array([b.Ly for b in boxes]))
        how = "box tilt xy/Ly with flips undone"
    input_text = Path(input_file).read_text() if input_file else ""
    attrs: dict[str, Any] = {
        "params": params.to_dict() if params is not None else {},
        "set_name": params.name if params is not None else "",
        "protocol": "ingested",
        "rate": float(strain_rate or 0.0),
        "seed": -1,
        "strain_max": float(strains[-1]),
        "frame_interval": float(np.diff(strains).mean()) if len(steps) > 1 else 0.0,
        "frame_steps": 0,
        "n_frames_target": len(steps),
        "strain_from": how,
        "sources": [str(p) for p in expand(atom_files) + expand(contact_files)],
        "preparation": {"method": "unknown (ingested from LAMMPS dumps)"},
        "jamflow_version": __version__,
        "lammps_version": "unknown (ingested)",
        "lammps_input": input_text,
        "lammps_resume_inputs": [],
    }
    tmp = out.with_name(out.name + ".partial")
    with RunWriter.create(tmp, attrs, store_forces=store_forces) as writer:
        for k, step in enumerate(steps):
            try:
                frame = build_frame(atoms[step], contacts[step], k, strains[k], rho=rho,
                                    colmap=colmap, meta={"step": step})
            except DumpError as exc:
                raise DumpError(f"frame {k} (timestep {step}): {exc}") from None
            a = frame.arrays
            # no LAMMPS pressure in a dump: store the contact virial, -(1/A) sum b_a f_b
            fvec = -a["fn"][:, None] * _unit(a["branch"]) + a["ft"]
            w = np.einsum("ca,cb->ab", a["branch"], fvec) / frame.box.area
            frame.meta.update(pxx_virial=-w[0, 0], pyy_virial=-w[1, 1], pxy_virial=-w[0, 1],
                              pressure_source="contacts", relax_steps=-1, converged=None,
                              n_contacts=int(a["ci"].size))
            writer.append(frame)
            if progress:
                print(f"[{out}] frame {k + 1}/{len(steps)} step {step}", file=sys.stderr)
        writer.set_attrs(status="complete")
    tmp.replace(out)  # only a finished conversion carries the requested name
    return out


def _unit(v: np.ndarray) -> np.ndarray:
    d = np.linalg.norm(v, axis=1)
    return v / np.where(d > 0, d, 1.0)[:, None]
