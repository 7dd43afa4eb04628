"""The simulation layer: parameter set + seed -> LAMMPS runs -> a per-run HDF5 file of frames.

jamflow renders real LAMMPS input files from the templates in ``jamflow/templates/`` into a
work directory next to the run file (``run.h5`` -> ``run.lammps/``) and runs them with the
``lmp`` executable (under an MPI launcher when ``ranks > 1``). LAMMPS writes one per-atom and
one local dump per frame, a restart file at every frame boundary and a marker line in
``frames.txt`` once a frame is complete. jamflow follows ``frames.txt``, converts every complete
frame into the run file (:mod:`jamflow.runfile`), flushes it, and then deletes the frame's dumps
and the older restart files. ``cd run.lammps && lmp -in run.in`` reruns a run by hand.

Resuming (``resume=True``) continues from the restart file of the last frame in the run file;
nothing after that frame is trusted.
"""

from __future__ import annotations

import ctypes
import json
import math
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from jamflow import __version__
from jamflow.params import ParameterSet, get_parameter_set

PROTOCOLS = ("quasistatic", "finite_rate")
DEFAULT_RATE = 5e-4
MARKER_FIELDS = ("index", "step", "strain", "relax_steps", "converged", "fmax", "tmax", "ke",
                 "press", "pxx", "pyy", "pxy", "pxx_virial", "pyy_virial", "pxy_virial")


class SimulationError(RuntimeError):
    """A LAMMPS run failed; the message names the run and quotes LAMMPS's ERROR line."""


# ----------------------------------------------------------------------------- templates
def template_text(name: str) -> str:
    """The raw text of ``templates/<name>.in``."""
    return resources.files("jamflow").joinpath("templates", f"{name}.in").read_text()


_PLACEHOLDER = re.compile(r"@\{(\w+)\}")


def render(name: str, **values: Any) -> str:
    """Fill the ``@{key}`` placeholders of a template; a missing key is an error naming it."""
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
    if not isinstance(seed, int) or seed < 0 or seed > 10_000_000:
        raise ValueError(f"seed must be an integer in 0..10000000, got {seed!r}")
    return {"seed_anneal": 7919 * seed + 12345}


def damping_blocks(ps: ParameterSet, affine: bool) -> tuple[str, str]:
    """LAMMPS lines for the translational and the rotational global damping (eqs. 7-8)."""
    g1, g2 = ps.damping_coefficients()
    if g1 == 0:
        return "# eta = 0: no global damping", "# eta = 0: no rotational damping"
    scale = f"scale 2 {g2 / g1!r}"
    rot = f"fix             visrot all viscous/sphere {g1!r} {scale}"
    if affine:
        coef = f"{ps.eta!r}*mass" if ps.eta_mass_scaled else f"{ps.eta!r}"
        trans = (
            "# global damping relative to the affine streaming velocity gdot*(y-ylo)\n"
            f"variable        dampx atom -{coef}*(vx-v_gdot*(y-ylo))\n"
            f"variable        dampy atom -{coef}*vy\n"
            "fix             visc all addforce v_dampx v_dampy 0.0"
        )
    else:
        trans = ("# global damping of the absolute velocity\n"
                 f"fix             visc all viscous {g1!r} {scale}")
    return trans, rot


def model_block(ps: ParameterSet, thermo_every: int = 10000) -> str:
    """The contact model, integrator, computes and thermo (fresh runs and resumes alike)."""
    g1, g2 = ps.damping_coefficients()
    _, rot = damping_blocks(ps, affine=False)
    return render(
        "model", **_contact_coeffs(ps),
        skin=float(ps.skin), dt=float(ps.dt), rot_damping=rot,
        eta_scale2=float(g2 / g1) if g1 else 1.0, qs_tol=float(ps.qs_tol),
        gamma_atom=f"{ps.eta!r}*mass" if ps.eta_mass_scaled else f"{ps.eta!r}",
        thermo_every=int(thermo_every),
    )


