"""One writer per run file (issue 26, cases 1, 2 and 6): two real ``jamflow simulate``
processes on the same ``--out``, ``--overwrite`` beside a running writer, readers of a file
being written, and ``--overwrite`` that replaces the old run only once the new one is done."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from jamflow.io.runfile import open_run
from jamflow.io.runlock import RunLocked, WriterLock, lock_holder, lock_path
from jamflow.params import get_parameter_set
from jamflow.simulate import SimulationError, run_simulation
from jamflow.simulate.inputs import DATA_FILE, initial_data

SRC = str(Path(__file__).resolve().parents[1] / "src")
ENV = dict(os.environ, PYTHONPATH=SRC + os.pathsep + os.environ.get("PYTHONPATH", ""))
#: a tiny finite-rate run: N 64, 3 frames 1000 steps apart (a few seconds)
ARGS = ["--set", "I", "--N", "64", "--protocol", "finite_rate", "--rate", "5e-3",
        "--strain-max", "0.02", "--frame-interval", "0.01", "--set-override",
        "prep_anneal_steps=200", "--quiet"]
KW = dict(protocol="finite_rate", rate=5e-3, strain_max=0.02, frame_interval=0.01, N=64,
          overrides={"prep_anneal_steps": 200}, progress=False)


def _simulate(seed: int, out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "jamflow.cli", "simulate", "--seed",
                             str(seed), *ARGS, "--out", str(out), *extra], env=ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def _wait_for(cond, proc: subprocess.Popen, timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while not cond():
        assert proc.poll() is None, f"the writer ended early: {proc.communicate()}"
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.02)


def _assert_whole_run_of_seed(out: Path, seed: int, n_frames: int = 3) -> None:
    """The run file is complete and every file of it belongs to ``seed``'s run alone."""
    with open_run(out) as run:
        assert run.attrs["status"] == "complete" and len(run) == n_frames
        assert run.attrs["seed"] == seed
    work = out.with_name(out.stem + ".lammps")
    ps = get_parameter_set("I", {"N": 64, "prep_anneal_steps": 200})
    assert (work / DATA_FILE).read_text() == initial_data(ps, seed)
    assert f"(numpy, seed {seed})" in (work / "run.in").read_text()


@pytest.mark.slow
def test_two_simultaneous_writers_one_wins_the_other_touches_nothing(tmp_path):
    out = tmp_path / "s.h5"
    # as `... & ... & wait`; 6 frames, so that the winner is surely still at work when the
    # other reaches the lock (a second or two of Python start-up)
    longer = ("--strain-max", "0.05")
    a, b = _simulate(1, out, *longer), _simulate(2, out, *longer)
    results = {seed: (p.wait(timeout=300), p.communicate()) for seed, p in ((1, a), (2, b))}
    codes = {seed: rc for seed, (rc, _) in results.items()}
    assert sorted(codes.values()) == [0, 1], results
    winner = next(seed for seed, rc in codes.items() if rc == 0)
    loser = 3 - winner
    err = results[loser][1][1]
    assert "being written by another process" in err and "pid " in err
    assert "Traceback" not in err and "BlockingIOError" not in err
    _assert_whole_run_of_seed(out, winner, n_frames=6)
    assert not lock_path(out).exists()  # released by the winner


