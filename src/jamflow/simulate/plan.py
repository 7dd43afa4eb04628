"""The first stage of a run: what it will do, resolved once, before anything is written.

Its frames laid out in strain (:class:`Plan`, with the names of their dump and restart files),
and everything else one simulation needs (:class:`RunPlan`): the parameter set, the seed, the
prepared packing, how frames are stored (:func:`check_storage`) and how LAMMPS is launched.
Every error names the option.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from jamflow.analysis.options import parse_analysis_options
from jamflow.params import ParameterSet, resolve_parameter_set

PROTOCOLS = ("quasistatic", "finite_rate")
DEFAULT_RATE = 5e-4


@dataclass(frozen=True)
class Plan:
    """How many frames, and how far apart (strain and, for finite rate, steps).

    Attributes
    ----------
    protocol : str
        ``quasistatic`` or ``finite_rate``.
    rate : float
        Shear rate (1/τ; 0 quasi-static).
    frame_strain : float
        Strain between frames (at a finite rate: a whole number of MD steps).
    frame_steps : int
        Finite rate: MD steps between frames; quasi-static: 0.
    n_frames : int
        Frames, including frame 0 at zero strain.
    strain_max : float
        Target strain.
    """

    protocol: str
    rate: float
    frame_strain: float
    frame_steps: int  # finite rate: MD steps between frames; quasi-static: 0
    n_frames: int  # including frame 0 at zero strain
    strain_max: float

    def frame_tag(self, k: int, step: int) -> str:
        """The name part of frame k's dump and restart files.

        Parameters
        ----------
        k : int
            Frame number.
        step : int
            Its MD step.

        Returns
        -------
        str
            The step (finite rate) or the frame number (quasi-static).
        """
        return str(step) if self.protocol == "finite_rate" else str(k)


def restart_tag(path: Path) -> str:
    """The frame tag of a restart file ``restarts/frame.<tag>.restart`` (see
    :meth:`Plan.frame_tag`).

    Parameters
    ----------
    path : Path
        The restart file.

    Returns
    -------
    str
        Its tag.
    """
    return path.name[len("frame."):-len(".restart")]


def make_plan(ps: ParameterSet, protocol: str, strain_max: float, rate: float | None = None,
              frame_interval: float | None = None) -> Plan:
    """Lay out a run's frames: how many, and how far apart in strain and MD steps.

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.
    protocol : {"quasistatic", "finite_rate"}
        The shear protocol.
    strain_max : float
        Target strain, ``>= 0``.
    rate : float, optional
        Shear rate (1/τ), finite rate only; default ``DEFAULT_RATE``.
    frame_interval : float, optional
        Strain between frames; default ``ps.delta_gamma``. At a finite rate rounded to whole MD
        steps.

    Returns
    -------
    Plan
        The frames.

    Raises
    ------
    ValueError
        If the protocol is unknown, ``strain_max`` negative, the interval or rate not positive,
        the interval below one MD step, or a rate given for quasi-static shear.
    """
    if protocol not in PROTOCOLS:
        raise ValueError(f"protocol must be one of {', '.join(PROTOCOLS)}, got {protocol!r}")
    if not strain_max >= 0:
        raise ValueError(f"strain_max must be >= 0, got {strain_max!r}")
    interval = ps.delta_gamma if frame_interval is None else float(frame_interval)
    if not interval > 0:
        raise ValueError(f"frame_interval must be positive, got {frame_interval!r}")
    if protocol == "finite_rate":
        rate = DEFAULT_RATE if rate is None else float(rate)
        if not rate > 0:
            raise ValueError(f"rate must be positive for finite-rate shear, got {rate!r}")
        # a frame is a whole number of MD steps: the nearest one to the interval asked for;
        # the plan (and the run file's frame_interval) holds the strain it actually reaches
        steps = round(interval / (rate * ps.dt))
        if steps < 1:
            raise ValueError(
                f"frame_interval {interval!r} is below one MD step of strain rate*dt = "
                f"{rate * ps.dt!r} (rate {rate!r}, dt {ps.dt!r}): use a frame_interval of at "
                f"least {rate * ps.dt!r}, or a smaller dt")
        interval = steps * rate * ps.dt
    else:
        if rate is not None:
            raise ValueError("rate applies to finite_rate shear only")
        rate, steps = 0.0, 0
    n = int(math.floor(strain_max / interval + 1e-9)) + 1
    return Plan(protocol, rate, interval, steps, n, float(strain_max))


@dataclass(frozen=True)
class RunPlan:
    """Everything one simulation needs, resolved and validated once, before LAMMPS starts.

    Built by :meth:`build` from the options of ``jamflow simulate`` (or of
    :func:`jamflow.simulate.run.run_simulation`); the run is then started
    (:func:`jamflow.simulate.start.start_run`), its frames collected as LAMMPS writes them
    (:class:`jamflow.simulate.frames.FrameCollector`) and finished
    (:func:`jamflow.simulate.finish.finish_run`), in that order, by
    :func:`jamflow.simulate.run.simulate`.

    Attributes
    ----------
    params : ParameterSet
        The resolved parameter set.
    seed : int
        The run's seed.
    frames : Plan
        Its frames.
    out : Path
        The run file.
    packing : Path or None
        A prepared packing to shear.
    store_every : int
        Keep the arrays of every ``store_every``-th frame.
    row_analyses : tuple of str
        Analysis option strings whose rows thinned frames keep.
    store_forces : bool
        Store per-atom forces and torques.
    ranks : int
        MPI ranks of LAMMPS.
    mpi_launcher : str
        The MPI launcher.
    lmp : str or None
        The LAMMPS executable (None: ``lmp`` of the venv or PATH).
    workdir : Path
        Where LAMMPS runs: ``run.h5`` -> ``run.lammps/``.
    label : str
        The run's name in progress lines and errors.
    """

    params: ParameterSet
    seed: int
    frames: Plan
    out: Path
    #: a prepared packing (a run file holding frame 0 and its restart file) to shear, or None
    packing: Path | None = None
    #: how frames are stored (:func:`check_storage`, :class:`~jamflow.simulate.frames.FrameStore`)
    store_every: int = 1
    row_analyses: tuple[str, ...] = ()
    store_forces: bool = False
    #: how LAMMPS is launched (:func:`jamflow.simulate.process.run_lammps`)
    ranks: int = 1
    mpi_launcher: str = "mpirun"
    lmp: str | None = None

    @classmethod
    def build(cls, param_set: str | ParameterSet, seed: int, protocol: str,
              strain_max: float, out: str | Path, rate: float | None = None,
              frame_interval: float | None = None, N: int | None = None,
              overrides: dict[str, Any] | None = None,
              extra_sets: dict[str, dict[str, Any]] | None = None,
              packing: str | Path | None = None, store_every: int = 1,
              row_analyses: Sequence[str] = (), store_forces: bool = False, ranks: int = 1,
              mpi_launcher: str = "mpirun", lmp: str | None = None) -> RunPlan:
        """Resolve the set (a name looked up with ``overrides``/``extra_sets``, ``N`` a
        shortcut for ``overrides["N"]``, or a :class:`ParameterSet`), lay out the frames and
        check the seed and the storage options; every error names the option.

        Parameters
        ----------
        param_set : str or ParameterSet
            A set by name, or a parameter set.
        seed : int
            Seed, ``0 .. 10**7``.
        protocol : {"quasistatic", "finite_rate"}
            The shear protocol.
        strain_max : float
            Target strain.
        out : str or Path
            The run file.
        rate : float, optional
            Shear rate (1/τ), finite rate only.
        frame_interval : float, optional
            Strain between frames.
        N : int, optional
            Number of disks (``overrides["N"]``).
        overrides : dict, optional
            Parameter values replacing the set's.
        extra_sets : dict of str to dict, optional
            Further parameter sets by name.
        packing : str or Path, optional
            A prepared packing to shear.
        store_every : int
            Keep the arrays of every ``store_every``-th frame.
        row_analyses : sequence of str
            Analysis option strings for thinned frames.
        store_forces : bool
            Store per-atom forces and torques.
        ranks : int
            MPI ranks of LAMMPS.
        mpi_launcher : str
            The MPI launcher.
        lmp : str, optional
            The LAMMPS executable.

        Returns
        -------
        RunPlan
            The plan.

        Raises
        ------
        ValueError
            If an option is invalid (the message names it).
        """
        overrides = dict(overrides or {})
        if N is not None:
            overrides["N"] = N
        ps = resolve_parameter_set(param_set, overrides, extra_sets)
        check_seed(seed)
        check_storage(store_every, row_analyses)
        return cls(ps, seed, make_plan(ps, protocol, strain_max, rate, frame_interval),
                   Path(out), None if packing is None else Path(packing), store_every,
                   tuple(row_analyses), bool(store_forces), ranks, mpi_launcher, lmp)

    @property
    def protocol(self) -> str:
        """The shear protocol of the frames, ``quasistatic`` or ``finite_rate``."""
        return self.frames.protocol

    @property
    def workdir(self) -> Path:
        """Where LAMMPS runs: ``run.h5`` -> ``run.lammps/``."""
        return workdir_for(self.out)

    @property
    def label(self) -> str:
        """The run's name in progress lines and errors."""
        return str(self.out)


