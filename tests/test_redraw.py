"""Committed figures redraw from committed tables (``jamflow figures redraw``).

Two checks: the redraw of a small committed table equals the campaign's own path to the same
figures (``jamflow aggregate`` to a CSV, then ``jamflow figures figN``), pixel for pixel; and
every figure folder under docs/ with a recipe reproduces its committed PNGs from its table.
"""

from __future__ import annotations

import gzip
import shutil
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest

from jamflow.cli import main
from jamflow.figures.redraw import RECIPE, TABLE, read_recipe, store_table

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "tests" / "data" / "redraw"
COMMITTED = sorted(p.parent for p in (ROOT / "docs").rglob(RECIPE) if "_build" not in p.parts)

#: Pixels that may differ between a committed PNG and its redraw (anti-aliasing of a changed
#: FreeType build); the figure's data and text are otherwise the same.
MAX_DIFFERENT_PIXELS = 1e-3


def different_pixels(a: Path, b: Path) -> float:
    """Fraction of pixels that differ between two PNGs (1.0 if their sizes differ)."""
    x, y = mpimg.imread(a), mpimg.imread(b)
    if x.shape != y.shape:
        return 1.0
    return float((np.abs(x - y).max(axis=-1) > 0).mean())


def test_redraw_equals_the_campaigns_own_path(tmp_path):
    folder = tmp_path / "figs"
    shutil.copytree(TINY, folder)
    assert main(["figures", "redraw", str(folder)]) == 0
    # the campaign's path: the aggregate rule's command, then each figure rule's command
    table = tmp_path / "frames.csv"
    table.write_bytes(gzip.decompress((TINY / TABLE).read_bytes()))
    recipe = read_recipe(TINY)
    binned = tmp_path / "binned.csv"
    bins = [a for var, w in recipe["bin_widths"].items() for a in ("--bin", f"{var}={w!r}")]
    assert main(["aggregate", str(table), *bins, "--out", str(binned)]) == 0
    assert main(["figures", "fig2", "--aggregate", str(binned), "--mu", "1.0",
                 "--out", str(tmp_path / "fig2")]) == 0
    assert main(["figures", "fig3", "--aggregate", str(binned), "--mu", "0.1",
                 "--out", str(tmp_path / "fig3")]) == 0
    assert main(["figures", "fig5", "--frames", str(table),
                 "--out", str(tmp_path / "fig5")]) == 0
    for name in recipe["figures"]:
        assert different_pixels(folder / f"{name}.png", tmp_path / f"{name}.png") == 0.0, name


def test_store_table_is_reproducible_and_lossless(tmp_path):
    table = tmp_path / "frames.csv"
    table.write_bytes(gzip.decompress((TINY / TABLE).read_bytes()))
    a = store_table(table, tmp_path / "a").read_bytes()
    b = store_table(table, tmp_path / "b").read_bytes()
    assert a == b  # no time stamp in the gzip header
    assert gzip.decompress(a) == table.read_bytes()


@pytest.mark.parametrize("bad, message", [
    ("bin_widths: {Z_mu: 0.1}\nfigures: {fig1b: {}}\n", "cannot be drawn from a per-frame"),
    ("bin_widths: {Z_mu: 0}\nfigures: {fig2: {}}\n", "bin_widths"),
    ("bins: {Z_mu: 0.1}\nfigures: {fig2: {}}\n", "unknown key"),
    ("bin_widths: {Z_mu: 0.1}\n", "lists no figure"),
])
def test_bad_recipes_are_named(tmp_path, bad, message):
    (tmp_path / RECIPE).write_text(bad)
    with pytest.raises(ValueError, match=message) as err:
        read_recipe(tmp_path)
    assert RECIPE in str(err.value)


@pytest.mark.parametrize("folder", COMMITTED, ids=[str(p.relative_to(ROOT)) for p in COMMITTED])
def test_committed_figures_redraw_from_their_tables(folder, tmp_path):
    copy = tmp_path / folder.name
    copy.mkdir()
    for name in (RECIPE, TABLE):
        shutil.copy(folder / name, copy / name)
    assert main(["figures", "redraw", str(copy)]) == 0
    for name in read_recipe(folder)["figures"]:
        frac = different_pixels(folder / f"{name}.png", copy / f"{name}.png")
        assert frac <= MAX_DIFFERENT_PIXELS, (
            f"{folder.relative_to(ROOT)}/{name}.png is not what its table draws ({frac:.2%} "
            "of pixels differ): run make docs-figures")
