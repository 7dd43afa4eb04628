"""The last stage of a run: the run file says how it ended -- complete, failed or interrupted.

:func:`finish_run` is called once LAMMPS has stopped. When it exited cleanly the run file gets
the versions and the preparation's result, then ``complete`` (with the quasi-static frames not
in force balance reported), or ``failed`` if LAMMPS wrote fewer frames than planned. When it
failed or was interrupted (``stopped_by``), every frame that did complete is kept and the run
file says why it is not complete.
"""

from __future__ import annotations

import sys

from jamflow.simulate.frames import FrameCollector
from jamflow.simulate.plan import RunPlan
from jamflow.simulate.process import SimulationError, lammps_version
from jamflow.simulate.start import Start


def finish_run(run: RunPlan, start: Start, frames: FrameCollector,
               stopped_by: BaseException | None = None) -> None:
    """Close the run file with its status once LAMMPS has stopped.

    ``stopped_by``: the exception that stopped LAMMPS (a :class:`SimulationError`, a failed
    frame, Ctrl-C), or None when it exited cleanly; a clean exit with fewer frames than
    planned raises :class:`SimulationError`.

    Parameters
    ----------
    run : RunPlan
        The plan.
    start : Start
        The started run.
    frames : FrameCollector
        Its frame collector.
    stopped_by : BaseException, optional
        What stopped LAMMPS.

    Raises
    ------
    SimulationError
        If LAMMPS exited cleanly before the last frame.
    """
    writer = start.writer
    if stopped_by is not None:
        if isinstance(stopped_by, SimulationError):
            frames.collect(finished=False)
            status, error = "failed", str(stopped_by)
        else:
            # e.g. a dump that cannot be read, or Ctrl-C: the stored frames stay valid
            status = "interrupted" if isinstance(stopped_by, KeyboardInterrupt) else "failed"
            error = f"{type(stopped_by).__name__}: {stopped_by}"
        writer.set_attrs(status=status, error=error)
        writer.close()
        return
    writer.set_attrs(lammps_version=lammps_version(run.workdir))
    prepared = run.workdir / "prepared.txt"
    if start.first_frame == 0 and prepared.exists():
        # e.g. "PREPARED energy 1e-17 fnorm 3e-9 press 1e-9": the state the shear starts from
        words = prepared.read_text().split()
        info = dict(zip(words[1::2], map(float, words[2::2]), strict=False))
        writer.set_attrs(preparation_result=info)
    if not frames.complete:
        writer.set_attrs(status="failed", error=f"LAMMPS finished after {frames.next_frame} "
                         f"of {run.frames.n_frames} frames")
        writer.close()
        raise SimulationError(f"run {run.label}: LAMMPS finished but only {frames.next_frame} "
                              f"of {run.frames.n_frames} frames were written [see "
                              f"{run.workdir}]")
    if frames.unbalanced:
        # relaxed and extended (see templates/quasistatic.in) and still not in force balance:
        # flagged force_balanced = False, which aggregates and figures leave out
        print(f"[{run.label}] {len(frames.unbalanced)} quasi-static frame(s) NOT in force "
              f"balance (max|F| or max|T| >= qs_tol {run.params.qs_tol:g}): "
              f"{frames.unbalanced}", file=sys.stderr, flush=True)
    writer.set_attrs(status="complete")
    writer.close()