def workdir_for(out: str | Path) -> Path:
    """The LAMMPS work directory of the run file ``out``: ``run.h5`` -> ``run.lammps/``.

    Parameters
    ----------
    out : str or Path
        The run file.

    Returns
    -------
    Path
        The work directory.
    """
    out = Path(out)
    return out.with_name(out.stem + ".lammps")


def check_seed(seed: int) -> int:
    """A run seed is an integer in 0..10^7 (LAMMPS's own seeds are derived from it).

    Parameters
    ----------
    seed : int
        The seed.

    Returns
    -------
    int
        ``seed`` as an int.

    Raises
    ------
    ValueError
        If it is not an integer in 0..10^7.
    """
    if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed <= 10_000_000:
        raise ValueError(f"seed must be an integer in 0..10000000, got {seed!r}")
    return seed


def parse_row_analysis(options: str) -> dict:
    """Keyword arguments of :func:`jamflow.analysis.run.run_analysis` from ``jamflow analyze``
    options, e.g. ``"--epsilon 1e-08 --contacts geometric --k 3 --l 2"``.

    The options are read by ``jamflow analyze``'s own option definitions and mapping
    (:mod:`jamflow.analysis.options`), so a thinned frame's row is made with exactly the
    settings the analyze job of the same options uses.

    Parameters
    ----------
    options : str
        ``jamflow analyze`` options.

    Returns
    -------
    dict
        The keyword arguments.

    Raises
    ------
    ValueError
        If an option is invalid.
    """
    try:
        return parse_analysis_options(options, prog="--row-analysis")
    except ValueError as exc:
        raise ValueError(f"--row-analysis {options!r}: {exc}") from None


