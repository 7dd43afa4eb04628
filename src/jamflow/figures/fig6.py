"""SI Fig. 6: redundant bonds and floppy modes under shear, and its view against strain.

:func:`fig6` draws the SI's four panels from the aggregated table (bin means, error bars over
seeds) and, given the per-frame table, every frame's own point under them, with the count of
frames near isostaticity that have redundant bonds and floppy modes at once
(:func:`jamflow.campaign.aggregate.maxwell_window`): the SI's claim is that this count is about zero
for (a) and (b) and not for (c) and (d). :func:`fig6_strain` shows the frictionless runs
against strain: the pseudo-frictional Z_mu and P_inf of their force-free frames and the real
pressure P of every frame.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from jamflow.analysis.pseudofrictional import DEFAULT_PSEUDO_RULE
from jamflow.campaign.aggregate import ISOSTATIC_HALF_WIDTH, maxwell_window, truthy, with_modes
from jamflow.campaign.config import DEFAULT_CONTACT_GAP
from jamflow.figures._common import (
    caption,
    check_aggregate,
    check_frames,
    emptiest_corner,
    empty_panel,
    new_figure,
    plot_binned,
    save,
    select,
    set_color,
)
from jamflow.figures.fig2to5 import (
    BY_LABEL,
    _groups,
    _selection_text,
    _zline,
    si_epsilon,
)
from jamflow.io.network import FINITE_FORCE

_FIG6_Q = (
    ("redundant_fraction", "o", "-"),
    ("floppy_per_particle", "s", "--"),
)
PSEUDO_MODE = "pseudo_frictional"


def fig6_panels(mu_a: float = 0.0, mu_b: float = 1.0) -> list[dict]:
    """The four panels of SI Fig. 6: selection, x variable and isostatic line of each.

    (a) frictionless, x = Z_NR, isostatic 4 ((2,2) game); (b) frictional mu_b, x = Z_mu,
    isostatic 3 ((3,2) game); (c), (d) the pseudo-frictional analysis of ref. [9] (Vinutha &
    Sastry, PRE 99, 012123 (2019)) on the force-free frames of frictionless runs, with infinite
    and with finite friction (pseudo_mu = inf, 1): analysed as frictional, so x = Z_mu =
    Z_NR - n_m with the frictional isostatic line 3.

    Parameters
    ----------
    mu_a : float
        Friction coefficient of the frictionless panels (0).
    mu_b : float
        Friction coefficient of panel (b).

    Returns
    -------
    list of dict
        One dict per panel: letter, title, x variable ``by``, isostatic ``z_iso``, selection.
    """
    return [
        dict(letter="a", title=f"frictionless, mu = {mu_a:g}", by="Z_NR", z_iso=4.0,
             cond={"mu": mu_a, "analysis_mode": "standard"}),
        dict(letter="b", title=f"frictional, mu = {mu_b:g}", by="Z_mu", z_iso=3.0,
             cond={"mu": mu_b, "analysis_mode": "standard"}),
        dict(letter="c", title="pseudo-frictional, ref. [9] (infinite friction)", by="Z_mu",
             z_iso=3.0, cond={"analysis_mode": PSEUDO_MODE, "pseudo_mu": float("inf")}),
        dict(letter="d", title="pseudo-frictional, finite friction mu = 1", by="Z_mu",
             z_iso=3.0, cond={"analysis_mode": PSEUDO_MODE, "pseudo_mu": 1.0}),
    ]  # fmt: skip


def pseudo_variant(sub: pd.DataFrame, contact_gap: float | None = None,
                   rule: str | None = None) -> pd.DataFrame:
    """One pseudo-frictional variant of ``sub`` (aggregated or per-frame rows): the contact
    gap ``contact_gap`` (default: the campaign default if present, else the smallest) and the
    force solution ``rule`` (default: the default rule if present, else the first). Standard
    rows pass through.

    Parameters
    ----------
    sub : pandas.DataFrame
        Aggregated or per-frame rows.
    contact_gap : float, optional
        The contact gap of the variant.
    rule : str, optional
        The force rule of the variant.

    Returns
    -------
    pandas.DataFrame
        The rows of that variant and the standard rows.
    """

    if sub.empty or "contact_gap" not in sub.columns:
        return sub
    pseudo = (sub["analysis_mode"] == PSEUDO_MODE).to_numpy()
    if not pseudo.any():
        return sub
    gaps = pd.to_numeric(sub["contact_gap"], errors="coerce").to_numpy(float)
    keep = ~pseudo
    if contact_gap is None:
        present = np.unique(gaps[pseudo & np.isfinite(gaps)])
        if present.size == 0:
            contact_gap = math.nan
        elif np.isclose(present, DEFAULT_CONTACT_GAP).any():
            contact_gap = DEFAULT_CONTACT_GAP
        else:
            contact_gap = float(present.min())
    same = (np.isnan(gaps) if math.isnan(contact_gap)
            else np.isclose(gaps, contact_gap, rtol=1e-9, atol=0.0))
    rules = sub["pseudo_rule"].astype(str).to_numpy()
    if rule is None:
        present = sorted(set(rules[pseudo]))
        rule = DEFAULT_PSEUDO_RULE if DEFAULT_PSEUDO_RULE in present else present[0]
    keep |= pseudo & same & (rules == rule)
    out = sub.loc[keep]
    out.attrs = dict(sub.attrs)
    return out


def _panel_frames(frames: pd.DataFrame, panel: dict, protocol: str | None,
                  epsilon: float | None, contact_gap: float | None,
                  rule: str | None) -> pd.DataFrame:
    """The per-frame rows a Fig. 6 panel draws (the same selection as its binned curves)."""
    cond = {"protocol": protocol, "epsilon": epsilon, **panel["cond"]}
    sub = select(frames, **cond)
    return pseudo_variant(si_epsilon(sub, epsilon), contact_gap, rule)


def fig6_selection(frames: pd.DataFrame, mu_a: float = 0.0, mu_b: float = 1.0,
                   protocol: str | None = "quasistatic", epsilon: float | None = None,
                   contact_gap: float | None = None, rule: str | None = None
                   ) -> list[tuple[dict, pd.DataFrame]]:
    """``(panel, per-frame rows)`` of each Fig. 6 panel (``fig6_panels``): what the
    figure draws and what ``benchmarks/qs_jump.py`` counts.

    Parameters
    ----------
    frames : pandas.DataFrame
        The per-frame table.
    mu_a : float
        Friction coefficient of the frictionless panels.
    mu_b : float
        Friction coefficient of panel (b).
    protocol : str or None
        Only this protocol (None: all).
    epsilon : float, optional
        Only this mobilization threshold.
    contact_gap : float, optional
        The pseudo-frictional variant's contact gap.
    rule : str, optional
        The pseudo-frictional variant's force rule.

    Returns
    -------
    list of tuple of (dict, pandas.DataFrame)
        Panel and its rows.
    """
    check_frames(frames)
    frames = with_modes(frames)
    return [(panel, _panel_frames(frames, panel, protocol, epsilon, contact_gap, rule))
            for panel in fig6_panels(mu_a, mu_b)]


def window_text(rows: pd.DataFrame, by: str, z_iso: float) -> str:
    """"2.8 < Z_mu < 3.2: k of m frames with redundant bonds and floppy modes at once".

    Parameters
    ----------
    rows : pandas.DataFrame
        One panel's per-frame rows.
    by : str
        The coordination column.
    z_iso : float
        Its isostatic value.

    Returns
    -------
    str
        The line.
    """
    win = maxwell_window(rows, by, z_iso, group_keys=("analysis_mode",))
    n_win = int(win["n_window"].sum()) if len(win) else 0
    lo, hi = z_iso - ISOSTATIC_HALF_WIDTH, z_iso + ISOSTATIC_HALF_WIDTH
    head = f"{lo:g} < {BY_LABEL[by]} < {hi:g}"
    if not n_win:
        return f"{head}: no frame"
    n_both = int(win["n_both"].sum())
    below, above = int(win["n_both_below"].sum()), int(win["n_both_above"].sum())
    z = pd.to_numeric(rows[by], errors="coerce")
    in_below = int(((z > lo) & (z < z_iso)).sum())
    in_above = int(((z >= z_iso) & (z < hi)).sum())
    return (f"{head}: {n_both} of {n_win} frames have redundant bonds and floppy modes\n"
            f"at once ({below} of {in_below} frames below {z_iso:g}, {above} of {in_above} "
            "above)")


def _mobilization_text(rows: pd.DataFrame) -> str:
    """Whether panel (d) can differ from (c): how often its force solution mobilizes."""
    done = rows[truthy(rows["pseudo_force_free"])] if "pseudo_force_free" in rows else rows
    if done.empty:
        return "(d) = (c) up to the rattler rule: no frame analysed"
    rule = ", ".join(sorted(set(done["pseudo_rule"].astype(str)))) or "-"
    n_bal = int(truthy(done["pseudo_balanced"]).sum()) if "pseudo_balanced" in done else 0
    n_mob = int((pd.to_numeric(done["n_m"], errors="coerce") > 0).sum())
    return (f"differs from (c) by the angle rattler rule and by the contacts its force\n"
            f"solution ({rule}) mobilizes: n_m > 0 in {n_mob} of {len(done)} frames "
            f"(balanced at mu = 1: {n_bal})")


#: y range of the zoom on the frames near isostaticity (redundant fraction and floppy modes
#: per non-rattler there are a few per cent)
ZOOM_Y = (-0.003, 0.08)


def _zoom_inset(ax, z_iso: float, rows: pd.DataFrame, by: str):
    """An inset of ``ax`` on the window of ``window_text`` around ``z_iso``, in the corner
    that hides the fewest of the frames ``rows`` drawn under it."""
    x = pd.to_numeric(rows[by], errors="coerce").to_numpy(float) if len(rows) else []
    ys = [pd.to_numeric(rows[q], errors="coerce").to_numpy(float) for q, _, _ in _FIG6_Q]
    xs = np.concatenate([x] * len(ys)) if len(rows) else np.zeros(0)
    ax.autoscale_view()
    inset = ax.inset_axes(emptiest_corner(ax, xs, np.concatenate(ys) if len(rows)
                                          else np.zeros(0)))
    inset.set_xlim(z_iso - ISOSTATIC_HALF_WIDTH, z_iso + ISOSTATIC_HALF_WIDTH)
    inset.set_ylim(*ZOOM_Y)
    inset.axvline(z_iso, color="0.5", ls=":", lw=1)
    inset.tick_params(labelsize=6.5)
    inset.set_title("frames near isostaticity", fontsize=6.5)
    inset.set_gid("zoom")
    return inset


def _frame_points(ax, rows: pd.DataFrame, by: str, color: str, label: str,
                  tag: str = "") -> None:
    """Every frame's redundant fraction (dots) and floppy modes per non-rattler (open squares);
    frames with both at once ringed in black. ``tag`` prefixes the artists' gids."""
    x = pd.to_numeric(rows[by], errors="coerce").to_numpy(float)
    both = ((pd.to_numeric(rows["n_redundant"], errors="coerce") > 0)
            & (pd.to_numeric(rows["n_floppy"], errors="coerce") > 0)).to_numpy()
    for q, marker, _ in _FIG6_Q:
        y = pd.to_numeric(rows[q], errors="coerce").to_numpy(float)
        ok = np.isfinite(x) & np.isfinite(y)
        ax.scatter(x[ok], y[ok], s=7, marker=marker, alpha=0.35, lw=0.6,
                   facecolors=color if q == "redundant_fraction" else "none", edgecolors=color,
                   zorder=1, gid=f"{tag}frames|{q}|{label}")
        hit = ok & both
        if hit.any():
            ax.scatter(x[hit], y[hit], s=16, marker=marker, facecolors="none",
                       edgecolors="black", lw=0.6, zorder=2, gid=f"{tag}both|{q}|{label}")


