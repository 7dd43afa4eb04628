"""Rendering LAMMPS inputs: the templates in ``jamflow/templates/`` filled from a parameter set.

Every LAMMPS input jamflow runs is a real file built here from ``templates/*.in``: the system
(random insertion), the preparation, the contact model, and the shear protocol of a fresh run
or of a resume.
"""

from __future__ import annotations

import math
import re
from importlib import resources
from pathlib import Path
from typing import Any

from jamflow import __version__, relaxers
from jamflow.params import ParameterSet
from jamflow.simulate.plan import Plan, check_seed
from jamflow.simulate.plugin import damping_plugin, load_command


def template_text(name: str) -> str:
    """The raw text of ``templates/<name>.in``.

    Parameters
    ----------
    name : str
        Template name, without ``.in``.

    Returns
    -------
    str
        Its text.
    """
    return resources.files("jamflow").joinpath("templates", f"{name}.in").read_text()


_PLACEHOLDER = re.compile(r"@\{(\w+)\}")


def render(name: str, **values: Any) -> str:
    """Fill the ``@{key}`` placeholders of a template; a missing key is an error naming it.

    Parameters
    ----------
    name : str
        Template name, without ``.in``.
    **values
        Placeholder -> value.

    Returns
    -------
    str
        The filled template.

    Raises
    ------
    KeyError
        If a placeholder has no value.
    """
    text = template_text(name)

    def sub(m: re.Match) -> str:
        key = m.group(1)
        if key not in values:
            raise KeyError(f"template {name}.in needs a value for @{{{key}}}")
        v = values[key]
        return repr(float(v)) if isinstance(v, float) else str(v)

    return _PLACEHOLDER.sub(sub, text)


def _seeds(seed: int) -> dict[str, int]:
    """LAMMPS random seeds (positive, < 2^30) derived from the run seed."""
    return {"seed_anneal": 7919 * check_seed(seed) + 12345}


