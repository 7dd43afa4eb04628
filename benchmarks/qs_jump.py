"""The discontinuous jump of quasi-static runs, per seed, from a per-frame table.

    python benchmarks/qs_jump.py results/aggregate/frames.csv [--set II] [--epsilon 1e-12]
        [--seed 1]

For every quasi-static run: the last frame before gamma_c (P < 1e-7) and the first after it,
their P, P_inf and Z_mu, whether every frame below gamma_c has P < 1e-7 and P_inf = 0 (and the
largest P and P_inf there), the smallest P after gamma_c and the fraction of frames after it
with P_inf > 0, how many frames are not force-balanced, and the relaxation steps (the largest,
and at gamma_c). Then per set: distinct frames, unbalanced ones, the largest residuals, and the
median, largest and total relaxation steps of the strained frames. Last, the jamming signature of
SI Fig. 6 per set and analysis (standard or pseudo-frictional): how many quasi-static frames
carry finite forces (P >= 1e-7), how many force-free frames keep non-rattlers, floppy modes,
redundant bonds or a spanning rigid cluster, and how many force-bearing frames keep floppy
modes.

Then SI Fig. 6's claim (section VII), per panel of the figure and with the figure's selection
(``jamflow.figures.fig6.fig6_selection``): of the frames near isostaticity (2.8 < Z_mu < 3.2;
3.8 < Z_NR < 4.2 for the frictionless panel a), the fraction that have redundant bonds and
floppy modes at once (``jamflow.campaign.aggregate.maxwell_window``): about 0 for (a) and (b) and
not 0 for (c) and (d), says the SI. Last, the pseudo-frictional analyses per set, friction and
contact gap: frames analysed (force-free) and left out (finite forces), the means of Z, Z_NR, n_m
and Z_mu, the frames a balanced network exists for, the same window, and how many seeds have a
frame with Z_mu < 2.9 followed later in strain by one with Z_mu > 3.1. And the mobilization at
each epsilon analysed: over the force-bearing frames of each set, the mean n_m (and its
range), the mean Z_mu and the range of Z_NR; over every frame, the gap in Z_mu around 3
(Fig. 4). ``--seed`` keeps one seed (e.g. Fig. 5's sample).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
import pandas as pd

from jamflow.campaign.aggregate import pseudo_frictional_summary

P_FINITE = 1e-7


def jump_rows(frames: pd.DataFrame) -> list[dict]:
    """One dict per (set, seed, epsilon) quasi-static run (standard analysis rows); see the
    module docstring."""
    out = []
    qs = frames[frames.protocol == "quasistatic"]
    if "analysis_mode" in qs.columns:  # the jump is the runs' own: their standard analysis
        qs = qs[qs.analysis_mode.fillna("standard").isin(("standard", ""))]
    for (set_name, eps, seed), run in qs.groupby(["set", "epsilon", "seed"]):
        run = run.sort_values("strain")
        finite = run.index[run.pressure >= P_FINITE]
        first = run.loc[finite[0]] if len(finite) else None
        below = run[run.strain < first.strain] if first is not None else run
        last_below = below.iloc[-1] if len(below) else None
        after = run[run.strain >= first.strain] if first is not None else run.iloc[:0]
        out.append({
            "set": set_name, "epsilon": eps, "seed": seed, "frames": len(run),
            "unbalanced": int((~run.force_balanced.astype(bool)).sum()),
            "gamma_below": None if last_below is None else last_below.strain,
            "P_below": None if last_below is None else last_below.pressure,
            "P_inf_below": None if last_below is None else last_below.P_inf,
            "gamma_c": None if first is None else first.strain,
            "P_c": None if first is None else first.pressure,
            "P_inf_c": None if first is None else first.P_inf,
            "Z_mu_c": None if first is None else first.Z_mu,
            "below_all_unjammed": bool(((below.pressure < P_FINITE) & (below.P_inf == 0)).all()),
            "P_max_below": below.pressure.max() if len(below) else None,
            "P_inf_max_below": below.P_inf.max() if len(below) else None,
            "P_min_after": None if first is None else after.pressure.min(),
            "spanning_after": None if first is None else (after.P_inf > 0).mean(),
            "max_relax_steps": int(run.relax_steps.max()),
            "relax_steps_c": None if first is None else int(first.relax_steps),
        })
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("frames", help="per-frame table (e.g. results/aggregate/frames.csv)")
    ap.add_argument("--set", dest="set_name", default=None, help="only this set")
    ap.add_argument("--epsilon", type=float, default=None, help="only this epsilon")
    ap.add_argument("--seed", type=int, default=None, help="only this seed")
    args = ap.parse_args(argv)
    frames = pd.read_csv(args.frames)
    if args.set_name:
        frames = frames[frames.set == args.set_name]
    if args.seed is not None:
        frames = frames[frames.seed == args.seed]
    if args.epsilon is not None:
        frames = frames[(frames.epsilon - args.epsilon).abs() <= 1e-3 * args.epsilon]
    rows = jump_rows(frames)
    if not rows:
        print("no quasi-static frames", file=sys.stderr)
        return 1
    print(pd.DataFrame(rows).to_string(index=False, float_format=lambda v: f"{v:.3g}"))
    print()
    print(summary(frames).to_string(float_format=lambda v: f"{v:.3g}"))
    print()
    print(signature(frames).to_string())
    print()
    print(mobilization(frames).to_string(float_format=lambda v: f"{v:.3g}"))
    if "analysis_mode" in frames.columns and (frames.mu == 0).any():
        pd.set_option("display.width", 200)
        print()
        print("SI Fig. 6: frames near isostaticity with redundant bonds and floppy modes at once")
        print(fig6_windows(frames).to_string(index=False, float_format=lambda v: f"{v:.3g}"))
        gaps = pseudo_frictional_summary(frames)
        if len(gaps):
            print()
            print("pseudo-frictional analyses by set, friction and contact gap")
            print(gaps.to_string(index=False, float_format=lambda v: f"{v:.3g}"))
    return 0


def mobilization(frames: pd.DataFrame) -> pd.DataFrame:
    """Per (set, epsilon), standard analysis: n_m and Z_mu over the force-bearing quasi-static
    frames (P >= 1e-7); Z_NR over them; and of every frame, how many have Z_mu below 3 (their
    largest), the smallest Z_mu above 3, and how many have none (no non-rattler)."""
    qs = frames[frames.protocol == "quasistatic"]
    if "analysis_mode" in qs.columns:
        qs = qs[qs.analysis_mode == "standard"]
    jam = qs[qs.pressure >= P_FINITE]
    by, every = jam.groupby(["set", "epsilon"]), qs.groupby(["set", "epsilon"])
    return pd.DataFrame({"jammed_frames": by.size(), "n_m_mean": by.n_m.mean(),
                         "n_m_min": by.n_m.min(), "n_m_max": by.n_m.max(),
                         "Z_mu_mean": by.Z_mu.mean(), "Z_NR_min": by.Z_NR.min(),
                         "Z_NR_max": by.Z_NR.max(),
                         "frames_Z_mu_below_3": every.Z_mu.apply(lambda z: int((z < 3).sum())),
                         "max_Z_mu_below_3": every.Z_mu.apply(lambda z: z[z < 3].max()),
                         "min_Z_mu_above_3": every.Z_mu.apply(lambda z: z[z > 3].min()),
                         "frames_Z_mu_nan": every.Z_mu.apply(lambda z: int(z.isna().sum()))})


def fig6_windows(frames: pd.DataFrame) -> pd.DataFrame:
    """Per Fig. 6 panel and curve (set, contact gap): the isostatic window of
    :func:`jamflow.campaign.aggregate.maxwell_window` over the rows the figure draws."""
    from jamflow.campaign.aggregate import maxwell_window
    from jamflow.figures.fig6 import fig6_selection

    out = []
    for panel, rows in fig6_selection(frames):
        if rows.empty:
            continue
        win = maxwell_window(rows, panel["by"], panel["z_iso"],
                             group_keys=("set", "contact_gap", "pseudo_rule"))
        counts = ["n_window", "n_below", "n_above", "n_both", "n_both_below", "n_both_above"]
        total = {c: int(win[c].sum()) for c in counts}
        total.update(set="all", contact_gap=win.contact_gap.iloc[0] if len(win) else np.nan,
                     pseudo_rule="", n_seeds=int(rows["seed"].nunique()),
                     fraction=total["n_both"] / total["n_window"] if total["n_window"]
                     else np.nan)
        win = pd.concat([win, pd.DataFrame([total])], ignore_index=True)
        win.insert(0, "panel", panel["letter"])
        win.insert(1, "by", f"{panel['z_iso'] - 0.2:g} < {panel['by']} < "
                            f"{panel['z_iso'] + 0.2:g}")
        out.append(win)
    return pd.concat(out, ignore_index=True) if out else pd.DataFrame()


def signature(frames: pd.DataFrame) -> pd.DataFrame:
    """Per (set, analysis_mode, pseudo_mu, epsilon): the SI's jamming signature (Fig. 6) in
    counts of quasi-static frames. Jammed means finite forces, P >= 1e-7."""
    qs = frames[frames.protocol == "quasistatic"].copy()
    for col, default in (("analysis_mode", "standard"), ("pseudo_mu", float("nan"))):
        if col not in qs.columns:
            qs[col] = default
    qs["pseudo_mu"] = qs["pseudo_mu"].fillna(0.0)  # standard rows: a key groupby keeps
    jammed = qs.pressure >= P_FINITE
    qs["jammed"] = jammed
    qs["unjammed_nonrattlers"] = ~jammed & (qs.n_nonrattlers > 0)
    qs["unjammed_floppy"] = ~jammed & (qs.n_floppy > 0)
    qs["unjammed_redundant"] = ~jammed & (qs.n_redundant > 0)
    qs["unjammed_spanning"] = ~jammed & (qs.P_inf > 0)
    qs["jammed_floppy"] = jammed & (qs.n_floppy > 0)
    keys = ["set", "analysis_mode", "pseudo_mu", "epsilon"]
    cols = ["jammed", "unjammed_nonrattlers", "unjammed_floppy", "unjammed_redundant",
            "unjammed_spanning", "jammed_floppy"]
    out = qs.groupby(keys)[cols].sum().astype(int)
    out.insert(0, "frames", qs.groupby(keys).size())
    return out


def summary(frames: pd.DataFrame) -> pd.DataFrame:
    """Per set: force balance and relaxation steps over the distinct quasi-static frames."""
    qs = frames[frames.protocol == "quasistatic"].drop_duplicates(["set", "seed", "frame"])
    strained = qs[qs.strain > 0]
    return pd.DataFrame({
        "frames": qs.groupby("set").size(),
        "unbalanced": (~qs.force_balanced.astype(bool)).groupby(qs["set"]).sum(),
        "max_fmax": qs.groupby("set").fmax_contacts.max(),
        "max_tmax": qs.groupby("set").tmax_contacts.max(),
        "median_relax_steps": strained.groupby("set").relax_steps.median(),
        "max_relax_steps": strained.groupby("set").relax_steps.max(),
        "total_relax_steps": strained.groupby("set").relax_steps.sum(),
    })


if __name__ == "__main__":
    sys.exit(main())
