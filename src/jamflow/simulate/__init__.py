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

A run's life reads in one direction, plan -> start -> frames -> finish, one module per stage;
a module imports only those before it in the order process, plugin, plan, inputs, start,
frames, finish, run, prepare (``tests/test_layers.py``):

- :mod:`~jamflow.simulate.plan`: what a run will do, resolved once (protocol, frames,
  storage, launch);
- :mod:`~jamflow.simulate.start`: a fresh run, a resume after its last complete frame, or a
  run from a prepared packing, and what the run file records about its run;
- :mod:`~jamflow.simulate.frames`: each complete frame, followed by its marker, read from its
  dumps and stored in the run file (kept or thinned);
- :mod:`~jamflow.simulate.finish`: the run file's status once LAMMPS has stopped;
- :mod:`~jamflow.simulate.run`: the orchestrator, plan -> start -> frames -> finish;
- :mod:`~jamflow.simulate.prepare`: the unjammed packing that every rate of a seed shears (a
  run of its own).

The tools the stages use:

- :mod:`~jamflow.simulate.process`: running ``lmp`` (MPI, errors, signals);
- :mod:`~jamflow.simulate.plugin`: the compiled ``fix damp/affine``;
- :mod:`~jamflow.simulate.inputs`: LAMMPS inputs rendered from the templates.
"""

from jamflow.simulate.frames import MARKER_FIELDS, read_markers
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
from jamflow.simulate.run import run_simulation, simulate
from jamflow.simulate.start import run_attrs

__all__ = [
    "DEFAULT_RATE", "MARKER_FIELDS", "PROTOCOLS", "Plan", "RunPlan", "SimulationError",
    "Terminated",
    "damping_blocks", "find_lmp", "frame_dumps", "fresh_input", "lammps_command", "lammps_env",
    "make_plan", "model_block", "prepare_packing", "qs_step_block", "read_markers", "render",
    "resume_input", "run_attrs", "run_lammps", "run_simulation", "simulate", "template_text",
    "workdir_for",
]