def damping_blocks(ps: ParameterSet, affine: bool, rate: float = 0.0,
                   plugin: Path | None = None) -> tuple[str, str]:
    """LAMMPS lines for the translational and the rotational global damping (eqs. 7-8).

    ``affine``: a sheared box (finite rate at ``rate``), where ``ps.damping`` and
    ``ps.rot_damping`` say whether velocities are damped relative to the affine flow
    u = gdot (y - ylo) and spins relative to its vorticity -gdot/2. The model block (every
    protocol) damps rotation absolutely with fix visrot; the finite-rate block replaces it for
    ``rot_damping: affine``. ``plugin``: the compiled ``fix damp/affine``
    (``jamflow.simulate.plugin``), which does the affine parts in one loop; without it
    they are atom-style variables, with the same arithmetic.

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.
    affine : bool
        The box is sheared at ``rate``.
    rate : float
        Shear rate (1/τ).
    plugin : Path, optional
        The compiled damping plugin.

    Returns
    -------
    translational : str
        LAMMPS lines of the translational damping.
    rotational : str
        LAMMPS lines of the rotational damping.
    """
    g1, g2 = ps.damping_coefficients()
    if g1 == 0:
        return "# eta = 0: no global damping", "# eta = 0: no rotational damping"
    scale = f"scale 2 {g2 / g1!r}"
    rot = f"fix             visrot all viscous/sphere {g1!r} {scale}"
    absolute = ("# global damping of the absolute velocity\n"
                f"fix             visc all viscous {g1!r} {scale}")
    if not affine:
        return absolute, rot
    trans_affine, rot_affine = ps.damping == "affine", ps.rot_damping == "affine"
    if not rot_affine:
        rot = "# rotational damping of the absolute spin: fix visrot of the model"
    # the spin relaxes exactly towards -gdot/2 over each step, at the rate g_i / I_i, after
    # the step's torque kick: stable at any dt, but the steady spin response to a torque is
    # short by ~x/2, x = dt g_i / I_i (docs/guide/timestep.md); the per-atom torques LAMMPS
    # reports hold the contacts only. v_wdecay also serves the half-step spin of the frames
    d1, d2 = (math.exp(-ps.dt * k) for k in ps.rotational_damping_rates())
    wdecay = f"variable        wdecay atom (type==1)*{d1!r}+(type==2)*{d2!r}"
    if plugin is not None and (trans_affine or rot_affine):
        args = f"{float(rate)!r} {g1!r} {scale}"
        if trans_affine:
            args += f" stream {ps.eta!r}" + (" mass" if ps.eta_mass_scaled else "")
        if rot_affine:
            args += f" spin {d1!r} {d2!r}"
        parts = (["translation against gdot*(y-ylo)"] * trans_affine
                 + ["spin against -gdot/2"] * rot_affine)
        trans = (f"# global damping, {' and '.join(parts)}: the compiled fix damp/affine\n"
                 f"{load_command(plugin)}\n"
                 f"fix             visc all damp/affine {args}")
        if rot_affine:
            rot = ("# rotational damping relative to the affine vorticity: fix visc\n"
                   f"unfix           visrot\n{wdecay}")
        return trans, rot
    if rot_affine:
        # fix set evaluates v_wdamp without marking c_ctq stale: only a fix that evaluates a
        # variable in the step does (fix addforce), so absolute translation adds a zero one
        fresh = ("" if trans_affine else
                 "variable        zero equal 0.0\n"
                 "fix             ctqfresh all addforce v_zero 0.0 0.0\n")
        rot = (
            "# rotational damping relative to the affine vorticity -gdot/2\n"
            "unfix           visrot\n"
            f"{wdecay}\n{fresh}"
            "variable        wdamp atom -0.5*v_gdot+(c_ctq[2]+0.5*v_gdot)*v_wdecay\n"
            "fix             visrot all set 1 0 group all omega 0.0 0.0 v_wdamp"
        )
    if not trans_affine:
        return absolute, rot
    # -g_i (v - u(y)) with the streaming profile u = (gdot*(y-ylo), 0): fix viscous gives
    # -g_i v at its native speed, an atom-style addforce the remaining g_i u(y) (one
    # variable, half the cost of damping both components by variables)
    coef = _damping_coef(ps)
    trans = (
        "# global damping relative to the affine streaming velocity gdot*(y-ylo)\n"
        f"fix             visc all viscous {g1!r} {scale}\n"
        f"variable        dampx atom {coef}*v_gdot*(y-ylo)\n"
        "fix             viscaff all addforce v_dampx 0.0 0.0"
    )
    return trans, rot


def finite_rate_damping(ps: ParameterSet, rate: float) -> tuple[str, str]:
    """The damping blocks of a finite-rate run: with the compiled fix damp/affine when the
    damping has an affine part and the plugin is available (built on first use), else with
    atom-style variables, and a comment that says why (it is kept with the run's input).

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.
    rate : float
        Shear rate (1/τ).

    Returns
    -------
    translational : str
        LAMMPS lines of the translational damping.
    rotational : str
        LAMMPS lines of the rotational damping.
    """
    if "affine" not in (ps.damping, ps.rot_damping) or ps.eta == 0:
        return damping_blocks(ps, affine=True, rate=rate)
    status = damping_plugin()
    trans, rot = damping_blocks(ps, affine=True, rate=rate, plugin=status.path)
    if status.path is None:
        trans = f"# atom-style variables: fix damp/affine is not available ({status.reason})\n" \
            + trans
    return trans, rot


def _damping_coef(ps: ParameterSet) -> str:
    """The global damping coefficient g_i as an atom-style expression."""
    return f"{ps.eta!r}*mass" if ps.eta_mass_scaled else f"{ps.eta!r}"


