"""SI Figs. 2 to 5, drawn from campaign tables: Figs. 2, 3 and 4 from the aggregated table,
Fig. 5 from the per-frame table (Fig. 6 is :mod:`jamflow.figures.fig6`).

Every function takes the table(s), an output stem and selection keywords, writes
``<stem>.png`` and ``<stem>.pdf`` and returns the Figure. A panel whose selection has no rows
says so in text instead of failing, so a partial campaign still yields every figure file.

Artist ids (``gid``) let tests and users find the plotted data again:
``"<quantity>|<group label>"`` on each error-bar container and its data line.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.lines import Line2D

from jamflow.analysis.mobilization import default_epsilon
from jamflow.campaign.aggregate import balanced_frames, with_modes
from jamflow.figures._common import (
    FRAME_ID_COLUMNS,
    UNIT_FORCE,
    UNIT_STRESS,
    caption,
    check_aggregate,
    check_frames,
    empty_panel,
    eps_label,
    fraction_ylim,
    group_labels,
    new_figure,
    plot_binned,
    same_value,
    save,
    sci,
    select,
)
from jamflow.io.network import FINITE_FORCE

#: Columns that split an aggregated selection into separately drawn curves.
GROUP_COLS: tuple[str, ...] = ("set", "N", "epsilon", "protocol", "rate")

# Isostatic coordination in 2D (Maxwell counting with the SI's periodic (k, l) games):
# frictionless disks have 2 degrees of freedom each -> Z_iso = 4; frictional disks 3 -> 3.
Z_ISO_FRICTIONLESS = 4.0
Z_ISO_FRICTIONAL = 3.0

QUANTITY_LABEL = {
    "P_inf": r"$P_\infty$",
    # the column is -sxy (positive under positive shear; SI section I's sign of sigma)
    "shear_stress": r"shear stress $-\sigma_{xy}$",
    "pressure": "$P$",
    "mean_contact_force": "mean contact force",
    "mean_total_force": "mean total force per particle",
    "largest_cluster_fraction": "largest rigid cluster / $N$",
    "redundant_fraction": "redundant fraction",
    "floppy_per_particle": "floppy modes per particle",
    "n_m": "$n_m$",
}
#: Physical range of a fraction-like quantity: error bars are clipped to it, never beyond.
BOUNDS: dict[str, tuple[float, float]] = {
    q: (0.0, 1.0) for q in ("P_inf", "P_inf_nr", "largest_cluster_fraction",
                             "redundant_fraction", "finite_force_fraction")
}
#: One marker per curve of a panel (in the legend's order), so overlapping curves stay apart.
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "<", ">")
BY_LABEL = {"Z_mu": r"$Z_\mu$", "Z_NR": r"$Z_{NR}$", "Z": "$Z$", "strain": r"strain $\gamma$"}


def _panel_title(ax, letter: str | None, text: str, sub: pd.DataFrame) -> None:
    head = f"({letter}) {text}" if letter else text
    ax.set_title(f"{head}\n{caption(sub)}", fontsize=8.5, loc="left")


def _groups(sub: pd.DataFrame) -> tuple[list[tuple], list[str], list[pd.DataFrame]]:
    """Split ``sub`` by :data:`GROUP_COLS`, ordered by protocol then descending rate."""
    keys, frames = [], []
    for key, g in sub.groupby(list(GROUP_COLS), sort=True, dropna=False):
        keys.append(key)
        frames.append(g)
    order = sorted(
        range(len(keys)),
        key=lambda k: (keys[k][3], -float(keys[k][4]), str(keys[k][0]), keys[k][1], -keys[k][2]),
    )
    keys = [keys[k] for k in order]
    frames = [frames[k] for k in order]
    return keys, group_labels(keys, GROUP_COLS), frames


def si_epsilon(sub: pd.DataFrame, epsilon: float | None) -> pd.DataFrame:
    """Keep the SI's epsilon where a campaign analysed the same runs at several.

    The campaign analyses some runs at several epsilon (for Fig. 5); the other figures show
    the SI's choice (:func:`jamflow.analysis.mobilization.default_epsilon`: 1e-8 for mu = 0.1, 1e-12
    for mu = 1). Per (set, mu): if several epsilon are present and the SI's is among them, only
    its rows are kept; otherwise all are kept (and the legend tells them apart). An explicit
    ``epsilon`` was already selected by the caller and is left alone.

    Parameters
    ----------
    sub : pandas.DataFrame
        Aggregated or per-frame rows.
    epsilon : float or None
        The caller's explicit choice (then ``sub`` is returned as it is).

    Returns
    -------
    pandas.DataFrame
        The rows kept.
    """
    if epsilon is not None or sub.empty:
        return sub
    keep = np.ones(len(sub), dtype=bool)
    for (_, mu), g in sub.groupby(["set", "mu"], dropna=False):
        eps = g["epsilon"].unique()
        if len(eps) < 2:
            continue
        wanted = default_epsilon(float(mu))
        if same_value(eps, wanted).any():
            keep[sub.index.get_indexer(g.index)] = same_value(g["epsilon"], wanted)
    out = sub[keep]
    out.attrs = dict(sub.attrs)
    return out


def _selection_text(**cond) -> str:
    parts = []
    for k, v in cond.items():
        if v is None or (k == "analysis_mode" and v == "standard"):
            continue
        if k == "protocol":
            parts.append(str(v).replace("_", "-"))
        elif k in ("mu",):
            parts.append(f"mu = {v:g}")
        elif k == "epsilon":
            parts.append(f"epsilon = {v:g}")
        elif k == "by":
            parts.append(f"binned by {v}")
        elif k == "quantity":
            parts.append(f"{v}")
        else:
            parts.append(f"{k} = {v}")
    return "no data for " + ", ".join(parts)


def _binned_panel(
    ax,
    agg: pd.DataFrame,
    quantity: str,
    by: str,
    letter: str | None,
    title: str,
    *,
    ylabel: str | None = None,
    reach=None,
    **cond,
) -> pd.DataFrame:
    """One panel: ``quantity`` against ``by`` for every group in the selection ``cond``.

    Each curve has its own marker, the earlier ones drawn larger so that a curve under
    another still shows its rim; bars of a fraction are clipped to [0, 1] (:data:`BOUNDS`);
    open markers (one seed in the bin) are named in the legend. ``reach``, an Axes below this
    one, gets :func:`_reach_strip`: where each curve's bins begin and end.
    """
    sub = si_epsilon(select(agg, quantity=quantity, by=by, **cond), cond.get("epsilon"))
    ax.set_xlabel(BY_LABEL.get(by, by))
    ax.set_ylabel(ylabel or QUANTITY_LABEL.get(quantity, quantity))
    if sub.empty:
        empty_panel(ax, _selection_text(quantity=quantity, by=by, **cond))
        ax.set_title(f"({letter}) {title}" if letter else title, fontsize=8.5, loc="left")
        if reach is not None:
            reach.remove()
        return sub
    keys, labels, parts = _groups(sub)
    n = len(parts)
    colors = []
    for i, (label, g) in enumerate(zip(labels, parts, strict=True)):
        cont = plot_binned(ax, g, label, gid=f"{quantity}|{label}",
                           marker=MARKERS[i % len(MARKERS)], ms=3.5 + 1.0 * (n - 1 - i),
                           bounds=BOUNDS.get(quantity))
        colors.append(cont.lines[0].get_color())
    if quantity in BOUNDS:
        fraction_ylim(ax, sub["mean"])
    handles, names = ax.get_legend_handles_labels()
    if any(str(line.get_gid()).endswith("|single-seed") for line in ax.lines):
        handles.append(Line2D([], [], ls="none", marker="o", ms=4, mfc="white", mec="0.3"))
        names.append("open: one seed in the bin (no bar)")
    ax.legend(handles, names, fontsize=7.5, frameon=False)
    _panel_title(ax, letter, title, sub)
    if reach is not None:
        _reach_strip(reach, ax, labels, parts, colors, by)
    return sub


def _reach_strip(ax_r, ax, labels, parts, colors, by: str) -> None:
    """Below ``ax``: one bar per curve from its first to its last bin, ending in a marker.

    Curves that lie on top of one another (P_inf = 0 at every rate below the transition)
    hide where each one ends; this strip shows it, in the curves' order and colours.
    """
    for k, (g, color) in enumerate(zip(parts, colors, strict=True)):
        x = g["bin_center"].to_numpy(float)
        ax_r.plot([x.min(), x.max()], [k, k], color=color, lw=2.5, solid_capstyle="butt",
                  gid=f"reach|{labels[k]}")
        ax_r.plot([x.max()], [k], ls="none", marker=MARKERS[k % len(MARKERS)], ms=5,
                  color=color)
    ax_r.set_yticks(range(len(parts)), labels, fontsize=7)
    ax_r.set_ylim(len(parts) - 0.5, -0.5)
    ax_r.set_xlabel(ax.get_xlabel())
    ax.set_xlabel("")
    ax.tick_params(labelbottom=False)
    ax_r.set_title(f"{BY_LABEL.get(by, by)} range of each curve's bins", fontsize=7.5,
                   loc="left")


def _zline(ax, z: float, text: str, *axes_below) -> None:
    """A dotted line at ``z`` with its label beside it, inside the axes: left of the line, or
    right of it when the line sits in the left part of the panel; the x range is widened to
    show the line. ``axes_below`` get the line without a label."""
    lo, hi = ax.get_xlim()
    if not lo < z < hi:
        pad = 0.05 * (max(hi, z) - min(lo, z))
        lo, hi = min(lo, z - pad), max(hi, z + pad)
        ax.set_xlim(lo, hi)
    for other in axes_below:
        other.axvline(z, color="0.5", ls=":", lw=1)
    ax.axvline(z, color="0.5", ls=":", lw=1, gid=f"zline|{z:g}")
    left_of_line = (z - lo) / (hi - lo) > 0.4
    ax.annotate(
        text,
        xy=(z, 0.98),
        xycoords=ax.get_xaxis_transform(),
        xytext=(-3 if left_of_line else 3, 0),
        textcoords="offset points",
        fontsize=7,
        color="0.35",
        va="top",
        ha="right" if left_of_line else "left",
        bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.8},
        gid="zline-label",
    )


# -- Fig. 2 ------------------------------------------------------------------------------


def fig2(agg: pd.DataFrame, stem: str | Path, *, mu: float = 1.0, epsilon: float | None = None):
    """P_inf against Z_mu (binned) for finite-rate runs at friction ``mu``, one curve per rate,
    with the strip of each curve's Z_mu range below.

    ``agg``: aggregated table (see ``jamflow.figures._common.AGG_COLUMNS``).

    Parameters
    ----------
    agg : pandas.DataFrame
        The aggregated (binned) table of ``jamflow aggregate``.
    stem : str or Path
        Output path without suffix: ``<stem>.png`` and ``<stem>.pdf`` are written.
    mu : float
        Friction coefficient of the runs drawn.
    epsilon : float, optional
        Only the rows of this mobilization threshold (default: the SI's, :func:`si_epsilon`).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (also saved).
    """
    agg = check_aggregate(agg)
    fig = new_figure(5.2, 5.0)
    gs = fig.add_gridspec(2, 1, height_ratios=[4, 1])
    ax = fig.add_subplot(gs[0])
    ax_r = fig.add_subplot(gs[1], sharex=ax)
    sub = _binned_panel(
        ax,
        agg,
        "P_inf",
        "Z_mu",
        None,
        rf"Fig. 2: $P_\infty$ vs $Z_\mu$, finite-rate shear, $\mu = {mu:g}$",
        reach=ax_r,
        protocol="finite_rate",
        mu=mu,
        epsilon=epsilon,
        analysis_mode="standard",
    )
    if not sub.empty:
        _zline(ax, Z_ISO_FRICTIONAL, r"$Z_\mu = 3$", ax_r)
    return save(fig, stem)


# -- Fig. 3 ------------------------------------------------------------------------------


def fig3(agg: pd.DataFrame, stem: str | Path, *, mu: float = 0.1, epsilon: float | None = None):
    """Finite-rate shear at ``mu``: (a) the shear stress -sigma_xy against strain, (b) P_inf
    against Z_mu, with the strip of each curve's Z_mu range below (b).

    Parameters
    ----------
    agg : pandas.DataFrame
        The aggregated (binned) table of ``jamflow aggregate``.
    stem : str or Path
        Output path without suffix: ``<stem>.png`` and ``<stem>.pdf`` are written.
    mu : float
        Friction coefficient of the runs drawn.
    epsilon : float, optional
        Only the rows of this mobilization threshold (default: the SI's, :func:`si_epsilon`).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (also saved).
    """
    agg = check_aggregate(agg)
    fig = new_figure(9.5, 5.0)
    gs = fig.add_gridspec(2, 2, height_ratios=[4, 1])
    ax_a = fig.add_subplot(gs[:, 0])
    ax_b = fig.add_subplot(gs[0, 1])
    ax_r = fig.add_subplot(gs[1, 1], sharex=ax_b)
    cond = {"protocol": "finite_rate", "mu": mu, "epsilon": epsilon, "analysis_mode": "standard"}
    _binned_panel(
        ax_a,
        agg,
        "shear_stress",
        "strain",
        "a",
        rf"shear stress $-\sigma_{{xy}}$ vs strain, $\mu = {mu:g}$",
        ylabel=rf"$-\sigma_{{xy}}$ ({UNIT_STRESS})",
        **cond,
    )
    sub = _binned_panel(
        ax_b, agg, "P_inf", "Z_mu", "b", rf"$P_\infty$ vs $Z_\mu$, $\mu = {mu:g}$",
        reach=ax_r, **cond,
    )
    if not sub.empty:
        _zline(ax_b, Z_ISO_FRICTIONAL, r"$Z_\mu = 3$", ax_r)
    fig.suptitle(f"Fig. 3: finite-rate shear with mu = {mu:g}", fontsize=10)
    return save(fig, stem)


# -- Fig. 4 ------------------------------------------------------------------------------

_FIG4_LEFT = (("mean_contact_force", "tab:blue"), ("mean_total_force", "tab:green"))
_FIG4_RIGHT = ("largest_cluster_fraction", "tab:orange")
_LINESTYLES = ("-", "--", "-.", ":")


def _aligned_zero_ylim(ax, twin, values) -> None:
    """Left y range from 0 up to the data, with its zero at the height of the twin's zero
    (:func:`fraction_ylim` puts the fraction's 0 a margin above the bottom)."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    top = 1.05 * float(v.max()) if v.size and v.max() > 0 else 1.0
    lo, hi = twin.get_ylim()
    zero_at = (0.0 - lo) / (hi - lo)  # the twin's zero, as a fraction of the axis height
    ax.set_ylim(-zero_at / (1.0 - zero_at) * top, top)


def _fig4_frame_counts(sub: pd.DataFrame) -> str:
    """'k of n frames have Z_mu undefined (no non-rattler): in no bin' for one panel."""
    q = sub[sub["quantity"] == _FIG4_RIGHT[0]]
    if q.empty:
        return ""
    keys = [c for c in ("set", "protocol", "rate", "N", "epsilon") if c in q.columns]
    per_curve = q.groupby(keys, dropna=False).agg(
        binned=("count", "sum"), nan=("n_by_nan", "first"), unb=("n_unbalanced", "first"))
    binned, nan, unb = (int(per_curve[c].sum()) for c in ("binned", "nan", "unb"))
    if not nan:
        return ""
    by = str(q["by"].iloc[0])
    return (f"{nan} of {binned + nan} balanced frames have no non-rattler\n"
            f"({by} undefined): in no bin, not drawn")


def fig4(agg: pd.DataFrame, stem: str | Path, *, mu: float = 0.1, epsilon: float | None = None,
         frames: pd.DataFrame | None = None):
    """Quasi-static shear at ``mu``: forces (left axis) and largest rigid cluster / N (right
    axis) against Z_mu (left panel) and Z_NR (right panel), all after removing rattlers.

    The two y axes share their zero. With ``frames`` (the per-frame table) every balanced
    frame's cluster fraction is drawn as a faint point under the bin means, so a bin that
    holds jammed and unjammed frames shows both populations instead of their mean alone. The
    frames with no non-rattler (Z_mu and Z_NR undefined: unjammed) lie in no bin; each panel
    says how many.

    Parameters
    ----------
    agg : pandas.DataFrame
        The aggregated (binned) table of ``jamflow aggregate``.
    stem : str or Path
        Output path without suffix: ``<stem>.png`` and ``<stem>.pdf`` are written.
    mu : float
        Friction coefficient of the runs drawn.
    epsilon : float, optional
        Only the rows of this mobilization threshold (default: the SI's, :func:`si_epsilon`).
    frames : pandas.DataFrame, optional
        The per-frame table, for the faint per-frame points.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (also saved).
    """
    agg = check_aggregate(agg)
    fig = new_figure(10.0, 4.2)
    axes = fig.subplots(1, 2)
    cond = {"protocol": "quasistatic", "mu": mu, "epsilon": epsilon, "analysis_mode": "standard"}
    quantities = [q for q, _ in _FIG4_LEFT] + [_FIG4_RIGHT[0]]
    for ax, by, side in zip(axes, ("Z_mu", "Z_NR"), ("left", "right"), strict=True):
        sub = si_epsilon(select(agg, by=by, quantity=quantities, **cond), epsilon)
        ax.set_xlabel(BY_LABEL[by])
        ax.set_ylabel(f"force ({UNIT_FORCE})")
        title = f"({side}) quasi-static, mu = {mu:g}, x = {by}"
        if sub.empty:
            empty_panel(ax, _selection_text(by=by, **cond))
            ax.set_title(title, fontsize=8.5, loc="left")
            continue
        twin = ax.twinx()
        twin.set_ylabel("largest rigid cluster / $N$", color=_FIG4_RIGHT[1])
        fraction_ylim(twin, sub.loc[sub["quantity"] == _FIG4_RIGHT[0], "mean"])
        keys, labels, parts = _groups(sub)
        handles = []
        for k, (label, g) in enumerate(zip(labels, parts, strict=True)):
            ls = _LINESTYLES[k % len(_LINESTYLES)]
            suffix = f" [{label}]" if len(keys) > 1 else ""
            for q, color in _FIG4_LEFT:
                gq = g[g["quantity"] == q]
                if not gq.empty:
                    handles.append(plot_binned(ax, gq, QUANTITY_LABEL[q] + suffix,
                                               gid=f"{q}|{label}", color=color, ls=ls))
            q, color = _FIG4_RIGHT
            gq = g[g["quantity"] == q]
            if not gq.empty:
                handles.append(plot_binned(twin, gq, QUANTITY_LABEL[q] + suffix,
                                           gid=f"{q}|{label}", color=color, ls=ls,
                                           marker="s", bounds=BOUNDS[q]))
        if frames is not None:
            rows = si_epsilon(balanced_frames(select(with_modes(frames), **cond)), epsilon)
            if not rows.empty:
                twin.scatter(rows[by], rows[_FIG4_RIGHT[0]], s=6, color=_FIG4_RIGHT[1],
                             alpha=0.25, lw=0, zorder=1, gid=f"frames|{_FIG4_RIGHT[0]}")
                handles.append(Line2D([], [], ls="none", marker="o", ms=3, alpha=0.4,
                                      color=_FIG4_RIGHT[1], label="one frame's cluster / N"))
        _aligned_zero_ylim(ax, twin, sub.loc[sub["quantity"] != _FIG4_RIGHT[0], "mean"]
                           + sub.loc[sub["quantity"] != _FIG4_RIGHT[0], "sem"].fillna(0))
        # the forces in front of the cluster's faint points
        ax.set_zorder(twin.get_zorder() + 1)
        ax.patch.set_visible(False)
        # Z_mu = 3 is the isostatic point at any mu > 0; Z_NR = 3 only when no contact slides
        # (mu -> infinity), which the label says so the line is not read as Z_mu's.
        note = "" if by == "Z_mu" else r" (isostatic only if $n_m = 0$)"
        _zline(ax, Z_ISO_FRICTIONAL, f"{BY_LABEL[by]} = 3{note}")
        ax.legend(handles=handles, fontsize=7, frameon=False, loc="center left")
        counts = _fig4_frame_counts(sub)
        if counts:
            ax.text(0.98, 0.04, counts, transform=ax.transAxes, ha="right", va="bottom",
                    fontsize=7, color="0.3", gid="frames-in-no-bin")
        ax.set_title(f"{title}\n{caption(sub)}", fontsize=8.5, loc="left")
    fig.suptitle("Fig. 4: forces and largest rigid cluster after removing rattlers", fontsize=10)
    return save(fig, stem)


# -- Fig. 5 ------------------------------------------------------------------------------

_FIG5_FRAME_COLS = ("pressure", "n_m")


#: Fig. 5's sample: the SI's spurious rigidity lies in gamma in [0.05, 0.1], before the jam,
#: so the default sample is the first seed still unjammed at this strain.
FIG5_UNJAMMED_UNTIL = 0.05


def first_jam(run: pd.DataFrame) -> float:
    """Strain of the first frame of one run whose pressure is finite (P >= 1e-7; NaN if none).

    Parameters
    ----------
    run : pandas.DataFrame
        Rows of one run (columns ``strain pressure``).

    Returns
    -------
    float
        The strain.
    """
    r = run.sort_values("strain")
    jammed = r[pd.to_numeric(r["pressure"], errors="coerce") >= FINITE_FORCE]
    return float(jammed["strain"].iloc[0]) if len(jammed) else np.nan


def pick_sample(sub: pd.DataFrame, unjammed_until: float = FIG5_UNJAMMED_UNTIL
                ) -> tuple[str, int, str]:
    """``(set, seed, rule)`` of the sample Fig. 5 draws from the quasi-static rows ``sub``.

    The first (set, seed), in order, whose first jammed frame (P >= 1e-7) comes after strain
    ``unjammed_until``, so that the sample has the unjammed window in which the SI looks for
    a spurious transition and the jam itself; failing that, the one that jams last (a seed
    that never jams shows no transition: it is taken only when no seed jams). ``rule`` says
    which held.

    Parameters
    ----------
    sub : pandas.DataFrame
        Quasi-static per-frame rows.
    unjammed_until : float
        The strain before which the sample should stay unjammed.

    Returns
    -------
    tuple of (str, int, str)
        Set, seed and the rule that chose them.
    """
    runs = [((str(k[0]), int(k[1])), g) for k, g in sub.groupby(["set", "seed"], sort=True)]
    jams = [(key, first_jam(g)) for key, g in runs]
    jamming = [(key, gc) for key, gc in jams if np.isfinite(gc)]
    for key, gc in jamming:
        if gc > unjammed_until:
            return (*key, f"first seed unjammed to {unjammed_until:g} (first jams at {gc:.3g})")
    if jamming:
        key, gc = max(jamming, key=lambda kg: kg[1])
        return (*key, f"no seed unjammed to {unjammed_until:g}: the latest jam ({gc:.3g})")
    return (*jams[0][0], "no seed jams (P < 1e-7 throughout)")


def _one_sample(
    frames: pd.DataFrame,
    mu: float,
    seed: int | None,
    set_name: str | None,
    include_unbalanced: bool = False,
) -> pd.DataFrame:
    """Frames of one quasi-static sample at ``mu``: the given (set, seed) or the one
    :func:`pick_sample` picks, standard analysis only, without the frames not in force balance
    unless ``include_unbalanced`` (their number is in ``attrs['n_unbalanced']``; the rule
    that picked the sample in ``attrs['rule']``)."""
    sub = select(with_modes(frames), protocol="quasistatic", mu=mu, set=set_name, seed=seed,
                 analysis_mode="standard")  # fmt: skip
    if sub.empty:
        return sub
    if seed is None:
        set_name, seed, rule = pick_sample(balanced_frames(sub, include_unbalanced))
    else:
        set_name, rule = str(sub.sort_values("set").iloc[0]["set"]), "seed given"
    one = select(sub, set=set_name, seed=int(seed)).copy()
    kept = balanced_frames(one, include_unbalanced)
    left_out = ~one.index.isin(kept.index)
    # A frame left out keeps its strain with NaN values, so the curves break there instead of
    # joining its neighbours across it.
    values = [c for c in one.columns if c not in FRAME_ID_COLUMNS
              and pd.api.types.is_numeric_dtype(one[c])]  # fmt: skip
    one[values] = one[values].astype(float)
    one.loc[left_out, values] = np.nan
    # Count frames, not rows: each frame has one row per epsilon.
    one.attrs["n_unbalanced"] = int(one.loc[left_out, "frame"].nunique())
    one.attrs["rule"] = rule
    return one


def _coinciding(s: pd.DataFrame, column: str, epsilons) -> list[list[float]]:
    """``epsilons`` grouped by identical ``column`` against strain (NaN equal to NaN), in
    order: curves that coincide exactly are drawn once, under one label naming them all."""
    groups: list[tuple[np.ndarray, list[float]]] = []
    for e in epsilons:
        y = s[same_value(s["epsilon"], e)].sort_values("strain")[column].to_numpy(float)
        for ref, members in groups:
            if ref.shape == y.shape and np.array_equal(ref, y, equal_nan=True):
                members.append(e)
                break
        else:
            groups.append((y, [e]))
    return [members for _, members in groups]


def _eps_group_label(members: Sequence[float]) -> str:
    if len(members) == 1:
        return eps_label(members[0])
    names = ", ".join(f"${sci(e)}$" for e in members)
    return rf"$\varepsilon$ = {names} (identical)"


def _eps_styles(epsilons: Sequence[float]) -> dict[float, dict]:
    """Colour, line style and marker per epsilon. Curves of different epsilon often coincide
    (at mu = 1 hardly any contact is mobilized), so the first ones are drawn wider and with
    bigger markers: coinciding curves stay visible under the later ones."""
    palette = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")
    lines, marks = ("-", "--", ":", "-."), ("o", "s", "^", "v")
    n = len(epsilons)
    return {
        e: {
            "color": palette[k % len(palette)], "ls": lines[k % 4], "marker": marks[k % 4],
            "lw": 1.0 + 0.6 * (n - 1 - k), "ms": 2.5 + 1.2 * (n - 1 - k),
        }
        for k, e in enumerate(epsilons)
    }  # fmt: skip


def _fig5_sample_caption(s: pd.DataFrame) -> str:
    r = s.iloc[0]
    text = f"set {r['set']} | N = {int(r['N'])} | seed {int(r['seed'])} | rate: quasi-static"
    n_unb = int(s.attrs.get("n_unbalanced", 0))
    if n_unb:
        text += f" | {n_unb} unbalanced frame{'s' * (n_unb != 1)} left out"
    if s.attrs.get("rule"):
        text += f"\nsample: {s.attrs['rule']}"
    return text


def _fig5_pressure_panel(ax, s: pd.DataFrame, cluster: str, letter: str, mu: float, epsilons):
    ax.set_xlabel(r"strain $\gamma$")
    ax.set_ylabel(f"pressure $P$ ({UNIT_STRESS})")
    title = f"({letter}) P and {cluster} vs strain, mu = {mu:g}"
    if s.empty:
        empty_panel(ax, f"no quasi-static frames with mu = {mu:g}")
        ax.set_title(title, fontsize=8.5, loc="left")
        return
    eps_present = sorted(s["epsilon"].unique(), reverse=True)
    eps_show = [e for e in eps_present if epsilons is None or same_value(epsilons, e).any()]
    styles = _eps_styles(eps_show)
    # The pressure comes from the simulation, not the analysis: it is the same at every
    # epsilon, so draw it once (from the first epsilon's rows).
    p = s[same_value(s["epsilon"], eps_present[0])].sort_values("strain")
    pr = p["pressure"].to_numpy(dtype=float)
    # Log axis that always reaches below the finite-force line 1e-7: the point of Fig. 5a is
    # that P stays below it until the rigidity transition. P <= 0 (no contact force at all)
    # cannot sit on a log axis: such frames are drawn as open triangles at the axis floor.
    pos = pr > 0
    floor = min(FINITE_FORCE / 10.0, pr[pos].min() / 3.0) if pos.any() else FINITE_FORCE / 10
    ax.set_yscale("log")
    ax.plot(p["strain"], np.where(pos, pr, np.nan), color="k", lw=1.5, marker=".", ms=4,
            label="$P$", gid="pressure")  # fmt: skip
    zero = pr <= 0  # NaN (a frame left out) is neither
    if zero.any():
        ax.plot(p["strain"].to_numpy()[zero], np.full(zero.sum(), floor), "v", color="k",
                mfc="none", ms=5, label=rf"$P \leq 0$ (at ${sci(floor)}$)", gid="pressure-zero")
    top = max(pr[pos].max() * 3.0, FINITE_FORCE * 10) if pos.any() else FINITE_FORCE * 10
    ax.set_ylim(floor / 2.0, top)
    ax.axhline(
        FINITE_FORCE,
        color="k",
        ls="--",
        lw=0.8,
        gid="finite-force-threshold",
        label=rf"finite-force threshold ${sci(FINITE_FORCE)}$",
    )
    twin = ax.twinx()
    twin.set_ylabel(f"{QUANTITY_LABEL.get(cluster, cluster)} (rigid-cluster fraction)")
    fraction_ylim(twin, s[cluster])
    for members in _coinciding(s, cluster, eps_show):
        e = members[0]
        g = s[same_value(s["epsilon"], e)].sort_values("strain")
        twin.plot(g["strain"], g[cluster], label=_eps_group_label(members),
                  gid=f"{cluster}|{e:g}", **styles[e])
    # P and its P <= 0 markers in front of the cluster curves
    ax.set_zorder(twin.get_zorder() + 1)
    ax.patch.set_visible(False)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = twin.get_legend_handles_labels()
    # Below the panel: P and the cluster fraction share the plot, and a legend inside hides one.
    ax.legend(h1 + h2, l1 + l2, fontsize=7, frameon=False, ncols=3, loc="upper center",
              bbox_to_anchor=(0.5, -0.13))  # fmt: skip
    ax.set_title(f"{title}\n{_fig5_sample_caption(s)}", fontsize=8.5, loc="left")


def fig5(
    frames: pd.DataFrame,
    stem: str | Path,
    *,
    mu_a: float = 0.1,
    mu_c: float = 1.0,
    seed: int | None = None,
    set_a: str | None = None,
    set_c: str | None = None,
    epsilons: Sequence[float] | None = None,
    cluster: str = "P_inf",
    include_unbalanced: bool = False,
):
    """Dependence on epsilon for one quasi-static sample (per-frame table, several epsilon).

    (a) pressure P (left, log) with the finite-force threshold 1e-7, and the rigid-cluster
    fraction ``cluster`` (right) against strain, one curve per epsilon, at ``mu_a``;
    (b) n_m against strain at ``mu_a``; (c) as (a) at ``mu_c``.
    The sample is ``(set, seed)`` if given, else the first quasi-static one in the table.
    ``epsilons`` restricts which epsilon values are drawn (default: all present). Quasi-static
    frames flagged ``force_balanced = False`` are left out (and counted in the caption) unless
    ``include_unbalanced``.

    Parameters
    ----------
    frames : pandas.DataFrame
        The per-frame table.
    stem : str or Path
        Output path without suffix: ``<stem>.png`` and ``<stem>.pdf`` are written.
    mu_a : float
        Friction coefficient of panels (a) and (b).
    mu_c : float
        Friction coefficient of panel (c).
    seed : int, optional
        The sample's seed (default: :func:`pick_sample`).
    set_a : str, optional
        The sample's set at ``mu_a``.
    set_c : str, optional
        The sample's set at ``mu_c``.
    epsilons : sequence of float, optional
        The epsilon values drawn.
    cluster : str
        The rigid-cluster column drawn (``P_inf``, ``largest_cluster_fraction``...).
    include_unbalanced : bool
        Keep the frames that are not force balanced.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (also saved).
    """
    check_frames(frames, (*_FIG5_FRAME_COLS, cluster))
    fig = new_figure(14.0, 4.2)
    ax_a, ax_b, ax_c = fig.subplots(1, 3)
    sa = _one_sample(frames, mu_a, seed, set_a, include_unbalanced)
    sc = _one_sample(frames, mu_c, seed, set_c, include_unbalanced)
    _fig5_pressure_panel(ax_a, sa, cluster, "a", mu_a, epsilons)

    ax_b.set_xlabel(r"strain $\gamma$")
    ax_b.set_ylabel("$n_m$ (mobilized contacts per non-rattler)")
    title_b = f"(b) n_m vs strain, mu = {mu_a:g}"
    if sa.empty:
        empty_panel(ax_b, f"no quasi-static frames with mu = {mu_a:g}")
        ax_b.set_title(title_b, fontsize=8.5, loc="left")
    else:
        eps_show = [
            e
            for e in sorted(sa["epsilon"].unique(), reverse=True)
            if epsilons is None or same_value(epsilons, e).any()
        ]
        styles = _eps_styles(eps_show)
        for members in _coinciding(sa, "n_m", eps_show):
            e = members[0]
            g = sa[same_value(sa["epsilon"], e)].sort_values("strain")
            ax_b.plot(g["strain"], g["n_m"], label=_eps_group_label(members), gid=f"n_m|{e:g}",
                      **styles[e])
        # n_m is per non-rattler: undefined where every particle is a rattler (unjammed)
        g = sa[same_value(sa["epsilon"], eps_show[0])]
        undefined = g[g["n_m"].isna() & g["pressure"].notna()]["strain"].to_numpy(float)
        if undefined.size:
            ax_b.plot(undefined, np.zeros(undefined.size), ls="none", marker="|", ms=8,
                      color="0.45", transform=ax_b.get_xaxis_transform(), clip_on=False,
                      label=f"no non-rattler: $n_m$ undefined ({undefined.size} frames)",
                      gid="n_m-undefined")
        ax_b.set_xlim(ax_a.get_xlim())
        ax_b.legend(fontsize=7, frameon=False)
        ax_b.set_title(f"{title_b}\n{_fig5_sample_caption(sa)}", fontsize=8.5, loc="left")

    _fig5_pressure_panel(ax_c, sc, cluster, "c", mu_c, epsilons)
    fig.suptitle(
        "Fig. 5: rigidity transition of one quasi-static sample for several epsilon", fontsize=10
    )
    return save(fig, stem)
