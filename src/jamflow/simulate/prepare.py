"""Preparing the unjammed packing of a seed, which every rate of a campaign entry shears."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from jamflow.params import ParameterSet
from jamflow.simulate.run import run_simulation


def prepare_packing(
    param_set: str | ParameterSet,
    seed: int,
    out: str | Path,
    overrides: dict[str, Any] | None = None,
    extra_sets: dict[str, dict[str, Any]] | None = None,
    overwrite: bool = False,
    progress: bool = True,
    lmp: str | None = None,
) -> Path:
    """Prepare the unjammed packing of ``seed`` (insertion, FIRE, anneal, FIRE) into ``out``.

    The packing is a run file with frame 0 only, plus the LAMMPS restart file of that state in
    ``<out stem>.lammps/restarts``; :func:`jamflow.simulate.run.run_simulation` with
    ``packing=out`` shears it (:func:`jamflow.simulate.start.start_from_packing`).

    Parameters
    ----------
    param_set : str or ParameterSet
        A set by name, or a parameter set.
    seed : int
        Seed of the packing.
    out : str or Path
        The packing's run file.
    overrides : dict, optional
        Parameter values replacing the set's.
    extra_sets : dict of str to dict, optional
        Further parameter sets by name.
    overwrite : bool
        Replace an existing ``out``.
    progress : bool
        Report progress on stderr.
    lmp : str, optional
        The LAMMPS executable.

    Returns
    -------
    Path
        ``out``.

    Raises
    ------
    ValueError
        As :func:`~jamflow.simulate.run.run_simulation`.
    """
    # a finite-rate run with no strain: frame 0 is the prepared state itself, at step 0, so the
    # shear that starts from it counts strain from step 0 in either protocol
    return run_simulation(
        param_set, seed=seed, protocol="finite_rate", strain_max=0.0, out=out,
        overrides=overrides, extra_sets=extra_sets, overwrite=overwrite, progress=progress,
        keep_files=False, lmp=lmp,
    )