def _half_step_spin(ps: ParameterSet) -> str:
    """Atom-style omega of the force evaluation, from the end-of-step omega and torque: undo
    the final half kick (and, with rotational damping relative to the vorticity, the step's
    exact relaxation first)."""
    kick = f"{0.5 * ps.dt!r}*c_ctq[1]/(0.5*mass*radius*radius)"
    g1, _ = ps.damping_coefficients()
    if g1 and ps.rot_damping == "affine":
        return f"-0.5*v_gdot+(c_ctq[2]+0.5*v_gdot)/v_wdecay-{kick}"
    return f"c_ctq[2]-{kick}"


def model_block(ps: ParameterSet, thermo_every: int = 10000) -> str:
    """The contact model, integrator, computes and thermo (fresh runs and resumes alike).

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.
    thermo_every : int
        Steps between thermo lines.

    Returns
    -------
    str
        LAMMPS input lines.
    """
    g1, g2 = ps.damping_coefficients()
    _, rot = damping_blocks(ps, affine=False)
    return render(
        "model", contact_law=contact_law(ps),
        skin=float(ps.skin), dt=float(ps.dt), rot_damping=rot,
        eta_scale2=float(g2 / g1) if g1 else 1.0, qs_tol=float(ps.qs_tol),
        gamma_atom=_damping_coef(ps),
        thermo_every=int(thermo_every),
    )


DATA_FILE = "initial.data"


def system_block(ps: ParameterSet, seed: int) -> str:
    """The simulation box, disk types and the initial data file of a fresh run.

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.
    seed : int
        The run's seed.

    Returns
    -------
    str
        LAMMPS input lines.
    """
    return render(
        "system", N=ps.N, d_small=float(ps.d_small), d_large=float(ps.d_large),
        phi=float(ps.phi), rho=float(ps.rho), seed=seed, data_file=DATA_FILE,
    )


def initial_data(ps: ParameterSet, seed: int) -> str:
    """LAMMPS data file of the random insertion: N/2 small then N/2 large disks, uniform in the
    square box of side ``ps.box_length`` (numpy's default generator seeded with ``seed``).

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.
    seed : int
        The run's seed.

    Returns
    -------
    str
        The data file's text.
    """
    import numpy as np

    _seeds(seed)
    L = ps.box_length
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0.0, L, size=(ps.N, 2))
    n1 = ps.N // 2
    lines = [
        f"# jamflow {__version__}: random insertion of {ps.N} disks, seed {seed}",
        "",
        f"{ps.N} atoms",
        "2 atom types",
        "",
        f"0.0 {L!r} xlo xhi",
        f"0.0 {L!r} ylo yhi",
        "-0.5 0.5 zlo zhi",
        "0.0 0.0 0.0 xy xz yz",
        "",
        "Atoms # sphere",
        "",
    ]
    for k in range(ps.N):
        t, d = (1, ps.d_small) if k < n1 else (2, ps.d_large)
        lines.append(f"{k + 1} {t} {d!r} {ps.rho!r} {float(xy[k, 0])!r} {float(xy[k, 1])!r} 0.0")
    return "\n".join(lines) + "\n"


def preparation_info(ps: ParameterSet) -> dict[str, Any]:
    """The preparation protocol as recorded in the run file.

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.

    Returns
    -------
    dict
        ``method`` and the preparation's parameters.
    """
    return {
        "method": "random insertion at phi, FIRE (frictionless Hookean k_n), "
        + ("frictionless anneal, FIRE" if ps.prep_anneal_steps else "no anneal"),
        "anneal_steps": ps.prep_anneal_steps,
        "anneal_temperature": ps.prep_anneal_temperature,
        "fire_ftol": ps.prep_ftol,
        "fire_max_iter": ps.prep_max_iter,
        "timestep": ps.prep_timestep,
    }


