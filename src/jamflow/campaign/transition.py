"""Where, and how sharply, P_inf rises with Z_mu: the numbers behind SI Figs. 2 and 3b.

The SI bins P_inf by Z_mu over every frame of every seed and plots the mean per bin. The
numbers read off such a curve here are the Z_mu at which the binned mean first reaches a
level (0.2, 0.5, 0.8; linear interpolation between bin centres), the *centre* Z(0.5) and the
*width* Z(0.8) - Z(0.2) of the rise. The frames of one run are strongly correlated, so errors
are the jackknife over seeds: the curve recomputed leaving out one seed at a time. Two rates
run on the same packings (the same seeds) are compared by the jackknife of the *difference*,
which keeps the seed-to-seed correlation between them.

Per seed, :func:`first_rise` gives the Z_mu of the first frame (in strain order) whose
largest rigid cluster spans: where rigidity first appears in that run.

Every function takes a per-frame table with at least the columns ``seed``, ``Z_mu``,
``P_inf`` (and ``strain`` for :func:`first_rise`), one row per frame.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

#: Levels of P_inf whose crossings are read off a curve.
LEVELS: tuple[float, ...] = (0.2, 0.5, 0.8)


def crossing(z: np.ndarray, p: np.ndarray, level: float, width: float) -> float:
    """Z_mu at which the binned mean of ``p`` first reaches ``level``.

    Parameters
    ----------
    z : (M,) float
        Z_mu of M frames (NaN rows are ignored).
    p : (M,) float
        P_inf of the same frames.
    level : float
        The level of P_inf.
    width : float
        Bin width in Z_mu; bins are ``[k width, (k+1) width)``, drawn at their centres.

    Returns
    -------
    float
        Linear interpolation between the centres of the last bin below ``level`` and the first
        one at or above it; the first bin's centre if it is already at the level; NaN if no bin
        reaches it.
    """
    ok = np.isfinite(z) & np.isfinite(p)
    z, p = np.asarray(z)[ok], np.asarray(p)[ok]
    if z.size == 0:
        return math.nan
    bins = np.floor(z / width).astype(int)
    uniq, inverse = np.unique(bins, return_inverse=True)
    centres = (uniq + 0.5) * width
    means = np.bincount(inverse, weights=p) / np.bincount(inverse)
    above = np.flatnonzero(means >= level)
    if above.size == 0:
        return math.nan
    k = above[0]
    if k == 0:
        return float(centres[0])
    x0, x1, y0, y1 = centres[k - 1], centres[k], means[k - 1], means[k]
    return float(x0 + (level - y0) * (x1 - x0) / (y1 - y0))


def curve_numbers(frames: pd.DataFrame, width: float) -> dict[str, float]:
    """Crossings ``Z0.2``, ``Z0.5``, ``Z0.8`` and ``width`` (Z0.8 - Z0.2) of the pooled curve.

    Parameters
    ----------
    frames : pandas.DataFrame
        Per-frame rows of one curve (columns ``Z_mu P_inf``), all seeds pooled.
    width : float
        Bin width in Z_mu.

    Returns
    -------
    dict of str to float
        ``Z0.2``, ``Z0.5``, ``Z0.8`` and ``width``; NaN where the curve never reaches a level.
    """
    z, p = frames["Z_mu"].to_numpy(float), frames["P_inf"].to_numpy(float)
    out = {f"Z{level:g}": crossing(z, p, level, width) for level in LEVELS}
    out["width"] = out["Z0.8"] - out["Z0.2"]
    return out


def _jackknife_error(full: float, parts: Sequence[float]) -> float:
    vals = np.asarray(parts, float)
    n = vals.size
    if n < 2 or not (math.isfinite(full) and np.all(np.isfinite(vals))):
        return math.nan
    return math.sqrt((n - 1) / n * float(np.sum((vals - vals.mean()) ** 2)))


def jackknife(frames: pd.DataFrame, width: float) -> dict[str, tuple[float, float]]:
    """Each number of :func:`curve_numbers` as ``(value, jackknife error over seeds)``.

    The error is NaN with fewer than two seeds, or where a leave-one-out curve never reaches
    a level.

    Parameters
    ----------
    frames : pandas.DataFrame
        Per-frame rows of one curve (columns ``seed Z_mu P_inf``).
    width : float
        Bin width in Z_mu.

    Returns
    -------
    dict of str to tuple of float
        Number name -> (value, error).
    """
    full = curve_numbers(frames, width)
    seeds = sorted(frames["seed"].unique())
    parts = [curve_numbers(frames[frames["seed"] != s], width) for s in seeds]
    return {k: (v, _jackknife_error(v, [p[k] for p in parts])) for k, v in full.items()}


@dataclass(frozen=True)
class Difference:
    """A number of two curves compared: ``a - b`` with its jackknife error ``error``.

    ``paired`` says whether the two share every seed (then the jackknife leaves one seed out
    of both at once, keeping their correlation); otherwise the two errors add in quadrature.

    Attributes
    ----------
    a : float
        The number of the first curve.
    b : float
        The number of the second curve.
    difference : float
        ``a - b``.
    error : float
        Jackknife error of the difference.
    paired : bool
        The two curves share every seed.
    significance : float
        ``difference / error``.
    """

    a: float
    b: float
    difference: float
    error: float
    paired: bool

    @property
    def significance(self) -> float:
        """``difference / error`` (NaN without an error)."""
        if not (math.isfinite(self.error) and self.error > 0):
            return math.nan
        return self.difference / self.error


def compare(a: pd.DataFrame, b: pd.DataFrame, key: str, width: float) -> Difference:
    """Compare the number ``key`` (e.g. ``"width"``) of the curves of frames ``a`` and ``b``.

    Parameters
    ----------
    a : pandas.DataFrame
        Per-frame rows of the first curve.
    b : pandas.DataFrame
        Per-frame rows of the second curve.
    key : str
        A number of :func:`curve_numbers`.
    width : float
        Bin width in Z_mu.

    Returns
    -------
    Difference
        The two values and their difference with its error.
    """
    va, vb = curve_numbers(a, width)[key], curve_numbers(b, width)[key]
    seeds_a, seeds_b = set(a["seed"].unique()), set(b["seed"].unique())
    if seeds_a == seeds_b:
        seeds = sorted(seeds_a)
        parts = [curve_numbers(a[a["seed"] != s], width)[key]
                 - curve_numbers(b[b["seed"] != s], width)[key] for s in seeds]
        return Difference(va, vb, va - vb, _jackknife_error(va - vb, parts), True)
    ea = jackknife(a, width)[key][1]
    eb = jackknife(b, width)[key][1]
    return Difference(va, vb, va - vb, math.hypot(ea, eb), False)


def first_rise(frames: pd.DataFrame, level: float = 0.0) -> pd.DataFrame:
    """Per seed: the first sheared frame (in strain order) with P_inf above ``level``.

    Parameters
    ----------
    frames : pandas.DataFrame
        Per-frame rows of one curve (columns ``seed strain Z_mu P_inf``).
    level : float
        The level P_inf must exceed.

    Returns
    -------
    pandas.DataFrame
        One row per seed: ``seed``, ``strain``, ``Z_mu`` and ``P_inf`` of that frame (NaN
        where no frame rises), ``Z_mu_max`` (the largest Z_mu the run reaches) and
        ``n_frames``.
    """
    rows = []
    for seed, g in frames[frames["strain"] > 0].groupby("seed"):
        g = g.sort_values("strain")
        up = g[g["P_inf"] > level]
        hit = up.iloc[0] if len(up) else None
        rows.append({
            "seed": seed,
            "strain": float(hit["strain"]) if hit is not None else math.nan,
            "Z_mu": float(hit["Z_mu"]) if hit is not None else math.nan,
            "P_inf": float(hit["P_inf"]) if hit is not None else math.nan,
            "Z_mu_max": float(g["Z_mu"].max()),
            "n_frames": len(g),
        })
    return pd.DataFrame(rows, columns=["seed", "strain", "Z_mu", "P_inf", "Z_mu_max",
                                       "n_frames"])


def mean_and_sem(values) -> tuple[float, float]:
    """Mean and standard error of the finite ``values`` (SEM NaN for fewer than two).

    Parameters
    ----------
    values : array-like of float
        The values; NaN and inf are left out.

    Returns
    -------
    mean : float
        Their mean (NaN if none).
    sem : float
        Standard error of the mean, ``std(ddof=1) / sqrt(n)``.
    """
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return math.nan, math.nan
    if v.size < 2:
        return float(v.mean()), math.nan
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(v.size))
