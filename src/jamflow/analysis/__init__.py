"""The analysis of each frame: one contact network in, one table row out, and a run's frames
into its per-frame table (SI sections II-VII).

- :mod:`~jamflow.analysis.rigidity`: the (k, l) pebble game, rigid clusters, stressed regions;
- :mod:`~jamflow.analysis.rattlers`: recursive rattler removal (SI section III);
- :mod:`~jamflow.analysis.mobilization`: mobilized (sliding) contacts (SI section VI);
- :mod:`~jamflow.analysis.percolation`: winding-number percolation of rigid clusters (SI IV);
- :mod:`~jamflow.analysis.stress`: the stress tensor from contacts and velocities;
- :mod:`~jamflow.analysis.frame`: the per-frame analysis that yields one table row per frame;
- :mod:`~jamflow.analysis.pseudofrictional`: frictionless frames analysed as if frictional
  (SI section VII);
- :mod:`~jamflow.analysis.options`: the analysis settings as command-line options;
- :mod:`~jamflow.analysis.run`: every frame of a run file into the per-frame table;
- :mod:`~jamflow.analysis.linear_modes`: the fastest linear mode of a frame's contact springs;
- :mod:`~jamflow.analysis.synthetic`: contact networks with known answers.

The per-frame analysis is also importable from here: ``from jamflow.analysis import
AnalysisParams, FrameAnalysis, FrameResult, ROW_COLUMNS, analyze_frame``.
"""

from __future__ import annotations

#: the names of :mod:`jamflow.analysis.frame` that ``from jamflow.analysis import ...`` gives
EXPORTS = ("AnalysisParams", "FrameAnalysis", "FrameResult", "ROW_COLUMNS", "analyze_frame")


def __getattr__(name: str):
    # imported on first use, not with the package: the settings' options and the synthetic
    # networks are imported without numba, so ``jamflow analyze --help`` stays fast
    if name in EXPORTS:
        from jamflow.analysis import frame

        return getattr(frame, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *EXPORTS])
