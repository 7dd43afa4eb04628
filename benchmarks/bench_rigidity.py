"""Benchmark of the rigidity core: pebble game + clusters + stressed regions, and analyze_frame.

Two families of networks of N disks, each in three regimes per game (below rigidity
percolation, just above it, deep in the rigid phase):

- ``lattice``: bond-diluted periodic triangular lattices, vertices numbered row by row
  (spatially ordered ids), contacts in random order;
- ``overlap``: overlap networks of the SI's 50:50 bidisperse disks at uniformly random
  positions (``jamflow.analysis.synthetic.overlap_network``): vertex ids random in space, as LAMMPS
  atom ids are, and contacts in random order. The mean overlap number sets the regime.

Two games: frictional (3, 2) with 10 % of the contacts mobilized (single edges), the rest
sticking (double edges, inserted back to back as analyze_frame does); frictionless (2, 2),
single edges.

Per N it prints the CPU seconds (best of ``--repeat`` rounds over all sizes, five calls a round
for N <= 65536, where a call takes milliseconds) of

- ``game``: ``pebble_game`` with the vertex positions, as ``analyze_frame`` calls it (counts,
  ``stressed``, rigid clusters), on the graph analyze_frame builds, rattlers included;
- ``ids``: the same without positions (the vertex numbers are taken as the spatial order);
- ``indep``: the first access of ``independent`` (the greedy basis in the caller's order,
  computed on demand by replaying the stressed edges; analyze_frame never asks for it);
- ``frame``: the whole ``analyze_frame`` (rattlers, mobilization, game, clusters, winding
  numbers, P_inf);

then the fitted growth exponents d log t / d log N over all sizes, the same for the work
(vertices visited by all pebble searches, ``PebbleGameResult.search_visits``; printed per vertex
as ``visits/N``) and the peak memory.

    python benchmarks/bench_rigidity.py                    # N = 4096 ... 1048576
    python benchmarks/bench_rigidity.py --quick            # N = 4096, 16384, one repeat
    python benchmarks/bench_rigidity.py --family overlap   # one family only
"""

from __future__ import annotations

import argparse
import dataclasses
import resource
import time

import numpy as np

from jamflow.analysis import AnalysisParams, analyze_frame
from jamflow.analysis.rigidity import pebble_game
from jamflow.analysis.synthetic import lattice_network, overlap_network

# Regime parameters: the bond-keeping fraction of the lattice, the mean overlap number of the
# overlap network. Lattice: (3, 2) with 10 % mobilized percolates near keep ~ 0.55 (0.60 gives
# Z ~ 3.6, the range of shear-jammed packings; 0.80 gives Z ~ 4.8); (2, 2) at keep ~ 0.66.
# Overlap networks of random disks are heterogeneous and percolate later: (3, 2) near Z ~ 5,
# (2, 2) near Z ~ 6.
REGIMES = {
    ("lattice", "(3,2)"): {"below": 0.45, "above": 0.60, "deep": 0.80},
    ("lattice", "(2,2)"): {"below": 0.60, "above": 0.70, "deep": 0.90},
    ("overlap", "(3,2)"): {"below": 4.0, "above": 5.5, "deep": 7.0},
    ("overlap", "(2,2)"): {"below": 5.0, "above": 6.5, "deep": 8.0},
}
SIZES = [4096, 16384, 65536, 262144, 1048576]
MOBILIZED_FRACTION = 0.1


def make_network(family, n_target, parameter, rng):
    """A network with |f_t| = mu f_n on a random 10 % of its contacts (mobilized for mu = 1)."""
    if family == "lattice":
        side = int(round(np.sqrt(n_target)))
        side += side % 2
        net = lattice_network(side, side, keep=parameter, rng=rng, tangential_ratio=1.0)
    else:
        net = overlap_network(n_target, parameter, tangential_ratio=1.0, rng=rng)
    mobilized = rng.random(net.n_contacts) < MOBILIZED_FRACTION
    return dataclasses.replace(net, ft=np.where(mobilized[:, None], net.ft, 0.0)), mobilized


def game_edges(net, mobilized, frictional):
    pairs = np.stack([net.i, net.j], axis=1)
    if not frictional:
        return pairs
    return np.repeat(pairs, np.where(mobilized, 1, 2), axis=0)


def cpu_best_of(repeat, fn, *args, **kwargs):
    """Smallest CPU time of ``repeat`` calls, and the last result."""
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.process_time()
        out = fn(*args, **kwargs)
        best = min(best, time.process_time() - t0)
    return best, out


