"""jamflow on a real Slurm: a one-node cluster started from Debian's slurm-wlm packages.

The module-scoped fixture ``slurm`` runs ``.ci/slurm/up.sh`` (installs slurmctld, slurmd, munge
and slurm-client with apt-get when they are missing, starts the daemons, waits for the node to be
idle) and ``.ci/slurm/down.sh`` afterwards, which stops every daemon up.sh started, by PID. The
tests skip, with the reason, when they cannot have a cluster: not root, no apt-get or no package
registry (up.sh exit 2), or daemons that do not come up.

Every test here is marked ``slurm`` (and ``slow``): ``pytest -m "not slurm"`` leaves them out.
Measured here (2 shared cores): about 4.5 minutes in all, of which the campaign test (the tiny
campaign through Slurm, then locally) is 4. The time-limit/resubmission test takes another ~4
minutes and runs only with ``JAMFLOW_SLURM_LONG=1``.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import yaml

pytestmark = [pytest.mark.slurm, pytest.mark.slow]

REPO = Path(__file__).resolve().parents[1]
UP = REPO / ".ci" / "slurm" / "up.sh"
DOWN = REPO / ".ci" / "slurm" / "down.sh"
DATA = Path(__file__).resolve().parent / "data"
VENV_BIN = Path(sys.executable).parent


@dataclass
class Cluster:
    """A running test cluster: its state directory and the environment that reaches it."""

    state: Path
    env: dict[str, str]

    def run(self, *cmd: str, timeout: float = 60, cwd: Path | None = None) -> str:
        """Run a Slurm client command against this cluster; return its stdout."""
        proc = subprocess.run(
            cmd, env=self.env, cwd=cwd, capture_output=True, text=True, timeout=timeout
        )
        if proc.returncode != 0:
            raise AssertionError(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr}")
        return proc.stdout

    def job_record(self, jobid: str) -> dict[str, str]:
        """Slurm's own record of a job, as key -> value of ``scontrol show job -o``.

        Falls back to the jobcomp/filetxt history that up.sh configures, for jobs that slurmctld
        has already purged (MinJobAge).
        """
        proc = subprocess.run(
            ["scontrol", "show", "job", "-o", jobid],
            env=self.env, capture_output=True, text=True, timeout=30,
        )
        line = proc.stdout.strip() if proc.returncode == 0 else ""
        if not line:
            comp = self.state / "log" / "jobcomp.log"
            lines = comp.read_text().splitlines() if comp.exists() else []
            line = next((ln for ln in lines if ln.startswith(f"JobId={jobid} ")), "")
        record = dict(re.findall(r"(\w+)=(\S*)", line))
        if "Name" in record and "JobName" not in record:  # jobcomp spells it Name
            record["JobName"] = record["Name"]
        return record

    def wait_for_jobs(self, jobids: list[str], timeout: float = 300) -> None:
        """Wait until none of ``jobids`` is pending, running or completing."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            out = self.run("squeue", "-h", "-o", "%i", "-j", ",".join(jobids))
            if not out.strip():
                return
            time.sleep(1)
        raise AssertionError(f"Slurm jobs {jobids} still queued after {timeout} s")