DATA_FILE = "initial.data"


def system_block(ps: ParameterSet, seed: int) -> str:
    return render(
        "system", N=ps.N, d_small=float(ps.d_small), d_large=float(ps.d_large),
        phi=float(ps.phi), rho=float(ps.rho), seed=seed, data_file=DATA_FILE,
    )


def initial_data(ps: ParameterSet, seed: int) -> str:
    """LAMMPS data file of the random insertion: N/2 small then N/2 large disks, uniform in the
    square box of side ``ps.box_length`` (numpy's default generator seeded with ``seed``)."""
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
    """The preparation protocol as recorded in the run file."""
    return {
        "method": "random insertion at phi, FIRE (frictionless Hookean k_n), "
        + ("frictionless anneal, FIRE" if ps.prep_anneal_steps else "no anneal"),
        "anneal_steps": ps.prep_anneal_steps,
        "anneal_temperature": ps.prep_anneal_temperature,
        "fire_ftol": ps.prep_ftol,
        "fire_max_iter": ps.prep_max_iter,
    }


def prepare_block(ps: ParameterSet, seed: int) -> str:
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
        rc12=float((ps.d_small + ps.d_large) / 2), skin=float(ps.skin), dt=float(ps.dt),
        anneal_block=anneal, **common,
    )


def frame_dumps(every: int, tag: str) -> str:
    return render("frame_dumps", dump_every=every, dump_tag=tag)


# ----------------------------------------------------------------------------- planning
@dataclass(frozen=True)
class Plan:
    """How many frames, and how far apart (strain and, for finite rate, steps)."""

    protocol: str
    rate: float
    frame_strain: float
    frame_steps: int  # finite rate: MD steps between frames; quasi-static: 0
    n_frames: int  # including frame 0 at zero strain
    strain_max: float

    def frame_tag(self, k: int, step: int) -> str:
        """The name part of frame k's dump and restart files."""
        return str(step) if self.protocol == "finite_rate" else str(k)


def make_plan(ps: ParameterSet, protocol: str, strain_max: float, rate: float | None = None,
              frame_interval: float | None = None) -> Plan:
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
        steps = round(interval / (rate * ps.dt))
        if steps < 1 or abs(steps * rate * ps.dt - interval) > 1e-6 * interval:
            raise ValueError(
                f"frame_interval {interval!r} must be a whole number of MD steps of strain "
                f"rate*dt = {rate * ps.dt!r}"
            )
        interval = steps * rate * ps.dt
    else:
        if rate is not None:
            raise ValueError("rate applies to finite_rate shear only")
        rate, steps = 0.0, 0
    n = int(math.floor(strain_max / interval + 1e-9)) + 1
    return Plan(protocol, rate, interval, steps, n, float(strain_max))


def protocol_block(ps: ParameterSet, plan: Plan, first_frame: int, resume_step: int | None,
                   from_packing: bool = False) -> str:
    """Shear commands from frame ``first_frame`` (0 for a fresh run) to the last frame.

    ``from_packing``: the restart is a prepared packing (frame 0) rather than a frame of this
    shear, so the velocities are set as at the start of a fresh shear.
    """
    fresh = resume_step is None
    if plan.protocol == "finite_rate":
        trans, _ = damping_blocks(ps, affine=ps.damping == "affine")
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
            skip_upto=-1 if fresh else resume_step,
            frame_dumps=frame_dumps(plan.frame_steps, "*"), step0=0, dt=float(ps.dt),
            end_step=(plan.n_frames - 1) * plan.frame_steps,
            # the restart command writes only after the first step: frame 0 needs its own
            restart_zero="write_restart   restarts/frame.0.restart" if fresh else "",
        )
    # quasi-static: the box is at rest while relaxing, so affine damping = absolute damping
    trans, _ = damping_blocks(ps, affine=False)
    rest = "velocity        all set 0.0 0.0 0.0\n" if from_packing else ""
    return rest + render(
        "quasistatic", k_first=first_frame, k_last=plan.n_frames - 1,
        frame_strain=float(plan.frame_strain), qs_ramp_steps=ps.qs_ramp_steps,
        qs_tol=float(ps.qs_tol), qs_check_every=ps.qs_check_every,
        qs_max_steps=ps.qs_max_steps, trans_damping=trans,
        qs_step=qs_step_block(ps, plan.frame_strain),
        no_step_frame=0 if fresh else -1, frame_dumps=frame_dumps(1, "${k}"),
    )