def prepare_block(ps: ParameterSet, seed: int) -> str:
    """The preparation of an unjammed packing: FIRE, an optional anneal, FIRE.

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.
    seed : int
        The run's seed.

    Returns
    -------
    str
        LAMMPS input lines.
    """
    k_half = ps.k_n / 2
    common = dict(prep_ftol=float(ps.prep_ftol), prep_max_iter=ps.prep_max_iter,
                  prep_max_eval=10 * ps.prep_max_iter)
    anneal = ""
    if ps.prep_anneal_steps:
        anneal = render("anneal", prep_anneal_steps=ps.prep_anneal_steps,
                        prep_anneal_temperature=float(ps.prep_anneal_temperature),
                        seed_anneal=_seeds(seed)["seed_anneal"], **common)
    return render(
        "prepare", prep_label=preparation_info(ps)["method"], k_half=float(k_half),
        rc11=float(ps.d_small), rc22=float(ps.d_large),
        rc12=float((ps.d_small + ps.d_large) / 2), skin=float(ps.skin),
        prep_dt=float(ps.prep_timestep), anneal_block=anneal, **common,
    )


#: what a frame stores (read back by :mod:`jamflow.io.dumps`): per-atom state, and per contact
#: the ids, the normal and the tangential force on atom 1 and x_1 - x_2
ATOM_COLUMNS = "id type radius mass x y ix iy vx vy omegaz fx fy tqz"
ATOM_MODIFY = "sort id format float %.17g"
CONTACT_COLUMNS = "c_cpp[1] c_cpp[2] c_cpl[1] c_cpl[2] c_cpl[3] c_cpl[4] c_cpl[5] c_cpl[6]"
CONTACT_MODIFY = ("colname 1 id1 colname 2 id2 colname 3 fnx colname 4 fny colname 5 ftx "
                  "colname 6 fty colname 7 dx colname 8 dy format float %.17g")


def frame_dumps(every: int, tag: str, velocities: str = "vx vy omegaz") -> str:
    """Per-atom and contact dumps every ``every`` steps, skipped while ``v_fskip`` is true.

    ``velocities``: the three dump columns written as vx, vy and omegaz (per-atom names, or
    e.g. the end-of-step velocities a fix stored).

    Parameters
    ----------
    every : int
        Steps between dumps.
    tag : str
        The dump files' tag (a LAMMPS variable expression).
    velocities : str
        The columns written as vx, vy and omegaz.

    Returns
    -------
    str
        LAMMPS input lines.
    """
    columns = ATOM_COLUMNS.replace("vx vy omegaz", velocities)
    modify = ATOM_MODIFY
    if velocities != "vx vy omegaz":
        first = ATOM_COLUMNS.split().index("vx") + 1
        modify = (f"colname {first} vx colname {first + 1} vy colname {first + 2} omegaz "
                  + modify)
    return render("frame_dumps", dump_every=every, dump_tag=tag, atom_columns=columns,
                  atom_modify=modify, contact_columns=CONTACT_COLUMNS,
                  contact_modify=CONTACT_MODIFY)


#: the numbers of a FRAME marker after "FRAME index step strain relax_steps converged"
#: (see ``jamflow.simulate.frames.MARKER_FIELDS``)
MARKER_VALUES = ("$(v_fm:%.17g) $(v_tm:%.17g) $(ke:%.17g) $(press:%.17g) $(pxx:%.17g) "
                 "$(pyy:%.17g) $(pxy:%.17g) $(c_pvir[1]:%.17g) $(c_pvir[2]:%.17g) "
                 "$(c_pvir[4]:%.17g)")


def _finite_rate_frame_zero(frame_steps: int) -> str:
    """Frame 0 of a fresh finite-rate run: the state at step 0, with the forces of the setup
    evaluation that the first step uses."""
    return "\n".join([
        "# frame 0: the state the shear starts from",
        "variable        fskip equal 0",
        frame_dumps(1, "*"),
        # start/stop: fix deform takes its rate (and the streaming velocity of ghost atoms
        # across y) from the run's length, which a bare "run 0" makes zero
        f"run             0 start 0 stop {int(frame_steps)}",
        "undump          fa",
        "undump          fc",
        "write_restart   restarts/frame.0.restart",
        f'print           "FRAME 0 0 0 0 1 {MARKER_VALUES}" append frames.txt screen no',
    ])


