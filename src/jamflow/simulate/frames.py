"""Collecting frames while LAMMPS runs: each complete frame, read from its dumps, checked for
force balance and stored in the run file, then its dumps and older restart files deleted."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

from jamflow.io.dumps import build_frame, read_dump
from jamflow.io.forcebalance import balance_meta
from jamflow.io.runfile import FrameData, RunWriter
from jamflow.params import ParameterSet
from jamflow.simulate.plan import RunPlan
from jamflow.simulate.resume import _drop_old_restarts, read_markers
from jamflow.thinning import FrameStore


class FrameCollector:
    """Follows ``frames.txt`` (LAMMPS's frame markers) and stores each complete frame.

    :meth:`collect` is called while LAMMPS runs (``finished=False``) and once after it stopped
    (``finished=True``); ``next_frame`` is the first frame not yet stored, and
    ``unbalanced`` lists the quasi-static frames that are not in force balance.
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
        """Store every frame whose marker, dumps and restart file are complete."""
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
    (``strain_per_step``: the box strain of one MD step, rate * dt; 0 at rest)."""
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