def qs_step_block(ps: ParameterSet, strain: float) -> str:
    """One quasi-static strain step (affine ramp with forces off); see templates/qs_step.in."""
    ramp_rate = strain / (ps.qs_ramp_steps * ps.dt)
    return render("qs_step", frame_strain=float(strain), ramp_rate=float(ramp_rate),
                  qs_ramp_steps=ps.qs_ramp_steps, **_contact_coeffs(ps))


def _contact_coeffs(ps: ParameterSet) -> dict[str, float]:
    return dict(k_n=float(ps.k_n), eta_n=float(ps.eta_n), k_t=float(ps.k_t),
                x_t=float(ps.eta_t / ps.eta_n) if ps.eta_n > 0 else 0.0, mu=float(ps.mu))


def header(ps: ParameterSet, seed: int, plan: Plan, note: str) -> str:
    return (
        f"# jamflow {__version__} LAMMPS input: {note}\n"
        f"# parameter set {ps.name!r}, seed {seed}, protocol {plan.protocol}"
        + (f", rate {plan.rate!r}" if plan.protocol == "finite_rate" else "")
        + f", {plan.n_frames} frames every {plan.frame_strain!r} strain\n"
        "# run with: lmp -in <this file>  (in this directory)\n"
    )


def fresh_input(ps: ParameterSet, seed: int, plan: Plan) -> str:
    """The complete LAMMPS input of a new run: preparation, then shear."""
    return "\n".join([
        header(ps, seed, plan, "new run"),
        system_block(ps, seed),
        prepare_block(ps, seed),
        model_block(ps),
        protocol_block(ps, plan, 0, None),
    ])


def resume_input(ps: ParameterSet, seed: int, plan: Plan, frame: int, step: int,
                 restart_file: str, from_packing: bool = False) -> str:
    note = "start from a prepared packing" if from_packing else f"resume after frame {frame}"
    return "\n".join([
        header(ps, seed, plan, note),
        render("resume", resume_frame=frame, resume_step=step, restart_file=restart_file),
        model_block(ps),
        protocol_block(ps, plan, frame + 1, step, from_packing=from_packing),
    ])


# ----------------------------------------------------------------------------- running
def find_lmp() -> str:
    """The ``lmp`` executable: the PyPI wheel's binary, else ``lmp`` next to Python or on PATH.

    The wheel's ``lmp`` entry point is a Python wrapper that starts the real binary as a child
    of its own; run the binary directly (with the wrapper's library path, see
    :func:`lammps_env`) so that killing jamflow also kills LAMMPS and leaves no orphan.
    """
    try:
        import importlib.util

        spec = importlib.util.find_spec("lammps")
        if spec is not None and spec.origin:
            binary = Path(spec.origin).with_name("lmp")
            if binary.exists() and os.access(binary, os.X_OK):
                return str(binary)
    except (ImportError, ValueError):
        pass
    cand = Path(sys.executable).with_name("lmp")
    if cand.exists():
        return str(cand)
    found = shutil.which("lmp")
    if not found:
        raise FileNotFoundError("the LAMMPS executable 'lmp' is not in the venv or on PATH")
    return found


