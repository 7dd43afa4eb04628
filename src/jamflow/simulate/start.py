"""The second stage of a run: the run file opened or created, and the LAMMPS input that writes
its next frame -- a fresh run, a resume after its last complete frame, or a run from a prepared
packing.

A resume continues from the restart file of the last frame in the run file, after forgetting
everything an interrupted run left behind that frame; nothing after that frame is trusted. A
prepared packing (made by :func:`jamflow.simulate.prepare.prepare_packing`) is a run file
holding frame 0, with the LAMMPS restart file of that state in ``<packing stem>.lammps/
restarts``; a run that starts from it takes over that restart file, and its own LAMMPS input
then writes frame 0 from it with the run's model. Every start records what the run file
keeps about its run (:func:`run_attrs`, :func:`record_continuation`).
"""

from __future__ import annotations

import json
import re
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from jamflow import __version__
from jamflow.io.runfile import RunWriter, open_run
from jamflow.params import FIELD_DEFAULTS, ParameterSet
from jamflow.simulate.inputs import (
    DATA_FILE,
    fresh_input,
    initial_data,
    preparation_info,
    resume_input,
)
from jamflow.simulate.plan import Plan, RunPlan, restart_tag, workdir_for


@dataclass
class Start:
    """A started run: its open run file, the first frame LAMMPS will write, and the input.

    Attributes
    ----------
    writer : RunWriter
        The open run file.
    first_frame : int
        The first frame LAMMPS will write.
    input_text : str
        The LAMMPS input.
    input_name : str
        Its file name in the work directory.
    """

    writer: RunWriter
    first_frame: int
    input_text: str
    input_name: str


