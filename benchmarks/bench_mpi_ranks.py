"""Benchmark: LAMMPS cost per disk and MD step with 1 and 2 MPI ranks, and per strain unit.

Runs the quasi-static shear input of the Slurm tests (tests/data/shear2d_qs.in: gran/hooke/history
with Table I set II coefficients, nve/sphere, viscous damping) on random bidisperse packings of
N disks, as `lmp` (1 rank) or `mpirun -np R lmp`, and reads LAMMPS's own "Loop time" lines.
Prints, per N and rank count: microseconds per disk-step, MD steps per second, the speed-up over
one rank, and the wall time one strain unit would take at gamma_dot = 5e-4 and dt = 0.002
(Table I sets I and III: 1 / (gamma_dot * dt) = 1e6 MD steps per strain unit), scaled linearly
from the measured N.

    python benchmarks/bench_mpi_ranks.py [--sizes 2000 4096] [--ranks 1 2] [--steps 4000]
        [--launcher "srun --mpi=pmi2"]

Run it alone: the timings are wall-clock, and another busy process on the same cores shows up
as a slower, not a failing, result.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

INPUT = Path(__file__).resolve().parents[1] / "tests" / "data" / "shear2d_qs.in"
STEPS_PER_STRAIN_UNIT = 1.0 / (5e-4 * 0.002)  # finite-rate sets I and III


def write_packing(path: Path, n: int, phi: float = 0.84, seed: int = 7) -> None:
    """Random bidisperse (sigma 1.0 / 1.4) disks at area fraction phi, as a LAMMPS data file."""
    rng = np.random.default_rng(seed)
    d = np.where(np.arange(n) < n // 2, 1.0, 1.4)
    rng.shuffle(d)
    side = float(np.sqrt(np.sum(np.pi * d**2 / 4) / phi))
    xy = rng.uniform(0.0, side, size=(n, 2))
    head = (
        f"benchmark packing\n\n{n} atoms\n2 atom types\n\n0 {side:.12f} xlo xhi\n"
        f"0 {side:.12f} ylo yhi\n-0.5 0.5 zlo zhi\n0 0 0 xy xz yz\n\nAtoms # sphere\n\n"
    )
    rows = [
        f"{i + 1} {1 if d[i] < 1.2 else 2} {d[i]} 1.0 {xy[i, 0]:.12f} {xy[i, 1]:.12f} 0.0"
        for i in range(n)
    ]
    path.write_text(head + "\n".join(rows) + "\n")


def run_once(workdir: Path, n: int, ranks: int, steps: int, launcher: str) -> tuple[float, int]:
    """Run the input with `ranks` ranks; return (loop seconds, MD steps) summed over its runs.

    The first run (the relaxation of the random overlapping start) is left out: it is the
    one with the most overlaps, not a typical sheared state.
    """
    data = workdir / f"packing{n}.data"
    if not data.exists():
        write_packing(data, n)
    log = workdir / f"log_{n}_{ranks}.lammps"
    cmd = ["lmp"] if ranks == 1 else [*shlex.split(launcher), "-np", str(ranks), "lmp"]
    cmd += [
        "-in", str(INPUT), "-var", "data", data.name, "-var", "out", f"out_{n}_{ranks}.txt",
        "-var", "nsteps", "2", "-var", "dgamma", "0.001", "-var", "nrelax", str(steps),
        "-log", log.name, "-screen", "none",
    ]
    proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{proc.stdout[-2000:]}{proc.stderr[-2000:]}")
    loops = re.findall(
        rf"Loop time of ([0-9.eE+-]+) on {ranks} procs for (\d+) steps with {n} atoms",
        log.read_text(),
    )
    if len(loops) < 2:
        raise SystemExit(f"{log}: expected 3 'Loop time' lines on {ranks} procs, got {loops}")
    seconds = sum(float(t) for t, _ in loops[1:])
    md_steps = sum(int(s) for _, s in loops[1:])
    return seconds, md_steps


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[2000, 4096])
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--steps", type=int, default=4000, help="MD steps per strain increment")
    ap.add_argument("--launcher", default="mpirun", help="MPI launcher for more than one rank")
    args = ap.parse_args(argv)
    print(f"# {INPUT.name}, {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}")
    print(f"# {'N':>6} {'ranks':>5} {'us/disk-step':>13} {'steps/s':>9} {'speed-up':>8}"
          f" {'min/strain unit (N=16384)':>26}")
    with tempfile.TemporaryDirectory(prefix="jamflow-bench-") as tmp:
        for n in args.sizes:
            base = None
            for ranks in args.ranks:
                seconds, steps = run_once(Path(tmp), n, ranks, args.steps, args.launcher)
                per_step = seconds / steps
                base = base or per_step
                per_strain_16384 = per_step * 16384 / n * STEPS_PER_STRAIN_UNIT / 60
                print(f"  {n:>6} {ranks:>5} {1e6 * per_step / n:>13.4f} {1 / per_step:>9.0f}"
                      f" {base / per_step:>8.2f} {per_strain_16384:>26.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