def lammps_env() -> dict[str, str]:
    """Environment for LAMMPS: the pip ``mpich`` library directory on LD_LIBRARY_PATH, as the
    wheel's own ``lmp`` wrapper sets it (the binary fails on ``libmpi.so.12`` without it)."""
    env = dict(os.environ)
    try:
        from importlib import metadata

        libs = [p for p in (metadata.files("mpich") or []) if "libmpi.so" in str(p)]
        if libs:
            mpi_lib = str(Path(libs[0].locate()).parent)
            old = env.get("LD_LIBRARY_PATH", "")
            if mpi_lib not in old.split(os.pathsep):
                env["LD_LIBRARY_PATH"] = f"{old}{os.pathsep}{mpi_lib}" if old else mpi_lib
    except Exception:  # noqa: BLE001 - no pip mpich: LAMMPS from conda or a module system
        pass
    return env


def lammps_command(input_name: str, ranks: int = 1, mpi_launcher: str = "mpirun",
                   lmp: str | None = None) -> list[str]:
    """``lmp -in FILE`` (prefixed by the launcher when ``ranks > 1``).

    ``mpi_launcher`` is split like a shell word list; ``{ranks}`` in it is replaced by the rank
    count, otherwise ``-np RANKS`` is appended (mpirun/mpiexec style).
    """
    if not isinstance(ranks, int) or ranks < 1:
        raise ValueError(f"ranks must be a positive integer, got {ranks!r}")
    cmd = [lmp or find_lmp(), "-in", input_name, "-log", "log.lammps", "-nocite"]
    if ranks == 1:
        return cmd
    if not mpi_launcher.strip():
        mpi_launcher = "mpirun"  # the workflow's default resource is "" (one-rank runs)
    if "{ranks}" in mpi_launcher:
        prefix = shlex.split(mpi_launcher.replace("{ranks}", str(ranks)))
    else:
        prefix = shlex.split(mpi_launcher) + ["-np", str(ranks)]
    if shutil.which(prefix[0]) is None and not Path(prefix[0]).exists():
        venv_bin = Path(sys.executable).with_name(prefix[0])
        if not venv_bin.exists():
            raise FileNotFoundError(f"MPI launcher {prefix[0]!r} not found")
        prefix[0] = str(venv_bin)
    return prefix + cmd


class Terminated(BaseException):
    """jamflow received SIGTERM while LAMMPS ran."""


def _raise_terminated(signum, frame):
    raise Terminated(f"terminated by signal {signum}")


def _die_with_parent() -> None:  # pragma: no cover - runs in the child
    """Let the kernel kill LAMMPS when jamflow dies (so a killed run leaves no orphan)."""
    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except OSError:
        pass


def lammps_error(workdir: Path) -> str | None:
    """LAMMPS's own ERROR line from the screen output or the log, if there is one."""
    for name in ("lammps.out", "log.lammps"):
        path = workdir / name
        if not path.exists():
            continue
        for line in path.read_text(errors="replace").splitlines():
            if line.startswith("ERROR") or " ERROR: " in line or line.startswith("MPI_ABORT"):
                return line.strip()
    return None


def lammps_version(workdir: Path) -> str:
    path = workdir / "lammps.out"
    if path.exists():
        for line in path.read_text(errors="replace").splitlines():
            m = re.match(r"LAMMPS \((.+)\)", line)
            if m:
                return m.group(1)
    return "unknown"