def first_access_of_independent(n, edges, k, l, positions):
    """CPU time of the first ``.independent`` of a fresh result (the caller-order replay)."""
    res = pebble_game(n, edges, k, l, positions=positions)
    t0 = time.process_time()
    res.independent  # noqa: B018 (the access is what is timed)
    return time.process_time() - t0


def exponent(n, t):
    return np.polyfit(np.log(n), np.log(t), 1)[0] if len(n) > 1 else float("nan")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=SIZES)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--family", choices=["lattice", "overlap"], nargs="+",
                    default=["lattice", "overlap"])
    ap.add_argument("--quick", action="store_true", help="N = 4096, 16384 and one repeat")
    args = ap.parse_args(argv)
    if args.quick:
        args.sizes, args.repeat = [4096, 16384], 1

    # warm up the numba kernels so compilation is not timed
    net, mob = make_network("lattice", 64, 0.8, np.random.default_rng(0))
    for frictional, (k, l), mu in [(True, (3, 2), 1.0), (False, (2, 2), 0.0)]:
        edges = game_edges(net, mob, frictional)
        first_access_of_independent(net.n_particles, edges, k, l, net.positions)
        pebble_game(net.n_particles, edges, k, l)
        analyze_frame(net, AnalysisParams(mu=mu))

    print(f"{'family':>7} {'game':>5} {'regime':>6} {'N':>8} {'edges':>8} {'spans':>5} "
          f"{'largest':>7} {'visits/N':>8} {'game_s':>8} {'ids_s':>8} {'indep_s':>8} "
          f"{'frame_s':>8}")
    fits = {}
    for (family, game), regimes in REGIMES.items():
        if family not in args.family:
            continue
        frictional = game == "(3,2)"
        k, l = (3, 2) if frictional else (2, 2)
        params = AnalysisParams(mu=1.0 if frictional else 0.0)
        for regime, parameter in regimes.items():
            cases = []
            for n_target in args.sizes:
                net, mob = make_network(family, n_target, parameter,
                                        np.random.default_rng(n_target))
                cases.append((net, game_edges(net, mob, frictional)))
            # Rounds over all sizes, best time per size: this machine's speed drifts by tens
            # of percent over minutes, and interleaving spreads the drift over every size
            # instead of biasing the fitted exponent.
            best = np.full((len(cases), 4), np.inf)
            for _ in range(args.repeat):
                for c, (net, edges) in enumerate(cases):
                    n = net.n_particles
                    inner = 5 if n <= 65536 else 1  # milliseconds: more samples
                    xy = net.positions
                    t_game, res = cpu_best_of(inner, pebble_game, n, edges, k, l, positions=xy)
                    t_ids, _ = cpu_best_of(inner, pebble_game, n, edges, k, l)
                    t_indep = min(first_access_of_independent(n, edges, k, l, xy)
                                  for _ in range(inner))
                    t_frame, fr = cpu_best_of(inner, analyze_frame, net, params)
                    best[c] = np.minimum(best[c], [t_game, t_ids, t_indep, t_frame])
            rows = []
            for c, (net, edges) in enumerate(cases):
                n = net.n_particles
                res = pebble_game(n, edges, k, l, positions=net.positions)
                spans = analyze_frame(net, params).row["percolating"]
                largest = int(res.cluster_sizes.max()) if res.n_clusters else 0
                t_game, t_ids, t_indep, t_frame = best[c]
                rows.append((n, t_game, t_ids, t_indep, t_frame, res.search_visits))
                print(f"{family:>7} {game:>5} {regime:>6} {n:>8} {len(edges):>8} "
                      f"{'yes' if spans else 'no':>5} {largest / n:>7.3f} "
                      f"{res.search_visits / n:>8.2f} {t_game:>8.4f} {t_ids:>8.4f} "
                      f"{t_indep:>8.4f} {t_frame:>8.4f}", flush=True)
            del cases
            a = np.array(rows, dtype=float)
            fits[family, game, regime] = [exponent(a[:, 0], a[:, c]) for c in range(1, 6)]
    print(f"\ngrowth exponents over N = {min(args.sizes)} ... {max(args.sizes)} "
          f"(CPU time of game / ids / indep / frame; search work):")
    for (family, game, regime), (eg, ei, eind, ef, ew) in fits.items():
        print(f"  {family:>7} {game} {regime:>6}: N^{eg:.2f} / N^{ei:.2f} / N^{eind:.2f} / "
              f"N^{ef:.2f}; work N^{ew:.2f}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak resident memory of this process: {peak:.0f} MB")


if __name__ == "__main__":
    main()
