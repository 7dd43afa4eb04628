"""``jamflow prepare``: the unjammed packing of one parameter set and seed, ready to shear."""

from __future__ import annotations

import argparse
import sys


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the options of ``jamflow prepare`` to its sub-parser.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The sub-command's parser.
    """
    p.add_argument("--set", default="II", help="parameter set name (Table I: I, II, III, IV; F0)")
    p.add_argument("--seed", type=int, required=True, help="seed of the random insertion")
    p.add_argument("--N", type=int, default=None, help="number of disks (overrides the set)")
    p.add_argument("--set-override", action="append", default=[], metavar="KEY=VALUE",
                   help="override a field of the set (repeatable)")
    p.add_argument("--sets-file", default=None, help="JSON/YAML file with extra parameter sets")
    p.add_argument("--out", required=True, help="packing file to write (HDF5, frame 0 only)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing packing")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def run(args: argparse.Namespace) -> int:
    """``jamflow prepare``: prepare the unjammed packing of a seed.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of :func:`add_arguments`.

    Returns
    -------
    int
        Exit status: 0 on success, 1 on an error it reports on stderr.
    """
    from jamflow.commands.simulate import _parameter_set
    from jamflow.simulate import SimulationError, prepare_packing

    ps = _parameter_set(args)
    try:
        prepare_packing(ps, args.seed, args.out, overwrite=args.overwrite,
                        progress=not args.quiet)
    except SimulationError as exc:
        print(f"jamflow prepare: error: {exc}", file=sys.stderr)
        return 1
    return 0
