"""Benchmark of the rigidity core: pebble game + clusters + stressed regions.

Frictional (3, 2) graphs of N disks from bond-diluted triangular lattices, contacts in random
order, each contact a double (sticking) or single (mobilized, 10 %) edge. Three dilutions per N:
below rigidity percolation (no spanning cluster), just above it and deep in the rigid phase
(one spanning cluster). Prints the
seconds per call (best of a few) and the growth exponent d log t / d log N.

    python benchmarks/bench_rigidity.py [--sizes 1024 4096 16384 65536] [--repeat 3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from jamflow.analysis import AnalysisParams, analyze_frame
from jamflow.rigidity import pebble_game
from jamflow.synthetic import lattice_network


def frictional_edges(net, rng, mobilized_fraction=0.1):
    pairs = np.stack([net.i, net.j], axis=1)
    mult = np.where(rng.random(len(pairs)) < mobilized_fraction, 1, 2)
    return np.repeat(pairs, mult, axis=0)


def best_of(fn, repeat, *args):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn(*args)
        times.append(time.perf_counter() - t0)
    return min(times), out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1024, 4096, 16384, 65536])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    # warm up the numba kernels so compilation is not timed
    net = lattice_network(8, 8, keep=0.8, rng=0)
    pebble_game(net.n_particles, frictional_edges(net, np.random.default_rng(0)), 3, 2)
    analyze_frame(net, AnalysisParams(mu=1.0))

    # bond-keeping fractions: below the (3,2) rigidity threshold, just above it (Z ~ 3.6, the
    # range of shear-jammed packings) and deep in the rigid phase (Z ~ 4.8)
    regimes = {"below": 0.45, "above": 0.60, "deep": 0.80}
    print(f"{'N':>7} {'regime':>6} {'edges':>8} {'spanning':>8} {'largest':>8} "
          f"{'pebble_game_s':>13} {'analyze_frame_s':>15}")
    timings = {r: [] for r in regimes}
    for n_target in args.sizes:
        side = int(round(np.sqrt(n_target)))
        side += side % 2
        for regime, keep in regimes.items():
            rng = np.random.default_rng(n_target)
            net = lattice_network(side, side, keep=keep, rng=rng)
            edges = frictional_edges(net, rng)
            t_game, res = best_of(pebble_game, args.repeat, net.n_particles, edges, 3, 2)
            largest = int(res.cluster_sizes.max()) if res.n_clusters else 0
            t_frame, fr = best_of(analyze_frame, args.repeat, net, AnalysisParams(mu=1.0))
            timings[regime].append((net.n_particles, t_game))
            print(f"{net.n_particles:>7} {regime:>6} {len(edges):>8} "
                  f"{str(fr.percolating):>8} {largest / net.n_particles:>8.3f} "
                  f"{t_game:>13.4f} {t_frame:>15.4f}")
    for regime, rows in timings.items():
        n, t = np.array(rows).T
        if len(n) > 1:
            slope = np.polyfit(np.log(n), np.log(t), 1)[0]
            print(f"growth exponent ({regime}): t ~ N^{slope:.2f}")


if __name__ == "__main__":
    main()