def run_lammps(input_text: str, input_name: str, workdir: Path, label: str, ranks: int = 1,
               mpi_launcher: str = "mpirun", on_poll=None, poll_interval: float = 0.05,
               lmp: str | None = None) -> None:
    """Write ``input_text`` to ``workdir/input_name`` and run LAMMPS on it there.

    ``on_poll(finished: bool)`` is called while LAMMPS runs and once after it exits cleanly.
    A non-zero exit raises :class:`SimulationError` quoting LAMMPS's ERROR line.
    """
    workdir = Path(workdir)
    (workdir / input_name).write_text(input_text)
    cmd = lammps_command(input_name, ranks, mpi_launcher, lmp)
    with open(workdir / "lammps.out", "ab") as out:
        out.write(f"\n# jamflow: {shlex.join(cmd)}\n".encode())
        out.flush()
        proc = subprocess.Popen(cmd, cwd=workdir, stdout=out, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, preexec_fn=_die_with_parent,
                                env=lammps_env())
        # SIGTERM (how Snakemake and Slurm stop a job) would end Python without cleanup;
        # turn it into an exception so LAMMPS is stopped and the stored frames stay valid
        previous = None
        if threading.current_thread() is threading.main_thread():
            previous = signal.signal(signal.SIGTERM, _raise_terminated)
        try:
            while proc.poll() is None:
                if on_poll is not None:
                    on_poll(False)
                time.sleep(poll_interval)
        except BaseException:
            proc.kill()
            proc.wait()
            raise
        finally:
            if previous is not None:
                signal.signal(signal.SIGTERM, previous)
    rc = proc.returncode
    if rc != 0:
        err = lammps_error(workdir) or "no ERROR line (killed?)"
        how = f"signal {-rc}" if rc < 0 else f"exit code {rc}"
        raise SimulationError(
            f"run {label}: LAMMPS failed ({how}) on {input_name}: {err} "
            f"[see {workdir / 'lammps.out'}]"
        )
    if on_poll is not None:
        on_poll(True)


def read_markers(path: Path) -> dict[int, dict[str, Any]]:
    """Complete ``FRAME`` lines of ``frames.txt`` by frame index (the last one of an index wins)."""
    out: dict[int, dict[str, Any]] = {}
    if not path.exists():
        return out
    text = path.read_text()
    for line in text.splitlines(keepends=True):
        if not line.endswith("\n") or not line.startswith("FRAME "):
            continue
        parts = line.split()[1:]
        if len(parts) != len(MARKER_FIELDS):
            continue
        rec: dict[str, Any] = {}
        for key, val in zip(MARKER_FIELDS, parts, strict=True):
            rec[key] = float(val)
        for key in ("index", "step", "relax_steps"):
            rec[key] = int(round(rec[key]))
        rec["converged"] = bool(rec["converged"])
        out[rec["index"]] = rec
    return out


# ----------------------------------------------------------------------------- the run
def workdir_for(out: str | Path) -> Path:
    out = Path(out)
    return out.with_name(out.stem + ".lammps")


