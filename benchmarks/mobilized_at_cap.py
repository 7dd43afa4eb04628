"""Do sliding contacts read the Coulomb cap? (issue 10, item 2; issue 17)

Two uses:

    python benchmarks/mobilized_at_cap.py [--set III] [--rate 2e-3] [--strain 0.2]
    python benchmarks/mobilized_at_cap.py --runs results/IV/quasistatic/rate~0/seed~{1,2}/run.h5
        [--jammed]

The first runs set I (mu = 1) at N = 256, finite rate, and prints, over all frames after the
first, how many contacts read |f_t|/|f_n| within 1e-12 (relative) of mu, how many lie
1e-12 .. 1e-4 below it (where the SI's epsilon = 1e-12 would call a sliding contact sticking),
and how many have f_n < 0.

The second reads existing run files (e.g. the default campaign's quasi-static runs) and prints,
per parameter set, the histogram of the force-bearing contacts (|f| >= 1e-7) of every frame
counted by their distance below the cap, 1 - |f_t|/(mu |f_n|): on the cap (<= 1e-12, rounding
included), then by decade up to 1e-2, and above; how many frames have a contact on the cap; and
how far below the cap in force (mu |f_n| - |f_t|) the contacts 1e-12 .. 1e-8 below it lie, and
the ratio of those within 1e-8 below the cap (1e-12 .. 1e-8) to those on it. ``--jammed``
counts only the jammed frames (P >= 1e-7, the pressure of the stored contacts) flagged
balanced.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

from jamflow.analysis.stress import pressure, stress_tensor
from jamflow.io.network import FINITE_FORCE
from jamflow.io.runfile import open_run

#: upper edges of the histogram of 1 - |f_t| / (mu |f_n|); the first bin is "on the cap"
GAP_EDGES = (1e-12, 1e-10, 1e-8, 1e-6, 1e-4, 1e-2)


def cap_gaps(network, mu: float) -> np.ndarray:
    """1 - |f_t| / (mu |f_n|) of the force-bearing contacts (|f| >= 1e-7) of a frame."""
    f = np.hypot(network.fn, network.ft_magnitude)
    bearing = f >= FINITE_FORCE
    return 1.0 - network.ft_magnitude[bearing] / (mu * np.abs(network.fn[bearing]))


def gap_histogram(gaps: np.ndarray) -> list[int]:
    """Counts of ``gaps`` in (-inf, 1e-12], (1e-12, 1e-10], ..., (1e-4, 1e-2], (1e-2, inf)."""
    edges = np.array(GAP_EDGES)
    return np.bincount(np.searchsorted(edges, gaps, side="left"),
                       minlength=len(edges) + 1).tolist()


def histogram_table(paths: list[str], jammed: bool = False) -> str:
    """The markdown table of :func:`gap_histogram` per parameter set over the run files."""
    rows: dict[str, dict] = {}
    for path in paths:
        with open_run(path) as run:
            mu = float(run.attrs["params"]["mu"])
            name = run.attrs["params"]["name"], run.attrs["params"].get("relax", "")
            if mu <= 0:
                print(f"{path}: mu = 0, no cap; skipped", file=sys.stderr)
                continue
            row = rows.setdefault(name, dict(runs=0, frames=0, with_cap=0,
                                             counts=[0] * (len(GAP_EDGES) + 1)))
            row["runs"] += 1
            # the spring integrates relative displacements of positions up to the box side L,
            # which carry a rounding of L * 2.2e-16: a force gap below k_t times that is zero
            p = run.attrs["params"]
            first = next(iter(run))
            row["rounding"] = max(row.get("rounding", 0.0), float(p["k_t"]) * float(
                np.max(np.abs(first.box.vectors))) * np.finfo(float).eps)
            for fr in run:
                if jammed and not (fr.meta.get("force_balanced", True) and pressure(
                        stress_tensor(fr.network, kinetic=False)) >= FINITE_FORCE):
                    continue
                gaps = cap_gaps(fr.network, mu)
                h = gap_histogram(gaps)
                near = (gaps > GAP_EDGES[0]) & (gaps < GAP_EDGES[2])
                bearing = np.hypot(fr.network.fn, fr.network.ft_magnitude) >= FINITE_FORCE
                fn = np.abs(fr.network.fn[bearing])[near]
                row.setdefault("near", []).append(np.stack([gaps[near] * mu * fn, fn], axis=1))
                row["counts"] = [a + b for a, b in zip(row["counts"], h, strict=True)]
                row["frames"] += 1
                row["with_cap"] += h[0] > 0
    pairs = zip(GAP_EDGES[:-1], GAP_EDGES[1:], strict=True)
    labels = ["<= 1e-12"] + [f"{lo:g}-{hi:g}" for lo, hi in pairs] + [f"> {GAP_EDGES[-1]:g}"]
    lines = ["| set | relaxer | runs | frames | frames with a contact on the cap | contacts | "
             + " | ".join(labels) + " |", "|" + "---|" * (6 + len(labels))]
    for name, row in rows.items():
        lines.append(f"| {name[0]} | {name[1]} | {row['runs']} | {row['frames']} | "
                     f"{row['with_cap']} | "
                     f"{sum(row['counts']):,} | " + " | ".join(f"{c:,}" for c in row["counts"])
                     + " |")
    for name, row in rows.items():
        on, below = row["counts"][0], sum(row["counts"][1:3])
        near = np.concatenate(row["near"]) if row.get("near") else np.zeros((0, 2))
        rounding = row["rounding"]
        beyond = int(np.sum(near[:, 0] > rounding)) if len(near) else 0
        lines.append(f"\n{name[0]} ({name[1]}{', jammed frames' if jammed else ''}): {below:,} "
                     f"contacts within 1e-8 below the cap (1e-12-1e-8) against {on:,} on it: "
                     f"{below / on if on else float('nan'):.3g}x; of them {beyond:,} lie more "
                     f"than the rounding of the spring, k_t L 2.2e-16 = {rounding:.2g}, below "
                     f"it in force ({beyond / on if on else float('nan'):.3g}x)")
        near = np.concatenate(row["near"]) if row.get("near") else np.zeros((0, 2))
        if len(near):
            q = np.quantile(near, [0.1, 0.9], axis=0)
            lines.append(f"\n{name[0]} ({name[1]}): the {len(near):,} contacts 1e-12-1e-8 below "
                         f"the cap lie {q[0, 0]:.2g}-{q[1, 0]:.2g} below it in force, with |f_n| "
                         f"{q[0, 1]:.2g}-{q[1, 1]:.2g} (10-90 %)")
    return "\n".join(lines)


def finite_rate_counts(set_name: str, rate: float, strain: float, N: int) -> str:
    from jamflow.simulate import run_simulation

    with tempfile.TemporaryDirectory(prefix="jamflow-cap-") as tmp:
        out = Path(tmp) / "run.h5"
        run_simulation(set_name, seed=1, protocol="finite_rate", rate=rate,
                       strain_max=strain, frame_interval=0.01, out=out,
                       overrides={"N": N}, progress=False)
        with open_run(out) as run:
            mu = run.attrs["params"]["mu"]
            total = at_cap = near = attractive = 0
            for fr in list(run)[1:]:
                net = fr.network
                with np.errstate(divide="ignore", invalid="ignore"):
                    gap = (mu - net.ft_magnitude / np.abs(net.fn)) / mu
                total += gap.size
                at_cap += int(np.sum(np.abs(gap) <= 1e-12))
                near += int(np.sum((gap > 1e-12) & (gap < 1e-4)))
                attractive += int(np.sum(net.fn < 0))
    return (f"set {set_name}, N = {N}, rate {rate:g}, strain 0..{strain}: {total} contacts; "
            f"at mu (within 1e-12): {at_cap}; 1e-12..1e-4 below mu: {near}; f_n < 0: "
            f"{attractive}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", default="I")
    ap.add_argument("--rate", type=float, default=2e-3)
    ap.add_argument("--strain", type=float, default=0.2)
    ap.add_argument("--N", type=int, default=256)
    ap.add_argument("--runs", nargs="+", metavar="RUN_H5",
                    help="histogram of the cap distance over these run files instead")
    ap.add_argument("--jammed", action="store_true",
                    help="with --runs: only the jammed (P >= 1e-7), balanced frames")
    args = ap.parse_args(argv)
    if args.runs:
        print(histogram_table(args.runs, args.jammed))
    else:
        print(finite_rate_counts(args.set, args.rate, args.strain, args.N))
    return 0


if __name__ == "__main__":
    sys.exit(main())
