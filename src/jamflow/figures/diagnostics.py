"""Per-run diagnostics: the per-frame numbers of one run against strain.

Five stacked panels sharing the strain axis:
1. sigma_xy and P (unconverged quasi-static frames marked with a red cross);
2. Z, Z_NR and Z_mu;
3. P_inf and the largest-cluster fraction;
4. the redundant fraction;
5. relaxation steps per strain step (quasi-static runs; frames not in force balance crossed).

The per-frame table may hold the same frames analysed at several epsilon. Stress, Z and Z_NR
do not depend on epsilon (they come from the simulation and the rattler removal), so they are
drawn once; Z_mu, P_inf, the cluster fraction and the redundant fraction are drawn per epsilon.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from jamflow.figures._common import (
    RUN_KEY,
    UNIT_STRESS,
    check_frames,
    empty_panel,
    eps_label,
    fraction_ylim,
    new_figure,
    rate_label,
    same_value,
    save,
)
from jamflow.figures.relaxation import relaxation_panel

DIAG_COLUMNS = (
    "shear_stress",
    "pressure",
    "Z",
    "Z_NR",
    "Z_mu",
    "P_inf",
    "largest_cluster_fraction",
    "redundant_fraction",
)


def runs_in(frames: pd.DataFrame) -> list[tuple]:
    """The distinct runs ``(set, protocol, rate, seed)`` in a per-frame table, sorted.

    Parameters
    ----------
    frames : pandas.DataFrame
        The per-frame table.

    Returns
    -------
    list of tuple
        The run keys.
    """
    keys = frames[list(RUN_KEY)].drop_duplicates()
    return [tuple(r) for r in keys.sort_values(list(RUN_KEY)).itertuples(index=False)]


def run_id(key: tuple) -> str:
    """A file-name-safe id of a run key, e.g. ``I_finite_rate_rate5e-06_seed3``.

    Parameters
    ----------
    key : tuple
        ``(set, protocol, rate, seed)``.

    Returns
    -------
    str
        The id.
    """
    s, protocol, rate, seed = key
    return f"{s}_{protocol}_rate{float(rate):g}_seed{int(seed)}"


def run_diagnostics(frames: pd.DataFrame, stem: str | Path, *, title: str | None = None):
    """Diagnostics of exactly one run (``frames`` holds one (set, protocol, rate, seed)).

    An empty table gives a figure that says so; a table with several runs is an error that
    lists them (split it with :func:`runs_in`).

    Parameters
    ----------
    frames : pandas.DataFrame
        The per-frame rows of one run.
    stem : str or Path
        Output path without suffix: ``<stem>.png`` and ``<stem>.pdf`` are written.
    title : str, optional
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (also saved).

    Raises
    ------
    ValueError
        If ``frames`` holds several runs.
    """
    check_frames(frames, DIAG_COLUMNS)
    fig = new_figure(6.5, 11.5)
    axes = fig.subplots(5, 1, sharex=True)
    runs = runs_in(frames)
    if len(runs) > 1:
        shown = ", ".join(run_id(k) for k in runs[:5]) + (" ..." if len(runs) > 5 else "")
        raise ValueError(
            f"per-frame table {frames.attrs.get('source', '<table>')} holds {len(runs)} runs "
            f"({shown}); run_diagnostics draws one run -- select one first"
        )
    if not runs:
        for ax in axes:
            empty_panel(ax, "no frames in the table")
        fig.suptitle(title or "run diagnostics: no frames", fontsize=10)
        return save(fig, stem)

    s, protocol, rate, seed = runs[0]
    first = frames.iloc[0]
    eps_values = sorted(frames["epsilon"].unique(), reverse=True)
    multi_eps = len(eps_values) > 1
    base = frames[same_value(frames["epsilon"], eps_values[0])].sort_values("strain")
    strain = base["strain"].to_numpy(dtype=float)

    ax = axes[0]
    # shear stress resisting the imposed shear (= -sxy of the compression-positive tensor)
    ax.plot(strain, base["shear_stress"], color="tab:blue", lw=1.2, label=r"$\sigma_{xy}$",
            gid="shear_stress")
    ax.plot(strain, base["pressure"], color="k", lw=1.2, label="$P$", gid="pressure")
    if "converged" in base.columns:
        conv = base["converged"].astype(str).str.lower().isin(("true", "1", "1.0"))
        bad = ~conv.to_numpy()
        if bad.any():
            ax.plot(
                strain[bad],
                base["pressure"].to_numpy()[bad],
                "x",
                color="tab:red",
                ms=6,
                label=f"unconverged frames ({int(bad.sum())})",
                gid="unconverged",
            )
    ax.set_ylabel(f"stress ({UNIT_STRESS})")
    ax.legend(fontsize=7, frameon=False)

    ax = axes[1]
    # Curves that often coincide (Z_NR = Z_mu without mobilized contacts, P_inf = largest
    # cluster once it percolates) are drawn wide underneath and thin on top.
    ax.plot(strain, base["Z"], color="0.3", lw=1.2, label="$Z$", gid="Z")
    ax.plot(strain, base["Z_NR"], color="tab:purple", lw=3.0, alpha=0.6, label="$Z_{NR}$",
            gid="Z_NR")  # fmt: skip
    ax.axhline(3.0, color="0.6", ls=":", lw=0.8)
    ax.set_ylabel("coordination")

    styles = ("-", "--", "-.", ":")
    for k, e in enumerate(eps_values):
        g = frames[same_value(frames["epsilon"], e)].sort_values("strain")
        ls = styles[k % len(styles)]
        tag = f", {eps_label(e)}" if multi_eps else ""
        gt = f"|{e:g}"
        axes[1].plot(
            g["strain"],
            g["Z_mu"],
            color="tab:green",
            ls=ls,
            lw=1.2,
            label=rf"$Z_\mu${tag}",
            gid="Z_mu" + gt,
        )
        axes[2].plot(
            g["strain"],
            g["P_inf"],
            color="tab:red",
            ls=ls,
            lw=3.0,
            alpha=0.6,
            label=rf"$P_\infty${tag}",
            gid="P_inf" + gt,
        )
        axes[2].plot(
            g["strain"],
            g["largest_cluster_fraction"],
            color="tab:orange",
            ls=ls,
            lw=1.0,
            marker=".",
            ms=3,
            label=f"largest cluster / N{tag}",
            gid="largest_cluster_fraction" + gt,
        )
        axes[3].plot(
            g["strain"],
            g["redundant_fraction"],
            color="tab:brown",
            ls=ls,
            lw=1.2,
            label=f"redundant / bonds{tag}",
            gid="redundant_fraction" + gt,
        )
    axes[1].legend(fontsize=7, frameon=False, ncols=2)
    axes[2].set_ylabel("fraction of particles")
    fraction_ylim(axes[2], frames[["P_inf", "largest_cluster_fraction"]].to_numpy().ravel())
    axes[2].legend(fontsize=7, frameon=False)
    axes[3].set_ylabel("redundant fraction")
    axes[3].legend(fontsize=7, frameon=False)
    relaxation_panel(axes[4], frames)
    axes[4].set_xlabel(r"strain $\gamma$")

    eps_txt = ", ".join(f"{e:g}" for e in eps_values)
    head = title or "run diagnostics"
    fig.suptitle(
        f"{head}: set {s}, {rate_label(protocol, rate)}, seed {int(seed)}\n"
        f"N = {int(first['N'])}, mu = {float(first['mu']):g}, epsilon = {eps_txt}, "
        f"{len(base)} frames",
        fontsize=9,
    )
    return save(fig, stem)