def run_simulation(
    param_set: str | ParameterSet = "II",
    seed: int = 0,
    protocol: str = "quasistatic",
    strain_max: float = 0.3,
    out: str | Path = "run.h5",
    rate: float | None = None,
    frame_interval: float | None = None,
    N: int | None = None,
    overrides: dict[str, Any] | None = None,
    extra_sets: dict[str, dict[str, Any]] | None = None,
    ranks: int = 1,
    mpi_launcher: str = "mpirun",
    resume: bool = False,
    overwrite: bool = False,
    progress: bool = True,
    keep_files: bool = False,
    lmp: str | None = None,
    packing: str | Path | None = None,
) -> Path:
    """Run one simulation and write (or extend) its run file; return the run file's path.

    ``param_set`` is a set name (looked up with ``overrides``/``extra_sets``; ``N`` is a
    shortcut for ``overrides["N"]``) or a :class:`ParameterSet`. With ``resume=True`` an
    existing run file is continued from its last frame (its stored parameters must match);
    without it an existing file is an error unless ``overwrite=True``.

    ``packing`` is a prepared packing from :func:`prepare_packing` (a run file holding frame 0
    only, with its restart file): the run then starts from that state instead of preparing
    its own, so every rate of a campaign entry shears the same initial packing of a seed.
    """
    from jamflow.dumps import build_frame, read_dump
    from jamflow.runfile import RunWriter

    out = Path(out)
    overrides = dict(overrides or {})
    if N is not None:
        overrides["N"] = N
    if isinstance(param_set, ParameterSet):
        ps = param_set
        if overrides:
            import dataclasses

            from jamflow.params import _check_keys, _coerce

            _check_keys(overrides, where="override")
            ps = dataclasses.replace(ps, **_coerce(overrides))
        ps = ps.validate()
    else:
        ps = get_parameter_set(param_set, overrides, extra_sets)
    plan = make_plan(ps, protocol, strain_max, rate, frame_interval)
    _seeds(seed)
    workdir = workdir_for(out)
    label = str(out)

    if out.exists() and not resume and not overwrite:
        raise ValueError(f"{out} exists: pass resume=True (--resume) to continue it, "
                         "or overwrite=True (--overwrite) to start again")
    writer = None
    start_frame = 0
    if resume and out.exists():
        writer = RunWriter.open_append(out)
        _check_same_run(writer, ps, seed, plan, out)
        start_frame = writer.n_frames
        if writer.h5.attrs.get("n_frames_target", 0) != plan.n_frames:
            writer.set_attrs(n_frames_target=plan.n_frames, strain_max=plan.strain_max)
    if writer is None or start_frame == 0:
        if writer is not None:
            writer.close()
        if workdir.exists():
            shutil.rmtree(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "frames").mkdir(exist_ok=True)
    (workdir / "restarts").mkdir(exist_ok=True)

    if start_frame == 0 and packing is not None:
        writer = _start_from_packing(Path(packing), out, workdir, ps, seed, plan)
        start_frame = 1
    if start_frame == 0:
        text = fresh_input(ps, seed, plan)
        (workdir / DATA_FILE).write_text(initial_data(ps, seed))
        input_name = "run.in"
        (workdir / "frames.txt").write_text("")
        writer = RunWriter.create(out, run_attrs(ps, seed, plan, workdir, lammps_input=text))
    else:
        last = start_frame - 1
        if start_frame >= plan.n_frames:
            writer.set_attrs(status="complete")
            writer.close()
            _say(progress, f"[{label}] already has {start_frame} frames; nothing to do")
            return out
        g = writer.h5["frames"][f"{last:06d}"]
        step = int(g.attrs["step"])
        restart = Path("restarts") / f"frame.{plan.frame_tag(last, step)}.restart"
        if not (workdir / restart).exists():
            writer.close()
            raise ValueError(f"{out}: cannot resume, restart file {workdir / restart} of frame "
                             f"{last} is missing")
        _clean_after(workdir, plan, last, step)
        from_packing = last == 0 and bool(writer.h5.attrs.get("packing", ""))
        text = resume_input(ps, seed, plan, last, step, str(restart), from_packing)
        input_name = f"resume.{last}.in"
        inputs = json.loads(writer.h5.attrs.get("lammps_resume_inputs", "[]"))
        writer.set_attrs(lammps_resume_inputs=inputs + [text], status="running")

    t0 = time.monotonic()
    state = {"next": start_frame, "last_report": 0.0}

    def commit(finished: bool) -> None:
        markers = read_markers(workdir / "frames.txt")
        while state["next"] < plan.n_frames:
            k = state["next"]
            if k not in markers:
                break
            # finite rate: frame k's dumps and restart are complete once the marker of frame
            # k+1 is printed (it comes first in a step) or LAMMPS has exited cleanly
            if plan.protocol == "finite_rate" and not finished and (k + 1) not in markers:
                break
            m = markers[k]
            tag = plan.frame_tag(k, m["step"])
            atoms = next(read_dump(workdir / "frames" / f"atoms.{tag}.dump"))
            contacts = next(read_dump(workdir / "frames" / f"contacts.{tag}.dump"))
            meta = {key: m[key] for key in MARKER_FIELDS if key not in ("index", "strain")}
            frame = build_frame(atoms, contacts, k, m["strain"], rho=ps.rho, meta=meta)
            frame.meta["n_contacts"] = int(frame.arrays["ci"].size)
            writer.append(frame)
            if not keep_files:
                for kind in ("atoms", "contacts"):
                    (workdir / "frames" / f"{kind}.{tag}.dump").unlink(missing_ok=True)
                _drop_old_restarts(workdir, plan, keep=tag)
            state["next"] = k + 1
            now = time.monotonic()
            if progress and (now - state["last_report"] > 1.0 or k + 1 == plan.n_frames
                             or plan.protocol == "quasistatic"):
                state["last_report"] = now
                extra = (f", relaxed in {m['relax_steps']} steps"
                         f"{'' if m['converged'] else ' (NOT converged)'}"
                         if plan.protocol == "quasistatic" else "")
                _say(True, f"[{label}] frame {k + 1}/{plan.n_frames} strain {m['strain']:.6g}"
                     f"{extra}, {now - t0:.1f} s")

    try:
        run_lammps(text, input_name, workdir, label, ranks, mpi_launcher, on_poll=commit,
                   lmp=lmp)
    except SimulationError as exc:
        commit(False)  # keep every frame that did complete
        writer.set_attrs(status="failed", error=str(exc))
        writer.close()
        raise
    except BaseException as exc:
        # e.g. a dump that cannot be read, or Ctrl-C: the stored frames stay valid, the run
        # is not complete
        status = "interrupted" if isinstance(exc, KeyboardInterrupt) else "failed"
        writer.set_attrs(status=status, error=f"{type(exc).__name__}: {exc}")
        writer.close()
        raise
    writer.set_attrs(lammps_version=lammps_version(workdir))
    prepared = workdir / "prepared.txt"
    if start_frame == 0 and prepared.exists():
        # e.g. "PREPARED energy 1e-17 fnorm 3e-9 press 1e-9": the state the shear starts from
        words = prepared.read_text().split()
        info = dict(zip(words[1::2], map(float, words[2::2]), strict=False))
        writer.set_attrs(preparation_result=info)
    if state["next"] != plan.n_frames:
        writer.set_attrs(status="failed", error=f"LAMMPS finished after {state['next']} of "
                         f"{plan.n_frames} frames")
        writer.close()
        raise SimulationError(f"run {label}: LAMMPS finished but only {state['next']} of "
                              f"{plan.n_frames} frames were written [see {workdir}]")
    writer.set_attrs(status="complete")
    writer.close()
    return out