def start_run(run: RunPlan, resume: bool = False, overwrite: bool = False) -> Start | None:
    """Open the run file and write the LAMMPS input that produces its next frame.

    With ``resume`` an existing run file is continued after its last frame (its stored
    parameters must match); without it an existing file is an error unless ``overwrite``.
    Returns None when the run file already holds every frame.

    Parameters
    ----------
    run : RunPlan
        The plan.
    resume : bool
        Continue an existing run file.
    overwrite : bool
        Start anew over an existing run file.

    Returns
    -------
    Start or None
        The started run, or None when it is complete.

    Raises
    ------
    ValueError
        If the run file exists without ``resume``/``overwrite``, or cannot be resumed (other
        parameters, a missing restart file), or the packing does not fit.
    FileNotFoundError
        If the packing is missing.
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


def _make_workdir(workdir: Path, clean: bool) -> None:
    if clean and workdir.exists():
        shutil.rmtree(workdir)
    for sub in ("frames", "restarts"):
        (workdir / sub).mkdir(parents=True, exist_ok=True)


# ------------------------------------------------------------------------------- a resume
def _open_to_continue(run: RunPlan) -> RunWriter:
    writer = RunWriter.open_append(run.out)
    _check_same_run(writer, run.params, run.seed, run.frames, run.out)
    if writer.h5.attrs.get("n_frames_target", 0) != run.frames.n_frames:
        writer.set_attrs(n_frames_target=run.frames.n_frames, strain_max=run.frames.strain_max)
    return writer


def _check_same_run(writer, ps: ParameterSet, seed: int, plan: Plan, out: Path) -> None:
    attrs = writer.h5.attrs
    # a field the file does not know was added later: the file ran with its default
    stored = {**FIELD_DEFAULTS, **json.loads(attrs["params"])}
    diff = sorted(k for k, v in ps.to_dict().items()
                  if k != "description" and stored.get(k) != v)
    problems = [f"parameter {k}: stored {stored.get(k)!r}, requested {getattr(ps, k)!r}"
                for k in diff]
    for key, want in (("protocol", plan.protocol), ("seed", seed), ("rate", plan.rate),
                      ("frame_interval", plan.frame_strain)):
        have = attrs[key]
        have = have.item() if hasattr(have, "item") else have
        if have != want:
            problems.append(f"{key}: stored {have!r}, requested {want!r}")
    if problems:
        writer.close()
        raise ValueError(f"{out}: cannot resume a different run: " + "; ".join(problems))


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


def _clean_after(workdir: Path, plan: Plan, last: int, step: int) -> None:
    """Before a resume: forget everything an interrupted run left after frame ``last``."""
    keep = int(plan.frame_tag(last, step))
    for p in (workdir / "restarts").glob("frame.*.restart"):
        tag = restart_tag(p)
        if tag.isdigit() and int(tag) > keep:
            p.unlink()
    for p in (workdir / "frames").glob("*.dump"):
        p.unlink()
    markers = workdir / "frames.txt"
    if markers.exists():
        lines = [ln for ln in markers.read_text().splitlines(keepends=True)
                 if ln.startswith("FRAME ") and ln.endswith("\n")
                 and int(ln.split()[1]) <= last]
        markers.write_text("".join(lines))


# ------------------------------------------------------------------- from a prepared packing
def _from_packing(run: RunPlan) -> Start:
    """Shear a prepared packing: LAMMPS writes frame 0 from the packing's restart file with
    this run's model (quasi-static: relaxed and checked; finite rate: with this run's streaming
    profile and the forces of its first step), so only the restart file is taken over."""
    writer = start_from_packing(run)
    text = resume_input(run.params, run.seed, run.frames, -1, 0, "restarts/frame.0.restart",
                        from_packing=True)
    record_continuation(writer, text)
    return Start(writer, 0, text, "run.in")


def start_from_packing(run: RunPlan) -> RunWriter:
    """Begin ``run`` from the restart file of its prepared packing.

    Returns the open writer of the new (empty) run file. The run's LAMMPS input then writes
    frame 0 itself from that restart: a quasi-static run relaxes it with the contact model, a
    finite-rate run gives it its own streaming profile and the forces of its first step, as a
    fresh run does. The packing must agree with the run on :data:`PREPARATION_FIELDS`, the
    preparation's time step and the seed.

    Parameters
    ----------
    run : RunPlan
        The plan, with ``run.packing`` set.

    Returns
    -------
    RunWriter
        The writer of the new run file.

    Raises
    ------
    FileNotFoundError
        If the packing is missing.
    ValueError
        If its restart file is missing, it was prepared with other parameters or another seed,
        or it holds no frame.
    """
    packing, ps, seed = run.packing, run.params, run.seed
    if not packing.exists():
        raise FileNotFoundError(f"no prepared packing {packing}")
    restart = packing_restart(packing)
    if not restart.exists():
        raise ValueError(f"packing {packing}: its restart file {restart} is missing")
    with open_run(packing) as prep:
        attrs = dict(prep.attrs)
        diff = preparation_mismatch(attrs, ps)
        if diff:
            raise ValueError(f"packing {packing} was prepared with other parameters: "
                             + ", ".join(diff))
        if int(attrs.get("seed", -1)) != seed:
            raise ValueError(f"packing {packing} has seed {attrs.get('seed')}, not {seed}")
        if len(prep) < 1:
            raise ValueError(f"packing {packing} holds no frame")
        step = prep.frame(0).step
    writer = RunWriter.create(run.out, run_attrs(
        ps, seed, run.frames, run.workdir,
        preparation=attrs.get("preparation", preparation_info(ps)),
        preparation_result=attrs.get("preparation_result", {}),
        packing=str(packing),
        lammps_version=attrs.get("lammps_version", "unknown"),
        lammps_input=attrs.get("lammps_input", ""),
    ))
    tag = run.frames.frame_tag(0, step)
    shutil.copy(restart, run.workdir / "restarts" / f"frame.{tag}.restart")
    (run.workdir / "frames.txt").write_text("")
    return writer


def packing_restart(packing: Path) -> Path:
    """The restart file of a prepared packing's frame 0.

    Parameters
    ----------
    packing : Path
        The packing's run file.

    Returns
    -------
    Path
        The restart file (which may not exist).
    """
    return workdir_for(packing) / "restarts" / "frame.0.restart"


#: the fields a prepared packing depends on (system, insertion, FIRE, anneal) besides its time
#: step: a packing serves a run that agrees on these and on ``prep_timestep``, whatever its
#: contact model, damping or dt, because the run's own LAMMPS input writes frame 0 from the
#: packing's restart file (positions only) with its model
PREPARATION_FIELDS = ("N", "phi", "rho", "d_small", "diameter_ratio", "k_n", "skin",
                      "prep_anneal_steps", "prep_anneal_temperature", "prep_ftol",
                      "prep_max_iter")


def preparation_mismatch(attrs: dict[str, Any], ps: ParameterSet) -> list[str]:
    """How a packing's run attributes (``params``, ``preparation``) and ``ps`` differ in what
    the preparation depends on, as ``"field stored != wanted"``. A packing from before the
    preparation had its own time step was prepared at its ``dt``.

    Parameters
    ----------
    attrs : dict
        The packing's run attributes.
    ps : ParameterSet
        The run's parameter set.

    Returns
    -------
    list of str
        The differences (empty: the packing fits).
    """
    stored = attrs.get("params", {})
    out = [f"{k} {stored.get(k)!r} != {getattr(ps, k)!r}" for k in PREPARATION_FIELDS
           if stored.get(k) != getattr(ps, k)]
    step = (attrs.get("preparation") or {}).get("timestep", stored.get("dt"))
    if step != ps.prep_timestep:
        out.append(f"preparation time step {step!r} != {ps.prep_timestep!r}")
    return out


# ------------------------------------------------------------------------------ a fresh run
def _fresh(run: RunPlan) -> Start:
    """A new run: preparation, then shear, from the random insertion of the run's seed."""
    text = fresh_input(run.params, run.seed, run.frames)
    (run.workdir / DATA_FILE).write_text(initial_data(run.params, run.seed))
    (run.workdir / "frames.txt").write_text("")
    writer = RunWriter.create(run.out, run_attrs(run.params, run.seed, run.frames, run.workdir,
                                                 lammps_input=text))
    return Start(writer, 0, text, "run.in")


