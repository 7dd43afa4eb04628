"""Running LAMMPS: the ``lmp`` binary, its environment, MPI launchers, errors and signals."""

from __future__ import annotations

import ctypes
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path


class SimulationError(RuntimeError):
    """A LAMMPS run failed; the message names the run and quotes LAMMPS's ERROR line."""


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

    Parameters
    ----------
    input_name : str
        The input file.
    ranks : int
        MPI ranks, ``>= 1``.
    mpi_launcher : str
        The launcher command.
    lmp : str, optional
        The LAMMPS executable (default :func:`find_lmp`).

    Returns
    -------
    list of str
        The command.

    Raises
    ------
    ValueError
        If ``ranks`` is not a positive integer.
    FileNotFoundError
        If LAMMPS or the launcher is not found.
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
    """LAMMPS's own ERROR line from the screen output or the log, if there is one; a plugin
    that failed to load (whose fix style is then "unrecognized") is named before it.

    Parameters
    ----------
    workdir : Path
        The LAMMPS work directory.

    Returns
    -------
    str or None
        The ERROR line.
    """
    for name in ("lammps.out", "log.lammps"):
        path = workdir / name
        if not path.exists():
            continue
        cause = None
        for line in path.read_text(errors="replace").splitlines():
            if "Open of file" in line and "failed" in line or "plugin" in line.lower() \
                    and "fail" in line.lower():
                cause = cause or line.strip()
            if line.startswith("ERROR") or " ERROR: " in line or line.startswith("MPI_ABORT"):
                return f"{cause}; then {line.strip()}" if cause else line.strip()
    return None


def _signal_text(signum: int) -> str:
    try:
        name = signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"
    text = f"signal {signum} ({name})"
    if name in ("SIGBUS", "SIGSEGV", "SIGILL"):
        text += (": LAMMPS crashed, e.g. on a damaged shared library such as a truncated "
                 "damping plugin (jamflow.simulate.plugin verifies its cache before use)")
    elif name == "SIGKILL":
        text += ": killed (out of memory, a time limit, or by hand)"
    return text


def lammps_version(workdir: Path) -> str:
    """The LAMMPS version a run printed in ``lammps.out``.

    Parameters
    ----------
    workdir : Path
        The LAMMPS work directory.

    Returns
    -------
    str
        The version, or ``"unknown"``.
    """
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

    Parameters
    ----------
    input_text : str
        The LAMMPS input.
    input_name : str
        Its file name.
    workdir : Path
        Where LAMMPS runs.
    label : str
        The run's name in errors.
    ranks : int
        MPI ranks.
    mpi_launcher : str
        The launcher command.
    on_poll : callable, optional
        ``on_poll(finished)``.
    poll_interval : float
        Seconds between polls.
    lmp : str, optional
        The LAMMPS executable.

    Raises
    ------
    SimulationError
        If LAMMPS exits with an error.
    Terminated
        If jamflow receives SIGTERM (LAMMPS is stopped).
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
        err = lammps_error(workdir) or "no ERROR line"
        how = _signal_text(-rc) if rc < 0 else f"exit code {rc}"
        raise SimulationError(
            f"run {label}: LAMMPS failed ({how}) on {input_name}: {err} "
            f"[see {workdir / 'lammps.out'}]"
        )
    if on_poll is not None:
        on_poll(True)
