"""Small synthetic campaign tables in the formats of the lead's analysis and aggregation.

The numbers are smooth made-up curves with noise from a fixed seed; they only need to be
distinct per group so that a test can tell which curve is which.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

FRAME_COLUMNS = [
    "set",
    "protocol",
    "rate",
    "seed",
    "mu",
    "N",
    "epsilon",
    "frame",
    "strain",
    "n_particles",
    "n_contacts",
    "n_rattlers",
    "n_nonrattlers",
    "Z",
    "Z_NR",
    "n_m",
    "Z_mu",
    "k",
    "l",
    "n_bonds",
    "n_independent",
    "n_redundant",
    "n_stressed",
    "redundant_fraction",
    "n_floppy",
    "floppy_per_particle",
    "n_clusters",
    "largest_cluster_size",
    "largest_cluster_fraction",
    "largest_cluster_fraction_nr",
    "spans_x",
    "spans_y",
    "percolating",
    "P_inf",
    "P_inf_nr",
    "sxx",
    "shear_stress",
    "syx",
    "syy",
    "pressure",
    "mean_contact_force",
    "mean_total_force",
    "finite_force_fraction",
    "converged",
    "relax_steps",
]

AGG_QUANTITIES = [
    "P_inf",
    "shear_stress",
    "mean_contact_force",
    "mean_total_force",
    "largest_cluster_fraction",
    "redundant_fraction",
    "floppy_per_particle",
    "pressure",
    "n_m",
]


def aggregate_table(groups, bys=("Z_mu", "Z_NR", "Z", "strain"), n_bins=6, seed=0):
    """Long-format aggregated table for ``groups``: dicts with set, protocol, rate, mu, N,
    epsilon (and optionally n_seeds). Every quantity of :data:`AGG_QUANTITIES` is binned by
    every variable of ``bys``; some bins have count 1 and sem NaN, as real tables do."""
    rng = np.random.default_rng(seed)
    rows = []
    for gi, g in enumerate(groups):
        for by in bys:
            lo, hi = (0.0, 0.3) if by == "strain" else (2.0, 4.5)
            edges = np.linspace(lo, hi, n_bins + 1)
            for q in AGG_QUANTITIES:
                for b in range(n_bins):
                    count = int(rng.integers(1, 9))
                    rows.append(
                        {
                            "set": g["set"],
                            "protocol": g["protocol"],
                            "rate": g["rate"],
                            "mu": g["mu"],
                            "N": g["N"],
                            "epsilon": g["epsilon"],
                            "by": by,
                            "bin_lo": edges[b],
                            "bin_hi": edges[b + 1],
                            "bin_center": 0.5 * (edges[b] + edges[b + 1]),
                            "quantity": q,
                            "mean": 0.05 * gi + 0.1 * b / n_bins + rng.random() * 0.005,
                            "sem": np.nan if count == 1 else 0.01 + 0.02 * rng.random(),
                            "count": count,
                            "n_seeds": min(count, g.get("n_seeds", 3)),
                        }
                    )
    df = pd.DataFrame(rows)
    # Shuffle so that the figures must sort by bin centre themselves.
    return df.sample(frac=1.0, random_state=seed).reset_index(drop=True)


def frames_table(runs, epsilons=(1e-3, 1e-6, 1e-8), n_frames=12, seed=0):
    """Per-frame table: ``runs`` are dicts with set, protocol, rate, seed, mu, N; each frame is
    repeated for every epsilon (the epsilon-independent columns identical across epsilon)."""
    rng = np.random.default_rng(seed)
    rows = []
    for r in runs:
        strain = np.arange(n_frames) * 0.01
        jam = 0.06
        pressure = np.where(strain > jam, 1e-3 * (strain - jam + 1e-3), 1e-9)
        z = 2.5 + 10 * strain
        for fr in range(n_frames):
            base = {c: 0 for c in FRAME_COLUMNS}
            base.update(
                set=r["set"],
                protocol=r["protocol"],
                rate=r["rate"],
                seed=r["seed"],
                mu=r["mu"],
                N=r["N"],
                frame=fr,
                strain=strain[fr],
                n_particles=r["N"],
                Z=z[fr],
                Z_NR=z[fr] + 0.2,
                sxy=-0.5 * pressure[fr],
                shear_stress=0.5 * pressure[fr],
                pressure=pressure[fr],
                sxx=pressure[fr],
                syy=pressure[fr],
                converged=fr != 3,
                relax_steps=1000 if r["protocol"] == "quasistatic" else 0,
            )
            for ei, eps in enumerate(epsilons):
                row = dict(base)
                jam_e = jam - 0.02 * ei
                row.update(
                    epsilon=eps,
                    n_m=0.3 - 0.05 * ei + 0.01 * rng.random(),
                    Z_mu=z[fr] - 0.3 + 0.05 * ei,
                    P_inf=float(strain[fr] > jam_e) * (0.8 + 0.01 * ei),
                    largest_cluster_fraction=min(1.0, 0.05 + strain[fr] * (3 + ei)),
                    redundant_fraction=max(0.0, strain[fr] - jam_e) * (1 + ei),
                    k=3,
                    l=2,
                )
                rows.append(row)
    return pd.DataFrame(rows, columns=FRAME_COLUMNS)
