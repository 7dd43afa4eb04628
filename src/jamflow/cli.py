"""The ``jamflow`` command line.

Each sub-command lives in its own module that defines ``add_arguments(parser)`` and
``run(args) -> int``. Modules are imported only when their command runs, so that
``jamflow --help`` stays fast and a command that needs LAMMPS does not load it for the others.
"""

from __future__ import annotations

import argparse
import importlib
import sys

#: sub-command name -> (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "analyze": ("jamflow.commands.analyze", "run the rigidity analysis over every frame of a run"),
    "prepare": ("jamflow.commands.prepare", "prepare the unjammed packing of a set and seed"),
    "simulate": ("jamflow.commands.simulate", "run one LAMMPS shear simulation into a run file"),
    "ingest": ("jamflow.commands.ingest", "read existing LAMMPS dumps into a run file"),
    "aggregate": ("jamflow.commands.aggregate", "bin per-frame tables by Z_mu, Z_NR, Z or strain"),
    "figures": ("jamflow.commands.figures", "draw the SI figures and per-run diagnostics"),
    "plan": ("jamflow.commands.cost", "runs, frames, CPU hours and disk of a campaign config"),
}


def _selected(argv: list[str]) -> str | None:
    """The sub-command named on the command line: the first argument that is not an option."""
    for arg in argv:
        if not arg.startswith("-"):
            return arg if arg in COMMANDS else None
    return None


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The parser of every sub-command; with ``only``, the full arguments of that one alone.

    A sub-command's arguments come from its module, so building all of them imports every
    command module (and what their ``add_arguments`` needs, e.g. ``plan``'s cost model): that
    is what the documentation wants. ``main`` builds only the command it runs, so that
    ``jamflow --help`` and every command start without importing the others.

    Parameters
    ----------
    only : str, optional
        A sub-command name; ``""`` builds the top-level parser with no sub-command's options.

    Returns
    -------
    argparse.ArgumentParser
        The parser.
    """
    from jamflow import __version__

    parser = argparse.ArgumentParser(prog="jamflow", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"jamflow {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module_name, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(_module=module_name)
        if only is None or name == only:
            importlib.import_module(module_name).add_arguments(p)
    return parser


def main(argv: list[str] | None = None) -> int:
    """The ``jamflow`` command: parse ``argv`` and run the sub-command's module.

    Parameters
    ----------
    argv : list of str, optional
        The arguments; default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status: the sub-command's, 1 for an error it raised (printed on stderr), 2 without
        a sub-command.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    only = _selected(argv)
    # no known command: the top-level help (or argparse's error) needs no command module
    parser = build_parser(only=only if only is not None else "")
    args = parser.parse_args(argv)
    if not getattr(args, "_module", None):
        parser.print_help()
        return 2
    module = importlib.import_module(args._module)
    try:
        return int(module.run(args) or 0)
    except (ValueError, FileNotFoundError, KeyError) as exc:
        print(f"jamflow {args.command}: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