def run_attrs(ps: ParameterSet, seed: int, plan: Plan, workdir: Path, **extra: Any
              ) -> dict[str, Any]:
    """The attributes a new run file starts with; ``extra`` adds or replaces entries."""
    attrs = {
        "params": ps.to_dict(),
        "set_name": ps.name,
        "protocol": plan.protocol,
        "rate": plan.rate,
        "seed": seed,
        "strain_max": plan.strain_max,
        "frame_interval": plan.frame_strain,
        "frame_steps": plan.frame_steps,
        "n_frames_target": plan.n_frames,
        "damping": ps.damping,
        "eta_mass_scaled": ps.eta_mass_scaled,
        "preparation": preparation_info(ps),
        "jamflow_version": __version__,
        "lammps_version": "unknown",
        "lammps_input": "",
        "lammps_resume_inputs": [],
        "workdir": str(workdir),
    }
    attrs.update(extra)
    return attrs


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
    ``<out stem>.lammps/restarts``; :func:`run_simulation` with ``packing=out`` shears it.
    """
    # finite-rate protocol with no strain: frame 0 is the prepared state itself, at step 0, so
    # the shear that starts from it counts strain from step 0 in either protocol
    return run_simulation(
        param_set, seed=seed, protocol="finite_rate", strain_max=0.0, out=out,
        overrides=overrides, extra_sets=extra_sets, overwrite=overwrite, progress=progress,
        keep_files=False, lmp=lmp,
    )


def _packing_restart(packing: Path) -> Path:
    return workdir_for(packing) / "restarts" / "frame.0.restart"


def _start_from_packing(packing: Path, out: Path, workdir: Path, ps: ParameterSet, seed: int,
                        plan: Plan):
    """Begin a run with the frame 0 and restart file of a prepared packing.

    Returns the open writer of the new run file, which then holds frame 0; the shear resumes
    from there like any resumed run.
    """
    from jamflow.runfile import FrameData, RunWriter, open_run

    if not packing.exists():
        raise FileNotFoundError(f"no prepared packing {packing}")
    restart = _packing_restart(packing)
    if not restart.exists():
        raise ValueError(f"packing {packing}: its restart file {restart} is missing")
    with open_run(packing) as prep:
        attrs = dict(prep.attrs)
        stored = attrs.get("params", {})
        diff = sorted(k for k, v in ps.to_dict().items()
                      if k not in ("description", "name") and stored.get(k) != v)
        if diff:
            raise ValueError(f"packing {packing} was prepared with other parameters: "
                             + ", ".join(f"{k} {stored.get(k)!r} != {getattr(ps, k)!r}"
                                         for k in diff))
        if int(attrs.get("seed", -1)) != seed:
            raise ValueError(f"packing {packing} has seed {attrs.get('seed')}, not {seed}")
        if len(prep) < 1:
            raise ValueError(f"packing {packing} holds no frame")
        f0 = prep.frame(0)
    frame = FrameData(index=0, strain=0.0, step=f0.step, box=f0.box, arrays=dict(f0.arrays),
                      meta=dict(f0.meta), origin=f0.origin)
    writer = RunWriter.create(out, run_attrs(
        ps, seed, plan, workdir,
        preparation=attrs.get("preparation", preparation_info(ps)),
        preparation_result=attrs.get("preparation_result", {}),
        packing=str(packing),
        lammps_version=attrs.get("lammps_version", "unknown"),
        lammps_input=attrs.get("lammps_input", ""),
    ))
    writer.append(frame)
    tag = plan.frame_tag(0, f0.step)
    shutil.copy(restart, workdir / "restarts" / f"frame.{tag}.restart")
    (workdir / "frames.txt").write_text("")
    return writer


def _say(progress: bool, msg: str) -> None:
    if progress:
        print(msg, file=sys.stderr, flush=True)


def _restart_tag(path: Path) -> str:
    return path.name[len("frame."):-len(".restart")]


def _drop_old_restarts(workdir: Path, plan: Plan, keep: str) -> None:
    """Delete restart files of frames before ``keep`` (the newest committed frame)."""
    for p in (workdir / "restarts").glob("frame.*.restart"):
        tag = _restart_tag(p)
        if tag.isdigit() and int(tag) < int(keep):
            p.unlink(missing_ok=True)


def _clean_after(workdir: Path, plan: Plan, last: int, step: int) -> None:
    """Before a resume: forget everything an interrupted run left after frame ``last``."""
    keep = int(plan.frame_tag(last, step))
    for p in (workdir / "restarts").glob("frame.*.restart"):
        tag = _restart_tag(p)
        if tag.isdigit() and int(tag) > keep:
            p.unlink()
    for p in (workdir / "frames").glob("*.dump"):
        p.unlink()
    markers = workdir / "frames.txt"
    if markers.exists():
        lines = [ln for ln in markers.read_text().splitlines(keepends=True)
                 if ln.startswith("FRAME ") and ln.endswith("\n")
                 and int(ln.split()[1]) <= last]
        markers.write_text("".join(lines))


def _check_same_run(writer, ps: ParameterSet, seed: int, plan: Plan, out: Path) -> None:
    attrs = writer.h5.attrs
    stored = json.loads(attrs["params"])
    diff = sorted(k for k, v in ps.to_dict().items()
                  if k != "description" and stored.get(k) != v)
    problems = [f"parameter {k}: stored {stored.get(k)!r}, requested {getattr(ps, k)!r}"
                for k in diff]
    for key, want in (("protocol", plan.protocol), ("seed", seed), ("rate", plan.rate),
                      ("frame_interval", plan.frame_strain)):
        have = attrs[key]
        have = have.item() if hasattr(have, "item") else have
        if have != want:
            problems.append(f"{key}: stored {have!r}, requested {want!r}")
    if problems:
        writer.close()
        raise ValueError(f"{out}: cannot resume a different run: " + "; ".join(problems))

