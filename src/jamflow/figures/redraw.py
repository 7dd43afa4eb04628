"""Redraw a folder's committed figures from its committed per-frame table.

A figure folder under ``docs/`` (the default campaign's ``docs/figures``, the showcase's
``docs/showcase``) holds its figures beside the data they were drawn from:

``frames.csv.gz``
    the per-frame table of every run (``results/aggregate/frames.csv`` of the campaign),
    gzip-compressed with a fixed header time so that the same table is the same bytes;
``redraw.yaml``
    how the figures are drawn from it: the bin widths of the aggregation and, per figure, the
    options of its function in :mod:`jamflow.figures`::

        bin_widths: {Z_mu: 0.05, Z_NR: 0.05, Z: 0.05, strain: 0.02}
        figures:
          fig2: {mu: 1.0}
          fig3: {mu: 0.1}

:func:`redraw` aggregates the table exactly as the campaign's ``aggregate`` rule does
(:func:`jamflow.campaign.aggregate.aggregate`) and draws every listed figure into the folder, so
every number a page quotes about a figure can be recomputed from data in the repository. Figures
that need the contacts of a frame (Fig. 1b, the packing picture) are drawn from run files by
the campaign and cannot be listed here.
"""

from __future__ import annotations

import gzip
import shutil
from collections.abc import Callable
from pathlib import Path

import yaml

from jamflow.campaign.aggregate import aggregate
from jamflow.figures._common import read_tables
from jamflow.figures.fig2to5 import fig2, fig3, fig4, fig5
from jamflow.figures.fig6 import fig6, fig6_strain
from jamflow.figures.relaxation import relaxation

TABLE = "frames.csv.gz"
RECIPE = "redraw.yaml"

#: What each figure is drawn from: "agg" (the binned table), "frames" (per-frame rows) or
#: "both" (the binned table with every frame under it).
_DRAWN_FROM: dict[str, tuple[Callable, str]] = {
    "fig2": (fig2, "agg"),
    "fig3": (fig3, "agg"),
    "fig4": (fig4, "both"),
    "fig6": (fig6, "both"),
    "fig5": (fig5, "frames"),
    "fig6_strain": (fig6_strain, "frames"),
    "relaxation": (relaxation, "frames"),
}
REDRAWABLE = tuple(_DRAWN_FROM)


def read_recipe(folder: Path) -> dict:
    """``redraw.yaml`` of ``folder``, checked: every key and figure name is known.

    Parameters
    ----------
    folder : Path
        The figure folder.

    Returns
    -------
    dict
        ``bin_widths`` and ``figures``.

    Raises
    ------
    FileNotFoundError
        If there is no recipe.
    ValueError
        If a key, a bin width or a figure name is invalid.
    """
    path = folder / RECIPE
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no redraw recipe (bin_widths and figures)")
    recipe = yaml.safe_load(path.read_text()) or {}
    unknown = sorted(set(recipe) - {"bin_widths", "figures"})
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {unknown}; want bin_widths and figures")
    widths = recipe.get("bin_widths") or {}
    if not widths or not all(isinstance(w, int | float) and w > 0 for w in widths.values()):
        raise ValueError(f"{path}: bin_widths must map variables to positive widths, "
                         f"got {widths!r}")
    figures = recipe.get("figures") or {}
    bad = sorted(set(figures) - set(REDRAWABLE))
    if bad:
        raise ValueError(f"{path}: figure(s) {bad} cannot be drawn from a per-frame table; "
                         f"known: {list(REDRAWABLE)}")
    if not figures:
        raise ValueError(f"{path}: 'figures' lists no figure")
    return {"bin_widths": dict(widths), "figures": {k: dict(v or {}) for k, v in
                                                    figures.items()}}


def store_table(source: Path, folder: Path) -> Path:
    """Copy the per-frame table ``source`` (CSV) into ``folder/frames.csv.gz``, reproducibly
    (gzip level 9, header time 0: the same table gives the same bytes).

    Parameters
    ----------
    source : Path
        The per-frame table (CSV).
    folder : Path
        The figure folder.

    Returns
    -------
    Path
        The stored table.
    """
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / TABLE
    tmp = out.with_name(out.name + ".part")
    with open(source, "rb") as src, open(tmp, "wb") as raw, \
            gzip.GzipFile(filename="", mode="wb", fileobj=raw, compresslevel=9, mtime=0) as gz:
        shutil.copyfileobj(src, gz)
    tmp.replace(out)
    return out


def redraw(folder: str | Path, source: str | Path | None = None) -> list[Path]:
    """Draw every figure ``folder/redraw.yaml`` lists from ``folder/frames.csv.gz``.

    Parameters
    ----------
    folder : str or Path
        The figure folder (``docs/figures``, ``docs/showcase``, ...).
    source : str or Path, optional
        A campaign's ``results/aggregate/frames.csv``: stored as the folder's table first.

    Returns
    -------
    list of Path
        The PNG files written (each with its PDF beside it).
    """
    folder = Path(folder)
    recipe = read_recipe(folder)
    if source is not None:
        store_table(Path(source), folder)
    frames = read_tables([folder / TABLE])
    agg = aggregate(frames, recipe["bin_widths"])
    # as the campaign's figure rules read it back from binned.csv: a set name stays a label
    agg["set"] = agg["set"].astype(str)
    agg.attrs["source"] = f"{folder / TABLE} binned"
    written = []
    for name, options in recipe["figures"].items():
        draw, needs = _DRAWN_FROM[name]
        stem = folder / name
        if needs == "agg":
            draw(agg, stem, **options)
        elif needs == "frames":
            draw(frames, stem, **options)
        else:
            draw(agg, stem, frames=frames, **options)
        written.append(stem.with_suffix(".png"))
    return written

