"""Campaign figure beyond the SI: relaxation steps and time per quasi-static strain step.

Vinutha, Ramola, Chakraborty & Sastry (2019), "Timescale divergence at the shear jamming
transition", report that the time a quasi-statically sheared packing needs to relax after a
strain step grows on both sides of the shear jamming strain gamma_c. jamflow records, for every
quasi-static frame, the relaxation steps (``relax_steps``) and the relaxation time in time
units (``relax_time``); this figure draws them against strain, one curve per run.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from jamflow.campaign.aggregate import unbalanced_mask, with_modes
from jamflow.figures._common import (
    RUN_KEY,
    check_frames,
    empty_panel,
    new_figure,
    same_value,
    save,
    set_color,
)

CITATION = (
    "cf. Vinutha, Ramola, Chakraborty & Sastry (2019), "
    '"Timescale divergence at the shear jamming transition"'
)
RELAX_COLUMNS = (("relax_steps", "relaxation steps per strain step"),
                 ("relax_time", "relaxation time per strain step (time units)"))  # fmt: skip


def one_row_per_frame(frames: pd.DataFrame) -> pd.DataFrame:
    """The standard-analysis rows of the quasi-static strain steps, one per (run, frame).

    A run analysed at several epsilon repeats every frame; relaxation numbers come from the
    simulation and are equal across epsilon, so the first epsilon's rows are kept. Frame 0 is
    the relaxed prepared packing, not the relaxation after a strain step, and is left out.

    Parameters
    ----------
    frames : pandas.DataFrame
        The per-frame table.

    Returns
    -------
    pandas.DataFrame
        The rows kept.
    """
    df = with_modes(frames)
    df = df[(df["protocol"].astype(str) == "quasistatic") & (df["analysis_mode"] == "standard")
            & (df["frame"] != 0)]  # fmt: skip
    out = df.drop_duplicates(subset=[*RUN_KEY, "frame"], keep="first")
    return out.sort_values([*RUN_KEY, "strain"])


def relaxation(frames: pd.DataFrame, stem: str | Path, *, log: bool = True):
    """Relaxation steps (left column) and time (right column) per quasi-static strain step
    against strain (frame 0, the relaxed prepared packing, left out): one row of panels per
    set, one line per seed in the set's colour (gid ``"<column>|<set> seed <seed>"``), so that
    no set's runs hide another's. Frames flagged ``force_balanced = False`` are red crosses
    (gid ``"<column>|unbalanced"``): their relaxation did not reach the tolerance. A panel
    whose column is absent says so.

    Parameters
    ----------
    frames : pandas.DataFrame
        The per-frame table.
    stem : str or Path
        Output path without suffix: ``<stem>.png`` and ``<stem>.pdf`` are written.
    log : bool
        Log y axes.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (also saved).
    """
    check_frames(frames)
    df = one_row_per_frame(frames)
    sets = sorted(map(str, df["set"].unique())) if not df.empty else []
    nrows = max(1, len(sets))
    fig = new_figure(11.0, 1.0 + 2.3 * nrows)
    axes = np.asarray(fig.subplots(nrows, 2, squeeze=False, sharex=True))
    styles = ("-", "--", ":", "-.")
    for row, ax_pair in enumerate(axes):
        name = sets[row] if sets else None
        rows = df[df["set"].astype(str) == name] if name is not None else df
        for ax, (col, label) in zip(ax_pair, RELAX_COLUMNS, strict=True):
            ax.set_ylabel(label.replace(" per strain step", "\nper strain step"), fontsize=8)
            if row == nrows - 1:
                ax.set_xlabel(r"strain $\gamma$")
            if rows.empty:
                empty_panel(ax, "no quasi-static frames in the table")
                continue
            if col not in rows.columns or rows[col].isna().all():
                empty_panel(ax, f"the per-frame table has no {col!r} values")
                continue
            for k, (key, g) in enumerate(rows.groupby(list(RUN_KEY), sort=True)):
                seed = int(key[3])
                y = pd.to_numeric(g[col], errors="coerce").to_numpy(float)
                run_name = f"{name} seed {seed}"
                ax.plot(g["strain"], np.where(y > 0, y, np.nan) if log else y, marker=".",
                        ms=3, lw=0.9, ls=styles[k % len(styles)], label=f"seed {seed}",
                        gid=f"{col}|{run_name}", color=set_color(name))
            bad = unbalanced_mask(rows)
            if bad.any():
                ax.plot(rows.loc[bad, "strain"],
                        pd.to_numeric(rows.loc[bad, col], errors="coerce"), "x",
                        color="tab:red", ms=6, gid=f"{col}|unbalanced",
                        label=f"not force balanced ({int(bad.sum())})")
            if log and (pd.to_numeric(rows[col], errors="coerce") > 0).any():
                ax.set_yscale("log")
            if col == RELAX_COLUMNS[0][0]:
                ax.legend(fontsize=6.5, frameon=False, ncols=2, loc="upper right")
                n = int(rows["N"].iloc[0])
                ax.set_title(f"set {name} (N = {n})", fontsize=8.5, loc="left")
    n_runs = 0 if df.empty else df.groupby(list(RUN_KEY)).ngroups
    ns = ", ".join(str(int(n)) for n in sorted(df["N"].unique())) if not df.empty else "-"
    fig.suptitle(
        "Relaxation per quasi-static strain step (beyond the SI; frame 0 left out)\n"
        f"set {', '.join(sets) or '-'} | N = {ns} | {n_runs} run{'s' * (n_runs != 1)} | "
        f"{CITATION}",
        fontsize=9,
    )
    return save(fig, stem)


def relaxation_panel(ax, run_frames: pd.DataFrame) -> None:
    """The diagnostics panel: relaxation steps of one run against strain (log axis), the
    unbalanced frames crossed. Finite-rate runs and tables without the column say so.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The panel.
    run_frames : pandas.DataFrame
        Per-frame rows of one run.
    """
    ax.set_ylabel("relaxation steps")
    if run_frames.empty:
        empty_panel(ax, "no frames in the table")
        return
    if str(run_frames["protocol"].iloc[0]) != "quasistatic":
        empty_panel(ax, "finite-rate run: no relaxation steps")
        return
    if "relax_steps" not in run_frames.columns:
        empty_panel(ax, "the per-frame table has no 'relax_steps' column")
        return
    eps0 = sorted(run_frames["epsilon"].unique(), reverse=True)[0]
    g = run_frames[same_value(run_frames["epsilon"], eps0) & (run_frames["frame"] != 0)]
    g = g.sort_values("strain")  # frame 0 (the prepared packing) is no strain step
    y = pd.to_numeric(g["relax_steps"], errors="coerce").to_numpy(float)
    ax.plot(g["strain"], np.where(y > 0, y, np.nan), color="tab:gray", marker=".", ms=4,
            lw=1.0, label="relax_steps", gid="relax_steps")  # fmt: skip
    bad = unbalanced_mask(g)
    if bad.any():
        ax.plot(g["strain"].to_numpy()[bad], y[bad], "x", color="tab:red", ms=6,
                label=f"not force balanced ({int(bad.sum())})", gid="relax_steps|unbalanced")
    if (y > 0).any():
        ax.set_yscale("log")
    ax.legend(fontsize=7, frameon=False)