def protocol_block(ps: ParameterSet, plan: Plan, first_frame: int, resume_step: int | None,
                   from_packing: bool = False) -> str:
    """Shear commands from frame ``first_frame`` (0 for a fresh run) to the last frame.

    ``from_packing``: the restart is a prepared packing (frame 0) rather than a frame of this
    shear, so the velocities are set as at the start of a fresh shear.

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.
    plan : Plan
        The run's frames.
    first_frame : int
        The first frame to write.
    resume_step : int or None
        The MD step of the restart (None for a fresh run).
    from_packing : bool
        The restart is a prepared packing.

    Returns
    -------
    str
        LAMMPS input lines.
    """
    fresh = resume_step is None
    if plan.protocol == "finite_rate":
        trans, rot = finite_rate_damping(ps, plan.rate)
        stream = (
            "# start with the affine streaming profile\n"
            "variable        vstream atom ${gdot}*(y-ylo)\n"
            "velocity        all set v_vstream 0.0 0.0"
            if fresh or from_packing
            else "# velocities and tangential history come from the restart file"
        )
        return render(
            "finite_rate", rate=float(plan.rate), frame_steps=plan.frame_steps,
            frame_strain=float(plan.frame_strain), stream_init=stream, trans_damping=trans,
            rot_damping=rot, half_step_spin=_half_step_spin(ps),
            k_first=max(first_frame, 1), k_last=plan.n_frames - 1,
            frame_zero=_finite_rate_frame_zero(plan.frame_steps) if first_frame == 0 else "",
            half_dt=float(0.5 * ps.dt), step0=0, dt=float(ps.dt),
            frame_dumps=frame_dumps(plan.frame_steps, "*",
                                    velocities="f_vsave[1] f_vsave[2] f_vsave[3]"),
        )
    rest = ("# the packing at rest: no preparation velocities\n"
            "velocity        all set 0.0 0.0 0.0\nset             group all omega 0.0 0.0 0.0\n"
            if from_packing else "")
    return rest + render(
        "quasistatic", k_first=first_frame, k_last=plan.n_frames - 1,
        frame_strain=float(plan.frame_strain), qs_ramp_steps=ps.qs_ramp_steps,
        qs_tol=float(LAMMPS_TOL_FRACTION * ps.qs_tol), qs_max_steps=ps.qs_max_steps,
        dt=float(ps.dt),
        relax_dt=float(ps.relax_timestep), relax_label=relax_label(ps),
        relax_setup=relax_setup(ps), relax_run=relax_run(ps, ""),
        qs_step=qs_step_block(ps, plan.frame_strain),
        no_step_frame=0 if first_frame == 0 else -1, at_rest_frame=at_rest_frame("${k}"),
    )


def at_rest_frame(tag: str) -> str:
    """Zero v and omega and dump the frame ``tag`` without a step (see templates/
    at_rest_frame.in): the frame is the relaxed state at rest, springs untouched.

    Parameters
    ----------
    tag : str
        The frame's file tag.

    Returns
    -------
    str
        LAMMPS input lines.
    """
    return render("at_rest_frame", frame_dumps=frame_dumps(1, tag))


#: LAMMPS stops a relaxation at this fraction of ``qs_tol`` (and of ``qs_tol_rel`` and of the
#: force-free floor): the independent check in Python (:mod:`jamflow.io.forcebalance`) sums the
#: dumped contacts again, in another order, and a frame relaxed just to the tolerance must not
#: fail it by rounding
LAMMPS_TOL_FRACTION = 0.5