def fig6(
    agg: pd.DataFrame,
    stem: str | Path,
    *,
    frames: pd.DataFrame | None = None,
    mu_a: float = 0.0,
    mu_b: float = 1.0,
    protocol: str | None = "quasistatic",
    epsilon: float | None = None,
    contact_gap: float | None = None,
    rule: str | None = None,
):
    """Redundant-contact fraction and floppy modes per non-rattler, the four panels of SI
    Fig. 6 (see ``fig6_panels``): each against the coordination number that matches its
    isostatic line. ``protocol`` (default quasi-static; ``None`` = every protocol, each curve
    labelled by its rate) keeps finite-rate and quasi-static data apart. Panels (c), (d) show
    one pseudo-frictional variant (``pseudo_variant``: ``contact_gap``, ``rule``).

    With ``frames`` (the per-frame table) every frame is drawn as a faint point under the bin
    means, frames with redundant bonds and floppy modes at once are ringed, and each panel
    counts them within 0.2 of its isostatic point (``window_text``).

    Parameters
    ----------
    agg : pandas.DataFrame
        The aggregated (binned) table of ``jamflow aggregate``.
    stem : str or Path
        Output path without suffix: ``<stem>.png`` and ``<stem>.pdf`` are written.
    frames : pandas.DataFrame, optional
        The per-frame table, for the faint per-frame points.
    mu_a : float
        Friction coefficient of the frictionless panels.
    mu_b : float
        Friction coefficient of panel (b).
    protocol : str or None
        Only this protocol (None: all).
    epsilon : float, optional
        Only this mobilization threshold.
    contact_gap : float, optional
        The pseudo-frictional variant's contact gap.
    rule : str, optional
        The pseudo-frictional variant's force rule.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (also saved).
    """
    agg = check_aggregate(agg)
    selected = None
    if frames is not None:
        selected = dict((p["letter"], rows) for p, rows in fig6_selection(
            frames, mu_a, mu_b, protocol, epsilon, contact_gap, rule))
    fig = new_figure(12.5, 10.5)
    axes = fig.subplots(2, 2).ravel()
    for ax, panel in zip(axes, fig6_panels(mu_a, mu_b), strict=True):
        by, z_iso = panel["by"], panel["z_iso"]
        cond = {"protocol": protocol, "epsilon": epsilon, **panel["cond"]}
        sub = select(agg, by=by, quantity=[q for q, _, _ in _FIG6_Q], **cond)
        sub = pseudo_variant(si_epsilon(sub, epsilon), contact_gap, rule)
        ax.set_xlabel(BY_LABEL[by])
        ax.set_ylabel("redundant fraction; floppy modes per non-rattler")
        title = f"({panel['letter']}) {panel['title']}"
        if sub.empty:
            if panel["cond"]["analysis_mode"] == PSEUDO_MODE:
                why = (f"no pseudo-frictional rows\n(analysis_mode = {PSEUDO_MODE},\n"
                       f"pseudo_mu = {panel['cond']['pseudo_mu']:g}) in the aggregate")
                if protocol:
                    why += f"\nfor protocol {protocol}"
            else:
                why = _selection_text(by=by, **cond)
            empty_panel(ax, why)
            ax.set_title(title, fontsize=8.5, loc="left")
            continue
        keys, labels, parts = _groups(sub)
        lines = [caption(sub)]
        if panel["cond"]["analysis_mode"] == PSEUDO_MODE:
            gaps = sorted({float(g) for g in sub["contact_gap"] if np.isfinite(g)})
            gap_text = ", ".join(f"{g:g}" for g in gaps) if gaps else "listed contacts"
            lines.append(f"force-free frames (P < {FINITE_FORCE:g}); contacts by gap < "
                         f"{gap_text} sigma")
        if selected is not None:
            rows = selected[panel["letter"]]
            fkeys, flabels, fparts = _groups(rows) if len(rows) else ([], [], [])
            for key, label, g in zip(fkeys, flabels, fparts, strict=True):
                _frame_points(ax, g, by, set_color(key[0]), label)
            zoom = _zoom_inset(ax, z_iso, rows, by)
            for key, label, g in zip(fkeys, flabels, fparts, strict=True):
                _frame_points(zoom, g, by, set_color(key[0]), label, tag="zoom|")
            lines.append(window_text(rows, by, z_iso))
            absent = sorted(set(rows["set"].astype(str)) - set(sub["set"].astype(str)))
            if absent:
                counts = rows["set"].astype(str).value_counts()
                lines.append("in no bin (no frame with " + BY_LABEL[by] + "): " + ", ".join(
                    f"set {name} ({counts[name]} frames)" for name in absent))
            if panel["letter"] == "d":
                lines.append("(d) " + _mobilization_text(rows))
        for key, label, g in zip(keys, labels, parts, strict=True):
            for q, marker, ls in _FIG6_Q:
                gq = g[g["quantity"] == q]
                if gq.empty:
                    continue
                name = ("redundant" if q == "redundant_fraction"
                        else "floppy per non-rattler")
                plot_binned(ax, gq, f"{name}, {label}", gid=f"{q}|{label}",
                            color=set_color(key[0]), marker=marker, ls=ls,
                            mfc="none" if q == "floppy_per_particle" else None, zorder=3)
        _zline(ax, z_iso, f"isostatic {BY_LABEL[by]} = {z_iso:g}")
        n_entries = sum(len(g["quantity"].unique()) for g in parts)
        if n_entries > 4 or selected is not None:  # legend below the panel, never over data
            ax.legend(fontsize=6.5, frameon=False, ncols=2, loc="upper center",
                      bbox_to_anchor=(0.5, -0.14))  # fmt: skip
        else:
            ax.legend(fontsize=7, frameon=False)
        ax.set_title(f"{title}\n" + "\n".join(lines), fontsize=8, loc="left")
    fig.suptitle(
        "Fig. 6: redundant contacts and floppy modes under shear"
        f" ({'all protocols' if protocol is None else protocol.replace('_', '-')}; "
        "open markers: bins from a single seed, no error bar"
        + ("; faint points: frames, ringed: redundant and floppy at once"
           if frames is not None else "") + ")",
        fontsize=10,
    )
    return save(fig, stem)


