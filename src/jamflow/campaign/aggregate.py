"""Aggregation across seeds: bin per-frame numbers by Z_mu, Z_NR, Z or strain (SI section IV).

The SI bins P_inf by the Z_mu of each configuration and averages per bin. Here every numeric
per-frame column is binned the same way, separately for each group of runs that belong on one
curve (parameter set, protocol, rate, friction, size, epsilon, and the analysis mode when the
table has one), with the mean over the frames in the bin, the standard error over *seeds*
and the counts of frames, seeds and undefined (NaN) values. The result is a long table with one
row per (group, binning variable, bin, quantity).

Why the standard error is over seeds: the frames of one run are consecutive strain steps of one
sample and strongly correlated, so the spread over frames says little about the uncertainty of
the bin mean. Independent runs (seeds) are independent samples: per bin, each seed contributes
the mean of its frames in that bin, and ``sem = std(seed means, ddof=1) / sqrt(n_seeds)``. A bin
filled by a single seed has no error estimate (NaN) and is drawn without a bar.

Quasi-static frames that are not in force balance (``force_balanced == False``, issue 9) are
left out by default and counted (``n_unbalanced`` of the group, and :func:`left_out_table`).
Tables without that column are not filtered. Finite-rate frames are never filtered by it.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import numpy as np
import pandas as pd

#: columns that identify which curve a frame belongs to
GROUP_KEYS = ("set", "protocol", "rate", "mu", "N", "epsilon")
#: further group keys used when a table has them: the pseudo-frictional analysis of ref. [9]
#: (SI Fig. 6c, d) writes rows with ``analysis_mode = "pseudo_frictional"``, the friction
#: ``pseudo_mu`` it assumed, its contact gap ``contact_gap`` and force solution
#: ``pseudo_rule``; they must never be averaged with the standard rows or with each other.
MODE_KEYS = ("analysis_mode", "pseudo_mu", "contact_gap", "pseudo_rule")
STANDARD_MODE = "standard"
#: columns never averaged (force_balanced is a filter: after it every kept frame is balanced)
ID_COLUMNS = set(GROUP_KEYS) | set(MODE_KEYS) | {"seed", "frame", "k", "l", "force_balanced",
                                                  "phi"}
LONG_COLUMNS = list(GROUP_KEYS) + list(MODE_KEYS) + [
    "by", "bin_lo", "bin_hi", "bin_center", "quantity", "mean", "sem", "count", "n_seeds",
    "n_nan", "n_by_nan", "n_unbalanced", "n_unsheared",
]  # fmt: skip
#: columns of :func:`left_out_table`
LEFT_OUT_COLUMNS = list(GROUP_KEYS) + list(MODE_KEYS) + [
    "n_frames", "n_unbalanced", "by", "n_by_nan", "n_unsheared",
]  # fmt: skip

_TRUE = {"true", "1", "1.0", "yes"}
_FALSE = {"false", "0", "0.0", "no"}


def with_modes(frames: pd.DataFrame) -> pd.DataFrame:
    """``frames`` with the :data:`MODE_KEYS` columns (absent or empty = the standard analysis:
    pseudo_mu and contact_gap NaN, pseudo_rule ""). Returns a copy; the input is not changed.

    Parameters
    ----------
    frames : pandas.DataFrame
        A per-frame table (``jamflow analyze`` rows, possibly of many runs).

    Returns
    -------
    pandas.DataFrame
        The copy.
    """
    df = frames.copy()
    if "analysis_mode" not in df.columns:
        df["analysis_mode"] = STANDARD_MODE
    else:
        mode = df["analysis_mode"].astype(object)
        df["analysis_mode"] = mode.where(mode.notna() & (mode.astype(str) != ""), STANDARD_MODE)
    for col in ("pseudo_mu", "contact_gap"):
        if col not in df.columns:
            df[col] = np.nan
        df[col] = pd.to_numeric(df[col], errors="coerce").astype(float)
    if "pseudo_rule" not in df.columns:
        df["pseudo_rule"] = ""
    df["pseudo_rule"] = df["pseudo_rule"].fillna("").astype(str)
    return df


def unbalanced_mask(frames: pd.DataFrame) -> np.ndarray:
    """(rows,) bool: quasi-static frames flagged ``force_balanced == False``.

    The flag may be a bool or a text/number read back from CSV. Missing values (a finite-rate
    row concatenated with quasi-static ones, or an old table) are not flagged, and neither is
    any row when the column is absent. A value that is neither true nor false is an error that
    names it.

    Parameters
    ----------
    frames : pandas.DataFrame
        A per-frame table (``jamflow analyze`` rows, possibly of many runs).

    Returns
    -------
    (rows,) bool
        The flagged rows.

    Raises
    ------
    ValueError
        If ``force_balanced`` holds a value that is neither true nor false.
    """
    n = len(frames)
    if "force_balanced" not in frames.columns or n == 0:
        return np.zeros(n, dtype=bool)
    flag = frames["force_balanced"]
    text = flag.astype(str).str.strip().str.lower()
    missing = flag.isna().to_numpy() | text.isin(("", "nan", "none")).to_numpy()
    false = text.isin(_FALSE).to_numpy()
    bad = ~(missing | false | text.isin(_TRUE).to_numpy())
    if bad.any():
        raise ValueError(
            f"column 'force_balanced' has value(s) {sorted(set(text[bad]))}; want true/false"
        )
    quasistatic = (frames["protocol"].astype(str) == "quasistatic").to_numpy()
    return quasistatic & false & ~missing


def unsheared_mask(frames: pd.DataFrame, by: str) -> np.ndarray:
    """(rows,) bool: finite-rate frames at strain 0 when binning by anything but the strain.

    SI section IV bins P_inf by Z_mu "for each strained sample": a finite-rate run's frame 0
    is the prepared packing, not a state of shear at the run's rate, so it lies in no Z_mu,
    Z_NR or Z bin (it stays the strain-0 point of the curves against strain). Quasi-static
    frame 0 is a relaxed state like every other frame and is binned.

    Parameters
    ----------
    frames : pandas.DataFrame
        A per-frame table (``jamflow analyze`` rows, possibly of many runs).
    by : str
        The binning variable.

    Returns
    -------
    (rows,) bool
        The rows in no bin.
    """
    n = len(frames)
    if by == "strain" or n == 0 or "strain" not in frames.columns:
        return np.zeros(n, dtype=bool)
    finite_rate = (frames["protocol"].astype(str) == "finite_rate").to_numpy()
    strain = pd.to_numeric(frames["strain"], errors="coerce").to_numpy(float)
    return finite_rate & (strain == 0.0)


def balanced_frames(frames: pd.DataFrame, include_unbalanced: bool = False) -> pd.DataFrame:
    """The frames an aggregate or figure uses: without the unbalanced quasi-static ones unless
    ``include_unbalanced``. ``attrs['n_unbalanced']`` holds how many were left out.

    Parameters
    ----------
    frames : pandas.DataFrame
        A per-frame table (``jamflow analyze`` rows, possibly of many runs).
    include_unbalanced : bool
        Keep the quasi-static frames that are not force balanced.

    Returns
    -------
    pandas.DataFrame
        The frames kept.
    """
    drop = np.zeros(len(frames), bool) if include_unbalanced else unbalanced_mask(frames)
    out = frames.loc[~drop]
    out.attrs = dict(frames.attrs)
    out.attrs["n_unbalanced"] = int(drop.sum())
    return out


def _group_keys(df: pd.DataFrame, group_keys: Iterable[str]) -> list[str]:
    return [g for g in group_keys if g in df.columns]


def bin_frames(
    frames: pd.DataFrame,
    by: str,
    bin_width: float,
    quantities: Iterable[str] | None = None,
    group_keys: Iterable[str] = GROUP_KEYS + MODE_KEYS,
    *,
    include_unbalanced: bool = False,
) -> pd.DataFrame:
    """Bin the rows of a per-frame table by column ``by`` in bins of ``bin_width``.

    Bins are ``[m w, (m + 1) w)`` for integer m, so tables binned with the same width line up.
    Returns the long table of ``LONG_COLUMNS``, one row per (group, bin, quantity):

    - ``mean``: mean of the quantity over the frames of the bin where it is defined;
    - ``sem``: standard error over seeds (the std, ddof 1, of the per-seed means of the bin,
      over sqrt(n_seeds)); NaN when one seed fills the bin;
    - ``count``: frames with a defined value; ``n_seeds``: seeds with a defined value;
    - ``n_nan``: frames of the bin where the quantity is NaN (left out of mean and count);
    - ``n_by_nan``: frames of the group whose ``by`` is NaN (e.g. Z_mu of a frame with no
      non-rattler), which lie in no bin;
    - ``n_unbalanced``: quasi-static frames of the group left out as not force balanced
      (see :func:`unbalanced_mask`; 0 with ``include_unbalanced``);
    - ``n_unsheared``: finite-rate frames 0 of the group, in no bin unless ``by`` is the
      strain (see :func:`unsheared_mask`).

    A bin where a quantity is NaN in every frame has no row for it. Frames without a ``seed``
    column count as one seed.

    Parameters
    ----------
    frames : pandas.DataFrame
        A per-frame table (``jamflow analyze`` rows, possibly of many runs).
    by : str
        The column to bin by (``Z_mu``, ``strain``...).
    bin_width : float
        Bin width, > 0.
    quantities : iterable of str, optional
        Columns to average; default every numeric column but the identifying ones
    (``ID_COLUMNS``) and ``by``.
    group_keys : iterable of str
        Columns that identify a curve (set, protocol, rate, analysis...).
    include_unbalanced : bool
        Keep the quasi-static frames that are not force balanced.

    Raises
    ------
    KeyError
        If ``by`` or a quantity is not a column.
    ValueError
        If ``bin_width`` is not positive.
    """
    if by not in frames.columns:
        raise KeyError(f"cannot bin by {by!r}: no such column in the per-frame table")
    if not bin_width > 0:
        raise ValueError(f"bin width for {by!r} must be > 0, got {bin_width}")
    df = with_modes(frames)
    group_keys = _group_keys(df, group_keys)
    if quantities is None:
        quantities = [
            c for c in frames.columns
            if c not in ID_COLUMNS and c != by and pd.api.types.is_numeric_dtype(frames[c])
        ]
    quantities = [q for q in quantities if q != by]
    missing = [q for q in quantities if q not in frames.columns]
    if missing:
        raise KeyError(f"quantities not in the per-frame table: {missing}")
    if df.empty or not quantities:
        return pd.DataFrame(columns=LONG_COLUMNS)

    drop = np.zeros(len(df), bool) if include_unbalanced else unbalanced_mask(df)
    df["_unbalanced"] = drop
    unsheared = unsheared_mask(df, by) & ~drop
    df["_unsheared"] = unsheared
    drop = drop | unsheared
    byv = pd.to_numeric(df[by], errors="coerce").to_numpy(float)
    df["_by_nan"] = ~np.isfinite(byv) & ~drop
    # Group-level counts, attached to every row of the group afterwards.
    gcounts = df.groupby(group_keys, dropna=False, sort=True)[
        ["_unbalanced", "_by_nan", "_unsheared"]].sum()
    gcounts = gcounts.rename(columns={"_unbalanced": "n_unbalanced", "_by_nan": "n_by_nan",
                                      "_unsheared": "n_unsheared"})

    df = df.loc[~drop & np.isfinite(byv)].copy()
    if df.empty:
        return pd.DataFrame(columns=LONG_COLUMNS)
    df["_bin"] = np.floor(df[by].to_numpy(float) / bin_width + 1e-9).astype(np.int64)
    df["_seed"] = df["seed"] if "seed" in df.columns else 0
    keys = group_keys + ["_bin"]
    values = df[quantities].apply(pd.to_numeric, errors="coerce").astype(float)
    for k in keys + ["_seed"]:
        values[k] = df[k]
    grouped = values.groupby(keys, dropna=False, sort=True)
    mean = grouped[quantities].mean()
    count = grouped[quantities].count()
    n_frames = grouped.size()
    per_seed = values.groupby(keys + ["_seed"], dropna=False, sort=True)[quantities].mean()
    seed_groups = per_seed.groupby(level=list(range(len(keys))), dropna=False, sort=True)
    seed_std = seed_groups.std(ddof=1)
    n_seeds = seed_groups.count()
    out = []
    for q in quantities:
        ns = n_seeds[q].reindex(mean.index)
        part = pd.DataFrame({
            "mean": mean[q],
            "sem": seed_std[q].reindex(mean.index) / np.sqrt(ns),
            "count": count[q],
            "n_seeds": ns,
            "n_nan": n_frames - count[q],
        }).reset_index()  # fmt: skip
        part["quantity"] = q
        out.append(part)
    long = pd.concat(out, ignore_index=True)
    long = long[long["count"] > 0].copy()  # a quantity undefined (NaN) in every frame
    long.loc[long["n_seeds"] < 2, "sem"] = np.nan
    long = long.merge(gcounts.reset_index(), on=group_keys, how="left")
    long["by"] = by
    long["bin_lo"] = long["_bin"] * bin_width
    long["bin_hi"] = (long["_bin"] + 1) * bin_width
    long["bin_center"] = (long["_bin"] + 0.5) * bin_width
    for g in LONG_COLUMNS:
        if g not in long.columns:
            long[g] = np.nan
    for c in ("count", "n_seeds", "n_nan", "n_by_nan", "n_unbalanced", "n_unsheared"):
        long[c] = long[c].fillna(0).astype(np.int64)
    return long[LONG_COLUMNS].reset_index(drop=True)


def aggregate(
    frames: pd.DataFrame, bin_widths: Mapping[str, float], *, include_unbalanced: bool = False
) -> pd.DataFrame:
    """Bin by every variable in ``bin_widths`` (e.g. ``{"Z_mu": 0.1, "strain": 0.01}``).

    Parameters
    ----------
    frames : pandas.DataFrame
        A per-frame table (``jamflow analyze`` rows, possibly of many runs).
    bin_widths : mapping of str to float
        Binning variable -> bin width.
    include_unbalanced : bool
        Keep the quasi-static frames that are not force balanced.

    Returns
    -------
    pandas.DataFrame
        The long tables of :func:`bin_frames`, concatenated.
    """
    parts = [
        bin_frames(frames, by, w, include_unbalanced=include_unbalanced)
        for by, w in bin_widths.items()
    ]
    parts = [p for p in parts if not p.empty]
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=LONG_COLUMNS)


def left_out_table(
    frames: pd.DataFrame, bys: Iterable[str], *, include_unbalanced: bool = False
) -> pd.DataFrame:
    """Per group and binning variable: frames in the table, quasi-static frames left out as
    not force balanced, frames whose binning variable is NaN (in no bin), and finite-rate
    frames 0 in no bin (:func:`unsheared_mask`).

    One row per (group, by) of :data:`LEFT_OUT_COLUMNS`; a group whose frames were all left
    out still has its rows, so the count is never lost with the frames.

    Parameters
    ----------
    frames : pandas.DataFrame
        A per-frame table (``jamflow analyze`` rows, possibly of many runs).
    bys : iterable of str
        The binning variables.
    include_unbalanced : bool
        Keep the quasi-static frames that are not force balanced.

    Returns
    -------
    pandas.DataFrame
        The counts.
    """
    df = with_modes(frames)
    if df.empty:
        return pd.DataFrame(columns=LEFT_OUT_COLUMNS)
    keys = _group_keys(df, GROUP_KEYS + MODE_KEYS)
    drop = np.zeros(len(df), bool) if include_unbalanced else unbalanced_mask(df)
    df["_unbalanced"] = drop
    parts = []
    for by in bys:
        if by not in df.columns:
            continue
        byv = pd.to_numeric(df[by], errors="coerce").to_numpy(float)
        unsheared = unsheared_mask(df, by) & ~drop
        df["_by_nan"] = ~np.isfinite(byv) & ~drop & ~unsheared
        df["_unsheared"] = unsheared
        g = df.groupby(keys, dropna=False, sort=True)
        part = pd.DataFrame({
            "n_frames": g.size(),
            "n_unbalanced": g["_unbalanced"].sum(),
            "n_by_nan": g["_by_nan"].sum(),
            "n_unsheared": g["_unsheared"].sum(),
        }).reset_index()  # fmt: skip
        part["by"] = by
        parts.append(part)
    if not parts:
        return pd.DataFrame(columns=LEFT_OUT_COLUMNS)
    out = pd.concat(parts, ignore_index=True)
    for c in LEFT_OUT_COLUMNS:
        if c not in out.columns:
            out[c] = np.nan
    return out[LEFT_OUT_COLUMNS]


#: the half-width of the window around the isostatic point in which :func:`maxwell_window`
#: looks for redundant bonds and floppy modes at once (SI section VII: 2.8 < Z_mu < 3.2)
ISOSTATIC_HALF_WIDTH = 0.2


def maxwell_window(frames: pd.DataFrame, by: str, z_iso: float,
                   half_width: float = ISOSTATIC_HALF_WIDTH,
                   group_keys: Iterable[str] = GROUP_KEYS + MODE_KEYS) -> pd.DataFrame:
    """Per group: frames near isostaticity, and how many break Maxwell counting (SI Fig. 6).

    Jammed packings follow Maxwell counting once rattlers are removed: no redundant bond
    below isostaticity, no floppy mode above it (SI section VII). Isostaticity of the (k, l)
    game is the exact count ``n_bonds = k n - l`` (Z_mu = 3 - 2 / N_NR in the (3, 2) game),
    where ``n_floppy - n_redundant = k n - l - n_bonds``; a frame with redundant bonds below it
    therefore has floppy modes too, and one with floppy modes above it has redundant bonds. So
    a frame *breaks Maxwell counting* when it has both (``n_redundant > 0`` and
    ``n_floppy > 0``) -- the SI's "redundant bonds while below, or floppy modes while above".

    Frames with ``|by - z_iso| < half_width`` count (``by`` finite); unbalanced quasi-static
    frames are left out as in :func:`bin_frames`. Returns one row per group: ``n_window``,
    ``n_below`` / ``n_above`` (by < z_iso, >= z_iso), ``n_both`` (frames with both),
    ``n_both_below``, ``n_both_above`` and ``fraction = n_both / n_window`` (NaN for an empty
    window), and ``n_seeds`` with a frame in the window.

    Parameters
    ----------
    frames : pandas.DataFrame
        A per-frame table (``jamflow analyze`` rows, possibly of many runs).
    by : str
        The coordination column (``Z_mu``).
    z_iso : float
        Its isostatic value.
    half_width : float
        Half width of the window around ``z_iso``.
    group_keys : iterable of str
        Columns that identify a curve.

    Returns
    -------
    pandas.DataFrame
        One row per group.

    Raises
    ------
    KeyError
        If a needed column is missing.
    """
    for col in (by, "n_redundant", "n_floppy"):
        if col not in frames.columns:
            raise KeyError(f"maxwell_window: no column {col!r} in the per-frame table")
    df = with_modes(frames)
    df = df.loc[~unbalanced_mask(df)]
    keys = _group_keys(df, group_keys)
    x = pd.to_numeric(df[by], errors="coerce")
    df = df.loc[np.isfinite(x) & ((x - z_iso).abs() < half_width)].copy()
    columns = keys + ["n_window", "n_below", "n_above", "n_both", "n_both_below",
                      "n_both_above", "fraction", "n_seeds"]
    if df.empty:
        return pd.DataFrame(columns=columns)
    x = pd.to_numeric(df[by]).to_numpy(float)
    both = ((pd.to_numeric(df["n_redundant"]) > 0) & (pd.to_numeric(df["n_floppy"]) > 0))
    df["_below"] = x < z_iso
    df["_above"] = ~df["_below"]
    df["_both"] = both.to_numpy()
    df["_both_below"] = df["_both"] & df["_below"]
    df["_both_above"] = df["_both"] & df["_above"]
    df["_seed"] = df["seed"] if "seed" in df.columns else 0
    g = df.groupby(keys, dropna=False, sort=True)
    out = pd.DataFrame({
        "n_window": g.size(),
        "n_below": g["_below"].sum(), "n_above": g["_above"].sum(), "n_both": g["_both"].sum(),
        "n_both_below": g["_both_below"].sum(), "n_both_above": g["_both_above"].sum(),
        "n_seeds": g["_seed"].nunique(),
    }).reset_index()  # fmt: skip
    out["fraction"] = out["n_both"] / out["n_window"]
    for c in ("n_window", "n_below", "n_above", "n_both", "n_both_below", "n_both_above"):
        out[c] = out[c].astype(np.int64)
    return out[columns]


def truthy(values) -> np.ndarray:
    """(rows,) bool of a flag column that may have been read back from CSV as text, numbers
    or bools: true/1/yes are True, everything else (false, NaN, empty) False.

    Parameters
    ----------
    values : array-like
        The column.

    Returns
    -------
    (rows,) bool
        True where the value is true.
    """
    text = pd.Series(values).astype(str).str.strip().str.lower()
    return text.isin(_TRUE).to_numpy()


def crosses_isostatic(run: pd.DataFrame, lo: float = 2.9, hi: float = 3.1) -> bool:
    """Whether a run's ``Z_mu`` is below ``lo`` at some strain and above ``hi`` at a later one
    (its frames with NaN Z_mu, e.g. not analysed, skipped).

    Parameters
    ----------
    run : pandas.DataFrame
        Rows of one run (columns ``strain Z_mu``).
    lo : float
        The Z_mu to start below.
    hi : float
        The Z_mu to reach later.

    Returns
    -------
    bool
        The run crosses.
    """
    run = run.sort_values("strain")
    z = pd.to_numeric(run["Z_mu"], errors="coerce").to_numpy(float)
    below = np.flatnonzero(z < lo)
    return bool(below.size) and bool((z[below[0] + 1:] > hi).any())


def pseudo_frictional_summary(frames: pd.DataFrame) -> pd.DataFrame:
    """The pseudo-frictional analyses of a per-frame table, one row per (set, pseudo_mu,
    contact_gap, pseudo_rule): ``frames`` analysed (force-free) and ``jammed_left_out``; the
    means of Z, Z_NR, n_m, Z_mu over the analysed frames; ``balanced`` (frames a nonzero
    balanced network exists for) and ``mobilizing`` (frames with n_m > 0); the isostatic
    window of :func:`maxwell_window` (``window``, ``both``, ``fraction``); ``seeds`` and
    ``seeds_crossing`` (seeds whose Z_mu goes from below 2.9 to above 3.1 with strain,
    :func:`crosses_isostatic`).

    Parameters
    ----------
    frames : pandas.DataFrame
        A per-frame table (``jamflow analyze`` rows, possibly of many runs).

    Returns
    -------
    pandas.DataFrame
        One row per pseudo-frictional analysis.
    """
    pseudo = with_modes(frames)
    pseudo = pseudo[pseudo.analysis_mode == "pseudo_frictional"]
    keys = ["set", "pseudo_mu", "contact_gap", "pseudo_rule"]
    rows = []
    for key, every in pseudo.groupby(keys, dropna=False, sort=True):
        free = truthy(every["pseudo_force_free"])
        g = every[free]
        win = maxwell_window(g, "Z_mu", 3.0, group_keys=keys)
        n_win = int(win.n_window.sum()) if len(win) else 0
        n_both = int(win.n_both.sum()) if len(win) else 0
        rows.append(dict(zip(keys, key, strict=True), frames=len(g),
                         jammed_left_out=int((~free).sum()), Z=g.Z.mean(), Z_NR=g.Z_NR.mean(),
                         n_m=g.n_m.mean(), Z_mu=g.Z_mu.mean(),
                         balanced=int(truthy(g["pseudo_balanced"]).sum()),
                         mobilizing=int((pd.to_numeric(g.n_m, errors="coerce") > 0).sum()),
                         window=n_win, both=n_both,
                         fraction=n_both / n_win if n_win else np.nan,
                         seeds=g.seed.nunique(),
                         seeds_crossing=sum(crosses_isostatic(r) for _, r in g.groupby("seed"))))
    return pd.DataFrame(rows)
