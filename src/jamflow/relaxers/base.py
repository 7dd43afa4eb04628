"""What a relaxer of a quasi-static strain step is: :class:`Relaxer`, and the shared constants.

A relaxer is registered by the module that defines it (one module per relaxer in
:mod:`jamflow.relaxers`, each with a module-level ``RELAXER``). It names its LAMMPS template,
its bound on ``relax_dt``, the time step it starts with, its own checks of a parameter set and
the LAMMPS lines it renders. It renders them through a *kit* that
:mod:`jamflow.simulate.inputs` passes in (``render``, ``contact_law``, ``damping_blocks``,
``unfix``, ``balanced``, ``LAMMPS_TOL_FRACTION``, ``damped_tail_steps``), so that this package
sits below the simulation layer and :mod:`jamflow.params` can validate with it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

#: ``relax_dt = 0`` relaxes each phase at this fraction of its stability bound (quench: 0.094
#: for sets I and II, 0.133 for IV, 0.163 for F0; damped dynamics 0.0126, 0.133, 0.0155)
RELAX_DT_FRACTION = 0.9
#: dt * (damping rate) of damped relaxation's default time step (``relax_dt = 0``): a step
#: keeps at least half the velocity, so the damped phase creeps as the SI's dynamics do
DAMPED_RELAX_DT_PRODUCT = 0.5


def no_checks(ps) -> list[tuple[str, str]]:
    """The checks of a relaxer without any of its own: none.

    Parameters
    ----------
    ps : ParameterSet
        The parameter set.

    Returns
    -------
    list of tuple of str
        ``(field, why)`` of every problem: empty.
    """
    return []


@dataclass(frozen=True)
class Relaxer:
    """One relaxer (the value of the parameter ``relax``).

    ``dt_bounds(ps)``: named upper bounds on a given ``relax_dt``. ``timestep(ps)``: the time
    step the relaxation starts with (``relax_dt``, or for 0 the relaxer's default).
    ``validate(ps)``: (field, why) of every problem of ``ps`` for this relaxer. ``setup(ps,
    kit)``: LAMMPS lines before the frame loop. ``run(ps, stage, dt, kit)``: one relaxation of
    at most ``qs_max_steps`` steps (``stage`` names its labels), which must end with the
    relaxer's convergence variable ``conv`` evaluated and no contact damping.

    Attributes
    ----------
    name : str
        The value of ``relax``.
    label : str
        One-line description, as the LAMMPS input states it.
    template : str
        Its LAMMPS template.
    description : str
        What it does.
    dt_bounds : callable
        ``dt_bounds(ps)``.
    timestep : callable
        ``timestep(ps)``.
    setup : callable
        ``setup(ps, kit)``.
    run : callable
        ``run(ps, stage, dt, kit)``.
    validate : callable
        ``validate(ps)``.
    """

    name: str
    label: str
    template: str
    description: str
    dt_bounds: Callable[[Any], dict[str, float]]
    timestep: Callable[[Any], float]
    setup: Callable[[Any, Any], str]
    run: Callable[[Any, str, float, Any], str]
    validate: Callable[[Any], list[tuple[str, str]]] = no_checks