#: Frames of fig6_strain's running mean (centred window over the strain steps).
RUNNING_FRAMES = 5


def running_mean(rows: pd.DataFrame, column: str) -> tuple[np.ndarray, np.ndarray]:
    """``(strain, mean)``: ``column`` averaged over the seeds at each strain, then over a
    centred window of :data:`RUNNING_FRAMES` strains (fewer at the ends; NaN frames skipped).

    Parameters
    ----------
    rows : pandas.DataFrame
        Per-frame rows (columns ``seed strain`` and ``column``).
    column : str
        The column averaged.

    Returns
    -------
    strain : (S,) float
        The strains.
    mean : (S,) float
        The running mean.
    """
    if rows.empty:
        return np.zeros(0), np.zeros(0)
    per_strain = (rows.assign(_v=pd.to_numeric(rows[column], errors="coerce"))
                  .groupby("strain")["_v"].mean().sort_index())
    smooth = per_strain.rolling(RUNNING_FRAMES, center=True, min_periods=1).mean()
    return smooth.index.to_numpy(float), smooth.to_numpy(float)


def _phi_label(rows: pd.DataFrame, set_name: str) -> str:
    phi = rows["phi"].dropna().unique() if "phi" in rows.columns else []
    return f"set {set_name}" + (f", phi = {float(phi[0]):g}" if len(phi) == 1 else "")