def balanced(ps: ParameterSet) -> str:
    """LAMMPS expression of :meth:`jamflow.io.forcebalance.Balance.balanced` at
    :data:`LAMMPS_TOL_FRACTION` of each threshold, in the variables ``fm`` and ``tm`` (the
    relaxer's largest force and torque imbalance) and the model block's computes of the normal
    contact forces (``cfa`` mean, ``cfx`` max, ``cfm`` min): max|F|, max|T| below ``qs_tol``
    and either below ``qs_tol_rel`` x the mean normal contact force (torques: x its product
    with the small radius) or every contact force below ``qs_tol`` (force-free).

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.

    Returns
    -------
    str
        The expression.
    """
    tol = LAMMPS_TOL_FRACTION * ps.qs_tol
    rel = LAMMPS_TOL_FRACTION * ps.qs_tol_rel
    arm = ps.d_small / 2
    return (f"(v_fm<{tol!r})&&(v_tm<{tol!r})&&(((v_fm<{rel!r}*c_cfa)&&"
            f"(v_tm<{rel * arm!r}*c_cfa))||((c_cfx<{tol!r})&&(c_cfm>{-tol!r})))")


def unfix(block: str) -> str:
    """``unfix`` lines for every fix a LAMMPS block defines (a comment when it has none).

    Parameters
    ----------
    block : str
        LAMMPS lines.

    Returns
    -------
    str
        The ``unfix`` lines.
    """
    ids = [line.split()[1] for line in block.splitlines() if line.startswith("fix ")]
    return "\n".join(f"unfix           {i}" for i in ids) or "# no fix to remove"


#: the tail of damped dynamics (no contact damping) runs at least this many contact damping
#: times m_eff eta / k before its convergence test: a contact still sliding when the damping
#: is switched off has its spring damp * v_t below the cap and reloads it by creeping on
DAMPED_TAIL_TIMES = 5.0


def damped_tail_steps(ps: ParameterSet, dt: float) -> int:
    """Steps (at ``dt``) of the tail of damped dynamics before its convergence test:
    :data:`DAMPED_TAIL_TIMES` x the longest contact damping time m_eff eta / k.

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.
    dt : float
        Time step (τ).

    Returns
    -------
    int
        MD steps.
    """
    m_eff = max(ps.masses) / 2
    times = [m_eff * ps.eta_n / ps.k_n, m_eff * ps.eta_t / ps.k_t if ps.mu > 0 else 0.0]
    return max(1, math.ceil(DAMPED_TAIL_TIMES * max(times) / dt))


class _Kit:
    """What a relaxer (:mod:`jamflow.relaxers`) renders its LAMMPS lines with."""

    LAMMPS_TOL_FRACTION = LAMMPS_TOL_FRACTION
    render = staticmethod(render)
    balanced = staticmethod(balanced)
    unfix = staticmethod(unfix)
    damped_tail_steps = staticmethod(damped_tail_steps)

    @staticmethod
    def contact_law(ps: ParameterSet, damped: bool = True) -> str:
        return contact_law(ps, damped)

    @staticmethod
    def damping_blocks(ps: ParameterSet, affine: bool) -> tuple[str, str]:
        return damping_blocks(ps, affine=affine)


KIT = _Kit()


def relax_label(ps: ParameterSet) -> str:
    """The relaxer's one-line description, as the LAMMPS input states it.

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.

    Returns
    -------
    str
        The description.
    """
    return relaxers.get(ps.relax).label


def relax_setup(ps: ParameterSet) -> str:
    """Lines before the frame loop that set up the relaxer ``ps.relax``.

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.

    Returns
    -------
    str
        LAMMPS input lines.
    """
    return relaxers.get(ps.relax).setup(ps, KIT)


def relax_run(ps: ParameterSet, stage: str, dt: float | None = None) -> str:
    """One relaxation of at most ``qs_max_steps`` steps at the time step ``dt`` (default
    ``ps.relax_timestep``), set by the caller; ``stage`` names its labels. Each relaxer sets
    its own contact law and ends without contact damping (:mod:`jamflow.relaxers`).

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.
    stage : str
        Name of the relaxation in its labels.
    dt : float, optional
        Time step (τ).

    Returns
    -------
    str
        LAMMPS input lines.
    """
    dt = ps.relax_timestep if dt is None else dt
    return relaxers.get(ps.relax).run(ps, stage, dt, KIT)


