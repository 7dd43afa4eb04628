"""``jamflow aggregate``: bin per-frame tables of many runs by Z_mu, Z_NR, Z or strain."""

from __future__ import annotations

import sys
from pathlib import Path


def add_arguments(p):
    p.add_argument("tables", type=Path, nargs="+", help="per-frame tables (.csv) of runs")
    p.add_argument("--bin", action="append", default=[], metavar="VAR=WIDTH",
                   help="binning variable and bin width, e.g. Z_mu=0.1 (repeatable; "
                        "default Z_mu=0.1 Z_NR=0.1 Z=0.1 strain=0.01)")
    p.add_argument("--out", type=Path, required=True, help="aggregated long table (.csv)")
    p.add_argument("--frames-out", type=Path, default=None,
                   help="also write all per-frame rows concatenated into this table")


def parse_bins(items):
    if not items:
        return {"Z_mu": 0.1, "Z_NR": 0.1, "Z": 0.1, "strain": 0.01}
    bins = {}
    for item in items:
        var, sep, width = item.partition("=")
        try:
            bins[var] = float(width)
        except ValueError:
            sep = ""
        if not sep or not var:
            raise ValueError(f"--bin wants VAR=WIDTH with a number, got {item!r}")
    return bins


def run(args) -> int:
    import pandas as pd

    from jamflow.aggregate import aggregate

    bins = parse_bins(args.bin)
    tables = []
    for path in args.tables:
        if not path.exists():
            raise FileNotFoundError(f"no per-frame table {path}")
        tables.append(pd.read_csv(path))
    frames = pd.concat(tables, ignore_index=True)
    agg = aggregate(frames, bins)
    for out, table in ((args.out, agg), (args.frames_out, frames)):
        if out is None:
            continue
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_suffix(out.suffix + ".part")
        table.to_csv(tmp, index=False)
        tmp.replace(out)
    print(f"jamflow aggregate: {len(frames)} frames from {len(tables)} tables -> {args.out}",
          file=sys.stderr)
    return 0