def _test_env(state: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["JAMFLOW_SLURM_DIR"] = str(state)
    env["SLURM_CONF"] = str(state / "slurm.conf")
    # Jobs inherit this environment (sbatch --export=ALL): the venv's snakemake, jamflow, lmp and
    # the pip mpich's mpirun must come first on PATH on the "compute node" too.
    env["PATH"] = f"{VENV_BIN}{os.pathsep}{env.get('PATH', '')}"
    src = str(REPO / "src")
    env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def _alive(pid_file: Path) -> bool:
    try:
        os.kill(int(pid_file.read_text()), 0)
    except (OSError, ValueError):
        return False
    return True


@pytest.fixture(scope="module")
def slurm(tmp_path_factory) -> Cluster:
    if os.name != "posix" or os.geteuid() != 0:
        pytest.skip("the local Slurm test cluster needs root (slurmd, munged, apt-get)")
    if shutil.which("bash") is None:
        pytest.skip("no bash to run .ci/slurm/up.sh")
    # JAMFLOW_SLURM_DIR reuses a cluster that is already up (then it is left running).
    given = os.environ.get("JAMFLOW_SLURM_DIR")
    state = Path(given) if given else tmp_path_factory.mktemp("slurm")
    env = _test_env(state)
    owned = not (_alive(state / "slurmctld.up.pid") and _alive(state / "slurmd.up.pid"))
    proc = subprocess.run(
        ["bash", str(UP)], env=env, capture_output=True, text=True, timeout=900
    )
    if proc.returncode != 0:
        if owned:
            subprocess.run(["bash", str(DOWN)], env=env, capture_output=True, timeout=120)
        tail = "\n".join(proc.stderr.strip().splitlines()[-12:])
        why = "Slurm cannot be installed here" if proc.returncode == 2 else "Slurm did not start"
        pytest.skip(f"{why} (.ci/slurm/up.sh exit {proc.returncode}):\n{tail}")
    cluster = Cluster(state=state, env=env)
    yield cluster
    if owned:
        pids = {p.name: p.read_text().strip() for p in state.glob("*.up.pid")}
        down = subprocess.run(
            ["bash", str(DOWN)], env=env, capture_output=True, text=True, timeout=120
        )
        assert down.returncode == 0, down.stderr
        # down.sh must really have stopped what up.sh started.
        for name, pid in pids.items():
            assert not Path(f"/proc/{pid}").exists(), f"{name} ({pid}) survived down.sh"


# --------------------------------------------------------------------------------------------
# The cluster itself
# --------------------------------------------------------------------------------------------


def test_cluster_runs_a_batch_job(slurm: Cluster, tmp_path: Path) -> None:
    """sbatch --wrap hostname goes through slurmctld and slurmd and is recorded as COMPLETED."""
    out = tmp_path / "hostname.out"
    jobid = slurm.run(
        "sbatch", "--parsable", "--wait", "-o", str(out), "--wrap", "hostname; echo $SLURM_JOB_ID",
        timeout=120,
    ).strip().split(";")[0]
    assert jobid.isdigit()
    host, seen_id = out.read_text().split()
    assert host == os.uname().nodename.split(".")[0]
    assert seen_id == jobid  # the script ran inside that very job
    record = slurm.job_record(jobid)
    assert record["JobState"] == "COMPLETED", record
    assert record["ExitCode"] == "0:0"


# --------------------------------------------------------------------------------------------
# LAMMPS with 2 MPI ranks inside a Slurm job vs 1 rank
# --------------------------------------------------------------------------------------------


def _write_packing(path: Path, n: int = 128, phi: float = 0.84, seed: int = 7) -> None:
    """A random bidisperse (sigma 1.0 / 1.4, half each) disk packing at area fraction ``phi``,
    overlaps and all (the input relaxes it), as a LAMMPS ``atom_style sphere`` data file."""
    rng = np.random.default_rng(seed)
    d = np.where(np.arange(n) < n // 2, 1.0, 1.4)
    rng.shuffle(d)
    side = float(np.sqrt(np.sum(np.pi * d**2 / 4) / phi))
    xy = rng.uniform(0.0, side, size=(n, 2))
    lines = [
        "jamflow test packing",
        "",
        f"{n} atoms",
        "2 atom types",
        "",
        f"0 {side:.12f} xlo xhi",
        f"0 {side:.12f} ylo yhi",
        "-0.5 0.5 zlo zhi",
        "0 0 0 xy xz yz",
        "",
        "Atoms # sphere",
        "",
    ]
    for i in range(n):
        kind = 1 if d[i] < 1.2 else 2
        lines.append(f"{i + 1} {kind} {d[i]} 1.0 {xy[i, 0]:.12f} {xy[i, 1]:.12f} 0.0")
    path.write_text("\n".join(lines) + "\n")


def _read_table(path: Path) -> np.ndarray:
    """The input's output table: shape (n_strain_steps + 1, 4) = gamma, sxy, p, z."""
    table = np.loadtxt(path, comments="#", ndmin=2)
    assert table.shape[1] == 4, f"{path}: expected 4 columns, got {table.shape[1]}"
    return table


#: strain steps of the 2-rank comparison: 40 steps of 0.005 = strain 0.2, 5000 MD steps each.
N_STEPS, D_GAMMA, N_RELAX = 40, 0.005, 5000


def test_two_mpi_ranks_in_slurm_match_one_rank(slurm: Cluster, tmp_path: Path) -> None:
    """The same sheared packing run as a 1-rank and as a 2-rank (``mpirun -np 2 lmp``) Slurm job.

    Domain decomposition changes the order of force summation, so the trajectories may differ
    in the last bits and, through plastic events, drift apart; bitwise equality is not asked.
    Asked: over the last half of the strain (0.1 to 0.2) the mean shear stress agrees within
    5 % of the mean pressure and the mean contact number within 0.05 contacts per disk, and
    the 2-rank run really was one LAMMPS on a 2-by-1 processor grid inside a 2-task job.
    """
    _write_packing(tmp_path / "packing.data")
    lmp_args = (
        f"-in {DATA / 'shear2d_qs.in'} -var data packing.data -var nsteps {N_STEPS}"
        f" -var dgamma {D_GAMMA} -var nrelax {N_RELAX} -screen none"
    )
    jobs = {}
    for ranks in (1, 2):
        launch = f"mpirun -np {ranks} lmp" if ranks > 1 else "lmp"
        wrap = (
            f"echo slurm_job=$SLURM_JOB_ID ntasks=$SLURM_NTASKS; "
            f"{launch} {lmp_args} -var out r{ranks}.txt -log log{ranks}.lammps"
        )
        jobs[ranks] = slurm.run(
            "sbatch", "--parsable", f"--ntasks={ranks}", "--cpus-per-task=1", "--mem=1000",
            "-t", "10", "-o", f"job{ranks}.out", "--wrap", wrap, cwd=tmp_path,
        ).strip().split(";")[0]
    slurm.wait_for_jobs(list(jobs.values()), timeout=600)

    for ranks, jobid in jobs.items():
        record = slurm.job_record(jobid)
        assert record.get("JobState") == "COMPLETED", (record, _tail(tmp_path / f"job{ranks}.out"))
        banner = (tmp_path / f"job{ranks}.out").read_text()
        assert f"slurm_job={jobid} ntasks={ranks}" in banner
        log = (tmp_path / f"log{ranks}.lammps").read_text()
        # One LAMMPS with `ranks` ranks, not `ranks` separate 1-rank runs writing the same file.
        assert _processor_grid(log) == ranks, log[:2000]
        assert f"on {ranks} procs for {N_RELAX} steps with 128 atoms" in log

    one, two = _read_table(tmp_path / "r1.txt"), _read_table(tmp_path / "r2.txt")
    assert one.shape == two.shape == (N_STEPS + 1, 4)
    np.testing.assert_allclose(two[:, 0], one[:, 0], atol=1e-9)  # the same strains
    late = one[:, 0] >= 0.1 - 1e-9
    p_mean = one[late, 2].mean()
    # A jammed, sheared packing: positive pressure, nonzero shear stress, Z above 3.
    assert p_mean > 1e-3 and one[late, 3].mean() > 3.0
    d_sxy = abs(two[late, 1].mean() - one[late, 1].mean())
    d_z = abs(two[late, 3].mean() - one[late, 3].mean())
    print(f"2 vs 1 rank, strain 0.1-0.2: |d<sxy>|/<p> = {d_sxy / p_mean:.2e}, |d<Z>| = {d_z:.2e}")
    assert d_sxy <= 0.05 * p_mean
    assert d_z <= 0.05


def _processor_grid(log: str) -> int:
    """The number of ranks of the last "P by Q by R MPI processor grid" line of a LAMMPS log."""
    grids = re.findall(r"(\d+) by (\d+) by (\d+) MPI processor grid", log)
    assert grids, "no MPI processor grid line in the LAMMPS log"
    return int(np.prod([int(g) for g in grids[-1]]))


def _tail(path: Path, n: int = 30) -> str:
    return "\n".join(path.read_text().splitlines()[-n:]) if path.exists() else f"(no {path})"


# --------------------------------------------------------------------------------------------
# The tiny test campaign through snakemake --profile profiles/slurm-test vs a local run
# --------------------------------------------------------------------------------------------

SUBMITTED = re.compile(r"has been submitted with SLURM jobid (\d+) \(log: (\S+)\)")
#: the campaign's data files (parameters, packings, run files, frame tables, aggregates). Left
#: out: LAMMPS work directories (``*.lammps/``: logs with timings, restart files), Snakemake's
#: benchmark tables (timings) and figures (which embed creation dates).
RESULT_SUFFIXES = {".h5", ".csv", ".json"}


def _copy_repo(dest: Path) -> Path:
    """A copy of the working tree without its runs, so that both campaigns start from nothing."""
    shutil.copytree(
        REPO,
        dest,
        ignore=shutil.ignore_patterns(
            ".git", ".venv", ".snakemake", "results", "logs", "__pycache__", ".pytest_cache",
            "*.egg-info", ".ruff_cache",
        ),
    )
    return dest


def _snakemake(workdir: Path, env: dict[str, str], *args: str, timeout: float) -> str:
    """Run snakemake in ``workdir``; return its whole log (stdout and stderr interleaved)."""
    env = dict(env)
    env["PYTHONPATH"] = str(workdir / "src")  # the copy's jamflow, in the jobs too
    proc = subprocess.run(
        [str(VENV_BIN / "snakemake"), *args],
        cwd=workdir, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        timeout=timeout,
    )
    (workdir / "snakemake-test.log").write_text(proc.stdout)
    assert proc.returncode == 0, f"snakemake {' '.join(args)} failed:\n{proc.stdout[-6000:]}"
    return proc.stdout


def _result_files(root: Path) -> dict[str, Path]:
    """results/ path -> file, for the data files of a finished campaign."""
    return {
        str(p.relative_to(root)): p
        for p in sorted((root / "results").rglob("*"))
        if p.is_file() and p.suffix in RESULT_SUFFIXES
        and not any(part.endswith(".lammps") for part in p.relative_to(root).parts)
    }


def _assert_same_content(a: Path, b: Path) -> None:
    """Equal results: numbers to 1e-9 relative, everything else byte for byte."""
    if a.suffix in {".h5", ".hdf5"}:
        import h5py

        with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
            names_a, names_b = [], []
            fa.visit(names_a.append)
            fb.visit(names_b.append)
            assert names_a == names_b, f"{a.name}: different HDF5 layout"
            for name in names_a:
                if isinstance(fa[name], h5py.Dataset):
                    va, vb = fa[name][()], fb[name][()]
                    if np.issubdtype(np.asarray(va).dtype, np.number):
                        np.testing.assert_allclose(vb, va, rtol=1e-9, atol=1e-12, err_msg=name)
                    else:
                        assert np.array_equal(va, vb), f"{a.name}:{name} differs"
        return
    if a.suffix in {".csv", ".tsv"}:
        import pandas as pd

        sep = "\t" if a.suffix == ".tsv" else ","
        da, db = pd.read_csv(a, sep=sep), pd.read_csv(b, sep=sep)
        pd.testing.assert_frame_equal(db, da, check_exact=False, rtol=1e-9, atol=1e-12)
        return
    assert a.read_bytes() == b.read_bytes(), f"{a} and {b} differ"


#: the campaign's target: every simulation, analysis and the aggregate table. The figures are
#: left out: they are volatile files here, and each would be one more Slurm job.
CAMPAIGN_TARGET = "results/aggregate/binned.csv"
#: the entries of config/test.yaml that go through Slurm: a finite-rate entry at two rates and a
#: quasi-static one cover every rule and the analysis groups; the others would only repeat them
SLURM_ENTRIES = ("I", "II")
SLURM_CONFIG = "slurm_campaign.yaml"


def _slurm_config(repo: Path) -> str:
    """config/test.yaml cut to :data:`SLURM_ENTRIES`, written into the copy ``repo``."""
    config = yaml.safe_load((repo / "config" / "test.yaml").read_text())
    config["campaign"] = {k: v for k, v in config["campaign"].items() if k in SLURM_ENTRIES}
    assert set(config["campaign"]) == set(SLURM_ENTRIES), "config/test.yaml lost an entry"
    (repo / SLURM_CONFIG).write_text(yaml.safe_dump(config))
    return SLURM_CONFIG


def test_campaign_through_slurm_matches_local_run(slurm: Cluster, tmp_path: Path) -> None:
    """config/test.yaml (entries I and II) through snakemake-executor-plugin-slurm, then
    locally; same results."""
    for needed in ("Snakefile", "config/test.yaml"):
        assert (REPO / needed).exists(), f"the workflow's {needed} is missing from the repository"
    on_slurm = _copy_repo(tmp_path / "slurm")
    # the target goes first: --configfile takes every word after it
    log = _snakemake(
        on_slurm, slurm.env, CAMPAIGN_TARGET, "--profile", "profiles/slurm-test",
        "--configfile", _slurm_config(on_slurm), timeout=1200,
    )
    submitted = SUBMITTED.findall(log)
    assert submitted, f"no job went through sbatch:\n{log[-4000:]}"
    # Every simulate job and the analysis groups went through Slurm, each its own sbatch job.
    kinds = {Path(logfile).relative_to(on_slurm / ".snakemake" / "slurm_logs").parts[0]
             for _, logfile in submitted}
    assert "rule_simulate" in kinds, kinds
    n_simulate = sum("rule_simulate" in logfile for _, logfile in submitted)
    assert any(k.startswith("group_") for k in kinds), f"analysis jobs were not grouped: {kinds}"
    jobids = [jobid for jobid, _ in submitted]
    assert len(set(jobids)) == len(jobids)
    names = set()
    for jobid in jobids:
        record = slurm.job_record(jobid)
        assert record.get("JobState") == "COMPLETED", (jobid, record)
        assert Path(record["WorkDir"]).resolve() == on_slurm.resolve(), record
        names.add(record["JobName"])
    # All sbatch jobs carry the one run id of this Snakemake invocation as their job name.
    assert len(names) == 1, names

    local = _copy_repo(tmp_path / "local")
    local_log = _snakemake(
        local, slurm.env, CAMPAIGN_TARGET, "--profile", "profiles/local",
        "--configfile", _slurm_config(local), timeout=1200,
    )
    assert not SUBMITTED.search(local_log)
    files_slurm, files_local = _result_files(on_slurm), _result_files(local)
    assert CAMPAIGN_TARGET in files_slurm, sorted(files_slurm)
    assert sum(rel.endswith("/run.h5") for rel in files_slurm) == n_simulate
    assert sorted(files_slurm) == sorted(files_local)
    for rel, path in files_slurm.items():
        _assert_same_content(path, files_local[rel])


# --------------------------------------------------------------------------------------------
# `jamflow simulate --ranks 2` inside a Slurm job vs 1 rank, from the same prepared packing
# --------------------------------------------------------------------------------------------


def _run_file_table(path: Path) -> np.ndarray:
    """Per frame of a jamflow run file: strain, sigma_xy, pressure, Z; shape (n_frames, 4).

    Read through :func:`jamflow.io.runfile.open_run`, and computed here from the stored contacts,
    independently of jamflow's own stress code: sigma = (1/A) sum_c b_c (x) f_c, with b_c the
    branch vector from i to j and f_c = -fn n + ft the force on i (network.py's convention), so
    tension is positive and p = -trace(sigma)/2 is positive for repulsive contacts; Z = 2 C / N
    with every contact stored once.
    """
    from jamflow.io.runfile import open_run

    rows = []
    with open_run(path) as run:
        for frame in run:
            branch = frame["branch"]
            normal = branch / np.linalg.norm(branch, axis=1)[:, None]
            force = -frame["fn"][:, None] * normal + frame["ft"]
            sigma = np.einsum("ci,cj->ij", branch, force) / frame.box.area
            z = 2 * frame["ci"].shape[0] / frame.n_particles
            rows.append((frame.strain, sigma[0, 1], -np.trace(sigma) / 2, z))
    return np.array(rows)


def test_jamflow_simulate_two_ranks_in_slurm_match_one_rank(slurm: Cluster, tmp_path: Path):
    """One packing (N=256, set I at phi=0.86, finite rate 1e-3) is prepared and sheared to
    strain 0.01 by a 1-rank job; copies of it are continued (--resume) to strain 0.1 by a 1-rank
    and a 2-rank (mpirun -np 2) Slurm job. Over strain 0.05-0.1 the mean shear stress must agree
    within 5 % of the mean pressure, the mean Z within 0.05.

    The same packing is used because preparation (FIRE from random overlapping disks) is
    chaotic: fresh 1- and 2-rank runs start from different, equally valid packings.
    """
    if not (REPO / "src" / "jamflow" / "commands" / "simulate.py").exists():
        pytest.skip("jamflow simulate is not on this branch yet (it comes from branch lammps)")
    sim = (
        f"{sys.executable} -m jamflow.commands.simulate --set I --N 256 --set-override phi=0.86"
        " --seed 1 --protocol finite_rate --rate 1e-3 --frame-interval 0.01 --quiet"
    )

    def sbatch(name: str, ranks: int, cmd: str) -> str:
        return slurm.run(
            "sbatch", "--parsable", f"--ntasks={ranks}", "--cpus-per-task=1", "--mem=2000",
            "-t", "10", "-J", name, "-o", f"{name}.out", "--wrap", cmd, cwd=tmp_path,
        ).strip().split(";")[0]

    base = sbatch("base", 1, f"{sim} --strain-max 0.01 --out base.h5")
    slurm.wait_for_jobs([base], timeout=300)
    assert slurm.job_record(base).get("JobState") == "COMPLETED", _tail(tmp_path / "base.out")
    jobs = {}
    for ranks in (1, 2):
        shutil.copy(tmp_path / "base.h5", tmp_path / f"r{ranks}.h5")
        shutil.copytree(tmp_path / "base.lammps", tmp_path / f"r{ranks}.lammps")
        jobs[ranks] = sbatch(
            f"r{ranks}", ranks,
            f"{sim} --strain-max 0.1 --resume --ranks {ranks} --mpi-launcher mpirun"
            f" --out r{ranks}.h5",
        )
    slurm.wait_for_jobs(list(jobs.values()), timeout=600)
    for ranks, jobid in jobs.items():
        record = slurm.job_record(jobid)
        assert record.get("JobState") == "COMPLETED", (record, _tail(tmp_path / f"r{ranks}.out"))
        assert record.get("NumTasks", str(ranks)) == str(ranks), record
        log = (tmp_path / f"r{ranks}.lammps" / "log.lammps").read_text()
        assert _processor_grid(log) == ranks, log[-3000:]

    one, two = _run_file_table(tmp_path / "r1.h5"), _run_file_table(tmp_path / "r2.h5")
    assert one.shape == two.shape == (11, 4)
    np.testing.assert_allclose(two[:2], one[:2], rtol=0, atol=0)  # frames 0, 1: the copy
    np.testing.assert_allclose(two[:, 0], one[:, 0], atol=1e-9)
    late = one[:, 0] >= 0.05 - 1e-9
    p_mean = one[late, 2].mean()
    assert p_mean > 1e-3 and one[late, 3].mean() > 3.0  # jammed and sheared
    d_sxy = abs(two[late, 1].mean() - one[late, 1].mean())
    d_z = abs(two[late, 3].mean() - one[late, 3].mean())
    print(f"jamflow simulate 2 vs 1 rank, strain 0.05-0.1: |d<sxy>|/<p> = {d_sxy / p_mean:.2e},"
          f" |d<Z>| = {d_z:.2e}")
    assert d_sxy <= 0.05 * p_mean
    assert d_z <= 0.05


# --------------------------------------------------------------------------------------------
# A simulation killed at its Slurm time limit resumes when Snakemake resubmits it
# --------------------------------------------------------------------------------------------

#: One simulate job of ~2-3 minutes of one core (set I, N=1024, rate 5e-3, strain 4, a frame
#: every 0.25): Slurm's smallest time limit is 1 minute, and slurmctld enforces it only every
#: 30 s, so attempt 1 is killed after 60-90 s, part-way, and attempt 2 (10 minutes) finishes.
#: Measured here: attempt 1 got to frame 5 (load ~4 on 2 cores) or 9 (load ~2) of 16; 3-4 min.
RESUBMIT_CONFIG = """\
seeds: [1]
campaign:
  I:
    set: I
    protocol: finite_rate
    rates: [5.0e-3]
    N: 1024
    strain_max: 4.0
    frame_interval: 0.25
analysis:
  epsilon_scan: []
aggregate:
  bin_widths: {Z_mu: 0.25, Z_NR: 0.25, Z: 0.25, strain: 0.02}
figures:
  sample_entry: I
"""
RESUBMIT_RUN = "results/I/finite_rate/rate~5e-03/seed~1/run.h5"


@pytest.mark.skipif(
    os.environ.get("JAMFLOW_SLURM_LONG") != "1",
    reason="takes ~3 minutes of one core; set JAMFLOW_SLURM_LONG=1 to run it",
)
def test_simulate_killed_at_time_limit_resumes_on_retry(slurm: Cluster, tmp_path: Path) -> None:
    """Attempt 1 of simulate gets runtime=1 min and is killed by Slurm (TIMEOUT); Snakemake
    resubmits it (retries: 1) with 10 min, and the run continues from its last complete frame:
    the finished run file has every frame once, at strains 0, 0.25, ..., 4, and a resume."""
    work = _copy_repo(tmp_path / "repo")
    (work / "config" / "resubmit.yaml").write_text(RESUBMIT_CONFIG)
    log = _snakemake(
        work, slurm.env, RESUBMIT_RUN, "--profile", "profiles/slurm-test",
        "--configfile", "config/resubmit.yaml",
        # a command-line --set-resources replaces the profile's, so repeat its simulate lines
        "--set-resources", "simulate:runtime=1 if attempt == 1 else 10",
        "simulate:cpus_per_task=1", "simulate:mpi=''",
        timeout=900,
    )
    sim_jobs = [jobid for jobid, logfile in SUBMITTED.findall(log) if "rule_simulate" in logfile]
    assert len(sim_jobs) == 2, (
        f"expected two submissions of simulate, got {sim_jobs}: with one, attempt 1 finished"
        " within its 1-minute limit (a faster machine: raise strain_max in RESUBMIT_CONFIG)"
    )
    first, second = (slurm.job_record(j) for j in sim_jobs)
    assert first.get("JobState") == "TIMEOUT", first
    assert second.get("JobState") == "COMPLETED", second
    assert first["TimeLimit"] in ("00:01:00", "1"), first
    # the partial run file survived the kill (it is no declared output) and was continued
    from jamflow.io.runfile import open_run

    with open_run(work / RESUBMIT_RUN) as run:
        strains = np.asarray(run.strains)
        assert run.complete
        resumes = run.attrs["lammps_resume_inputs"]
    np.testing.assert_allclose(strains, np.arange(17) * 0.25, atol=1e-9)  # none lost, none twice
    # inputs after the first: the start from the prepared packing, then attempt 2's resume
    resumed = [int(m) for text in resumes for m in re.findall(r"resume after frame (\d+)", text)]
    assert len(resumed) == 1 and 0 < resumed[0] < 16, (
        f"attempt 2 should continue part-way through the run, not start over: {resumed}"
    )
    print(f"attempt 1 killed by Slurm's time limit; attempt 2 resumed after frame {resumed[0]}")
