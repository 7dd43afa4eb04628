"""``jamflow aggregate``: bin per-frame tables of many runs by Z_mu, Z_NR, Z or strain."""

from __future__ import annotations

import sys
from pathlib import Path


def add_arguments(p):
    """Add the options of ``jamflow aggregate`` to its sub-parser.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The sub-command's parser.
    """
    p.add_argument("tables", type=Path, nargs="+", help="per-frame tables (.csv) of runs")
    p.add_argument("--bin", action="append", default=[], metavar="VAR=WIDTH",
                   help="binning variable and bin width, e.g. Z_mu=0.1 (repeatable; "
                        "default Z_mu=0.1 Z_NR=0.1 Z=0.1 strain=0.01)")
    p.add_argument("--out", type=Path, required=True, help="aggregated long table (.csv)")
    p.add_argument("--frames-out", type=Path, default=None,
                   help="also write all per-frame rows concatenated into this table "
                        "(every row, the unbalanced ones included: figures filter them)")
    p.add_argument("--left-out", type=Path, default=None,
                   help="also write, per group and binning variable, how many frames were "
                        "left out (not force balanced) or lie in no bin (NaN) (.csv)")
    p.add_argument("--include-unbalanced", action="store_true",
                   help="keep quasi-static frames flagged force_balanced = False "
                        "(default: leave them out and count them)")


def parse_bins(items):
    """``--bin VAR=WIDTH`` options as binning widths (default Z_mu, Z_NR, Z 0.1, strain 0.01).

    Parameters
    ----------
    items : list of str or None
        The ``VAR=WIDTH`` strings.

    Returns
    -------
    dict of str to float
        Variable -> bin width.

    Raises
    ------
    ValueError
        If an item is not ``VAR=WIDTH`` with a number.
    """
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
    """``jamflow aggregate``: concatenate per-frame tables and bin them.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of :func:`add_arguments`.

    Returns
    -------
    int
        Exit status 0.

    Raises
    ------
    FileNotFoundError
        If a per-frame table is missing.
    ValueError
        If a ``--bin`` option is malformed.
    """
    import pandas as pd

    from jamflow.campaign.aggregate import aggregate, left_out_table

    bins = parse_bins(args.bin)
    tables = []
    for path in args.tables:
        if not path.exists():
            raise FileNotFoundError(f"no per-frame table {path}")
        tables.append(pd.read_csv(path))
    frames = pd.concat(tables, ignore_index=True)
    agg = aggregate(frames, bins, include_unbalanced=args.include_unbalanced)
    left_out = left_out_table(frames, bins, include_unbalanced=args.include_unbalanced)
    report_left_out(frames, left_out, args.include_unbalanced)
    for out, table in ((args.out, agg), (args.frames_out, frames), (args.left_out, left_out)):
        if out is None:
            continue
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_suffix(out.suffix + ".part")
        table.to_csv(tmp, index=False)
        tmp.replace(out)
    print(f"jamflow aggregate: {len(frames)} frames from {len(tables)} tables -> {args.out}",
          file=sys.stderr)
    return 0


def report_left_out(frames, left_out, include_unbalanced: bool) -> None:
    """Log lines: unbalanced quasi-static frames left out (per run), frames in no bin.

    Parameters
    ----------
    frames : pandas.DataFrame
        The concatenated per-frame table.
    left_out : pandas.DataFrame
        Its :func:`~jamflow.campaign.aggregate.left_out_table`.
    include_unbalanced : bool
        Unbalanced frames were kept.
    """
    from jamflow.campaign.aggregate import unbalanced_mask

    bad = unbalanced_mask(frames)
    if "force_balanced" not in frames.columns:
        print("jamflow aggregate: no force_balanced column; no frame filtered", file=sys.stderr)
    elif include_unbalanced:
        print(f"jamflow aggregate: --include-unbalanced: {int(bad.sum())} unbalanced "
              "quasi-static frames kept", file=sys.stderr)
    else:
        print(f"jamflow aggregate: left out {int(bad.sum())} unbalanced quasi-static frames "
              f"(force_balanced = False) of {len(frames)}", file=sys.stderr)
        if bad.any():
            keys = [c for c in ("set", "rate", "seed", "epsilon") if c in frames.columns]
            for key, g in frames[bad].groupby(keys, dropna=False):
                print(f"  {dict(zip(keys, key, strict=True))}: frames "
                      f"{', '.join(map(str, g['frame'].tolist()))}", file=sys.stderr)
    for _, row in left_out[left_out["n_by_nan"] > 0].iterrows():
        mode = row["analysis_mode"]
        if mode == "pseudo_frictional":  # which of the pseudo-frictional variants
            mode += f" mu {row['pseudo_mu']:g} gap {row['contact_gap']:g} {row['pseudo_rule']}"
        print(f"jamflow aggregate: set {row['set']} rate {row['rate']:g} eps {row['epsilon']:g} "
              f"({mode}): {int(row['n_by_nan'])} of {int(row['n_frames'])} "
              f"frames have {row['by']} = NaN and lie in no bin", file=sys.stderr)