@pytest.mark.slow
def test_second_writer_named_holder_and_overwrite_harms_nothing(tmp_path):
    out = tmp_path / "same.h5"
    first = _simulate(1, out)
    try:
        _wait_for(lambda: lock_holder(out) is not None and out.exists(), first)
        # pause the writer (jamflow and its LAMMPS) so that it is surely still running while
        # the others try; it keeps its lock
        os.killpg(first.pid, signal.SIGSTOP)
        holder = lock_holder(out)
        assert f"pid {first.pid}" in holder
        # a reader mid-run: "being written", not "not a readable HDF5 file"
        try:
            with open_run(out) as run:
                assert run.attrs["status"] == "running"
        except RunLocked as exc:
            assert "being written by another process" in str(exc)
            assert f"pid {first.pid}" in str(exc)
        # `jamflow analyze` mid-run: one line, "being written" or the status and frames
        done = subprocess.run([sys.executable, "-m", "jamflow.cli", "analyze", str(out),
                               "--out", str(out.with_suffix(".csv")), "--no-progress"],
                              env=ENV, capture_output=True, text=True, timeout=120)
        assert done.returncode == 1 and "Traceback" not in done.stderr
        assert ("being written by another process" in done.stderr
                or "status 'running'" in done.stderr), done.stderr
        assert "not a readable HDF5 file" not in done.stderr
        for extra in ((), ("--overwrite",), ("--resume",)):
            second = _simulate(2, out, *extra)
            rc = second.wait(timeout=120)
            err = second.communicate()[1]
            assert rc == 1, (extra, err)
            assert f"being written by another process (pid {first.pid}" in err, (extra, err)
            assert "Traceback" not in err
        os.killpg(first.pid, signal.SIGCONT)
        assert first.wait(timeout=300) == 0, first.communicate()
    finally:
        if first.poll() is None:
            os.killpg(first.pid, signal.SIGKILL)
            first.wait()
    _assert_whole_run_of_seed(out, 1)


def test_writer_lock_is_exclusive_names_its_holder_and_dies_with_it(tmp_path):
    out = tmp_path / "x.h5"
    with WriterLock(out):
        assert f"pid {os.getpid()}" in lock_holder(out)
        # another process cannot take it
        code = ("import sys; from jamflow.io.runlock import WriterLock, RunLocked\n"
                f"try:\n    WriterLock({str(out)!r}).acquire()\nexcept RunLocked as e:\n"
                "    print(e); sys.exit(3)\n")
        done = subprocess.run([sys.executable, "-c", code], env=ENV, capture_output=True,
                              text=True)
        assert done.returncode == 3 and f"pid {os.getpid()}" in done.stdout
    assert lock_holder(out) is None and not lock_path(out).exists()
    # a holder killed with SIGKILL leaves no stale lock: the kernel drops flock locks
    holder = subprocess.Popen([sys.executable, "-c", "import time; from jamflow.io.runlock import "
                               f"WriterLock; WriterLock({str(out)!r}).acquire(); print('ok', "
                               "flush=True); time.sleep(60)"], env=ENV, stdout=subprocess.PIPE,
                              text=True)
    assert holder.stdout.readline().strip() == "ok"
    assert lock_holder(out) is not None
    holder.kill()
    holder.wait()
    assert lock_holder(out) is None
    with WriterLock(out):
        pass


@pytest.mark.slow
def test_overwrite_replaces_the_old_run_only_when_the_new_one_is_complete(tmp_path):
    out = tmp_path / "run.h5"
    run_simulation("I", seed=1, out=out, **KW)
    before = out.read_bytes()
    with open_run(out) as run:
        pos1 = run.frame(-1)["pos"]
    # a new run that fails (here: no LAMMPS) leaves the old file and work folder as they were
    with pytest.raises(SimulationError):
        run_simulation("I", seed=2, out=out, overwrite=True, lmp="/bin/false", **KW)
    assert out.read_bytes() == before
    assert (tmp_path / "run.lammps" / "run.in").exists()
    _assert_whole_run_of_seed(out, 1)
    # a new run that completes replaces both
    run_simulation("I", seed=2, out=out, overwrite=True, **KW)
    _assert_whole_run_of_seed(out, 2)
    with open_run(out) as run:
        assert run.attrs["workdir"] == str(tmp_path / "run.lammps")
        assert not np.array_equal(run.frame(-1)["pos"], pos1)
    assert not (tmp_path / "run.overwrite.h5").exists()
    assert not (tmp_path / "run.overwrite.lammps").exists()
    assert not (tmp_path / "run.lammps.replaced").exists()
    # and it still resumes (extends) from its own work folder
    run_simulation("I", seed=2, out=out, resume=True, **{**KW, "strain_max": 0.03})
    with open_run(out) as run:
        assert len(run) == 4 and run.attrs["status"] == "complete"
