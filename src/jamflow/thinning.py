"""How a run's frames are stored: thinning (``store_every``) and the optional per-atom forces.

With ``store_every = k`` a run keeps the particles and contacts of frames 0, k, 2k, ... and of
its last frame; every other frame keeps its strain, step, box and LAMMPS numbers (the frame
meta) and the per-frame analysis rows of the requested analysis variants, computed here while
the frame is produced, by the code ``jamflow analyze`` runs
(:func:`jamflow.analysis.run.thinned_rows`). ``jamflow analyze`` then reads those rows for the
thinned frames and analyses the kept ones, so its table covers every frame and equals the
table of the unthinned run.

Why rows written as the frame is produced, and not a whole analysis in the simulate job: the
rows are committed with their frame in the run file (one flush), so a killed run keeps them
and a resumed run goes on from there; the analyze jobs, their directories, the aggregation
and the figures stay as they are; and the kept frames can still be re-analysed with new
settings. The price: a thinned frame has rows only for the variants given when it was produced
(in a campaign, the entry's analysis variants; changing them reruns the simulation, as a
changed parameter does), and the analysis of thinned frames runs in the simulate job.
"""

from __future__ import annotations

from collections.abc import Sequence

from jamflow.analysis.options import parse_analysis_options
from jamflow.analysis.run import thinned_rows
from jamflow.io.forcebalance import balance_meta
from jamflow.io.runfile import FrameData, RunWriter
from jamflow.params import QS_TOL_REL


def parse_row_analysis(options: str) -> dict:
    """Keyword arguments of :func:`jamflow.analysis.run.run_analysis` from ``jamflow analyze``
    options, e.g. ``"--epsilon 1e-08 --contacts geometric --k 3 --l 2"``.

    The options are read by ``jamflow analyze``'s own option definitions and mapping
    (:mod:`jamflow.analysis.options`), so a thinned frame's row is made with exactly the
    settings the analyze job of the same options uses.
    """
    try:
        return parse_analysis_options(options, prog="--row-analysis")
    except ValueError as exc:
        raise ValueError(f"--row-analysis {options!r}: {exc}") from None


class FrameStore:
    """Appends a run's frames, keeping the arrays of every ``store_every``-th frame and the last.

    ``row_analyses`` are ``jamflow analyze`` option strings (see :func:`parse_row_analysis`);
    thinned frames keep one row per string. ``store_forces`` keeps LAMMPS's per-atom force and
    torque in the kept frames (otherwise they are recomputed from the contacts on load).
    """

    def __init__(self, writer: RunWriter, n_frames: int, store_every: int = 1,
                 row_analyses: Sequence[str] = (), store_forces: bool = False):
        self.variants = self.check(store_every, row_analyses)
        self.writer = writer
        self.last = n_frames - 1
        self.store_every = store_every
        writer.store_forces = bool(store_forces) or writer.version == 1
        writer.set_attrs(store_every=store_every, row_analyses=list(row_analyses),
                         store_forces=writer.store_forces)
        self.attrs = writer.attrs

    @staticmethod
    def check(store_every: int, row_analyses: Sequence[str] = ()) -> list[dict]:
        """Validate the options before anything is written; the parsed variants."""
        if not isinstance(store_every, int) or isinstance(store_every, bool) \
                or store_every < 1:
            raise ValueError(f"store_every must be an integer >= 1, got {store_every!r}")
        if store_every > 1 and not row_analyses:
            raise ValueError("store_every > 1 needs at least one analysis variant "
                             "(--row-analysis): thinned frames would be lost to the analysis")
        return [parse_row_analysis(o) for o in row_analyses] if store_every > 1 else []

    def keeps(self, k: int) -> bool:
        """Whether frame ``k`` keeps its particles and contacts."""
        return k % self.store_every == 0 or k >= self.last

    def __call__(self, frame: FrameData) -> None:
        if self.keeps(frame.index):
            self.writer.append(frame)
            return
        if "fmax_contacts" not in frame.meta:
            # the force-balance residuals come from the contacts, which are not kept: record
            # them as the analysis would recompute them (runanalysis.relaxation_columns)
            params = self.attrs.get("params") or {}
            frame.meta.update(balance_meta(frame.arrays, float(params.get("qs_tol", 1e-9)),
                                           float(params.get("qs_tol_rel", QS_TOL_REL))))
        rows = thinned_rows(frame.as_frame(), self.attrs, self.variants)
        self.writer.append(frame, keep_arrays=False, rows=rows)