def qs_step_block(ps: ParameterSet, strain: float) -> str:
    """One quasi-static strain step (affine ramp with forces off); see templates/qs_step.in.

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.
    strain : float
        The strain of the step.

    Returns
    -------
    str
        LAMMPS input lines.
    """
    ramp_rate = strain / (ps.qs_ramp_steps * ps.dt)
    return render("qs_step", frame_strain=float(strain), ramp_rate=float(ramp_rate),
                  qs_ramp_steps=ps.qs_ramp_steps,
                  undamped_contact_law=contact_law(ps, damped=False))


def contact_law(ps: ParameterSet, damped: bool = True) -> str:
    """The ``pair_coeff`` of the contact model (eqs. 1-6), with its contact damping or
    without it (eta_n = eta_t = 0: springs and Coulomb cap alone). Changing it keeps every
    contact's tangential history.

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.
    damped : bool
        With contact damping.

    Returns
    -------
    str
        LAMMPS input lines.
    """
    c = _contact_coeffs(ps)
    eta_n, x_t = (c["eta_n"], c["x_t"]) if damped else (0.0, 0.0)
    return (f"pair_coeff      * * hooke {c['k_n']!r} {eta_n!r} tangential linear_history "
            f"{c['k_t']!r} {x_t!r} {c['mu']!r} damping mass_velocity")


def _contact_coeffs(ps: ParameterSet) -> dict[str, float]:
    return dict(k_n=float(ps.k_n), eta_n=float(ps.eta_n), k_t=float(ps.k_t),
                x_t=float(ps.eta_t / ps.eta_n) if ps.eta_n > 0 else 0.0, mu=float(ps.mu))


def header(ps: ParameterSet, seed: int, plan: Plan, note: str) -> str:
    """The comment lines that open a LAMMPS input: jamflow version, set, seed and frames.

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.
    seed : int
        The run's seed.
    plan : Plan
        The run's frames.
    note : str
        What the input does.

    Returns
    -------
    str
        LAMMPS input lines.
    """
    return (
        f"# jamflow {__version__} LAMMPS input: {note}\n"
        f"# parameter set {ps.name!r}, seed {seed}, protocol {plan.protocol}"
        + (f", rate {plan.rate!r}" if plan.protocol == "finite_rate" else "")
        + f", {plan.n_frames} frames every {plan.frame_strain!r} strain\n"
        "# run with: lmp -in <this file>  (in this directory)\n"
    )


def fresh_input(ps: ParameterSet, seed: int, plan: Plan) -> str:
    """The complete LAMMPS input of a new run: preparation, then shear.

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.
    seed : int
        The run's seed.
    plan : Plan
        The run's frames.

    Returns
    -------
    str
        The input.
    """
    return "\n".join([
        header(ps, seed, plan, "new run"),
        system_block(ps, seed),
        prepare_block(ps, seed),
        model_block(ps),
        protocol_block(ps, plan, 0, None),
    ])


def resume_input(ps: ParameterSet, seed: int, plan: Plan, frame: int, step: int,
                 restart_file: str, from_packing: bool = False) -> str:
    """The complete LAMMPS input that continues a run from a restart file.

    Parameters
    ----------
    ps : ParameterSet
        The run's parameter set.
    seed : int
        The run's seed.
    plan : Plan
        The run's frames.
    frame : int
        The frame of the restart.
    step : int
        Its MD step.
    restart_file : str
        The restart file, relative to the work directory.
    from_packing : bool
        The restart is a prepared packing.

    Returns
    -------
    str
        The input.
    """
    note = "start from a prepared packing" if from_packing else f"resume after frame {frame}"
    return "\n".join([
        header(ps, seed, plan, note),
        render("resume", resume_frame=frame, resume_step=step, restart_file=restart_file),
        model_block(ps),
        protocol_block(ps, plan, frame + 1, step, from_packing=from_packing),
    ])
