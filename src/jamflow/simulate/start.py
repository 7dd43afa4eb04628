"""Starting a run: the run file opened or created, and the LAMMPS input that writes its next
frame — a fresh run, a run from a prepared packing, or a resume after its last complete frame.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

from jamflow.io.runfile import RunWriter
from jamflow.simulate.inputs import DATA_FILE, fresh_input, initial_data, resume_input
from jamflow.simulate.packing import start_from_packing
from jamflow.simulate.plan import RunPlan
from jamflow.simulate.record import record_continuation, run_attrs
from jamflow.simulate.resume import _check_same_run, _clean_after


@dataclass
class Start:
    """A started run: its open run file, the first frame LAMMPS will write, and the input."""

    writer: RunWriter
    first_frame: int
    input_text: str
    input_name: str


def start_run(run: RunPlan, resume: bool = False, overwrite: bool = False) -> Start | None:
    """Open the run file and write the LAMMPS input that produces its next frame.

    With ``resume`` an existing run file is continued after its last frame (its stored
    parameters must match); without it an existing file is an error unless ``overwrite``.
    Returns None when the run file already holds every frame.
    """
    if run.out.exists() and not resume and not overwrite:
        raise ValueError(f"{run.out} exists: pass resume=True (--resume) to continue it, "
                         "or overwrite=True (--overwrite) to start again")
    if resume and run.out.exists():
        writer = _open_to_continue(run)
        if writer.n_frames > 0:
            _make_workdir(run.workdir, clean=False)
            return _resume(run, writer)
        writer.close()  # nothing to keep: start again
    _make_workdir(run.workdir, clean=True)
    if run.packing is not None:
        return _from_packing(run)
    return _fresh(run)


def _open_to_continue(run: RunPlan) -> RunWriter:
    writer = RunWriter.open_append(run.out)
    _check_same_run(writer, run.params, run.seed, run.frames, run.out)
    if writer.h5.attrs.get("n_frames_target", 0) != run.frames.n_frames:
        writer.set_attrs(n_frames_target=run.frames.n_frames, strain_max=run.frames.strain_max)
    return writer


def _make_workdir(workdir: Path, clean: bool) -> None:
    if clean and workdir.exists():
        shutil.rmtree(workdir)
    for sub in ("frames", "restarts"):
        (workdir / sub).mkdir(parents=True, exist_ok=True)


def _fresh(run: RunPlan) -> Start:
    """A new run: preparation, then shear, from the random insertion of the run's seed."""
    text = fresh_input(run.params, run.seed, run.frames)
    (run.workdir / DATA_FILE).write_text(initial_data(run.params, run.seed))
    (run.workdir / "frames.txt").write_text("")
    writer = RunWriter.create(run.out, run_attrs(run.params, run.seed, run.frames, run.workdir,
                                                 lammps_input=text))
    return Start(writer, 0, text, "run.in")


def _from_packing(run: RunPlan) -> Start:
    """Shear a prepared packing: LAMMPS writes frame 0 from the packing's restart file with
    this run's model (quasi-static: relaxed and checked; finite rate: with this run's streaming
    profile and the forces of its first step), so only the restart file is taken over."""
    writer = start_from_packing(run)
    text = resume_input(run.params, run.seed, run.frames, -1, 0, "restarts/frame.0.restart",
                        from_packing=True)
    record_continuation(writer, text)
    return Start(writer, 0, text, "run.in")


def _resume(run: RunPlan, writer: RunWriter) -> Start | None:
    """Continue after the last frame of the run file, from that frame's restart file."""
    first = writer.n_frames
    if first >= run.frames.n_frames:
        writer.set_attrs(status="complete")
        writer.close()
        return None
    last = first - 1
    step = int(writer.h5["frames"][f"{last:06d}"].attrs["step"])
    restart = Path("restarts") / f"frame.{run.frames.frame_tag(last, step)}.restart"
    if not (run.workdir / restart).exists():
        writer.close()
        raise ValueError(f"{run.out}: cannot resume, restart file {run.workdir / restart} of "
                         f"frame {last} is missing")
    _clean_after(run.workdir, run.frames, last, step)
    # a finite-rate frame 0 from a packing holds this run's streaming profile, which a resume
    # from it sets again (a no-op, needed for run files written before frame 0 was this run's
    # own); a quasi-static frame 0 is a relaxed state of this run
    from_packing = (last == 0 and bool(writer.h5.attrs.get("packing", ""))
                    and run.protocol == "finite_rate")
    text = resume_input(run.params, run.seed, run.frames, last, step, str(restart),
                        from_packing)
    record_continuation(writer, text)
    return Start(writer, first, text, f"resume.{last}.in")
