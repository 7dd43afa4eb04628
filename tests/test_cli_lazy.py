"""``jamflow --help`` and each command import only what they need (issue 25: start-up)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from jamflow.cli import COMMANDS, build_parser


def imported_after(argv: list[str]) -> set[str]:
    code = (
        "import sys\n"
        "from jamflow.cli import main\n"
        "try:\n"
        f"    main({argv!r})\n"
        "except SystemExit:\n"
        "    pass\n"
        "print(' '.join(sorted(sys.modules)))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    return set(out.stdout.split())


def test_top_level_help_imports_no_command_module():
    mods = imported_after(["--help"])
    assert not {m for m in mods if m.startswith("jamflow.commands")}
    assert not {"numba", "pandas", "h5py", "jamflow.campaign"} & mods


def test_a_command_imports_its_own_module_only():
    mods = imported_after(["aggregate", "--help"])
    assert "jamflow.commands.aggregate" in mods
    others = {m for name, (m, _) in COMMANDS.items() if name != "aggregate"}
    assert not others & mods
    assert "numba" not in mods


@pytest.mark.parametrize("name", list(COMMANDS))
def test_the_full_parser_still_has_every_command_s_arguments(name):
    full = build_parser()
    one = build_parser(only=name)
    sub_full = next(a for a in full._actions if a.dest == "command").choices[name]
    sub_one = next(a for a in one._actions if a.dest == "command").choices[name]
    assert sub_one.format_help() == sub_full.format_help()
    assert len(sub_full._actions) > 1  # more than -h