# ------------------------------------------------------- what the run file records of its run
def run_attrs(ps: ParameterSet, seed: int, plan: Plan, workdir: Path, **extra: Any
              ) -> dict[str, Any]:
    """The attributes a new run file starts with; ``extra`` adds or replaces entries.

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.
    seed : int
        The run's seed.
    plan : Plan
        Its frames.
    workdir : Path
        Its LAMMPS work directory.
    **extra
        Entries to add or replace.

    Returns
    -------
    dict
        The attributes.
    """
    attrs = {
        "params": ps.to_dict(),
        "set_name": ps.name,
        "protocol": plan.protocol,
        "rate": plan.rate,
        "seed": seed,
        "strain_max": plan.strain_max,
        "frame_interval": plan.frame_strain,
        "frame_steps": plan.frame_steps,
        "n_frames_target": plan.n_frames,
        "damping": ps.damping,
        "eta_mass_scaled": ps.eta_mass_scaled,
        "preparation": preparation_info(ps),
        "jamflow_version": __version__,
        "lammps_version": "unknown",
        "lammps_input": "",
        "lammps_resume_inputs": [],
        "workdir": str(workdir),
    }
    attrs.update(extra)
    attrs.update(damping_attrs(attrs.get("lammps_input") or ""))
    return attrs


_FALLBACK = re.compile(r"^# atom-style variables: fix damp/affine is not available \((.*)\)$",
                       re.MULTILINE)


def damping_attrs(text: str) -> dict[str, str]:
    """How a LAMMPS input damps (``damping_implementation``: ``plugin`` (fix damp/affine),
    ``variables`` (atom-style, the fallback) or ``native`` (fix viscous alone: absolute
    damping, or no shear)) and, for the fallback, why (``damping_fallback``, "" otherwise).

    Parameters
    ----------
    text : str
        The LAMMPS input.

    Returns
    -------
    dict of str to str
        ``damping_implementation`` and ``damping_fallback``.
    """
    if re.search(r"^fix\s+\S+\s+\S+\s+damp/affine", text, re.MULTILINE):
        impl = "plugin"
    elif "v_dampx" in text or "v_wdamp" in text:
        impl = "variables"
    else:
        impl = "native"
    m = _FALLBACK.search(text)
    return {"damping_implementation": impl, "damping_fallback": m.group(1) if m else ""}


def record_continuation(writer: RunWriter, text: str) -> None:
    """Keep a LAMMPS input that continues the run (a resume, or frame 0 from a packing), and
    how it damps (:func:`damping_attrs`: a resume may differ from the start).

    Parameters
    ----------
    writer : RunWriter
        The run file.
    text : str
        The continuing LAMMPS input.
    """
    inputs = json.loads(writer.h5.attrs.get("lammps_resume_inputs", "[]"))
    writer.set_attrs(lammps_resume_inputs=inputs + [text], status="running",
                     **damping_attrs(text))
