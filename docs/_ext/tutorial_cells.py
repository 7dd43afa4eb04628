"""IPython extension of the tutorials' notebooks: shell cells, figures, a copy of the workflow.

A tutorial's first, hidden cell runs ``%load_ext tutorial_cells``. A cell that ends with a
matplotlib figure then shows it (``%matplotlib inline``, which jamflow's figure functions do
not switch on themselves: they draw without pyplot), at twice the pixels of its size in
inches (``retina``), so that the packing pictures stay sharp. Its ``%%bash`` cells
run as ``bash -euo pipefail`` would run them from a terminal: the first command that fails
stops the cell with its exit status, and the cell's error stops the build
(``nb_execution_raise_on_error`` in ``docs/conf.py``). IPython's own ``%%bash`` only looks
at the status of the cell's last command. stderr is shown in line with stdout, as a
terminal shows it. The docs build renders these cells as plain ``bash`` blocks without the
``%%bash`` line (``jamflow_docs.py``), so they can be pasted into a shell.

``copy_workflow()`` puts the Snakefile, ``config.yaml`` and the workflow rules of this
checkout into the working directory (each notebook runs in a fresh temporary one), as the
tutorial's "from the root of a jamflow checkout" asks.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

#: the checkout this file belongs to (docs/_ext/ is two levels below its root)
CHECKOUT = Path(__file__).resolve().parents[2]
WORKFLOW_FILES = ("Snakefile", "config.yaml")
WORKFLOW_DIRS = ("workflow", "config", "envs")


class ShellCellError(RuntimeError):
    """A ``%%bash`` cell exited with a non-zero status."""


def run_bash(cell: str) -> str:
    """Run ``cell`` with ``bash -euo pipefail``; return stdout and stderr interleaved.

    Raises :class:`ShellCellError` (with the output) if a command fails.
    """
    proc = subprocess.run(["bash", "-euo", "pipefail", "-c", cell], stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, check=False)
    if proc.returncode != 0:
        raise ShellCellError(f"bash cell exited with status {proc.returncode}:\n"
                             f"{cell}\n--- output\n{proc.stdout[-5000:]}")
    return proc.stdout


def copy_workflow(dest: str | Path = ".", checkout: str | Path = CHECKOUT) -> None:
    """Copy the workflow of ``checkout`` (Snakefile, config, rules, schemas) into ``dest``."""
    checkout, dest = Path(checkout), Path(dest)
    for name in WORKFLOW_FILES:
        shutil.copy(checkout / name, dest / name)
    for name in WORKFLOW_DIRS:
        shutil.copytree(checkout / name, dest / name)


def load_ipython_extension(ipython) -> None:
    ipython.run_line_magic("matplotlib", "inline")
    ipython.run_line_magic("config", "InlineBackend.figure_formats = ['retina']")

    def bash(line: str, cell: str) -> None:
        print(run_bash(cell), end="")

    ipython.register_magic_function(bash, magic_kind="cell", magic_name="bash")
