"""Wall time to draw every figure (PNG + PDF) at paper-scale table sizes.

Run: ``PYTHONPATH=src nice python benchmarks/figures_render.py [--n-packing 16384]``

The tables are synthetic (random numbers in the campaign's column formats); only their size
matters here. Sizes: an aggregated table of 4 sets x 3 rates (+ quasi-static) x 4 binning
variables x 9 quantities x 40 bins; a per-frame table of one run with 500 frames x 3 epsilon;
a packing of a jittered triangular lattice with ``--n-packing`` disks and 3 contacts per disk.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from _synth import aggregate_table, frames_table  # noqa: E402
from jamflow import figures as F  # noqa: E402
from jamflow.io.network import Box, ContactNetwork  # noqa: E402


def lattice(n_side: int, rng) -> ContactNetwork:
    """Triangular lattice n_side x n_side (n_side even), nearest-neighbour contacts."""
    h = np.sqrt(3) / 2
    r, c = np.divmod(np.arange(n_side * n_side), n_side)
    pos = np.stack([c + 0.5 * (r % 2), r * h], axis=1) + rng.normal(0, 0.01, (r.size, 2))
    idx = lambda rr, cc: (rr % n_side) * n_side + (cc % n_side)  # noqa: E731
    odd = r % 2
    # Right neighbour, and the two neighbours in the row above (offset depends on parity).
    j = np.concatenate([idx(r, c + 1), idx(r + 1, c - 1 + odd), idx(r + 1, c + odd)])
    i = np.tile(np.arange(r.size), 3)
    m = i.size
    return ContactNetwork.from_arrays(
        pos, 0.51, Box(float(n_side), n_side * h, 0.0), i, j, rng.random(m), rng.normal(0, 0.1, m)
    )


def timed(label: str, fn) -> None:
    t = time.perf_counter()
    fn()
    print(f"{label:<34s} {time.perf_counter() - t:7.2f} s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-packing", type=int, default=16384)
    args = ap.parse_args()
    rng = np.random.default_rng(1)
    groups = [
        dict(set=s, protocol="finite_rate", rate=r, mu=mu, N=4096, epsilon=1e-8, n_seeds=20)
        for s, mu in (("I", 1.0), ("III", 0.1))
        for r in (5e-4, 5e-6, 5e-8)
    ] + [
        dict(set=s, protocol="quasistatic", rate=0.0, mu=mu, N=4096, epsilon=1e-8, n_seeds=20)
        for s, mu in (("II", 1.0), ("IV", 0.1), ("F", 0.0))
    ]
    agg = aggregate_table(groups, n_bins=40)
    runs = [
        dict(set="IV", protocol="quasistatic", rate=0.0, seed=1, mu=0.1, N=4096),
        dict(set="II", protocol="quasistatic", rate=0.0, seed=1, mu=1.0, N=4096),
    ]
    frames = frames_table(runs, n_frames=500)
    n_side = int(round(np.sqrt(args.n_packing) / 2)) * 2
    net = lattice(n_side, rng)
    n = net.n_particles
    vc = rng.integers(0, 40, n)
    vc[: n // 2] = 0
    res = SimpleNamespace(
        rattler=rng.random(n) < 0.05, vertex_cluster=vc, largest_cluster=0,
        mobilized=rng.random(net.n_contacts) < 0.05,
    )  # fmt: skip
    print(f"aggregate rows {len(agg)}, frame rows {len(frames)}, packing N = {n}, "
          f"contacts = {net.n_contacts}")  # fmt: skip
    with tempfile.TemporaryDirectory() as d:
        out = Path(d)
        timed("fig2", lambda: F.fig2(agg, out / "fig2"))
        timed("fig3", lambda: F.fig3(agg, out / "fig3"))
        timed("fig4", lambda: F.fig4(agg, out / "fig4"))
        timed("fig5 (500 frames x 3 eps)", lambda: F.fig5(frames, out / "fig5"))
        timed("fig6", lambda: F.fig6(agg, out / "fig6"))
        one = frames[frames["set"] == "IV"]
        timed("run_diagnostics (500 frames x 3 eps)", lambda: F.run_diagnostics(one, out / "d"))
        timed(f"fig1b (N = {n})", lambda: F.fig1b(net, out / "fig1b", mu=0.1))
        timed(f"packing_picture (N = {n})", lambda: F.packing_picture(net, res, out / "pack"))
        sizes = {p.name: p.stat().st_size for p in sorted(out.iterdir())}
    print("file sizes (kB):", ", ".join(f"{k} {v / 1e3:.0f}" for k, v in sizes.items()))


if __name__ == "__main__":
    main()
