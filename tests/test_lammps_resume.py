"""Kill a real run mid-way and resume it: no frame lost, none duplicated, same trajectory."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from jamflow.io.runfile import open_run
from jamflow.simulate import run_simulation

pytestmark = pytest.mark.slow

SRC = str(Path(__file__).resolve().parents[1] / "src")
KW = dict(seed=3, protocol="finite_rate", rate=1e-4, frame_interval=1e-3, N=64,
          overrides={"prep_anneal_steps": 200}, progress=False)
STRAIN = 0.01
FIELDS = ("pos", "vel", "omega", "force", "torque", "image", "ci", "cj", "fn", "ft", "branch")


def _kill_midway(out: Path, min_markers: int = 6) -> None:
    cmd = [sys.executable, "-m", "jamflow.commands.simulate", "--set", "I", "--seed", "3",
           "--protocol", "finite_rate", "--rate", "1e-4", "--strain-max", str(STRAIN),
           "--frame-interval", "1e-3", "--N", "64", "--set-override", "prep_anneal_steps=200",
           "--out", str(out), "--quiet"]
    env = dict(os.environ, PYTHONPATH=SRC + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen(cmd, env=env, start_new_session=True)
    markers = out.with_name(out.stem + ".lammps") / "frames.txt"
    deadline = time.monotonic() + 120
    try:
        while time.monotonic() < deadline:
            if markers.exists() and markers.read_text().count("FRAME") >= min_markers:
                break
            assert proc.poll() is None, "the run finished before it could be killed"
            time.sleep(0.01)
        time.sleep(0.3)  # let jamflow commit a few frames
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # jamflow and its LAMMPS child
        proc.wait()


def _assert_same(fa, fb, atol=0.0):
    assert (fa.index, fa.step, fa.strain) == (fb.index, fb.step, fb.strain)
    for key in FIELDS:
        np.testing.assert_allclose(fa[key], fb[key], rtol=0, atol=atol, err_msg=key)


def test_kill_and_resume_matches_split_run(tmp_path):
    killed = tmp_path / "killed.h5"
    _kill_midway(killed)
    with open_run(killed) as run:
        n = len(run)
        assert not run.complete and run.attrs["status"] == "running"
        # every stored frame is whole
        for fr in run:
            assert fr.n_particles == 64
    assert 1 <= n < 11
    # the interrupted run left debris after its last stored frame; resume must ignore it
    run_simulation("I", strain_max=STRAIN, out=killed, resume=True, **KW)

    # reference: stop cleanly at the same frame boundary, then continue
    split = tmp_path / "split.h5"
    run_simulation("I", strain_max=(n - 1) * 1e-3, out=split, **KW)
    run_simulation("I", strain_max=STRAIN, out=split, resume=True, **KW)
    whole = tmp_path / "whole.h5"
    run_simulation("I", strain_max=STRAIN, out=whole, **KW)

    with open_run(killed) as a, open_run(split) as b, open_run(whole) as c:
        assert len(a) == len(b) == len(c) == 11
        assert a.complete and b.complete
        np.testing.assert_allclose(a.strains, 1e-3 * np.arange(11), rtol=1e-12)
        assert [fr.step for fr in a] == [5000 * k for k in range(11)]
        assert len(a.attrs["lammps_resume_inputs"]) == 1
        for k in range(11):
            # LAMMPS reproduces a restart to round-off (in practice bit for bit)
            _assert_same(a.frame(k), b.frame(k), atol=1e-12)
            if k < n:  # frames before the kill are those of an uninterrupted run
                _assert_same(a.frame(k), c.frame(k), atol=1e-12)
        # the uninterrupted run differs only by the force recomputation at the restart
        diff = np.abs(a.frame(10)["pos"] - c.frame(10)["pos"]).max()
        assert diff < 1e-5


def test_resume_refuses_a_different_run(tmp_path):
    out = tmp_path / "r.h5"
    run_simulation("I", strain_max=2e-3, out=out, **KW)
    with pytest.raises(ValueError, match="mu"):
        run_simulation("I", strain_max=3e-3, out=out, resume=True,
                       **{**KW, "overrides": {"prep_anneal_steps": 200, "mu": 0.5}})
    with pytest.raises(ValueError, match="exists"):
        run_simulation("I", strain_max=3e-3, out=out, **KW)
    # extending a finished run to a larger strain works and appends the missing frames
    run_simulation("I", strain_max=3e-3, out=out, resume=True, **KW)
    with open_run(out) as run:
        assert len(run) == 4 and run.complete


def test_quasistatic_resume_continues_the_same_trajectory(tmp_path):
    # in the quasi-static loop the state after a frame is fully set by positions, spins and
    # tangential history (velocities are reset by the next strain step), so a restart at a
    # frame boundary reproduces the uninterrupted run to round-off
    kw = dict(seed=4, protocol="quasistatic", N=32, progress=False,
              overrides={"phi": 0.75, "prep_anneal_steps": 200, "qs_max_steps": 50000})
    whole, split = tmp_path / "whole.h5", tmp_path / "split.h5"
    run_simulation("II", strain_max=0.004, out=whole, **kw)
    run_simulation("II", strain_max=0.002, out=split, **kw)
    run_simulation("II", strain_max=0.004, out=split, resume=True, **kw)
    with open_run(whole) as a, open_run(split) as b:
        assert len(a) == len(b) == 5
        for fa, fb in zip(a, b, strict=True):
            assert fa.meta["relax_steps"] == fb.meta["relax_steps"]
            _assert_same(fa, fb, atol=1e-12)


def _lammps_processes_in(workdir: Path) -> list[int]:
    """PIDs of processes whose working directory is ``workdir`` (LAMMPS runs there)."""
    pids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            if Path(os.readlink(entry / "cwd")) == workdir.resolve():
                pids.append(int(entry.name))
        except OSError:
            continue
    return pids


def test_sigterm_to_jamflow_stops_lammps_and_the_run_resumes(tmp_path):
    """Snakemake and Slurm stop a job with SIGTERM to jamflow alone: no LAMMPS may outlive it."""
    out = tmp_path / "term.h5"
    cmd = [sys.executable, "-m", "jamflow.commands.simulate", "--set", "I", "--seed", "3",
           "--protocol", "finite_rate", "--rate", "1e-4", "--strain-max", str(STRAIN),
           "--frame-interval", "1e-3", "--N", "64", "--set-override", "prep_anneal_steps=200",
           "--out", str(out), "--quiet"]
    env = dict(os.environ, PYTHONPATH=SRC + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen(cmd, env=env)
    workdir = out.with_name(out.stem + ".lammps")
    markers = workdir / "frames.txt"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if markers.exists() and markers.read_text().count("FRAME") >= 4:
            break
        assert proc.poll() is None, "the run finished before it could be stopped"
        time.sleep(0.01)
    assert _lammps_processes_in(workdir), "LAMMPS should be running in the work directory"
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=30) == 143
    time.sleep(0.5)
    assert _lammps_processes_in(workdir) == []
    with open_run(out) as run:
        n = len(run)
        assert run.attrs["status"] == "failed" and 1 <= n < 11
    run_simulation("I", strain_max=STRAIN, out=out, resume=True, **KW)
    with open_run(out) as run:
        assert run.complete and len(run) == 11
