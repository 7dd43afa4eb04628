"""``jamflow ingest``: existing LAMMPS dumps (custom per-atom + local contacts) to a run file."""

from __future__ import annotations

import argparse
import sys


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the options of ``jamflow ingest`` to its sub-parser.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The sub-command's parser.
    """
    p.add_argument("--atoms", nargs="+", required=True, metavar="FILE",
                   help="per-atom custom dump file(s) or glob(s)")
    p.add_argument("--contacts", nargs="+", required=True, metavar="FILE",
                   help="local dump file(s) or glob(s) of the contacts")
    p.add_argument("--out", required=True, help="run file to write (HDF5)")
    p.add_argument("--set", default=None,
                   help="parameter set the dumps were made with (stored with the run)")
    p.add_argument("--set-override", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--sets-file", default=None, help="JSON/YAML file with extra parameter sets")
    p.add_argument("--rho", type=float, default=None,
                   help="areal density for masses when the dump has no mass column (default: "
                        "the set's rho, else 1)")
    p.add_argument("--strain-rate", type=float, default=None,
                   help="with --dt: strain = rate*dt*(step - first step); default: box tilt")
    p.add_argument("--dt", type=float, default=None, help="MD time step of the dumps")
    p.add_argument("--colmap", action="append", default=[], metavar="OLD=NEW",
                   help="rename a dump column to the expected name, e.g. c_prop[1]=id1")
    p.add_argument("--input", default=None, help="the LAMMPS input file to keep with the run")
    p.add_argument("--store-forces", action="store_true",
                   help="keep the dumps' per-atom fx fy tqz (default: recomputed from the "
                        "contacts on load)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing run file")
    p.add_argument("--quiet", action="store_true")


def run(args: argparse.Namespace) -> int:
    """``jamflow ingest``: convert a user's LAMMPS dumps into a run file.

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
    ValueError
        If a ``--colmap`` item is not ``OLD=NEW``, or as :func:`jamflow.io.ingest.ingest`.
    """
    from jamflow.io.ingest import ingest
    from jamflow.params import get_parameter_set, load_sets_file, parse_overrides

    params = None
    if args.set:
        extra = load_sets_file(args.sets_file) if args.sets_file else None
        params = get_parameter_set(args.set, parse_overrides(args.set_override), extra)
    colmap = {}
    for item in args.colmap:
        old, sep, new = item.partition("=")
        if not sep or not old or not new:
            raise ValueError(f"--colmap {item!r}: expected OLD=NEW")
        colmap[old] = new
    ingest(args.atoms, args.contacts, args.out, params=params, rho=args.rho,
           strain_rate=args.strain_rate, dt=args.dt, colmap=colmap or None,
           input_file=args.input, overwrite=args.overwrite, store_forces=args.store_forces,
           progress=not args.quiet)
    return 0


def main(argv: list[str] | None = None) -> int:
    """``python -m jamflow.commands.ingest``: the same as ``jamflow ingest``.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after ``ingest``; default ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status of :func:`jamflow.cli.main`.
    """
    from jamflow.cli import main as cli_main

    return cli_main(["ingest", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    sys.exit(main())
