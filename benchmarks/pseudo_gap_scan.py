"""The pseudo-frictional analysis (SI Fig. 6c-d) of frictionless runs at several contact gaps.

    python benchmarks/pseudo_gap_scan.py results/F0_8*/quasistatic/rate~0/seed~*/run.h5 \
        [--gaps 1e-6 1e-4 1e-3 1e-2] [--mu inf 1.0] [--out scan.csv]

Analyses every frame of each run (``jamflow.analysis.run.analyze_run``, the code the campaign's
analyze jobs run) with contacts by gap delta for each ``--gaps`` value and each pseudo-frictional
friction, and prints, per set, friction and gap
(``jamflow.campaign.aggregate.pseudo_frictional_summary``): the frames analysed (force-free) and
left out (finite forces), the mean Z, Z_NR, n_m and Z_mu, the frames a balanced force network exists
for, the frames near isostaticity (2.8 < Z_mu < 3.2) and how many of them have redundant bonds and
floppy modes at once, and the seeds whose Z_mu goes from below 2.9 to above 3.1 with strain. The
campaign does the same for the gaps of ``analysis: {contact_gap, contact_gap_scan}``; this script
keeps the scan out of the default campaign's budget. It takes about 6 s per run, gap and friction at
N = 256.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import pandas as pd

from jamflow.analysis.run import analyze_run
from jamflow.campaign.aggregate import pseudo_frictional_summary


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="frictionless quasi-static run files")
    ap.add_argument("--gaps", type=float, nargs="+", default=[1e-6, 1e-4, 1e-3, 1e-2],
                    help="contact gaps delta (units of the small diameter)")
    ap.add_argument("--mu", nargs="+", default=["inf", "1.0"],
                    help="frictions of the pseudo-frictional analysis")
    ap.add_argument("--rule", default=None, help="force solution (default least_friction)")
    ap.add_argument("--out", default=None, help="also write the per-frame rows to this CSV")
    args = ap.parse_args(argv)
    tables = []
    t0 = time.perf_counter()
    for path in args.runs:
        for gap in args.gaps:
            for mu in args.mu:
                tables.append(analyze_run(path, pseudo_mu=mu, contact_gap=gap,
                                          pseudo_rule=args.rule))
    frames = pd.concat(tables, ignore_index=True)
    seconds = time.perf_counter() - t0
    if args.out:
        frames.to_csv(args.out, index=False)
    pd.set_option("display.width", 200)
    print(pseudo_frictional_summary(frames).to_string(
        index=False, float_format=lambda v: "inf" if math.isinf(v) else f"{v:.3g}"))
    print(f"{len(tables)} analyses of {len(frames)} rows in {seconds:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
