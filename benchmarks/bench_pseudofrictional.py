"""Benchmark of the pseudo-frictional analysis (SI Fig. 6c-d): seconds per frame.

Two inputs:

- generic contact geometry: bond-diluted triangular lattices of N disks with jittered positions
  (keep 70 % or 90 % of the bonds), force-free, with the listed contacts;
- ``--runs``: the frames of frictionless run files (e.g. the campaign's ``F0_80``), with
  contacts by gap (``--contact-gap``, default 1e-4): the input of the campaign's analyses.

Each frame is analysed with pseudo_mu = inf and 1 and both force solutions (``least_friction``,
the default, and ``forced``). The time is dominated by the linear programs of
:func:`jamflow.analysis.pseudofrictional.solve_pseudo_forces` (HiGHS); ``pairs`` is the part spent
finding the pairs within the gap. Prints per (N, input, mu, rule): frames, median and largest
seconds per frame.

    python benchmarks/bench_pseudofrictional.py [--sizes 576 1024 2304] [--quick]
    python benchmarks/bench_pseudofrictional.py --runs results/F0_8*/quasistatic/*/*/run.h5
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from jamflow.analysis.pseudofrictional import PSEUDO_RULES, analyze_pseudo_frictional
from jamflow.analysis.synthetic import lattice_network
from jamflow.io.network import ContactNetwork


def jittered_lattice(n_side: int, keep: float, seed: int = 0) -> ContactNetwork:
    rng = np.random.default_rng(seed)
    base = lattice_network(n_side, n_side, keep=keep, rng=seed)
    pos = base.positions + rng.normal(scale=0.01, size=base.positions.shape)
    return ContactNetwork.from_arrays(pos, 0.525, base.box, base.i, base.j,
                                      fn=np.zeros(base.n_contacts),
                                      ft=np.zeros(base.n_contacts), shift=base.shift)


def run_frames(paths, every: int):
    """Force-free frames of the run files (every ``every``-th): (label, network) pairs."""
    from jamflow.analysis.stress import pressure, stress_tensor
    from jamflow.io.runfile import open_run

    for path in paths:
        with open_run(path) as run:
            for q in range(0, len(run), every):
                net = run.frame(q).network
                if pressure(stress_tensor(net)) < 1e-7:
                    yield f"run {run.attrs.get('set', '?')}", net


def time_one(net, mu, rule, gap):
    t0 = time.perf_counter()
    row = analyze_pseudo_frictional(net, mu, contact_gap=gap, rule=rule).row
    return time.perf_counter() - t0, row


def report(label, n, mu, rule, times, rows):
    times = np.asarray(times)
    balanced = sum(bool(r["pseudo_balanced"]) for r in rows)
    z = np.nanmean([r["Z_NR"] for r in rows]) if rows else math.nan
    print(f"{n:>6} {label:>16} {mu:>4g} {rule:>15} {len(times):>6} {z:>6.3f} {balanced:>8} "
          f"{np.median(times):>8.3f} {times.max():>8.3f}", flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[576, 1024, 2304],
                    help="numbers of disks of the lattices (squares of even numbers)")
    ap.add_argument("--quick", action="store_true", help="N = 256 only, to check the script")
    ap.add_argument("--runs", nargs="+", default=None, metavar="RUN.h5",
                    help="time the force-free frames of these frictionless runs instead")
    ap.add_argument("--contact-gap", type=float, default=1e-4,
                    help="contact gap of the run frames (units of the small diameter)")
    ap.add_argument("--every", type=int, default=1, help="every k-th frame of the runs")
    args = ap.parse_args(argv)
    print(f"{'N':>6} {'input':>16} {'mu':>4} {'rule':>15} {'frames':>6} {'Z_NR':>6} "
          f"{'balanced':>8} {'median s':>8} {'max s':>8}")
    if args.runs:
        nets = list(run_frames(args.runs, args.every))
        if not nets:
            raise SystemExit("no force-free frame in the runs")
        t0 = time.perf_counter()
        for _, net in nets:
            net.with_gap_contacts(args.contact_gap * net.small_diameter)
        pairs = (time.perf_counter() - t0) / len(nets)
        n = nets[0][1].n_particles
        for mu in (math.inf, 1.0):
            for rule in PSEUDO_RULES:
                out = [time_one(net, mu, rule, args.contact_gap) for _, net in nets]
                report(f"gap {args.contact_gap:g}", n, mu, rule, [t for t, _ in out],
                       [r for _, r in out])
        print(f"pairs within the gap: {pairs:.4f} s per frame (included above)")
        return
    sizes = [256] if args.quick else args.sizes
    for n in sizes:
        side = round(math.sqrt(n))
        side += side % 2
        for keep in (0.7, 0.9):
            net = jittered_lattice(side, keep)
            for mu in (math.inf, 1.0):
                for rule in PSEUDO_RULES:
                    t, row = time_one(net, mu, rule, None)
                    report(f"lattice {keep:g}", net.n_particles, mu, rule, [t], [row])


if __name__ == "__main__":
    main()
