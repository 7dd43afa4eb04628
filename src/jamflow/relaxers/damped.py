"""``relax: damped``: the SI's damped dynamics (eqs. 7-8, contact damping on) until balanced,
then the same dynamics without contact damping for at least 5 contact damping times and until
balanced again (the tail, always run, also after the step cap), so that a contact still
sliding reloads its spring to the cap. At ``relax_dt: 0`` it runs at 0.9 of its stability bound
with every damping term at dt * rate <= 0.5 (0.133 for set IV, 0.0126 for II); the SI's own
protocol is ``relax_dt: 0.002``. The default relaxer of sets III and IV."""

from __future__ import annotations

from jamflow.relaxers.base import DAMPED_RELAX_DT_PRODUCT, RELAX_DT_FRACTION, Relaxer

LABEL = "damped dynamics, eqs. 7-8, then a tail without contact damping"


def dt_bounds(ps) -> dict[str, float]:
    """Every term, the rotational global damping included (integrated explicitly here).

    Parameters
    ----------
    ps : ParameterSet
        The parameter set.

    Returns
    -------
    dict of str to float
        Bound name -> largest ``relax_dt`` (τ).
    """
    return ps.dt_bounds(rotational=True)


def timestep(ps) -> float:
    """``relax_dt``, or for 0 RELAX_DT_FRACTION of the smallest bound with every damping term
    at :data:`jamflow.relaxers.base.DAMPED_RELAX_DT_PRODUCT`.

    Parameters
    ----------
    ps : ParameterSet
        The parameter set.

    Returns
    -------
    float
        The time step (τ).
    """
    if ps.relax_dt > 0:
        return ps.relax_dt
    bounds = ps.dt_bounds(rotational=True, product=DAMPED_RELAX_DT_PRODUCT)
    return RELAX_DT_FRACTION * min(bounds.values())


def setup(ps, kit) -> str:
    # the box is at rest while relaxing, so affine damping = absolute damping
    """LAMMPS lines before the frame loop: the damping of the relaxation, at rest.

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
    trans, _ = kit.damping_blocks(ps, affine=False)
    return f"{trans}\nvariable        conv equal {kit.balanced(ps)}"


def phase(ps, stage: str, steps_left: str, dt: float, kit) -> str:
    """The damped phase and its tail, the damped phase limited to ``steps_left`` (a LAMMPS
    expression); the tail runs in any case.

    Parameters
    ----------
    ps : ParameterSet
        The parameter set.
    stage : str
        Name of the relaxation in its LAMMPS labels.
    steps_left : str
        LAMMPS expression of the steps the damped phase may take.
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
    return kit.render("relax_damped", steps_left=steps_left, stage=stage,
                      qs_check_every=ps.qs_check_every,
                      contact_law=kit.contact_law(ps, damped=True),
                      undamped_contact_law=kit.contact_law(ps, damped=False),
                      tail_steps=kit.damped_tail_steps(ps, dt))


def run(ps, stage: str, dt: float, kit) -> str:
    """One damped relaxation and its tail.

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
    return phase(ps, stage, f"{ps.qs_max_steps}-(step-${{rstart{stage}}})", dt, kit)


RELAXER = Relaxer(name="damped", label=LABEL, template="relax_damped",
                  description=__doc__.split("\n\n")[0], dt_bounds=dt_bounds,
                  timestep=timestep, setup=setup, run=run)
