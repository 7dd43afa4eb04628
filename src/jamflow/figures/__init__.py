"""The SI figures and per-run diagnostics.

One function per figure. Each takes the campaign table(s) -- or a ContactNetwork and its
analysis result for the one-frame pictures -- and an output stem, writes ``<stem>.png`` and
``<stem>.pdf`` and returns the :class:`matplotlib.figure.Figure`:

- :func:`~jamflow.figures.frame.fig1b`: ``|f_n|`` against the angle between contacts of
  two-contact particles
- :func:`~jamflow.figures.fig2to5.fig2`: P_inf against Z_mu, finite rate, mu = 1, per rate
- :func:`~jamflow.figures.fig2to5.fig3`: mu = 0.1 finite rate: (a) sigma_xy vs strain, (b) P_inf
  vs Z_mu
- :func:`~jamflow.figures.fig2to5.fig4`: quasi-static: forces and largest cluster vs Z_mu and Z_NR
- :func:`~jamflow.figures.fig2to5.fig5`: one quasi-static sample at several epsilon (per-frame
  table)
- :func:`~jamflow.figures.fig6.fig6`: redundant fraction and floppy modes per particle vs Z
- :func:`~jamflow.figures.fig6.fig6_strain`: frictionless runs vs strain: pseudo Z_mu, P_inf; real P
- :func:`~jamflow.figures.relaxation.relaxation`: beyond the SI: relaxation steps/time per
  quasi-static step
- :func:`~jamflow.figures.diagnostics.run_diagnostics`: one run's per-frame numbers against strain
- :func:`~jamflow.figures.frame.packing_picture`: one frame's disks coloured by rigid cluster

:mod:`~jamflow.figures.redraw` redraws a committed figure folder from its table. Figures are
drawn on Agg canvases without pyplot, so importing this never needs a display.
"""

from jamflow.figures._common import read_tables
from jamflow.figures.diagnostics import run_diagnostics, run_id, runs_in
from jamflow.figures.fig2to5 import fig2, fig3, fig4, fig5
from jamflow.figures.fig6 import fig6, fig6_strain
from jamflow.figures.frame import (
    fig1b,
    load_network_npz,
    packing_picture,
    save_network_npz,
    theta_min,
    two_contact_angles,
)
from jamflow.figures.relaxation import relaxation

__all__ = [
    "fig1b",
    "fig2",
    "fig3",
    "fig4",
    "fig5",
    "fig6",
    "fig6_strain",
    "load_network_npz",
    "packing_picture",
    "read_tables",
    "relaxation",
    "run_diagnostics",
    "run_id",
    "runs_in",
    "save_network_npz",
    "theta_min",
    "two_contact_angles",
]
