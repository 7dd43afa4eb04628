"""One simulation: parameter set + seed -> LAMMPS -> frames appended to the run file.

The orchestrator reads in one screen, one stage module after the other: a
:class:`~jamflow.simulate.plan.RunPlan` built once (``RunPlan.build``), then start
(:func:`~jamflow.simulate.start.start_run`: fresh, resumed, or from a packing), run LAMMPS
while a :class:`~jamflow.simulate.frames.FrameCollector` stores each frame it completes, and
finish (:func:`~jamflow.simulate.finish.finish_run`: status, versions, force-balance report,
or why LAMMPS stopped early).
"""

from __future__ import annotations

import dataclasses
import shutil
import sys
from pathlib import Path
from typing import Any

from jamflow.io.runfile import RunWriter
from jamflow.io.runlock import WriterLock
from jamflow.params import ParameterSet
from jamflow.simulate.finish import finish_run
from jamflow.simulate.frames import FrameCollector
from jamflow.simulate.plan import RunPlan, workdir_for
from jamflow.simulate.process import run_lammps
from jamflow.simulate.start import start_run


def run_simulation(
    param_set: str | ParameterSet = "II",
    seed: int = 0,
    protocol: str = "quasistatic",
    strain_max: float = 0.3,
    out: str | Path = "run.h5",
    rate: float | None = None,
    frame_interval: float | None = None,
    N: int | None = None,
    overrides: dict[str, Any] | None = None,
    extra_sets: dict[str, dict[str, Any]] | None = None,
    ranks: int = 1,
    mpi_launcher: str = "mpirun",
    resume: bool = False,
    overwrite: bool = False,
    progress: bool = True,
    keep_files: bool = False,
    lmp: str | None = None,
    packing: str | Path | None = None,
    store_every: int = 1,
    row_analyses: tuple[str, ...] | list[str] = (),
    store_forces: bool = False,
) -> Path:
    """Run one simulation and write (or extend) its run file; return the run file's path.

    The options are those of ``jamflow simulate``: ``RunPlan.build`` resolves them (the
    set by name with ``overrides``/``extra_sets``, ``N`` a shortcut for ``overrides["N"]``, or a
    :class:`ParameterSet`; the frames from ``protocol``, ``strain_max``, ``rate`` and
    ``frame_interval``; ``packing`` a prepared packing to shear; ``store_every``,
    ``row_analyses``, ``store_forces`` how frames are stored; ``ranks``, ``mpi_launcher``,
    ``lmp`` how LAMMPS is launched), and :func:`simulate` runs the plan.

    Parameters
    ----------
    param_set : str or ParameterSet
        A parameter set by name (``"I"`` .. ``"IV"``, Table I, or one of ``extra_sets``), or
        a :class:`~jamflow.params.ParameterSet`.
    seed : int
        Seed of the random initial packing, ``0 .. 10**7``.
    protocol : {"quasistatic", "finite_rate"}
        Quasi-static steps with relaxation, or shear at a constant rate.
    strain_max : float
        Shear strain at which the run stops, ``>= 0``.
    out : str or Path
        The run file; LAMMPS works in ``<out stem>.lammps/`` beside it.
    rate : float, optional
        Shear rate (1/τ), finite-rate shear only; default ``DEFAULT_RATE`` = 5e-4 of
        :mod:`jamflow.simulate.plan`.
    frame_interval : float, optional
        Strain between frames; default the parameter set's ``delta_gamma``. At a finite
        rate it is rounded to whole MD steps.
    N : int, optional
        Number of disks, a shortcut for ``overrides["N"]``.
    overrides : dict, optional
        Parameter values replacing the set's (``{"N": 256, "mu": 0.1}``).
    extra_sets : dict of str to dict, optional
        Further parameter sets by name (a config's ``parameter_sets``).
    ranks : int
        MPI ranks of LAMMPS (1: no launcher).
    mpi_launcher : str
        The MPI launcher command for ``ranks > 1``.
    resume : bool
        Continue an existing run file after its last complete frame.
    overwrite : bool
        Replace an existing run file (once the new run is complete).
    progress : bool
        Report progress on stderr.
    keep_files : bool
        Keep LAMMPS's dumps and restart files after their frames are stored.
    lmp : str, optional
        The LAMMPS executable; default ``lmp`` of the venv or PATH.
    packing : str or Path, optional
        A packing prepared by ``jamflow prepare`` to shear, instead of a fresh one.
    store_every : int
        Keep the arrays of every ``store_every``-th frame only (the others keep their
        analysis rows of ``row_analyses``).
    row_analyses : sequence of str
        Analysis variants (``jamflow analyze`` options) computed for each frame as it is
        produced; required for ``store_every > 1``.
    store_forces : bool
        Store LAMMPS's per-atom forces and torques in every frame.

    Returns
    -------
    Path
        The run file.

    Raises
    ------
    ValueError
        If an option is invalid (:meth:`~jamflow.simulate.plan.RunPlan.build`), or the run
        file exists without ``resume``/``overwrite``, or cannot be resumed.
    FileNotFoundError
        If LAMMPS, the MPI launcher or the packing is not found.
    jamflow.io.runlock.RunLocked
        If another process writes the run file.
    jamflow.simulate.process.SimulationError
        If LAMMPS fails or stops before the last frame.

    Examples
    --------
    The smallest run: 16 disks of set I sheared at a finite rate to a strain of 0.01, two
    frames (a few seconds with LAMMPS):

    >>> from jamflow.io.runfile import open_run
    >>> small = {"N": 16, "prep_max_iter": 3000, "prep_anneal_steps": 200}
    >>> path = run_simulation("I", seed=7, protocol="finite_rate", rate=1e-2,
    ...                       strain_max=0.01, frame_interval=0.01, out="fr.h5",
    ...                       overrides=small, progress=False)
    >>> with open_run(path) as run:
    ...     len(run), run.complete, run.strains.tolist(), run.frame(-1).network.n_particles
    (2, True, [0.0, 0.01], 16)
    """
    run = RunPlan.build(
        param_set, seed, protocol, strain_max, out, rate=rate, frame_interval=frame_interval,
        N=N, overrides=overrides, extra_sets=extra_sets, packing=packing,
        store_every=store_every, row_analyses=row_analyses, store_forces=store_forces,
        ranks=ranks, mpi_launcher=mpi_launcher, lmp=lmp)
    return simulate(run, resume=resume, overwrite=overwrite, progress=progress,
                    keep_files=keep_files)


