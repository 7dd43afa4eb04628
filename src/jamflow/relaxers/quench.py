"""``relax: quench``: MD with the springs and the Coulomb cap of eqs. 1-6 alone (no global and
no contact damping); every v and omega is zeroed whenever the global power F.v + T.omega turns
negative. Fast, but not the SI's path: its last oscillations leave loaded contacts a little
below the cap, so at the SI's epsilon it mobilizes fewer contacts than the SI's damped dynamics
(set IV: n_m about 0.38 lower, Z_mu as much higher; ``benchmarks/relax_compare.py``)."""

from __future__ import annotations

from jamflow.relaxers.base import RELAX_DT_FRACTION, Relaxer

LABEL = ("quench: v and omega zeroed whenever F.v + T.omega < 0, no global and no contact "
         "damping")


def dt_bounds(ps) -> dict[str, float]:
    """The contact springs alone: a quench has neither global nor contact damping.

    Parameters
    ----------
    ps : ParameterSet
        The parameter set.

    Returns
    -------
    dict of str to float
        Bound name -> largest ``relax_dt`` (τ).
    """
    return ps.contact_mode_dt_bounds()


def timestep(ps) -> float:
    """``relax_dt``, or for 0 RELAX_DT_FRACTION of the contact springs' bound.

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
    return RELAX_DT_FRACTION * min(dt_bounds(ps).values())


def setup(ps, kit, done: str = "v_conv") -> str:
    """The quench's convergence test (no global damping: LAMMPS's fx, fy, tqz are the contact
    forces and torques); ``done`` is when a quench phase stops.

    Parameters
    ----------
    ps : ParameterSet
        The parameter set.
    kit : module-like
        The rendering kit of :mod:`jamflow.simulate.inputs` (module docstring of
        :mod:`jamflow.relaxers.base`).
    done : str
        LAMMPS expression, true when a quench phase stops.

    Returns
    -------
    str
        LAMMPS input lines.
    """
    _, rot = kit.damping_blocks(ps, affine=False)
    return kit.render("quench_setup", unfix_rot_damping=kit.unfix(rot),
                      balanced=kit.balanced(ps), quench_done=done)


def run(ps, stage: str, dt: float, kit, check_every: int | None = None) -> str:
    """``check_every``: steps between tests of when to stop (default ``qs_check_every``: the
    balance test reads every contact force; quench_damped's handoff test is cheap, 1).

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
    check_every : int, optional
        Steps between stop tests.

    Returns
    -------
    str
        LAMMPS input lines.
    """
    return kit.render("relax_quench", relax_max=ps.qs_max_steps, stage=stage,
                      qs_check_every=check_every or ps.qs_check_every,
                      undamped_contact_law=kit.contact_law(ps, damped=False))


RELAXER = Relaxer(name="quench", label=LABEL, template="relax_quench",
                  description=__doc__.split("\n\n")[0], dt_bounds=dt_bounds,
                  timestep=timestep, setup=setup, run=run)
