"""The simulation layer: parameter set + seed -> LAMMPS runs -> a per-run HDF5 file of frames.

jamflow renders real LAMMPS input files from the templates in ``jamflow/templates/`` into a
work directory next to the run file (``run.h5`` -> ``run.lammps/``) and runs them with the
``lmp`` executable (under an MPI launcher when ``ranks > 1``). LAMMPS writes one per-atom and
one local dump per frame, a restart file at every frame boundary and a marker line in
``frames.txt`` once a frame is complete. jamflow follows ``frames.txt``, converts every complete
frame into the run file (:mod:`jamflow.io.runfile`), flushes it, and then deletes the frame's dumps
and the older restart files. ``cd run.lammps && lmp -in run.in`` reruns a run by hand.

Resuming (``resume=True``) continues from the restart file of the last frame in the run file;
nothing after that frame is trusted.

The layer is a small package, one module per job:

- :mod:`~jamflow.simulate.plan`: what a run will do, resolved once (protocol, frames,
  storage, launch);
- :mod:`~jamflow.simulate.inputs`: LAMMPS inputs rendered from the templates;
- :mod:`~jamflow.simulate.process`: running ``lmp`` (MPI, errors, signals);
- :mod:`~jamflow.simulate.resume`: frame markers, restart files, resume bookkeeping;
- :mod:`~jamflow.simulate.record`: what the run file records about its run;
- :mod:`~jamflow.simulate.packing`: starting from a prepared packing;
- :mod:`~jamflow.simulate.start`: a fresh run, a run from a packing, or a resume;
- :mod:`~jamflow.simulate.frames`: each complete frame into the run file;
- :mod:`~jamflow.simulate.run`: the orchestrator, plan -> start -> frames -> finish;
- :mod:`~jamflow.simulate.prepare`: the unjammed packing that every rate of a seed shears.
"""

from jamflow.simulate.inputs import (
    damping_blocks,
    frame_dumps,
    fresh_input,
    model_block,
    qs_step_block,
    render,
    resume_input,
    template_text,
)
from jamflow.simulate.plan import DEFAULT_RATE, PROTOCOLS, Plan, RunPlan, make_plan, workdir_for
from jamflow.simulate.prepare import prepare_packing
from jamflow.simulate.process import (
    SimulationError,
    Terminated,
    find_lmp,
    lammps_command,
    lammps_env,
    run_lammps,
)
from jamflow.simulate.record import run_attrs
from jamflow.simulate.resume import MARKER_FIELDS, read_markers
from jamflow.simulate.run import run_simulation, simulate

__all__ = [
    "DEFAULT_RATE", "MARKER_FIELDS", "PROTOCOLS", "Plan", "RunPlan", "SimulationError",
    "Terminated",
    "damping_blocks", "find_lmp", "frame_dumps", "fresh_input", "lammps_command", "lammps_env",
    "make_plan", "model_block", "prepare_packing", "qs_step_block", "read_markers", "render",
    "resume_input", "run_attrs", "run_lammps", "run_simulation", "simulate", "template_text",
    "workdir_for",
]
