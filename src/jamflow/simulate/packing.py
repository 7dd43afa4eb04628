"""Starting from a prepared packing: one unjammed state per seed that every rate shears.

A packing (made by :func:`jamflow.simulate.prepare.prepare_packing`) is a run file holding
frame 0, with the LAMMPS restart file of that state in ``<packing stem>.lammps/restarts``. A
run that starts from it takes over that restart file; its own LAMMPS input then writes frame 0
from it with the run's model.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

from jamflow.io.runfile import RunWriter, open_run
from jamflow.params import ParameterSet
from jamflow.simulate.inputs import preparation_info
from jamflow.simulate.plan import RunPlan, workdir_for
from jamflow.simulate.record import run_attrs


def packing_restart(packing: Path) -> Path:
    """The restart file of a prepared packing's frame 0."""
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
    preparation had its own time step was prepared at its ``dt``."""
    stored = attrs.get("params", {})
    out = [f"{k} {stored.get(k)!r} != {getattr(ps, k)!r}" for k in PREPARATION_FIELDS
           if stored.get(k) != getattr(ps, k)]
    step = (attrs.get("preparation") or {}).get("timestep", stored.get("dt"))
    if step != ps.prep_timestep:
        out.append(f"preparation time step {step!r} != {ps.prep_timestep!r}")
    return out


def start_from_packing(run: RunPlan) -> RunWriter:
    """Begin ``run`` from the restart file of its prepared packing.

    Returns the open writer of the new (empty) run file. The run's LAMMPS input then writes
    frame 0 itself from that restart: a quasi-static run relaxes it with the contact model, a
    finite-rate run gives it its own streaming profile and the forces of its first step, as a
    fresh run does. The packing must agree with the run on :data:`PREPARATION_FIELDS`, the
    preparation's time step and the seed.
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
