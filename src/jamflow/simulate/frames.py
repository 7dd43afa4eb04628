"""The third stage of a run: its frames, collected while LAMMPS runs, and how they are stored.

LAMMPS prints a ``FRAME`` line into ``frames.txt`` once a frame's dumps and restart file are
complete (:func:`read_markers`). :class:`FrameCollector` follows these lines: each complete
frame is read from its dumps, checked for force balance (:func:`read_frame`) and stored in
the run file (:class:`FrameStore`); then its dumps and the older restart files are deleted.

How frames are stored: with ``store_every = k`` a run keeps the particles and contacts of
frames 0, k, 2k, ... and of its last frame; every other frame keeps its strain, step, box and
LAMMPS numbers (the frame meta) and the per-frame analysis rows of the requested analysis
variants, computed here while the frame is produced, by the code ``jamflow analyze`` runs
(:func:`jamflow.analysis.run.thinned_rows`). ``jamflow analyze`` then reads those rows for the
thinned frames and analyses the kept ones, so its table covers every frame and equals the
table of the unthinned run.

Why rows written as the frame is produced, and not a whole analysis in the simulate job: the
rows are committed with their frame in the run file (one flush), so a killed run keeps them
and a resumed run goes on from there; the analyze jobs, their directories, the aggregation
and the figures stay as they are; and the kept frames can still be re-analysed with new
settings. The price: a thinned frame has rows only for the variants given when it was produced
(in a campaign, the entry's analysis variants; changing them reruns the simulation, as a
changed parameter does), and the analysis of thinned frames runs in the simulate job.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from jamflow.analysis.run import thinned_rows
from jamflow.io.dumps import build_frame, read_dump
from jamflow.io.forcebalance import balance_meta
from jamflow.io.runfile import FrameData, RunWriter
from jamflow.params import QS_TOL_REL, ParameterSet
from jamflow.simulate.plan import Plan, RunPlan, check_storage, restart_tag

MARKER_FIELDS = ("index", "step", "strain", "relax_steps", "converged", "fmax", "tmax", "ke",
                 "press", "pxx", "pyy", "pxy", "pxx_virial", "pyy_virial", "pxy_virial")
#: printed after MARKER_FIELDS by quasi-static frames only: the relaxation's time (steps x dt)
QS_MARKER_FIELDS = ("relax_time",)


def read_markers(path: Path) -> dict[int, dict[str, Any]]:
    """Complete ``FRAME`` lines of ``frames.txt`` by frame index (the last one of an index wins).

    Parameters
    ----------
    path : Path
        ``frames.txt`` of the work directory.

    Returns
    -------
    dict of int to dict
        Frame index -> the marker's numbers.
    """
    out: dict[int, dict[str, Any]] = {}
    if not path.exists():
        return out
    text = path.read_text()
    for line in text.splitlines(keepends=True):
        if not line.endswith("\n") or not line.startswith("FRAME "):
            continue
        parts = line.split()[1:]
        if len(parts) == len(MARKER_FIELDS):
            names = MARKER_FIELDS
        elif len(parts) == len(MARKER_FIELDS) + len(QS_MARKER_FIELDS):
            names = MARKER_FIELDS + QS_MARKER_FIELDS
        else:
            continue
        rec: dict[str, Any] = {}
        for key, val in zip(names, parts, strict=True):
            rec[key] = float(val)
        for key in ("index", "step", "relax_steps"):
            rec[key] = int(round(rec[key]))
        rec["converged"] = bool(rec["converged"])
        out[rec["index"]] = rec
    return out


class FrameCollector:
    """Follows ``frames.txt`` (LAMMPS's frame markers) and stores each complete frame.

    :meth:`collect` is called while LAMMPS runs (``finished=False``) and once after it stopped
    (``finished=True``); ``next_frame`` is the first frame not yet stored, and
    ``unbalanced`` lists the quasi-static frames that are not in force balance.

    Parameters
    ----------
    run : RunPlan
        The plan.
    writer : RunWriter
        The open run file.
    first_frame : int
        The first frame LAMMPS writes.
    progress : bool
        Show a progress bar.
    keep_files : bool
        Keep the dumps and restart files of stored frames.

    Attributes
    ----------
    next_frame : int
        The first frame not yet stored.
    unbalanced : list of int
        The quasi-static frames stored that are not in force balance.
    complete : bool
        Every frame of the plan is stored.
    """

    def __init__(self, run: RunPlan, writer: RunWriter, first_frame: int,
                 progress: bool = True, keep_files: bool = False):
        self.run = run
        self.store = FrameStore(writer, run.frames.n_frames, run.store_every,
                                run.row_analyses, run.store_forces)
        self.next_frame = first_frame
        self.unbalanced: list[int] = []
        self.progress = progress
        self.keep_files = keep_files
        self._t0 = time.monotonic()
        self._last_report = 0.0

    @property
    def complete(self) -> bool:
        return self.next_frame == self.run.frames.n_frames

    def collect(self, finished: bool) -> None:
        """Store every frame whose marker, dumps and restart file are complete.

        Parameters
        ----------
        finished : bool
            LAMMPS has stopped (the last frames are complete or never will be).
        """
        plan, workdir = self.run.frames, self.run.workdir
        markers = read_markers(workdir / "frames.txt")
        while self.next_frame < plan.n_frames:
            k = self.next_frame
            if k not in markers:
                break
            # finite rate: frame k's dumps and restart are complete once the marker of frame
            # k+1 is printed (it comes first in a step) or LAMMPS has exited cleanly
            if plan.protocol == "finite_rate" and not finished and (k + 1) not in markers:
                break
            marker = markers[k]
            tag = plan.frame_tag(k, marker["step"])
            frame = read_frame(workdir, tag, k, marker, self.run.params,
                               plan.rate * self.run.params.dt)
            if plan.protocol == "quasistatic" and not frame.meta["force_balanced"]:
                self.unbalanced.append(k)
            self.store(frame)
            if not self.keep_files:
                for kind in ("atoms", "contacts"):
                    (workdir / "frames" / f"{kind}.{tag}.dump").unlink(missing_ok=True)
                _drop_old_restarts(workdir, plan, keep=tag)
            self.next_frame = k + 1
            self._report(k, marker, frame)

    def _report(self, k: int, marker: dict[str, Any], frame: FrameData) -> None:
        plan = self.run.frames
        now = time.monotonic()
        if not self.progress or not (now - self._last_report > 1.0 or k + 1 == plan.n_frames
                                     or plan.protocol == "quasistatic"):
            return
        self._last_report = now
        extra = ""
        if plan.protocol == "quasistatic":
            extra = (f", relaxed in {marker['relax_steps']} steps, max|F| "
                     f"{frame.meta['fmax_contacts']:.2g} max|T| "
                     f"{frame.meta['tmax_contacts']:.2g}"
                     f"{'' if frame.meta['force_balanced'] else ' (NOT force-balanced)'}")
        print(f"[{self.run.label}] frame {k + 1}/{plan.n_frames} strain {marker['strain']:.6g}"
              f"{extra}, {now - self._t0:.1f} s", file=sys.stderr, flush=True)


def read_frame(workdir: Path, tag: str, k: int, marker: dict[str, Any],
               ps: ParameterSet, strain_per_step: float = 0.0) -> FrameData:
    """Frame k from its dumps, with the marker's numbers and the force balance in its meta
    (``strain_per_step``: the box strain of one MD step, rate * dt; 0 at rest).

    Parameters
    ----------
    workdir : Path
        The LAMMPS work directory.
    tag : str
        The frame's file tag (:meth:`Plan.frame_tag <jamflow.simulate.plan.Plan.frame_tag>`).
    k : int
        Frame number.
    marker : dict
        Its marker from ``frames.txt``.
    ps : ParameterSet
        The run's parameter set.
    strain_per_step : float
        Box strain of one MD step.

    Returns
    -------
    FrameData
        The frame.
    """
    atoms = next(read_dump(workdir / "frames" / f"atoms.{tag}.dump"))
    contacts = next(read_dump(workdir / "frames" / f"contacts.{tag}.dump"))
    meta = {key: val for key, val in marker.items() if key not in ("index", "strain")}
    frame = build_frame(atoms, contacts, k, marker["strain"], rho=ps.rho, meta=meta,
                        strain_per_step=strain_per_step)
    frame.meta["n_contacts"] = int(frame.arrays["ci"].size)
    # the second, independent check: residuals recomputed from the stored contacts; a
    # quasi-static relaxation that LAMMPS did not see converge (it hit its step cap) is not
    # balanced, whatever the recomputed residuals say
    frame.meta.update(balance_meta(frame.arrays, ps.qs_tol, ps.qs_tol_rel))
    if marker.get("converged") is not None and float(marker["converged"]) < 0.5 \
            and marker.get("relax_time") is not None:
        frame.meta["force_balanced"] = False
    return frame


def _drop_old_restarts(workdir: Path, plan: Plan, keep: str) -> None:
    """Delete restart files of frames before ``keep`` (the newest committed frame)."""
    for p in (workdir / "restarts").glob("frame.*.restart"):
        tag = restart_tag(p)
        if tag.isdigit() and int(tag) < int(keep):
            p.unlink(missing_ok=True)


class FrameStore:
    """Appends a run's frames, keeping the arrays of every ``store_every``-th frame and the last.

    ``row_analyses`` are ``jamflow analyze`` option strings (see
    :func:`~jamflow.simulate.plan.check_storage`);
    thinned frames keep one row per string. ``store_forces`` keeps LAMMPS's per-atom force and
    torque in the kept frames (otherwise they are recomputed from the contacts on load).

    Parameters
    ----------
    writer : RunWriter
        The open run file.
    n_frames : int
        Frames the run will have (the last is always kept).
    store_every : int
        Keep the arrays of every ``store_every``-th frame.
    row_analyses : sequence of str
        ``jamflow analyze`` option strings whose rows thinned frames keep.
    store_forces : bool
        Keep per-atom forces and torques.

    Raises
    ------
    ValueError
        As :func:`~jamflow.simulate.plan.check_storage`.
    """

    def __init__(self, writer: RunWriter, n_frames: int, store_every: int = 1,
                 row_analyses: Sequence[str] = (), store_forces: bool = False):
        self.variants = check_storage(store_every, row_analyses)
        self.writer = writer
        self.last = n_frames - 1
        self.store_every = store_every
        writer.store_forces = bool(store_forces) or writer.version == 1
        writer.set_attrs(store_every=store_every, row_analyses=list(row_analyses),
                         store_forces=writer.store_forces)
        self.attrs = writer.attrs

    def keeps(self, k: int) -> bool:
        """Whether frame ``k`` keeps its particles and contacts.

        Parameters
        ----------
        k : int
            Frame number.

        Returns
        -------
        bool
            Frame ``k`` keeps its arrays.
        """
        return k % self.store_every == 0 or k >= self.last

    def __call__(self, frame: FrameData) -> None:
        if self.keeps(frame.index):
            self.writer.append(frame)
            return
        if "fmax_contacts" not in frame.meta:
            # the force-balance residuals come from the contacts, which are not kept: record
            # them as the analysis would recompute them (jamflow.analysis.run.relaxation_columns)
            params = self.attrs.get("params") or {}
            frame.meta.update(balance_meta(frame.arrays, float(params.get("qs_tol", 1e-9)),
                                           float(params.get("qs_tol_rel", QS_TOL_REL))))
        rows = thinned_rows(frame.as_frame(), self.attrs, self.variants)
        self.writer.append(frame, keep_arrays=False, rows=rows)