def simulate(run: RunPlan, resume: bool = False, overwrite: bool = False,
             progress: bool = True, keep_files: bool = False) -> Path:
    """Run a planned simulation to its last frame; return the run file's path.

    Parameters
    ----------
    run : RunPlan
        The plan (:meth:`RunPlan.build <jamflow.simulate.plan.RunPlan.build>`).
    resume : bool
        Continue an existing run file after its last complete frame (its parameters must
        match).
    overwrite : bool
        Replace an existing run file (without it, and without ``resume``, an existing file is
        an error).
    progress : bool
        Report progress on stderr.
    keep_files : bool
        Keep LAMMPS's dumps and restart files after their frames are stored.

    Returns
    -------
    Path
        The run file.

    Raises
    ------
    ValueError
        If the run file exists without ``resume``/``overwrite``, or cannot be resumed.
    jamflow.io.runlock.RunLocked
        If another process writes the run file.
    jamflow.simulate.process.SimulationError
        If LAMMPS fails or stops before the last frame.

    Notes
    -----

    The run holds the writer lock of its run file (:class:`jamflow.io.runlock.WriterLock`) from
    before it touches the file or its work directory until it returns: a second writer of the
    same path gets :class:`jamflow.io.runlock.RunLocked` and changes nothing. ``overwrite`` of an
    existing file runs into :func:`overwrite_path` and its own work directory, and replaces the
    old file and work directory only once the new run is complete; until then (and if it fails
    or is killed) the old run is untouched.
    """
    with WriterLock(run.out, purpose="jamflow simulate"):
        if overwrite and not resume and run.out.exists():
            return _overwrite(run, progress, keep_files)
        return _simulate(run, resume, overwrite, progress, keep_files)


def overwrite_path(out: Path) -> Path:
    """Where ``--overwrite`` writes the new run until it is complete.

    Parameters
    ----------
    out : Path
        The run file to replace.

    Returns
    -------
    Path
        ``run.h5`` -> ``run.overwrite.h5`` (work directory ``run.overwrite.lammps/``).
    """
    return out.with_name(f"{out.stem}.overwrite{out.suffix}")


def _overwrite(run: RunPlan, progress: bool, keep_files: bool) -> Path:
    """Run into :func:`overwrite_path`, then put the new file and work directory in place."""
    out, tmp = run.out, overwrite_path(run.out)
    with WriterLock(tmp, purpose="jamflow simulate --overwrite"):
        tmp.unlink(missing_ok=True)  # debris of an earlier --overwrite that did not finish
        _simulate(dataclasses.replace(run, out=tmp), False, True, progress, keep_files)
        old_dir, new_dir = workdir_for(out), workdir_for(tmp)
        with RunWriter.open_append(tmp) as writer:
            writer.set_attrs(workdir=str(old_dir))
        trash = old_dir.with_name(old_dir.name + ".replaced")
        if trash.exists():
            shutil.rmtree(trash)
        if old_dir.exists():
            old_dir.rename(trash)
        if new_dir.exists():
            new_dir.rename(old_dir)
        tmp.replace(out)  # atomic: a reader sees the old run or the new one, never a mix
        shutil.rmtree(trash, ignore_errors=True)
    _say(progress, f"[{out}] replaced by the new run (--overwrite)")
    return out


def _simulate(run: RunPlan, resume: bool, overwrite: bool, progress: bool,
              keep_files: bool) -> Path:
    start = start_run(run, resume=resume, overwrite=overwrite)
    if start is None:
        _say(progress, f"[{run.label}] already has its {run.frames.n_frames} frames; "
             "nothing to do")
        return run.out
    frames = FrameCollector(run, start.writer, start.first_frame, progress, keep_files)
    try:
        run_lammps(start.input_text, start.input_name, run.workdir, run.label, run.ranks,
                   run.mpi_launcher, on_poll=frames.collect, lmp=run.lmp)
    except BaseException as exc:
        finish_run(run, start, frames, stopped_by=exc)
        raise
    finish_run(run, start, frames)
    return run.out


def _say(progress: bool, msg: str) -> None:
    if progress:
        print(msg, file=sys.stderr, flush=True)
