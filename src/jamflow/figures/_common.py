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


def check_aggregate(agg: pd.DataFrame) -> None:
    require_columns(agg, AGG_COLUMNS, "aggregate table")
    bad = sorted(set(agg["protocol"].astype(str)) - set(PROTOCOLS))
    if bad:
        raise ValueError(
            f"aggregate table {source_of(agg)}: column 'protocol' has unknown value(s) {bad}; "
            f"allowed: {list(PROTOCOLS)}"
        )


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


def caption(df: pd.DataFrame, seeds_col: str | None = None) -> str:
    """One line naming the sets, N, number of seeds and rates in ``df``.

    For an aggregated table the number of seeds is the largest ``n_seeds`` of any bin; for a
    per-frame table it is the number of distinct ``seed`` values.
    """
    if df.empty:
        return "no data"
    sets = ", ".join(sorted(map(str, df["set"].unique())))
    ns = ", ".join(str(int(n)) for n in sorted(df["N"].unique()))
    if seeds_col is None:
        seeds_col = "n_seeds" if "n_seeds" in df.columns else "seed"
    if seeds_col == "n_seeds":
        n_seeds = int(df["n_seeds"].max())
    else:
        n_seeds = int(df[seeds_col].nunique())
    # Same order as the legends: finite rates fastest first, then quasi-static.
    pairs = sorted(
        {(str(p), float(r)) for p, r in zip(df["protocol"], df["rate"], strict=True)},
        key=lambda pr: (pr[0], -pr[1]),
    )
    rates = ["quasi-static" if p == "quasistatic" else f"{r:.0e}" for p, r in pairs]
    seeds_word = "seed" if n_seeds == 1 else "seeds"
    text = f"set {sets} | N = {ns} | {n_seeds} {seeds_word} | rate: {', '.join(rates)}"
    if "epsilon" in df.columns:
        eps = sorted({float(e) for e in df["epsilon"]}, reverse=True)
        text += " | eps: " + ", ".join("-" if math.isnan(e) else f"{e:g}" for e in eps)
    return text


# -- drawing -----------------------------------------------------------------------------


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


def plot_binned(ax, sub: pd.DataFrame, label: str, gid: str, **kwargs):
    """Error-bar curve of one (group, quantity) of an aggregated table, sorted by bin centre.

    Bins with a single frame have an undefined sem (NaN); they are drawn without a bar.
    Returns the ErrorbarContainer.
    """
    sub = sub.sort_values("bin_center")
    style = {"marker": "o", "ms": 3.5, "capsize": 2, "lw": 1.2, "elinewidth": 0.8}
    style.update(kwargs)
    cont = ax.errorbar(
        sub["bin_center"].to_numpy(dtype=float),
        sub["mean"].to_numpy(dtype=float),
        yerr=sub["sem"].to_numpy(dtype=float),
        label=label,
        **style,
    )
    # Containers carry no gid; tag the data line and the bars so tests can find them.
    cont.lines[0].set_gid(gid)
    for bars in cont.lines[2]:
        bars.set_gid(gid + "|err")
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
