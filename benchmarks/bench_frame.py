"""CPU time and memory of the whole per-frame analysis (``analyze_frame``) from 4096 to 10^6 disks.

Usage::

    python benchmarks/bench_frame.py                      # the stored frames, 4096 ... 10^6
    python benchmarks/bench_frame.py --sizes 4096 65536 --repeat 1   # quicker
    python benchmarks/bench_frame.py --extract RUN.h5 --frame -1 --mu 0.1 --out F.npz

A real stored jammed frame (``benchmarks/data/*.npz``, extracted from jamflow runs with
``--extract``) is tiled k x k in its own sheared periodic box (box vectors ``k a`` and
``k b``; a contact that leaves its copy joins the neighbouring copy, with the image shift of the
big box). Each tiling is analysed twice: with ids in tile order (copy after copy, each in the
frame's own order), and with particle ids and contact order shuffled (ids random in space, as
LAMMPS atom ids become). For every tiling the script checks that Z, Z_NR, n_m, Z_mu, the
rattler fraction and P_inf equal the original frame's exactly (they are ratios of counts that
all scale by k^2 when the copies have the same rigid structure), and that the shuffled copy
gives the tile-order copy's whole row (sums to round-off); a mismatch is printed and makes the
exit status 1.

Times are CPU seconds (``time.process_time``) of one process pinned to one core (``--cpu``),
best of ``--repeat`` calls per stage and in total; the growth exponent is the least-squares
slope of log(time) against log(N) over all sizes. ``--memory`` (default on) then analyses the
largest shuffled tiling in a fresh process and reports its peak resident memory during the
call (``VmHWM`` after resetting it through ``/proc/self/clear_refs``) next to the memory the
frame itself holds.

The same command with ``PYTHONPATH`` pointing at an older jamflow's ``src`` (for example
``git archive 13fdc47 src | tar -x -C /tmp/old``) times that version's ``analyze_frame`` on the
same tilings (totals only, it has no stage timer).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from jamflow.analysis import AnalysisParams, analyze_frame
from jamflow.io.network import ContactNetwork

DATA = Path(__file__).resolve().parent / "data"
#: the stored frames (benchmarks/data), what they are and the analysis options they get
FRAMES = {
    "frame_II_mu1.npz": ("set II (mu = 1, phi = 0.825), just above gamma_c", {}),
    "frame_IV_gc.npz": ("set IV (mu = 0.1) at gamma_c, weak contacts sliding",
                        {"weak_as_sliding": True}),
    "frame_IV_deep.npz": ("set IV (mu = 0.1, phi = 0.86), deep jam", {}),
}
CHECKED = ("Z", "Z_NR", "n_m", "Z_mu", "rattler_fraction", "P_inf")
STAGES = ("order", "geometry", "rattlers", "mobilization", "graph", "game", "clusters",
          "percolation", "stress_forces", "map_back", "row")


def load_frame(path: Path):
    from jamflow.figures.frame import load_network_npz

    return load_network_npz(path)[0]


def tile(net: ContactNetwork, k: int, shuffle: bool, rng) -> ContactNetwork:
    """The frame repeated k x k in the box spanned by k a and k b; ids shuffled or in tile
    order (copy (ta, tb) holds ids (ta * k + tb) * n ...)."""
    n, m = net.n_particles, net.n_contacts
    b = net.box
    a_vec = np.array([b.Lx, 0.0])
    b_vec = np.array([b.xy, b.Ly])
    ta, tb = np.divmod(np.arange(k * k), k)
    pos = (net.positions[None, :, :] + (ta[:, None] * a_vec + tb[:, None] * b_vec)[:, None, :])
    pos = pos.reshape(-1, 2)
    i = (np.arange(k * k)[:, None] * n + net.i[None, :]).reshape(-1)
    # the copy the touching image of j lies in, and the shift of the big box it needs
    ja = ta[:, None] + net.shift[None, :, 0]
    jb = tb[:, None] + net.shift[None, :, 1]
    qa, ra = np.divmod(ja, k)
    qb, rb = np.divmod(jb, k)
    j = ((ra * k + rb) * n + net.j[None, :]).reshape(-1)
    shift = np.stack([qa.reshape(-1), qb.reshape(-1)], axis=1)
    reps = lambda x: np.tile(x, (k * k,) + (1,) * (x.ndim - 1))  # noqa: E731
    arrays = dict(radii=reps(net.radii), fn=reps(net.fn), ft=reps(net.ft),
                  branch=reps(net.branch))
    masses = None if net.masses is None else reps(net.masses)
    vel = None if net.velocities is None else reps(net.velocities)
    if shuffle:
        pid = rng.permutation(n * k * k)  # new id of each particle
        inv = np.argsort(pid)
        pos = pos[inv]
        arrays["radii"] = arrays["radii"][inv]
        masses = None if masses is None else masses[inv]
        vel = None if vel is None else vel[inv]
        corder = rng.permutation(m * k * k)
        i, j, shift = pid[i][corder], pid[j][corder], shift[corder]
        for key in ("fn", "ft", "branch"):
            arrays[key] = arrays[key][corder]
    return ContactNetwork.from_arrays(
        pos, arrays["radii"], (k * b.Lx, k * b.Ly, k * b.xy), i, j, arrays["fn"], arrays["ft"],
        branch=arrays["branch"], shift=shift, masses=masses, velocities=vel)


def checked(row: dict) -> dict:
    out = {key: row[key] for key in CHECKED if key in row}
    out["rattler_fraction"] = row["n_rattlers"] / row["n_particles"]
    return out


def same_row(a: dict, b: dict) -> list[str]:
    """Columns where two rows differ beyond round-off (sums) or at all (counts)."""
    bad = []
    for key, x in a.items():
        y = b[key]
        if isinstance(x, float) and isinstance(y, float):
            if math.isnan(x) and math.isnan(y):
                continue
            if not math.isclose(x, y, rel_tol=1e-9, abs_tol=1e-15):
                bad.append(key)
        elif x != y:
            bad.append(key)
    return bad


def timed(net, params, repeat):
    best_total = math.inf
    best = {}
    result = None
    for _ in range(repeat):
        timings: dict = {}
        t0 = time.process_time()
        try:
            result = analyze_frame(net, params, timings=timings)
        except TypeError:  # an older jamflow (PYTHONPATH=...): no stage times, the total only
            result = analyze_frame(net, params)
        total = time.process_time() - t0
        best_total = min(best_total, total)
        for key, val in timings.items():
            best[key] = min(best.get(key, math.inf), val)
    return result, best_total, best


def slope(ns, ts):
    x = np.log(np.asarray(ns, float))
    y = np.log(np.asarray(ts, float))
    return float(np.polyfit(x, y, 1)[0]) if len(ns) > 1 else math.nan


def params_for(name: str, net: ContactNetwork) -> AnalysisParams:
    """The analysis of a stored frame: its mu, the options of :data:`FRAMES`."""
    return AnalysisParams(mu=float(net.meta["mu"]), **FRAMES.get(name, ("", {}))[1])


def memory_child(path: str, k: int, seed: int) -> None:
    """Tile, reset the peak-RSS counter, analyse once, print the figures as JSON."""
    net = load_frame(Path(path))
    big = tile(net, k, True, np.random.default_rng(seed))
    params = params_for(Path(path).name, net)
    analyze_frame(tile(net, 1, True, np.random.default_rng(seed)), params)  # load kernels

    def status(key):
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
        return -1

    frame_bytes = sum(a.nbytes for a in (big.positions, big.radii, big.i, big.j, big.fn,
                                         big.ft, big.branch, big.shift)
                      if a is not None)
    frame_bytes += sum(a.nbytes for a in (big.masses, big.velocities) if a is not None)
    before = status("VmRSS")
    reset = True
    try:
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        reset = False
    analyze_frame(big, params)
    print(json.dumps(dict(n=big.n_particles, frame_bytes=frame_bytes, rss_before=before,
                          peak=status("VmHWM"), peak_reset=reset)))


def extract(args) -> int:
    from jamflow.analysis.run import frame_network
    from jamflow.figures.frame import save_network_npz
    from jamflow.io.runfile import open_run

    with open_run(args.extract) as run:
        q = args.frame % run.n_frames
        fr = run.frame(q)
        net = frame_network(fr)
        meta = dict(net.meta)
        meta.update(mu=args.mu, frame=q, strain=float(fr.strain))
    net = ContactNetwork.from_arrays(net.positions, net.radii, net.box, net.i, net.j, net.fn,
                                     net.ft, branch=net.branch, shift=net.shift,
                                     masses=net.masses, velocities=net.velocities, meta=meta)
    save_network_npz(args.out, net)
    row = analyze_frame(net, params_for(args.out.name, net)).row
    print(f"{args.out}: frame {q} of {args.extract}, N = {net.n_particles}, strain "
          f"{meta['strain']:.4f}: " + ", ".join(f"{k} {v:.4g}" for k, v in checked(row).items()))
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", nargs="*", type=Path, default=None,
                    help="frames (.npz of jamflow.figures.frame.save_network_npz with meta mu)")
    ap.add_argument("--sizes", nargs="+", type=int,
                    default=[4096, 16384, 65536, 262144, 1048576],
                    help="numbers of disks: each frame is tiled k x k with k^2 N0 = size "
                         "(sizes that no whole k gives are skipped)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--cpu", type=int, default=0, help="pin to this core (-1: no pinning)")
    ap.add_argument("--no-memory", action="store_true")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--extract", type=Path, default=None, help="run file to extract a frame from")
    ap.add_argument("--frame", type=int, default=-1)
    ap.add_argument("--mu", type=float, default=None)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--memory-child", nargs=3, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.cpu >= 0 and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {args.cpu})
    if args.memory_child:
        memory_child(args.memory_child[0], int(args.memory_child[1]), int(args.memory_child[2]))
        return 0
    if args.extract:
        return extract(args)
    paths = args.frames or [DATA / name for name in FRAMES if (DATA / name).exists()]
    rng = np.random.default_rng(args.seed)
    failed = False
    import jamflow

    print(f"jamflow from {Path(jamflow.__file__).parent}; CPU seconds, one core (cpu "
          f"{args.cpu}), best of {args.repeat}; load average at start {os.getloadavg()[0]:.1f}")
    for path in paths:
        net = load_frame(path)
        params = params_for(path.name, net)
        ref = analyze_frame(net, params).row  # also compiles / loads the kernels
        want = checked(ref)
        print(f"\n## {path.name}: {FRAMES.get(path.name, ('',))[0]}")
        print(f"N = {net.n_particles}, contacts {net.n_contacts}, mu = {params.mu}, "
              f"weak_as_sliding = {params.weak_as_sliding}, "
              f"strain {net.meta.get('strain', float('nan')):.4f}: "
              + ", ".join(f"{k} {v:.6g}" for k, v in want.items()))
        sizes = {False: [], True: []}
        totals = {False: [], True: []}
        stage_t = {False: [], True: []}
        ks = [k for k in (round(math.sqrt(size / net.n_particles)) for size in args.sizes)
              if k >= 1 and k * k * net.n_particles in args.sizes]
        for k in ks:
            rows = {}
            for shuffle in (False, True):
                big = tile(net, k, shuffle, rng)
                res, total, stages = timed(big, params, args.repeat)
                rows[shuffle] = res.row
                got = checked(res.row)
                bad = [key for key in CHECKED if got[key] != want[key]]
                if bad:
                    failed = True
                    print(f"  MISMATCH k={k} shuffled={shuffle}: "
                          + ", ".join(f"{b} {got[b]!r} != {want[b]!r}" for b in bad))
                sizes[shuffle].append(big.n_particles)
                totals[shuffle].append(total)
                stage_t[shuffle].append(stages)
                del big, res
            bad = same_row(rows[False], rows[True])
            if bad:
                failed = True
                print(f"  MISMATCH k={k}: shuffled row differs in {bad}")
        for shuffle in (False, True):
            name = "ids shuffled" if shuffle else "tile order"
            print(f"\n{name}:")
            print("| stage | " + " | ".join(f"{n:,}" for n in sizes[shuffle]) + " | growth |")
            print("|---|" + "---|" * (len(sizes[shuffle]) + 1))
            for st in STAGES if stage_t[shuffle][0] else ():
                ts = [s.get(st, 0.0) for s in stage_t[shuffle]]
                g = slope(sizes[shuffle], [max(t, 1e-6) for t in ts])
                print(f"| {st} | " + " | ".join(f"{t:.4f}" for t in ts) + f" | N^{g:.2f} |")
            g = slope(sizes[shuffle], totals[shuffle])
            print("| **whole analyze_frame** | " + " | ".join(f"**{t:.3f}**" for t in
                                                         totals[shuffle]) + f" | N^{g:.2f} |")
        if not args.no_memory and ks:
            k = max(ks)
            out = subprocess.run(
                [sys.executable, __file__, "--cpu", str(args.cpu), "--memory-child", str(path),
                 str(k), str(args.seed)], capture_output=True, text=True, check=True)
            mem = json.loads(out.stdout.strip().splitlines()[-1])
            print(f"\nmemory at N = {mem['n']:,} (ids shuffled): the frame's arrays "
                  f"{mem['frame_bytes'] / 2**30:.2f} GiB, process resident "
                  f"{mem['rss_before'] / 2**30:.2f} GiB before the call, peak "
                  f"{mem['peak'] / 2**30:.2f} GiB during it"
                  + ("" if mem["peak_reset"] else " (peak since start: clear_refs refused)"))
    print("\nall checks passed" if not failed else "\nSOME CHECKS FAILED")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
