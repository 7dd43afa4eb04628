"""The documentation's tutorials are notebooks that the docs build runs.

Every page under ``docs/tutorials/`` (but the index) is a MyST notebook: ``make docs`` runs its
``{code-cell}`` blocks with MyST-NB, each page in a fresh temporary directory, and shows what
they print and draw; a cell that fails stops the build (``nb_execution_raise_on_error``), and a
tutorial page that shows no output or no figure is a warning, so an error under ``-W``
(``docs/_ext/jamflow_docs.py``). CI runs ``make docs``, so a tutorial whose code no longer
works fails CI. The pages are run there and not here too, so that CI runs them once.

This file checks, without running them, what makes that work: every tutorial is a notebook
(a kernel in its front matter), has code cells, and shows no fenced ``python`` or ``bash``
block that the build would show but not run; and the ``%%bash`` cells of
``docs/_ext/tutorial_cells.py`` stop at the first failing command, as ``bash -euo pipefail``
does, which IPython's own ``%%bash`` does not.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))

import tutorial_cells  # noqa: E402  (docs/_ext is not a package)

TUTORIALS = sorted(p for p in (ROOT / "docs" / "tutorials").glob("*.md") if p.name != "index.md")
#: a fenced block at the start of a line: ```lang ... ``` (its language or {directive} and body)
FENCE = re.compile(r"^```(\S+)[^\n]*\n(.*?)^```\s*$", re.S | re.M)
FRONT_MATTER = re.compile(r"\A---\n(.*?)\n---\n", re.S)


def fenced_blocks(text: str) -> list[tuple[str, str]]:
    """(language or ``{directive}``, body) of the page's fenced blocks, in page order."""
    return FENCE.findall(text)


def code_cells(text: str) -> list[str]:
    """The bodies of the page's ``{code-cell}`` blocks (options included), in page order."""
    return [body for lang, body in fenced_blocks(text) if lang == "{code-cell}"]


def test_the_block_reader_finds_blocks_in_order():
    page = ("x\n```{code-cell} ipython3\n%%bash\necho 1\n```\ntext\n```yaml\na: 1\n```\n"
            "```{code-cell} ipython3\nprint(2)\n```\n")
    assert fenced_blocks(page) == [("{code-cell}", "%%bash\necho 1\n"), ("yaml", "a: 1\n"),
                                   ("{code-cell}", "print(2)\n")]
    assert code_cells(page) == ["%%bash\necho 1\n", "print(2)\n"]


def test_every_tutorial_is_a_notebook_with_code_cells():
    assert {p.name for p in TUTORIALS} >= {"new-sweep.md", "own-lammps-output.md",
                                           "rigidity-core.md"}
    for page in TUTORIALS:
        text = page.read_text()
        front = FRONT_MATTER.match(text)
        assert front and "kernelspec:" in front.group(1) and "name: python3" in front.group(1), (
            f"{page.name}: no kernel in the front matter, so MyST-NB would not run it")
        cells = code_cells(text)
        assert len(cells) >= 3, f"{page.name} has {len(cells)} code cells"
        # the extension that shows figures and runs %%bash cells is loaded by a hidden cell
        # before any other
        first = cells[0]
        assert first.startswith(":tags: [remove-cell]") and "%load_ext tutorial_cells" in first
        shown_not_run = [lang for lang, _ in fenced_blocks(text) if lang in ("python", "bash")]
        assert shown_not_run == [], (f"{page.name}: fenced {shown_not_run} blocks are shown "
                                     "but not run; make them {code-cell} blocks")


def test_bash_cells_stop_at_the_first_failing_command():
    assert tutorial_cells.run_bash("echo one\necho two >&2\n") == "one\ntwo\n"
    with pytest.raises(tutorial_cells.ShellCellError, match="status 3") as err:
        tutorial_cells.run_bash("echo before\n(exit 3)\necho after\n")
    assert "before" in str(err.value) and "after\n" not in str(err.value).split("--- output")[1]
    with pytest.raises(tutorial_cells.ShellCellError):  # pipefail: a failing pipe's head
        tutorial_cells.run_bash("false | cat\n")
    with pytest.raises(tutorial_cells.ShellCellError):  # nounset
        tutorial_cells.run_bash("echo $UNSET_IN_A_TUTORIAL\n")
    # "! cmd" as the last command expects cmd to fail: the cell fails if it succeeds
    assert tutorial_cells.run_bash("! false\n") == ""
    with pytest.raises(tutorial_cells.ShellCellError):
        tutorial_cells.run_bash("! true\n")


def test_copy_workflow_brings_what_snakemake_needs(tmp_path):
    tutorial_cells.copy_workflow(tmp_path, checkout=ROOT)
    for name in ("Snakefile", "config.yaml", "workflow/schemas/config.schema.yaml"):
        assert (tmp_path / name).is_file()
