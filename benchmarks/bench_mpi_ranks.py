"""How LAMMPS's speed in jamflow changes with the number of MPI ranks: 1 vs 2 (or more).

For each N, one finite-rate run of Table I set I (phi = 0.81, mu = 1, gamma_dot = 5e-4,
dt = 0.002) is made with ``jamflow.simulate.run_simulation(ranks=R)``, for each R, with
``mpirun`` from the pip mpich (or --launcher). The shear loop's wall time comes from LAMMPS's
own last "Loop time" line (preparation excluded). Printed per N and R: microseconds per
disk-step, the speed-up over one rank, the parallel efficiency, and the minutes one strain
unit takes (1 / (gamma_dot dt) = 1e6 MD steps) at this N.

    python benchmarks/bench_mpi_ranks.py                     # N = 1024, 4096; R = 1, 2
    python benchmarks/bench_mpi_ranks.py --sizes 16384 --ranks 1 2 4 --strain 0.004
    python benchmarks/bench_mpi_ranks.py --launcher "srun --mpi=pmi2 -n {ranks}"  # in sbatch

Run it alone, on otherwise idle cores: all timings are wall-clock, and ranks that share a core
with another busy process show up as a poor speed-up, not as an error.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import tempfile
from pathlib import Path

RATE, DT = 5e-4, 0.002
LOOP = re.compile(r"Loop time of ([\d.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


def shear_loop(log: Path) -> tuple[float, int, int, int]:
    """(seconds, ranks, steps, atoms) of the last run in a LAMMPS log: the shear run."""
    hits = LOOP.findall(log.read_text())
    if not hits:
        raise SystemExit(f"no 'Loop time' line in {log}")
    seconds, procs, steps, atoms = hits[-1]
    return float(seconds), int(procs), int(steps), int(atoms)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1024, 4096])
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--strain", type=float, default=0.01,
                    help="strain sheared per run (0.01 = 10^4 MD steps)")
    ap.add_argument("--launcher", default="mpirun", help="MPI launcher for more than one rank")
    args = ap.parse_args(argv)

    from jamflow.simulate import run_simulation, workdir_for

    print(f"# set I finite rate {RATE:g}, {os.cpu_count()} CPUs, "
          f"load average {os.getloadavg()[0]:.2f}, launcher {args.launcher!r}")
    print(f"# {'N':>6} {'ranks':>5} {'us/disk-step':>13} {'speed-up':>8} {'efficiency':>10}"
          f" {'min/strain unit':>15}")
    with tempfile.TemporaryDirectory(prefix="jamflow-bench-ranks-") as tmp:
        for n in args.sizes:
            base = None
            for ranks in args.ranks:
                out = Path(tmp) / f"N{n}_r{ranks}.h5"
                run_simulation("I", seed=1, protocol="finite_rate", strain_max=args.strain,
                               frame_interval=args.strain / 2, N=n, ranks=ranks,
                               mpi_launcher=args.launcher, out=out, progress=False)
                seconds, procs, steps, atoms = shear_loop(workdir_for(out) / "log.lammps")
                if procs != ranks or atoms != n:
                    raise SystemExit(f"{out}: LAMMPS ran {procs} ranks / {atoms} atoms, "
                                     f"asked {ranks} / {n}")
                per_step = seconds / steps
                base = base or per_step
                speedup = base / per_step
                minutes = per_step / (RATE * DT) / 60
                print(f"  {n:>6} {ranks:>5} {1e6 * per_step / n:>13.4f} {speedup:>8.2f}"
                      f" {speedup / ranks:>10.2f} {minutes:>15.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
