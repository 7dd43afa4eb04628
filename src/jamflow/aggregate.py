"""Aggregation across seeds: bin per-frame numbers by Z_mu, Z_NR, Z or strain (SI section IV).

The SI bins P_inf by the Z_mu of each configuration and averages per bin. Here every numeric
per-frame column is binned the same way, separately for each group of runs that belong on one
curve (parameter set, protocol, rate, friction, size, epsilon), with the mean, the standard
error over the frames in the bin and the counts of frames and seeds. The result is a long table
with one row per (group, binning variable, bin, quantity).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import numpy as np
import pandas as pd

#: columns that identify which curve a frame belongs to
GROUP_KEYS = ("set", "protocol", "rate", "mu", "N", "epsilon")
#: columns never averaged
ID_COLUMNS = set(GROUP_KEYS) | {"seed", "frame", "k", "l"}
LONG_COLUMNS = list(GROUP_KEYS) + [
    "by", "bin_lo", "bin_hi", "bin_center", "quantity", "mean", "sem", "count", "n_seeds",
]


def bin_frames(
    frames: pd.DataFrame,
    by: str,
    bin_width: float,
    quantities: Iterable[str] | None = None,
    group_keys: Iterable[str] = GROUP_KEYS,
) -> pd.DataFrame:
    """Bin the rows of a per-frame table by column ``by`` in bins of ``bin_width``.

    Bins are ``[m w, (m + 1) w)`` for integer m, so tables binned with the same width line up.
    Returns the long table of :data:`LONG_COLUMNS`. ``sem`` is the sample standard deviation
    over sqrt(count), NaN for a single frame.
    """
    if by not in frames.columns:
        raise KeyError(f"cannot bin by {by!r}: no such column in the per-frame table")
    if not bin_width > 0:
        raise ValueError(f"bin width for {by!r} must be > 0, got {bin_width}")
    group_keys = [g for g in group_keys if g in frames.columns]
    if quantities is None:
        quantities = [
            c for c in frames.columns
            if c not in ID_COLUMNS and c != by and pd.api.types.is_numeric_dtype(frames[c])
        ]
    quantities = [q for q in quantities if q != by]
    missing = [q for q in quantities if q not in frames.columns]
    if missing:
        raise KeyError(f"quantities not in the per-frame table: {missing}")
    if frames.empty:
        return pd.DataFrame(columns=LONG_COLUMNS)
    df = frames.copy()
    df["_bin"] = np.floor(df[by].to_numpy(float) / bin_width + 1e-9).astype(np.int64)
    values = df[quantities].astype(float)
    values["_bin"] = df["_bin"]
    for g in group_keys:
        values[g] = df[g]
    keys = group_keys + ["_bin"]
    grouped = values.groupby(keys, dropna=False, sort=True)
    mean = grouped[quantities].mean()
    std = grouped[quantities].std(ddof=1)
    count = grouped[quantities].count()
    if "seed" in df.columns:
        n_seeds = df.groupby(keys, dropna=False, sort=True)["seed"].nunique()
    else:
        n_seeds = grouped.size() * 0 + 1
    out = []
    for q in quantities:
        part = pd.DataFrame({
            "mean": mean[q],
            "sem": std[q] / np.sqrt(count[q]),
            "count": count[q],
            "n_seeds": n_seeds,
        }).reset_index()
        part["quantity"] = q
        out.append(part)
    long = pd.concat(out, ignore_index=True)
    long["by"] = by
    long["bin_lo"] = long["_bin"] * bin_width
    long["bin_hi"] = (long["_bin"] + 1) * bin_width
    long["bin_center"] = (long["_bin"] + 0.5) * bin_width
    for g in GROUP_KEYS:
        if g not in long.columns:
            long[g] = np.nan
    return long[LONG_COLUMNS]


def aggregate(frames: pd.DataFrame, bin_widths: Mapping[str, float]) -> pd.DataFrame:
    """Bin by every variable in ``bin_widths`` (e.g. ``{"Z_mu": 0.1, "strain": 0.01}``)."""
    parts = [bin_frames(frames, by, w) for by, w in bin_widths.items()]
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=LONG_COLUMNS)
