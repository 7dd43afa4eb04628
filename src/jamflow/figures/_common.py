"""Shared plumbing of the figure functions: table checks, selection, labels, saving.

Nothing here imports pyplot: every figure is built on an explicit :class:`matplotlib.figure.Figure`
with the Agg canvas, so drawing never needs a display and never touches global pyplot state.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from jamflow.campaign.aggregate import with_modes

#: Columns of the aggregated (long-format) table written by the campaign's aggregation step.
AGG_COLUMNS: tuple[str, ...] = (
    "set",
    "protocol",
    "rate",
    "mu",
    "N",
    "epsilon",
    "by",
    "bin_lo",
    "bin_hi",
    "bin_center",
    "quantity",
    "mean",
    "sem",
    "count",
    "n_seeds",
)

#: Identity columns of the per-frame table (one row per analysed frame and epsilon).
FRAME_ID_COLUMNS: tuple[str, ...] = (
    "set",
    "protocol",
    "rate",
    "seed",
    "mu",
    "N",
    "epsilon",
    "frame",
    "strain",
)

#: Columns that identify one simulation run in the per-frame table.
RUN_KEY: tuple[str, ...] = ("set", "protocol", "rate", "seed")

PROTOCOLS = ("finite_rate", "quasistatic")

# Units of the simulation (SI section I): length sigma, energy eps = k_n sigma^2 / 2, mass m.
# In 2D a stress is a force per length, i.e. energy per area.
UNIT_STRESS = r"$\epsilon/\sigma^2$"
UNIT_FORCE = r"$\epsilon/\sigma$"

DPI = 130


# -- tables ------------------------------------------------------------------------------


def source_of(df: pd.DataFrame) -> str:
    """Where a table came from (``df.attrs['source']``, set by :func:`read_tables`)."""
    return str(df.attrs.get("source", "<table>"))


def require_columns(df: pd.DataFrame, columns: Iterable[str], what: str) -> None:
    """Raise ``ValueError`` naming the table and every missing column."""
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise ValueError(
            f"{what} {source_of(df)}: missing column(s) {', '.join(map(repr, missing))}"
        )


def check_aggregate(agg: pd.DataFrame) -> pd.DataFrame:
    """Check an aggregated table and return it with the optional columns filled in.

    Tables written before the analysis modes and the force-balance filter existed lack
    ``analysis_mode``/``pseudo_mu`` (= standard rows) and the left-out counts (= none).
    """
    require_columns(agg, AGG_COLUMNS, "aggregate table")
    bad = sorted(set(agg["protocol"].astype(str)) - set(PROTOCOLS))
    if bad:
        raise ValueError(
            f"aggregate table {source_of(agg)}: column 'protocol' has unknown value(s) {bad}; "
            f"allowed: {list(PROTOCOLS)}"
        )
    out = with_modes(agg)
    for col in ("n_nan", "n_by_nan", "n_unbalanced", "n_unsheared"):
        if col not in out.columns:
            out[col] = 0
    out.attrs = dict(agg.attrs)
    return out


def check_frames(frames: pd.DataFrame, quantities: Iterable[str] = ()) -> None:
    require_columns(frames, (*FRAME_ID_COLUMNS, *quantities), "per-frame table")


def read_tables(paths: Sequence[str | Path]) -> pd.DataFrame:
    """Read and concatenate CSV (or Parquet) tables; ``attrs['source']`` names the files.

    A missing file raises ``FileNotFoundError`` naming it.
    """
    parts = []
    for p in map(Path, paths):
        if not p.is_file():
            raise FileNotFoundError(f"table not found: {p}")
        if p.suffix.lower() in (".parquet", ".pq"):
            part = pd.read_parquet(p)
            if "set" in part.columns:
                part["set"] = part["set"].astype(str)
            parts.append(part)
        else:
            try:
                # Set names such as "I" or "1" are labels, never numbers.
                parts.append(pd.read_csv(p, dtype={"set": str}))
            except pd.errors.EmptyDataError:
                raise ValueError(f"table {p} is empty (no header line)") from None
    if not parts:
        raise ValueError("no table given")
    df = pd.concat(parts, ignore_index=True) if len(parts) > 1 else parts[0]
    df.attrs["source"] = ", ".join(map(str, paths))
    return df


def select(df: pd.DataFrame, **conditions) -> pd.DataFrame:
    """Rows matching every ``column=value`` (``None`` = any). Floats compare with ``isclose``.

    A value may also be a list/tuple of accepted values.
    """
    mask = np.ones(len(df), dtype=bool)
    for col, val in conditions.items():
        if val is None:
            continue
        vals = val if isinstance(val, (list, tuple, set)) else [val]
        col_mask = np.zeros(len(df), dtype=bool)
        for v in vals:
            if isinstance(v, float) and pd.api.types.is_numeric_dtype(df[col]):
                col_mask |= same_value(df[col], v)
            else:
                col_mask |= (df[col] == v).to_numpy()
        mask &= col_mask
    out = df.loc[mask]
    out.attrs = dict(df.attrs)
    return out


def same_value(values, v: float) -> np.ndarray:
    """Elementwise ``values == v`` for floats: close within 1e-9 relative, and NaN == NaN
    (a table may leave epsilon empty where it does not apply, e.g. frictionless sets)."""
    return np.isclose(np.asarray(values, dtype=float), float(v), rtol=1e-9, atol=0.0,
                      equal_nan=True)  # fmt: skip


# -- labels ------------------------------------------------------------------------------


def sci(x: float, digits: int = 1) -> str:
    """``5e-06`` -> mathtext ``5\\times10^{-6}``; ``1e-08`` -> ``10^{-8}``; 0 -> ``0``."""
    x = float(x)
    if x == 0 or not math.isfinite(x):
        return f"{x:g}"
    exp = math.floor(math.log10(abs(x)))
    mant = x / 10**exp
    if abs(mant - round(mant)) < 1e-9:
        mant = round(mant)
    if exp == 0:
        return f"{x:g}"
    if mant == 1:
        return f"10^{{{exp}}}"
    if mant == -1:
        return f"-10^{{{exp}}}"
    m = f"{mant:.{digits}f}".rstrip("0").rstrip(".") if isinstance(mant, float) else str(mant)
    return rf"{m}\times10^{{{exp}}}"


def rate_label(protocol: str, rate: float) -> str:
    if protocol == "quasistatic":
        return "quasi-static"
    return rf"$\dot\gamma = {sci(rate)}$"


def eps_label(eps: float) -> str:
    return rf"$\varepsilon = {sci(eps)}$"


def _component_label(name: str, value) -> str:
    if name == "epsilon":
        return eps_label(value)
    if name == "mu":
        return rf"$\mu = {value:g}$"
    if name == "N":
        return f"N = {int(value)}"
    if name == "set":
        return f"set {value}"
    return f"{name} = {value}"


def group_labels(keys: Sequence[tuple], names: Sequence[str]) -> list[str]:
    """Legend labels for groups ``keys`` (tuples of ``names`` values).

    The rate (``protocol`` + ``rate``) always appears, since the legend is per rate; any other
    component appears only when it differs between groups.
    """
    labels = []
    varying = [
        n for k, n in enumerate(names) if len({key[k] for key in keys}) > 1 and n != "protocol"
    ]
    for key in keys:
        d = dict(zip(names, key, strict=True))
        parts = []
        if "rate" in d:
            parts.append(rate_label(d.get("protocol", "finite_rate"), d["rate"]))
        parts += [_component_label(n, d[n]) for n in varying if n != "rate"]
        labels.append(", ".join(parts))
    return labels


def _short_rate(rate: float) -> str:
    """``5e-04``; a rate that one digit would round (1.6e-3) keeps two: ``1.6e-03``."""
    short = f"{rate:.0e}"
    return short if float(short) == rate else f"{rate:.1e}"


def caption(df: pd.DataFrame, seeds_col: str | None = None) -> str:
    """One line naming the sets, N, seeds and rates in ``df``.

    For an aggregated table it gives the range of seeds per bin (``1-4 seeds per bin``) and,
    when there are any, the frames that lie in no bin or were left out (:func:`left_out_text`);
    for a per-frame table the number of distinct ``seed`` values.
    """
    if df.empty:
        return "no data"
    sets = ", ".join(sorted(map(str, df["set"].unique())))
    ns = ", ".join(str(int(n)) for n in sorted(df["N"].unique()))
    if seeds_col is None:
        seeds_col = "n_seeds" if "n_seeds" in df.columns else "seed"
    if seeds_col == "n_seeds":
        lo, hi = int(df["n_seeds"].min()), int(df["n_seeds"].max())
        seeds = f"{lo}-{hi} seeds per bin" if lo != hi else f"{hi} seed{'s' * (hi != 1)} per bin"
    else:
        n_seeds = int(df[seeds_col].nunique())
        seeds = f"{n_seeds} seed{'s' * (n_seeds != 1)}"
    # Same order as the legends: finite rates fastest first, then quasi-static.
    pairs = sorted(
        {(str(p), float(r)) for p, r in zip(df["protocol"], df["rate"], strict=True)},
        key=lambda pr: (pr[0], -pr[1]),
    )
    rates = ["quasi-static" if p == "quasistatic" else _short_rate(r) for p, r in pairs]
    text = f"set {sets} | N = {ns} | {seeds} | rate: {', '.join(rates)}"
    if "epsilon" in df.columns:
        values = np.asarray(df["epsilon"], dtype=float)
        # NaN (epsilon does not apply, mu = 0) once, as "-"; NaNs are not equal in a set.
        eps = sorted({float(e) for e in values[~np.isnan(values)]}, reverse=True)
        names = [f"{e:g}" for e in eps] + (["-"] if np.isnan(values).any() else [])
        text += " | eps: " + ", ".join(names)
    extra = left_out_text(df)
    return f"{text}\n{extra}" if extra else text


#: columns that identify one curve of an aggregated table (its group-level counts are equal)
CURVE_COLUMNS = ("set", "protocol", "rate", "mu", "N", "epsilon", "analysis_mode", "pseudo_mu",
                 "contact_gap", "pseudo_rule",
                 "by")  # fmt: skip


def left_out_counts(df: pd.DataFrame) -> tuple[int, int, int]:
    """``(unbalanced frames left out, frames with the binning variable NaN, unsheared
    finite-rate frames 0 in no bin)`` over the curves of an aggregated selection (each
    curve's group-level counts taken once)."""
    have = [c for c in ("n_unbalanced", "n_by_nan", "n_unsheared") if c in df.columns]
    if df.empty or not have:
        return 0, 0, 0
    keys = [c for c in CURVE_COLUMNS if c in df.columns]
    firsts = df.groupby(keys, dropna=False)[have].first()
    # n_unbalanced is per group, the same for every binning variable: count it once per group.
    n_unb = 0
    if "n_unbalanced" in have:
        gk = [k for k in keys if k != "by"]
        n_unb = int(df.groupby(gk, dropna=False)["n_unbalanced"].first().sum())
    n_nan = int(firsts["n_by_nan"].sum()) if "n_by_nan" in have else 0
    n_unsheared = int(firsts["n_unsheared"].sum()) if "n_unsheared" in have else 0
    return n_unb, n_nan, n_unsheared


def left_out_text(df: pd.DataFrame) -> str:
    """"k unbalanced frames left out; m frames with Z_mu = NaN in no bin; n unsheared frames 0
    in no bin" (empty if none)."""
    n_unb, n_nan, n_unsheared = left_out_counts(df)
    parts = []
    if n_unb:
        parts.append(f"{n_unb} unbalanced frame{'s' * (n_unb != 1)} left out")
    if n_nan:
        bys = ", ".join(sorted(map(str, df["by"].unique()))) if "by" in df.columns else "x"
        parts.append(f"{n_nan} frame{'s' * (n_nan != 1)} with {bys} = NaN in no bin")
    if n_unsheared:
        parts.append(f"{n_unsheared} unsheared frame{'s' * (n_unsheared != 1)} 0 in no bin")
    return "; ".join(parts)


# -- drawing -----------------------------------------------------------------------------

#: One colour per parameter set (campaign entry), the same in every figure and at every size.
SET_COLORS = {"I": "tab:blue", "II": "tab:purple", "III": "tab:red", "IV": "tab:cyan",
              "F0": "tab:blue", "F0_82": "tab:green", "F0_80": "tab:orange"}
_OTHER_COLORS = ("tab:brown", "tab:pink", "tab:olive", "tab:gray", "gold", "navy")


def set_color(name) -> str:
    """The colour of set ``name``: :data:`SET_COLORS`, else one picked from the set's name
    alone (a stable hash), so a user's set keeps its colour from figure to figure."""
    name = str(name)
    if name in SET_COLORS:
        return SET_COLORS[name]
    return _OTHER_COLORS[sum(name.encode()) % len(_OTHER_COLORS)]


def emptiest_corner(ax, x, y, size=(0.45, 0.42), margin=0.03) -> list[float]:
    """``[x0, y0, w, h]`` (axes fraction) of the corner of ``ax`` that covers the fewest of the
    data points (x, y): where an inset hides nothing, or the least."""
    w, h = size
    pts = ax.transAxes.inverted().transform(
        ax.transData.transform(np.c_[np.asarray(x, float), np.asarray(y, float)]))
    pts = pts[np.isfinite(pts).all(axis=1)]
    corners = [[1 - margin - w, 1 - margin - h - 0.08], [margin, 1 - margin - h - 0.08],
               [1 - margin - w, margin], [margin, margin]]
    def covered(c):
        return int(((pts[:, 0] > c[0]) & (pts[:, 0] < c[0] + w)
                    & (pts[:, 1] > c[1]) & (pts[:, 1] < c[1] + h)).sum())
    best = min(corners, key=covered)
    return [best[0], best[1], w, h]



def new_figure(width: float, height: float) -> Figure:
    """A Figure on an Agg canvas (independent of the pyplot backend)."""
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def empty_panel(ax, message: str) -> None:
    """Mark ``ax`` as having no data for its selection (the figure still renders)."""
    ax.text(
        0.5,
        0.5,
        message,
        transform=ax.transAxes,
        ha="center",
        va="center",
        fontsize=9,
        color="0.35",
        wrap=True,
        gid="no-data",
    )
    ax.set_xticks([])
    ax.set_yticks([])


def gapped(sub: pd.DataFrame, columns: Sequence[str]) -> dict[str, np.ndarray]:
    """Columns of one curve's bins, sorted by bin centre, with a NaN row wherever bins are
    missing (a bin's ``bin_lo`` beyond the previous ``bin_hi``), so no line spans a bin
    without data. Returns ``{column: (M,) float array}``."""
    sub = sub.sort_values("bin_center")
    lo = sub["bin_lo"].to_numpy(float)
    hi = sub["bin_hi"].to_numpy(float)
    width = np.maximum(hi - lo, 1e-300)
    gap = np.zeros(len(sub), bool)
    gap[1:] = lo[1:] > hi[:-1] + 1e-6 * width[1:]
    out = {}
    for c in columns:
        v = sub[c].to_numpy(float)
        out[c] = np.insert(v, np.flatnonzero(gap), np.nan) if gap.any() else v
    return out


def plot_binned(ax, sub: pd.DataFrame, label: str, gid: str, *,
                bounds: tuple[float, float] | None = None, **kwargs):
    """Error-bar curve of one (group, quantity) of an aggregated table, sorted by bin centre.

    The bar is the standard error over seeds; bins filled by a single seed have none (NaN)
    and their marker is drawn open (gid ``<gid>|single-seed``). Missing bins break the line
    (:func:`gapped`). ``bounds`` (lo, hi) clips the bars to a quantity's physical range (P_inf
    in [0, 1]): a bar never claims a value the quantity cannot take. Returns the
    ErrorbarContainer.
    """
    style = {"marker": "o", "ms": 3.5, "capsize": 2, "lw": 1.2, "elinewidth": 0.8}
    style.update(kwargs)
    cols = ["bin_center", "mean", "sem"] + (["n_seeds"] if "n_seeds" in sub.columns else [])
    d = gapped(sub, cols)
    yerr = d["sem"]
    if bounds is not None:
        lo, hi = bounds
        # (a mean outside the range, which a real fraction never has, keeps its point, no bar)
        yerr = np.vstack([np.clip(np.minimum(d["sem"], d["mean"] - lo), 0, None),
                          np.clip(np.minimum(d["sem"], hi - d["mean"]), 0, None)])
    cont = ax.errorbar(d["bin_center"], d["mean"], yerr=yerr, label=label, **style)
    # Containers carry no gid; tag the data line and the bars so tests can find them.
    cont.lines[0].set_gid(gid)
    for bars in cont.lines[2]:
        bars.set_gid(gid + "|err")
    if "n_seeds" in d:
        one = d["n_seeds"] == 1
        if one.any():
            # the curve's own colour, given explicitly: a plot without one would take the
            # next colour of the axes' cycle from the curve drawn after this one
            color = cont.lines[0].get_color()
            ax.plot(d["bin_center"][one], d["mean"][one], ls="none", marker=style["marker"],
                    ms=style["ms"], color=color, mfc="white", mec=color, zorder=3,
                    gid=gid + "|single-seed")  # fmt: skip
    return cont


def save(fig: Figure, stem: str | Path) -> Figure:
    """Write ``<stem>.png`` and ``<stem>.pdf`` (creating the directory) and return ``fig``."""
    stem = Path(stem)
    if stem.suffix.lower() in (".png", ".pdf"):
        stem = stem.with_suffix("")
    stem.parent.mkdir(parents=True, exist_ok=True)
    # "tight" keeps outside legends and labels of equal-aspect axes inside the image.
    fig.savefig(stem.with_name(stem.name + ".png"), dpi=DPI, bbox_inches="tight", pad_inches=0.05)
    fig.savefig(stem.with_name(stem.name + ".pdf"), bbox_inches="tight", pad_inches=0.05)
    return fig


def fraction_ylim(ax, values) -> None:
    """Y range [0, 1] with a margin, widened if data fall outside (never hide a bad value)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    lo = min(0.0, float(v.min())) if v.size else 0.0
    hi = max(1.0, float(v.max())) if v.size else 1.0
    pad = 0.03 * (hi - lo)
    ax.set_ylim(lo - pad, hi + pad)
