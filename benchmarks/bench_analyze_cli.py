"""CPU cost of `jamflow analyze` end to end on a one-frame run of 10^6 disks, against 256 disks.

Usage::

    python benchmarks/bench_analyze_cli.py              # k = 64: 256 x 64^2 = 1 048 576 disks
    python benchmarks/bench_analyze_cli.py --make-small RUN.h5   # store the 256-disk run

The small run is ``benchmarks/data/run_II_256.h5``: the last frame of a quasi-static set II
run at N = 256 (``--make-small`` writes it from any run file). The big run is that frame tiled
k x k in its sheared box (``bench_frame.tile``, ids in tile order), written with
:class:`jamflow.io.runfile.RunWriter` into a one-frame run with the small run's attributes. Both
are analysed by ``jamflow analyze RUN --out T.csv --no-progress`` in a fresh process, pinned to
one core (``--cpu``); the script prints the CPU seconds (user + system, of the child) and wall
seconds, best of ``--repeat``, and their difference, which is what the 10^6 frame costs: its
HDF5 read and unpack, building the network and ``analyze_frame``. It also times ``jamflow
--help``.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SMALL = HERE / "data" / "run_II_256.h5"
JAMFLOW = [sys.executable, "-m", "jamflow.cli"]


def child_cpu(cmd) -> tuple[float, float]:
    """(CPU seconds, wall seconds) of one run of ``cmd``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, wall


def best(cmd, repeat):
    runs = [child_cpu(cmd) for _ in range(repeat)]
    return min(c for c, _ in runs), min(w for _, w in runs)


def one_frame_run(src: Path, out: Path, k: int) -> int:
    """Write the last frame of ``src`` (tiled k x k) as a one-frame run ``out``; N."""
    sys.path.insert(0, str(HERE))
    from bench_frame import tile

    from jamflow.io.runfile import FrameData, RunWriter, open_run

    with open_run(src) as run:
        attrs = {key: v for key, v in run.attrs.items()
                 if key not in ("format", "format_version", "frame_layout", "n_frames",
                                "status", "store_forces")}
        fr = run.frame(run.n_frames - 1)
        net = fr.network
        a = fr.arrays
        n0 = net.n_particles
        big = tile(net, k, False, np.random.default_rng(0))
        reps = k * k
        arrays = {
            "id": np.arange(1, n0 * reps + 1), "type": np.tile(a["type"], reps),
            "radius": big.radii, "mass": big.masses, "pos": big.positions,
            "image": np.zeros((n0 * reps, 2), np.int64), "vel": big.velocities,
            "omega": np.tile(a["omega"], reps), "ci": big.i, "cj": big.j, "fn": big.fn,
            "ft": big.ft, "branch": big.branch, "shift": big.shift,
        }
        frame = FrameData(0, fr.strain, fr.step, big.box, arrays, dict(fr.meta), fr.origin)
    with RunWriter.create(out, attrs) as w:
        w.append(frame)
        w.set_attrs(status="complete")
    return n0 * reps


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--k", type=int, default=64, help="tiling of the 256-disk frame")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--cpu", type=int, default=0, help="pin to this core (-1: no pinning)")
    ap.add_argument("--make-small", type=Path, default=None,
                    help="write benchmarks/data/run_II_256.h5 from this run's last frame")
    args = ap.parse_args(argv)
    if args.make_small:
        n = one_frame_run(args.make_small, SMALL, 1)
        print(f"{SMALL}: {n} disks, {SMALL.stat().st_size / 1e3:.0f} kB")
        return 0
    if args.cpu >= 0 and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {args.cpu})  # inherited by the children
    print(f"load average at start {os.getloadavg()[0]:.1f}; one core (cpu {args.cpu}), "
          f"best of {args.repeat}")
    cpu, wall = best([*JAMFLOW, "--help"], args.repeat)
    print(f"jamflow --help: {cpu:.3f} s CPU, {wall:.3f} s wall")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        big = tmp / "big.h5"
        n = one_frame_run(SMALL, big, args.k)
        print(f"one-frame run of {n:,} disks: {big.stat().st_size / 2**20:.0f} MiB")
        results = {}
        for name, path in (("256", SMALL), (f"{n:,}", big)):
            cmd = [*JAMFLOW, "analyze", str(path), "--out", str(tmp / f"{path.stem}.csv"),
                   "--no-progress"]
            results[name] = best(cmd, args.repeat)
            print(f"jamflow analyze, {name} disks: {results[name][0]:.3f} s CPU, "
                  f"{results[name][1]:.3f} s wall")
        (c0, w0), (c1, w1) = results.values()
        print(f"the 10^6 frame costs {c1 - c0:.3f} s CPU ({w1 - w0:.3f} s wall) beyond the "
              "256-disk run")
    return 0


if __name__ == "__main__":
    sys.exit(main())