def check_storage(store_every: int, row_analyses: Sequence[str] = ()) -> list[dict]:
    """Validate how frames are stored before anything is written; the parsed analysis variants
    of the thinned frames (:func:`parse_row_analysis`; none without thinning).

    With ``store_every = k`` a run keeps the arrays of every k-th frame and the last
    (:class:`jamflow.simulate.frames.FrameStore`); the others keep only rows of the analysis
    variants ``row_analyses``, so thinning without one would lose frames to the analysis.

    Parameters
    ----------
    store_every : int
        Keep the arrays of every ``store_every``-th frame, ``>= 1``.
    row_analyses : sequence of str
        ``jamflow analyze`` option strings.

    Returns
    -------
    list of dict
        The parsed variants.

    Raises
    ------
    ValueError
        If ``store_every`` is not an integer >= 1, thinning has no variant, or a variant is
        invalid.
    """
    if not isinstance(store_every, int) or isinstance(store_every, bool) or store_every < 1:
        raise ValueError(f"store_every must be an integer >= 1, got {store_every!r}")
    if store_every > 1 and not row_analyses:
        raise ValueError("store_every > 1 needs at least one analysis variant "
                         "(--row-analysis): thinned frames would be lost to the analysis")
    return [parse_row_analysis(o) for o in row_analyses] if store_every > 1 else []