def fig6_strain(frames: pd.DataFrame, stem: str | Path, *, mu: float = 0.0,
                contact_gap: float | None = None, rule: str | None = None):
    """The frictionless quasi-static runs against strain, one column per set (phi): the
    pseudo-frictional Z_mu (top; line at 3) and P_inf (middle) of the force-free frames, for
    pseudo_mu = inf and 1, and the real pressure P of every frame (bottom, log axis; line at
    the finite-force threshold 1e-7, below which a frame is a pseudo-frictional input). One
    Thin lines are the seeds; the bold line is their mean at each strain, smoothed over
    ``RUNNING_FRAMES`` (5) frames, so the trend shows apart from the frame-to-frame swings.

    Parameters
    ----------
    frames : pandas.DataFrame
        The per-frame table.
    stem : str or Path
        Output path without suffix: ``<stem>.png`` and ``<stem>.pdf`` are written.
    mu : float
        Friction coefficient of the runs (0).
    contact_gap : float, optional
        The pseudo-frictional variant's contact gap.
    rule : str, optional
        The pseudo-frictional variant's force rule.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (also saved).
    """
    check_frames(frames, ("pressure",))
    frames = with_modes(frames)
    runs = select(frames, protocol="quasistatic", mu=mu)
    sets = sorted(runs["set"].astype(str).unique(),
                  key=lambda s: (-float(runs.loc[runs["set"] == s, "phi"].iloc[0])
                                 if "phi" in runs.columns else 0.0, s))
    ncol = max(1, len(sets))
    fig = new_figure(3.6 * ncol + 0.6, 8.4)
    axes = np.asarray(fig.subplots(3, ncol, squeeze=False, sharex=True))
    if not sets:
        for ax in axes.ravel():
            empty_panel(ax, f"no quasi-static rows with mu = {mu:g}")
        return save(fig, stem)
    styles = {math.inf: dict(color="tab:blue", ls="-"), 1.0: dict(color="tab:red", ls="--")}
    floor = 1e-12  # P <= 0 (no contact left) drawn at the floor of the log axis
    for col, name in enumerate(sets):
        rows = runs[runs["set"].astype(str) == name]
        pseudo = pseudo_variant(rows[rows["analysis_mode"] == PSEUDO_MODE], contact_gap, rule)
        std = rows[rows["analysis_mode"] == "standard"]
        if std.empty:  # every row carries the frame's own P: take one analysis's rows
            std = pseudo.drop_duplicates(["seed", "frame"])
        ax_z, ax_p, ax_f = axes[:, col]
        for pm, style in styles.items():
            part = select(pseudo, pseudo_mu=pm)
            for ax, q in ((ax_z, "Z_mu"), (ax_p, "P_inf")):
                for seed, g in part.groupby("seed", sort=True):
                    g = g.sort_values("strain")
                    ax.plot(g["strain"], g[q], lw=0.6, alpha=0.35,
                            gid=f"{q}|{name}|{pm:g}|{seed}", **style)
                x, y = running_mean(part, q)
                ax.plot(x, y, lw=2.0, label=f"pseudo mu = {pm:g}: mean of seeds, "
                        f"{RUNNING_FRAMES} frames", gid=f"{q}|{name}|{pm:g}|mean", **style)
        for seed, g in std.groupby("seed", sort=True):
            g = g.sort_values("strain")
            p = pd.to_numeric(g["pressure"], errors="coerce").to_numpy(float)
            ax_f.plot(g["strain"], np.maximum(p, floor), lw=0.9, color="0.25", alpha=0.8,
                      gid=f"pressure|{name}|{seed}")
        ax_z.axhline(3.0, color="0.5", ls=":", lw=1)
        ax_f.axhline(FINITE_FORCE, color="0.5", ls=":", lw=1)
        ax_f.set_yscale("log")
        n_free = int((pd.to_numeric(std["pressure"], errors="coerce") < FINITE_FORCE).sum())
        gaps = sorted({float(g) for g in pseudo["contact_gap"] if np.isfinite(g)})
        gap_text = ", ".join(f"{g:g}" for g in gaps) if gaps else "listed contacts"
        # the header names the rows drawn above (the pseudo-frictional ones, at their epsilon)
        ax_z.set_title(f"{_phi_label(rows, name)}\n{caption(pseudo if len(pseudo) else rows)}\n"
                       f"{n_free} of {len(std)} frames force-free; gap < {gap_text} sigma",
                       fontsize=8, loc="left")
        ax_f.set_xlabel(r"strain $\gamma$")
        if col == 0:
            ax_z.set_ylabel(r"pseudo-frictional $Z_\mu$")
            ax_p.set_ylabel(r"pseudo-frictional $P_\infty$")
            ax_f.set_ylabel(f"frictionless P (floor {floor:g})")
        if ax_z.get_legend_handles_labels()[0] and not any(a.get_legend() for a in axes[0]):
            ax_z.legend(fontsize=7, frameon=False)
        ax_p.set_ylim(-0.03, 1.03)
    fig.suptitle("Fig. 6, against strain: frictionless quasi-static shear, its force-free "
                 "frames analysed as frictional (ref. [9]); thin lines: seeds, bold: their "
                 "running mean", fontsize=10)
    return save(fig, stem)
