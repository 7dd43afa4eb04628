"""``relax: quench_damped`` (an option): the quench down to max|F|, max|T| < ``relax_handoff``
x the pressure before the relaxation, then damped dynamics with their tail for at most
``relax_damped_steps``, and where they do not converge the quench finishes from there. Each
phase runs at its own dt; ``handoffs.txt`` records the phase changes. Measured (issue 24): most
transition frames need more damped steps than the default 1e5, so the finishing quench
decides their state, and the handoff comes only after 240-500 quench steps; prefer
``relax: damped``."""

from __future__ import annotations

from jamflow.relaxers import damped, quench
from jamflow.relaxers.base import Relaxer

LABEL = ("the quench to max|F|, max|T| < relax_handoff, then damped dynamics, eqs. 7-8, and "
         "their tail without contact damping")

QUENCH_DONE = "(c_qmax[1]<v_hand)&&(c_qmax[2]<v_hand)"


def dt_bounds(ps) -> dict[str, float]:
    """A given ``relax_dt`` is used by both phases: every term.

    Parameters
    ----------
    ps : ParameterSet
        The parameter set.

    Returns
    -------
    dict of str to float
        Bound name -> largest ``relax_dt`` (τ).
    """
    return damped.dt_bounds(ps)


def timestep(ps) -> float:
    """It starts with the quench.

    Parameters
    ----------
    ps : ParameterSet
        The parameter set.

    Returns
    -------
    float
        The time step (τ).
    """
    return quench.timestep(ps)


def setup(ps, kit) -> str:
    """LAMMPS lines before the frame loop: the quench's and the damped phase's.

    Parameters
    ----------
    ps : ParameterSet
        The parameter set.
    kit : module-like
        The rendering kit of :mod:`jamflow.simulate.inputs` (module docstring of
        :mod:`jamflow.relaxers.base`).

    Returns
    -------
    str
        LAMMPS input lines.
    """
    return quench.setup(ps, kit, done=QUENCH_DONE)


def validate(ps) -> list[tuple[str, str]]:
    """The problems of ``ps`` for this relaxer (its handoff and damped-step budget).

    Parameters
    ----------
    ps : ParameterSet
        The parameter set.

    Returns
    -------
    list of tuple of str
        ``(field, why)`` of every problem.
    """
    if not ps.relax_handoff > 0:
        return [("relax_handoff", "must be positive (the quench hands over to damped dynamics "
                 "at max|F|, max|T| below relax_handoff x the pressure)")]
    return []


def run(ps, stage: str, dt: float, kit) -> str:
    """The damped phase runs at min(dt, its own timestep), at most ``relax_damped_steps``
    steps and at least one step of the budget left for the finishing quench.

    Parameters
    ----------
    ps : ParameterSet
        The parameter set.
    stage : str
        Name of the relaxation in its LAMMPS labels.
    dt : float
        MD time step (τ).
    kit : module-like
        The rendering kit of :mod:`jamflow.simulate.inputs` (module docstring of
        :mod:`jamflow.relaxers.base`).

    Returns
    -------
    str
        LAMMPS input lines.
    """
    budget = ps.qs_max_steps
    damped_dt = min(dt, damped.timestep(ps))
    own = f"{ps.relax_damped_steps}-(step-${{rstartd{stage}}})"
    rest = f"{budget - 1}-(step-${{rstart{stage}}})"
    left = f"ternary({own}<{rest},{own},{rest})"  # LAMMPS's min() is for computes only
    trans, rot = kit.damping_blocks(ps, affine=False)
    return kit.render("relax_quench_damped", handoff=float(ps.relax_handoff),
                      lammps_tol=float(kit.LAMMPS_TOL_FRACTION * ps.qs_tol),
                      damped_dt=float(damped_dt), damped_max=ps.relax_damped_steps,
                      relax_max=budget, stage=stage,
                      quench=quench.run(ps, stage, dt, kit, check_every=1),
                      damped=damped.phase(ps, stage, left, damped_dt, kit),
                      quench_finish=quench.run(ps, f"f{stage}", dt, kit),
                      quench_done=QUENCH_DONE, global_damping=f"{trans}\n{rot}",
                      unfix_global_damping=kit.unfix(f"{trans}\n{rot}"), dt=float(dt))


RELAXER = Relaxer(name="quench_damped", label=LABEL, template="relax_quench_damped",
                  description=__doc__.split("\n\n")[0], dt_bounds=dt_bounds,
                  timestep=timestep, setup=setup, run=run, validate=validate)
