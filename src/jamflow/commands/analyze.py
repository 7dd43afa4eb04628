"""``jamflow analyze RUN.h5``: the rigidity analysis of every frame of a run, as a table."""

from __future__ import annotations

import sys
from pathlib import Path

from jamflow.analysis.options import add_analysis_arguments, analysis_options


def add_arguments(p):
    """Add the options of ``jamflow analyze`` to its sub-parser.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The sub-command's parser.
    """
    p.add_argument("run", type=Path, help="per-run HDF5 file (from `jamflow simulate` or "
                   "`jamflow ingest`)")
    p.add_argument("--out", type=Path, required=True,
                   help="per-frame table: .csv, or .parquet (needs pyarrow)")
    add_analysis_arguments(p)
    p.add_argument("--label", action="append", default=[], metavar="KEY=VALUE",
                   help="extra identity column for every row (repeatable)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--allow-incomplete", action="store_true",
                   help="analyse the frames present of a run whose status is not 'complete' "
                        "(killed, failed or still running); without it such a run is an error")


def parse_labels(items):
    """``--label KEY=VALUE`` options as extra columns of every row.

    Parameters
    ----------
    items : list of str or None
        The ``KEY=VALUE`` strings.

    Returns
    -------
    dict of str to str
        Column -> value.

    Raises
    ------
    ValueError
        If an item is not ``KEY=VALUE``.
    """
    labels = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ValueError(f"--label wants KEY=VALUE, got {item!r}")
        labels[key] = value
    return labels


def run_state(path: Path) -> tuple[str, str]:
    """(status, one line naming the status and the frames present) of a run file.

    Parameters
    ----------
    path : Path
        The run file.

    Returns
    -------
    status : str
        The run's ``status`` attribute.
    line : str
        The message.
    """
    from jamflow.io.runfile import open_run

    with open_run(path) as run:
        status = str(run.attrs.get("status", "unknown"))
        target = run.attrs.get("n_frames_target")
        error = run.attrs.get("error")
        n = len(run)
    frames = f"{n} of {target} frames" if target is not None else f"{n} frames"
    line = f"{path}: status {status!r}, {frames} present"
    if error and status != "complete":
        line += f" ({error})"
    return status, line


def run(args) -> int:
    """``jamflow analyze``: the per-frame table of a run file.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of :func:`add_arguments`.

    Returns
    -------
    int
        Exit status: 0 on success, 1 for an incomplete run without ``--allow-incomplete``.
    """
    from jamflow.analysis.run import analyze_run

    labels = parse_labels(args.label)
    status, state = run_state(args.run)
    if status != "complete":
        if not args.allow_incomplete:
            print(f"jamflow analyze: error: {state}; resume or rerun it, or pass "
                  "--allow-incomplete to analyse the frames present", file=sys.stderr)
            return 1
        print(f"jamflow analyze: warning: {state}; analysing them (--allow-incomplete)",
              file=sys.stderr)
    table = analyze_run(args.run, labels=labels, progress=not args.no_progress,
                        **analysis_options(args))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.out.with_suffix(args.out.suffix + ".part")
    if args.out.suffix == ".parquet":
        try:
            table.to_parquet(tmp, index=False)
        except ImportError as exc:
            raise ValueError(f"--out {args.out}: writing Parquet needs pyarrow ({exc}); "
                             "use a .csv file") from None
    else:
        table.to_csv(tmp, index=False)
    tmp.replace(args.out)  # never leave a half-written table that looks complete
    print(f"jamflow analyze: {len(table)} frames of {args.run} -> {args.out}", file=sys.stderr)
    return 0
