"""How the finite-rate rigidity transition moves and sharpens with the shear rate (SI Figs. 2-3).

Reads a per-frame table of a campaign (``results/aggregate/frames.csv``, or a committed
``docs/showcase/frames.csv.gz``) and prints, per (set, rate), the curve that Figs. 2 and 3b
draw, P_inf binned by Z_mu and averaged over every frame in a bin, and three numbers read off
it (:mod:`jamflow.campaign.transition`): Z_mu where P_inf first reaches 0.2, 0.5 and 0.8, and the
width Z_mu(0.8) - Z_mu(0.2) of the rise, each with its jackknife error over seeds. Also printed: the
share of frames below Z_mu = 3 that have a spanning rigid cluster, and the mean n_m of the
sheared frames; then, per seed, the Z_mu of the first frame whose largest rigid cluster spans
(where rigidity first appears in that run, and whether that is below Z_mu = 3); then, with
``--compare FAST SLOW``, the widths and centres at two rates compared by the jackknife of their
difference over the seeds both share.

    python benchmarks/rate_dependence.py results/aggregate/frames.csv [--bin 0.05] \
        [--compare 1.6e-3 5e-5]

A rise that sharpens at lower rates shows as a width that falls with the rate by more than
three errors of the difference; "the transition occurs before Z_mu = 3" as Z_mu(0.5), and the
first spanning frame of every seed, below 3 by more than their errors.
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np
import pandas as pd

from jamflow.campaign.transition import LEVELS, compare, first_rise, jackknife, mean_and_sem

SIGMAS = 3.0  # the significance a claim needs here


def finite_rate_rows(df: pd.DataFrame) -> pd.DataFrame:
    """Finite-rate frames of the standard analysis at the SI's epsilon of each mu."""
    df = df[(df["protocol"] == "finite_rate") & (df["analysis_mode"] == "standard")]
    return df[np.isclose(df["epsilon"], np.where(df["mu"] >= 0.5, 1e-12, 1e-8))]


def _pm(v: float, e: float) -> str:
    if not math.isfinite(v):
        return "-"
    return f"{v:.3f}+-{e:.3f}" if math.isfinite(e) else f"{v:.3f}"


def print_curves(df: pd.DataFrame, width: float) -> None:
    print(f"P_inf binned by Z_mu (bins of {width}); Z(p): Z_mu where the binned mean first "
          "reaches p; +- jackknife over seeds")
    print(f"{'set':<5} {'mu':>4} {'N':>6} {'rate':>8} {'seeds':>5} {'frames':>6} "
          + " ".join(f"{'Z(' + format(lv, 'g') + ')':>14}" for lv in LEVELS)
          + f" {'width':>14} {'P_inf>0 below 3':>16} {'n_m':>6}")
    for (s, mu, n, rate), g in df.groupby(["set", "mu", "N", "rate"]):
        sheared = g[g["strain"] > 0]
        nums = jackknife(sheared, width)
        below = sheared[sheared["Z_mu"] < 3.0]
        share = (below["P_inf"] > 0).mean() if len(below) else math.nan
        cells = " ".join(f"{_pm(*nums[k]):>14}" for k in (*(f"Z{lv:g}" for lv in LEVELS),
                                                          "width"))
        print(f"{s:<5} {mu:>4g} {n:>6} {rate:>8.1e} {sheared['seed'].nunique():>5} "
              f"{len(sheared):>6} {cells} {share:>16.3f} {sheared['n_m'].mean():>6.3f}")


def print_first_rise(df: pd.DataFrame) -> None:
    print()
    print("First spanning frame per seed (P_inf > 0), in strain order: its strain and Z_mu; "
          "Z_mu max: the largest Z_mu of the run")
    for (s, mu, n, rate), g in df.groupby(["set", "mu", "N", "rate"]):
        rise = first_rise(g)
        cells = "  ".join(
            f"{int(r.seed)}: " + ("none" if not math.isfinite(r.Z_mu)
                                  else f"{r.Z_mu:.3f} @ {r.strain:.3f}")
            + f" (max {r.Z_mu_max:.2f})" for r in rise.itertuples())
        m, e = mean_and_sem(rise["Z_mu"])
        risen = rise["Z_mu"].notna()
        below = int((rise.loc[risen, "Z_mu"] < 3.0).sum())
        print(f"{s:<5} mu {mu:g} N {n} rate {rate:.1e}: {cells}")
        print(f"      mean first-spanning Z_mu {_pm(m, e)} over {int(risen.sum())} of "
              f"{len(rise)} seeds; {below} below Z_mu = 3")


def print_comparison(df: pd.DataFrame, fast: float, slow: float, width: float) -> None:
    print()
    print(f"Rate {fast:.1e} against {slow:.1e}, per set: difference fast - slow +- jackknife "
          "over the seeds (paired: both rates on the same packings)")
    for (s, n), g in df.groupby(["set", "N"]):
        a = g[np.isclose(g["rate"], fast, rtol=1e-6) & (g["strain"] > 0)]
        b = g[np.isclose(g["rate"], slow, rtol=1e-6) & (g["strain"] > 0)]
        if a.empty or b.empty:
            continue
        for key, what in (("width", "width Z(0.8)-Z(0.2)"), ("Z0.5", "centre Z(0.5)")):
            d = compare(a, b, key, width)
            sig = d.significance
            line = (f"{s:<5} N {n} {what:<20} {d.a:.3f} vs {d.b:.3f}: "
                    f"{_pm(d.difference, d.error)} ({sig:+.1f} SE, "
                    f"{'paired' if d.paired else 'unpaired'}, seeds "
                    f"{a['seed'].nunique()}/{b['seed'].nunique()})")
            if key == "width" and math.isfinite(sig):
                if sig >= SIGMAS:
                    line += f": sharpens at lower rate ({sig:.1f} SE >= {SIGMAS:g})"
                elif sig <= -SIGMAS:
                    line += f": broadens at lower rate ({-sig:.1f} SE)"
                else:
                    bound = d.difference + SIGMAS * d.error
                    line += (f": no sharpening at {SIGMAS:g} SE; the width falls by at most "
                             f"{max(bound, 0.0):.3f} ({SIGMAS:g} SE bound)")
            print(line)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("frames", nargs="+", help="per-frame table(s): results/aggregate/frames.csv")
    ap.add_argument("--bin", type=float, default=0.05, help="Z_mu bin width (default 0.05)")
    ap.add_argument("--compare", type=float, nargs=2, metavar=("FAST", "SLOW"), default=None,
                    help="compare the rise at two rates (e.g. 1.6e-3 5e-5)")
    args = ap.parse_args(argv)
    df = finite_rate_rows(pd.concat([pd.read_csv(f) for f in args.frames], ignore_index=True))
    print_curves(df, args.bin)
    print_first_rise(df)
    if args.compare:
        print_comparison(df, *args.compare, args.bin)
    return 0


if __name__ == "__main__":
    sys.exit(main())
