"""``jamflow simulate``: one LAMMPS shear run of a parameter set into a run file."""

from __future__ import annotations

import argparse
import sys


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the options of ``jamflow simulate`` to its sub-parser.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The sub-command's parser.
    """
    p.add_argument("--set", default="II", help="parameter set name (Table I: I, II, III, IV; F0)")
    p.add_argument("--seed", type=int, required=True, help="seed of the initial packing")
    p.add_argument("--protocol", required=True, choices=["quasistatic", "finite_rate"])
    p.add_argument("--rate", type=float, default=None,
                   help="shear rate for finite_rate (default 5e-4)")
    p.add_argument("--strain-max", type=float, default=0.3, help="final strain (default 0.3)")
    p.add_argument("--frame-interval", type=float, default=None,
                   help="strain between frames (default: the set's delta_gamma)")
    p.add_argument("--N", type=int, default=None, help="number of disks (overrides the set)")
    p.add_argument("--set-override", action="append", default=[], metavar="KEY=VALUE",
                   help="override a field of the set (repeatable)")
    p.add_argument("--sets-file", default=None, help="JSON/YAML file with extra parameter sets")
    p.add_argument("--ranks", type=int, default=1, help="MPI ranks for LAMMPS (default 1)")
    p.add_argument("--mpi-launcher", default="mpirun",
                   help="launcher prefix; '-np RANKS' is appended unless it contains {ranks}")
    p.add_argument("--packing", default=None,
                   help="start from this prepared packing (from `jamflow prepare`) instead of "
                        "preparing one")
    p.add_argument("--out", required=True,
                   help="run file to write (HDF5); its writer holds OUT.lock, so a second "
                        "writer of the same file is refused, naming the first")
    p.add_argument("--resume", action="store_true",
                   help="continue an existing run file from its last frame")
    p.add_argument("--overwrite", action="store_true",
                   help="replace an existing run file: the new run is written to "
                        "OUT-stem.overwrite.h5 and replaces it only once complete")
    p.add_argument("--keep-files", action="store_true",
                   help="keep every frame's dumps and restart files in the work directory")
    p.add_argument("--store-every", type=int, default=1, metavar="K",
                   help="keep particles and contacts of every K-th frame and the last; the "
                        "others keep the analysis rows of the --row-analysis variants")
    p.add_argument("--row-analysis", action="append", default=[], metavar="OPTIONS",
                   help="`jamflow analyze` options of a variant whose rows thinned frames "
                        "keep, e.g. '--epsilon 1e-12 --k 3 --l 2' (repeatable)")
    p.add_argument("--store-forces", action="store_true",
                   help="keep LAMMPS's per-atom force and torque (default: recomputed from "
                        "the contacts on load)")
    p.add_argument("--print-input", action="store_true",
                   help="print the LAMMPS input that would run, and exit")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def _parameter_set(args):
    from jamflow.params import get_parameter_set, load_sets_file, parse_overrides

    overrides = parse_overrides(args.set_override)
    if args.N is not None:
        overrides["N"] = args.N
    extra = load_sets_file(args.sets_file) if args.sets_file else None
    return get_parameter_set(args.set, overrides, extra)


def run(args: argparse.Namespace) -> int:
    """``jamflow simulate``: run one simulation (or print its LAMMPS input).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of :func:`add_arguments`.

    Returns
    -------
    int
        Exit status: 0 on success, 1 when LAMMPS fails, 143 on SIGTERM.
    """
    from jamflow.simulate import (
        SimulationError,
        Terminated,
        fresh_input,
        make_plan,
        run_simulation,
    )

    ps = _parameter_set(args)  # validated before LAMMPS starts
    if args.print_input:
        plan = make_plan(ps, args.protocol, args.strain_max, args.rate, args.frame_interval)
        sys.stdout.write(fresh_input(ps, args.seed, plan))
        return 0
    try:
        run_simulation(
            ps, seed=args.seed, protocol=args.protocol, strain_max=args.strain_max,
            out=args.out, rate=args.rate, frame_interval=args.frame_interval,
            ranks=args.ranks, mpi_launcher=args.mpi_launcher, resume=args.resume,
            overwrite=args.overwrite, progress=not args.quiet, keep_files=args.keep_files,
            packing=args.packing, store_every=args.store_every,
            row_analyses=args.row_analysis, store_forces=args.store_forces,
        )
    except SimulationError as exc:
        print(f"jamflow simulate: error: {exc}", file=sys.stderr)
        return 1
    except Terminated:
        print(f"jamflow simulate: terminated; {args.out} keeps its complete frames and "
              "continues with --resume", file=sys.stderr)
        return 143
    return 0


def main(argv: list[str] | None = None) -> int:
    """``python -m jamflow.commands.simulate``: the same as ``jamflow simulate``.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after ``simulate``; default ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status of :func:`jamflow.cli.main`.
    """
    from jamflow.cli import main as cli_main

    return cli_main(["simulate", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    sys.exit(main())
