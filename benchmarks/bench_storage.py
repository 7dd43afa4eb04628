"""Bytes per frame of a run file, old layout against lean frames, and the time to write and read.

Frames are synthetic (the file size depends on the counts and the integer ranges, not on the
physics): N particles with image flags in [-2, 2], ``--contacts-per-particle`` * N contacts
with shifts in [-1, 1], float64 values with full 53-bit mantissas, and a frame meta like a
LAMMPS run's (the marker fields of ``frames.txt``). The old layout (format_version 1) is
written by the same code path that still appends to v1 files. A thinned frame records
``--rows`` analysis rows of random float64 values in every column of the per-frame table.

    python benchmarks/bench_storage.py                 # N = 256 and 16384, about a minute
    python benchmarks/bench_storage.py --quick         # a few frames, for checking
    python benchmarks/bench_storage.py --quick --lammps-dumps 16384   # + real dumps (LAMMPS)

``overhead`` is the measured bytes less the frame's arrays (for a thinned frame: all of it);
:mod:`jamflow.campaign.costs` takes its per-frame constants from these columns.

Times are wall-clock per frame (best of the frames written): write = ``RunWriter.append``
with its two flushes, read = ``RunReader.frame``, +network = that and ``Frame.network``.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np

from jamflow.analysis import ROW_COLUMNS
from jamflow.campaign import costs
from jamflow.io.network import Box
from jamflow.io.runfile import FORMAT, FrameData, RunWriter, open_run
from jamflow.simulate.frames import MARKER_FIELDS


def synthetic_frame(k: int, n: int, cpp: float, rng: np.random.Generator) -> FrameData:
    c = int(round(cpp * n))
    ci = rng.integers(0, n, c)
    cj = (ci + rng.integers(1, n, c)) % n
    side = float(np.sqrt(n * 1.4))
    arrays = {
        "id": np.arange(1, n + 1), "type": 1 + (np.arange(n) % 2),
        "radius": np.where(np.arange(n) % 2, 0.7, 0.5),
        "mass": np.where(np.arange(n) % 2, np.pi * 0.49, np.pi * 0.25),
        "pos": rng.uniform(0, side, (n, 2)), "image": rng.integers(-2, 3, (n, 2)),
        "vel": rng.normal(size=(n, 2)), "omega": rng.normal(size=n),
        "force": rng.normal(size=(n, 2)), "torque": rng.normal(size=n),
        "ci": ci, "cj": cj, "fn": rng.normal(size=c), "ft": rng.normal(size=(c, 2)),
        "branch": rng.normal(size=(c, 2)), "shift": rng.integers(-1, 2, (c, 2)),
    }
    meta = {key: float(rng.normal()) for key in MARKER_FIELDS
            if key not in ("index", "strain", "step")}
    meta.update(step=100 * k, relax_steps=int(rng.integers(1e5)), converged=True,
                n_contacts=c, branch_residual=float(rng.uniform(0, 1e-4)))
    return FrameData(index=k, strain=1e-4 * k, step=100 * k, box=Box(side, side, 0.1 * k),
                     arrays=arrays, meta=meta, origin=(0.0, 0.0))


def v1_writer(path: Path) -> RunWriter:
    """An empty run file of format_version 1, appended to by the v1 code path, in HDF5's
    default object formats as the old writer used them."""
    h5 = h5py.File(path, "w")
    h5.attrs.update(format=FORMAT, format_version=1, n_frames=0, status="running")
    h5.create_group("frames")
    return RunWriter(h5)


def measure(path: Path, writer: RunWriter, frames: list[FrameData], keep=True, rows=None):
    empty = os.path.getsize(path)
    t_write = []
    for fd in frames:
        t0 = time.perf_counter()
        writer.append(fd, keep_arrays=keep, rows=rows)
        t_write.append(time.perf_counter() - t0)
    writer.close()
    size = os.path.getsize(path)
    # the first frame also writes the per-run constants (lean layout); count it apart
    t_read, t_net = [], []
    with open_run(path) as run:
        for k in range(len(run)):
            t0 = time.perf_counter()
            fr = run.frame(k)
            t1 = time.perf_counter()
            if fr.kept:
                _ = fr.network
            t2 = time.perf_counter()
            t_read.append(t1 - t0)
            t_net.append(t2 - t0)
    return dict(bytes=(size - empty) / len(frames), write=min(t_write), read=min(t_read),
                network=min(t_net))


def bench_dumps(n: int, root: Path) -> None:
    """Real LAMMPS text dumps of a short set I run at N: their bytes and the time to convert."""
    from jamflow.io.dumps import build_frame, read_dump
    from jamflow.simulate import run_simulation, workdir_for

    out = root / "dumps.h5"
    run_simulation("I", seed=1, protocol="finite_rate", rate=5e-4, strain_max=3e-4,
                   frame_interval=1e-4, out=out, progress=False, keep_files=True,
                   overrides={"N": n, "prep_anneal_steps": 0, "prep_max_iter": 2000})
    frames = workdir_for(out) / "frames"
    atoms = sorted(frames.glob("atoms.*.dump"), key=lambda p: int(p.name.split(".")[1]))
    best, size, c = float("inf"), 0, 0
    for a in atoms:
        cpath = a.with_name(a.name.replace("atoms", "contacts"))
        t0 = time.perf_counter()
        fd = build_frame(next(read_dump(a)), next(read_dump(cpath)), 0, 0.0)
        t = time.perf_counter() - t0
        if t < best:
            best, size, c = t, a.stat().st_size + cpath.stat().st_size, fd.arrays["ci"].size
            bytes_atoms = a.stat().st_size / n
            bytes_contact = cpath.stat().st_size / max(c, 1)
    print(f"LAMMPS dumps at N = {n} ({c} contacts): {bytes_atoms:.0f} bytes per particle, "
          f"{bytes_contact:.0f} per contact; read + build_frame {1e3 * best:.0f} ms "
          f"({1e9 * best / size:.0f} ns per byte)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[256, 16384])
    ap.add_argument("--frames", type=int, default=None,
                    help="frames per file (default 500 at N <= 4096, 20 above)")
    ap.add_argument("--contacts-per-particle", type=float, default=1.65,
                    help="C/N of the synthetic frames (default 1.65: the old layout's 3.8 MB per "
                         "frame at N = 16384 quoted in issue 12)")
    ap.add_argument("--rows", type=int, default=1, help="analysis rows per thinned frame")
    ap.add_argument("--quick", action="store_true", help="3 frames per file")
    ap.add_argument("--lammps-dumps", type=int, default=None, metavar="N",
                    help="also time the conversion of real LAMMPS dumps at N (runs LAMMPS)")
    args = ap.parse_args()
    cpp = args.contacts_per_particle
    rng = np.random.default_rng(1)
    row = {col: float(rng.normal()) for col in ROW_COLUMNS}
    rows = {f"mu~1_eps~1e-12_weak~0_contacts~geometric_kl~3-2_{i}": row
            for i in range(args.rows)}
    print(f"synthetic frames, {cpp:g} contacts per particle; bytes per frame from the file "
          "size; times per frame (best of the frames)")
    print(f"{'N':>6} {'layout':<22} {'bytes/frame':>12} {'model':>10} {'vs v1':>6} "
          f"{'overhead':>8} {'write ms':>9} {'read ms':>8} {'+network ms':>11}")
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.sizes:
            count = 3 if args.quick else args.frames or (500 if n <= 4096 else 20)
            frames = [synthetic_frame(k, n, cpp, rng) for k in range(count + 1)]
            results = {}
            layouts = (
                ("v1 (old)", lambda p: v1_writer(p), {}, costs.frame_bytes_v1(n, cpp)),
                ("lean", lambda p: RunWriter.create(p, {}), {}, costs.frame_bytes(n, cpp)),
                ("lean + store_forces", lambda p: RunWriter.create(p, {}, store_forces=True),
                 {}, costs.frame_bytes(n, cpp, store_forces=True)),
                ("thinned, no rows", lambda p: RunWriter.create(p, {}), dict(keep=False),
                 costs.THINNED_FRAME_BYTES),
                (f"thinned, {args.rows} row(s)", lambda p: RunWriter.create(p, {}),
                 dict(keep=False, rows=rows),
                 costs.THINNED_FRAME_BYTES + args.rows * costs.ROW_BYTES),
            )
            for name, make, kw, model in layouts:
                path = Path(tmp) / f"{n}_{len(results)}.h5"
                w = make(path)
                w.append(frames[0])  # frame 0 (and the lean constants) not counted
                r = measure(path, w, frames[1:], **kw)
                results[name] = r
                ratio = results["v1 (old)"]["bytes"] / r["bytes"]
                payload = (costs.frame_bytes_v1(n, cpp, overhead=False) if name.startswith("v1")
                           else costs.frame_bytes(n, cpp, "forces" in name, overhead=False))
                payload = payload if kw.get("keep", True) else 0
                print(f"{n:>6} {name:<22} {r['bytes']:>12,.0f} {model:>10,.0f} {ratio:>5.2f}x "
                      f"{r['bytes'] - payload:>8,.0f} "
                      f"{1e3 * r['write']:>9.2f} {1e3 * r['read']:>8.2f} "
                      f"{1e3 * r['network']:>11.2f}")
        if args.lammps_dumps:
            bench_dumps(args.lammps_dumps, Path(tmp))
    print("model constants (jamflow.campaign.costs): " + json.dumps(
        {name: getattr(costs, name) for name in (
            "FRAME_OVERHEAD_BYTES", "FORCES_DATASET_BYTES", "FRAME_OVERHEAD_BYTES_V1",
            "THINNED_FRAME_BYTES", "ROW_BYTES")}))


if __name__ == "__main__":
    main()
