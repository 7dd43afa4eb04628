"""Analyse every frame of a per-run HDF5 file into the per-frame table.

This is the glue between :mod:`jamflow.io.runfile` (what LAMMPS produced) and
:mod:`jamflow.analysis.frame` (what one frame means): it reads the run's parameter set for mu, adds
the run's identity (set, protocol, rate, seed, N) and each frame's strain and convergence flags
to the rows, and returns a pandas DataFrame.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import pandas as pd

from jamflow.analysis.frame import AnalysisParams, FrameAnalysis, load_frame_analysis
from jamflow.analysis.pseudofrictional import (
    DEFAULT_PSEUDO_RULE,
    PSEUDO_EPSILON,
    PSEUDO_MODE,
    STANDARD_MODE,
    PseudoFrictionalAnalysis,
)
from jamflow.analysis.rattlers import default_rattler_rule
from jamflow.io.forcebalance import balance_meta
from jamflow.io.runfile import open_run
from jamflow.params import QS_TOL_REL


def run_identity(attrs: dict) -> dict:
    """The identity columns of a run's rows.

    Parameters
    ----------
    attrs : dict
        The run's attributes (``set``, ``protocol``, ``rate``, ``seed`` and its parameter set
        under ``"params"``).

    Returns
    -------
    dict
        ``set``, ``protocol``, ``rate`` (0 for quasi-static runs), ``seed``, ``N`` and ``phi``.
    """
    params = attrs.get("params", {}) or {}
    rate = attrs.get("rate")
    protocol = attrs.get("protocol", "")
    if rate is None or (isinstance(rate, float) and math.isnan(rate)):
        rate = 0.0
    return {
        "set": attrs.get("set", attrs.get("set_name", "")),
        "protocol": protocol,
        "rate": float(rate) if protocol != "quasistatic" else 0.0,
        "seed": int(attrs.get("seed", -1)),
        "N": int(params.get("N", attrs.get("N", -1))),
        # the packing fraction tells the frictionless entries of SI Fig. 6 apart
        "phi": float(params.get("phi", math.nan)),
    }


def run_analysis(attrs: dict, path: str | Path = "run", mu: float | None = None,
                 rattler_rule: str | None = None, pseudo_mu: float | str | None = None,
                 contact_gap: float | None = None, pseudo_rule: str | None = None,
                 progress: bool = False, total: int | None = None,
                 frame_analysis: str | None = None, **settings
                 ) -> tuple[FrameAnalysis, dict, str]:
    """The analysis of a run's frames, the identity columns of its rows, and its row key.

    ``mu`` defaults to the run's parameter set, ``rattler_rule`` to the SI's rule for the
    run's protocol (:func:`jamflow.analysis.rattlers.default_rattler_rule`); the run's shear rate
    sets the streaming profile of the kinetic stress. ``settings`` are the other fields of
    :class:`~jamflow.analysis.frame.AnalysisParams` (``epsilon``, ``contacts``, ``k``, ...);
    ``pseudo_mu`` selects the pseudo-frictional analysis, with its contacts by gap
    ``contact_gap`` and its force solution ``pseudo_rule`` (both only there).
    ``frame_analysis`` (``"module:Class"``, :func:`~jamflow.analysis.frame.load_frame_analysis`)
    names the :class:`~jamflow.analysis.frame.FrameAnalysis` subclass that makes the standard
    rows. The key names every setting: it is
    under this name that a thinned frame keeps its row (:func:`thinned_rows`), which
    ``FrameAnalysis.run`` takes in place of a network.

    Parameters
    ----------
    attrs : dict
        The run's attributes.
    path : str or Path
        The run file's name, for error messages.
    mu : float, optional
        Friction coefficient; default the run's.
    rattler_rule : {"angle", "one_contact"}, optional
        Rattler rule; default the SI's for the run's protocol.
    pseudo_mu : float or "inf", optional
        Run the pseudo-frictional analysis with this friction.
    contact_gap : float, optional
        Pseudo-frictional contacts by gap, in units of σ.
    pseudo_rule : str, optional
        Pseudo-frictional force solution (``least_friction`` or ``forced``).
    progress : bool
        Show a progress bar.
    total : int, optional
        Number of frames, for the progress bar.
    frame_analysis : str, optional
        ``"module:Class"`` of a FrameAnalysis subclass.
    **settings
        Other fields of AnalysisParams.

    Returns
    -------
    tuple of (FrameAnalysis, dict, str)
        The analysis, the identity columns of its rows and its row key.

    Raises
    ------
    KeyError
        If the run records no ``mu`` and none is given.
    ValueError
        If pseudo-frictional settings are given without ``pseudo_mu``, or do not apply.
    """
    params = attrs.get("params", {}) or {}
    settings = {name: value for name, value in settings.items() if value is not None}
    if mu is None:
        if "mu" not in params:
            raise KeyError(f"{path}: the run records no friction coefficient 'mu'; pass --mu")
        mu = float(params["mu"])
    identity = run_identity(attrs)
    if rattler_rule is None:
        rattler_rule = default_rattler_rule(identity["protocol"], identity["rate"])
    ana_params = AnalysisParams(mu=mu, rattler_rule=rattler_rule, shear_rate=identity["rate"],
                                **settings)
    identity.update({"mu": mu, "epsilon": ana_params.resolved_epsilon,
                     "analysis_mode": STANDARD_MODE, "pseudo_mu": math.nan})
    analysis = load_frame_analysis(frame_analysis)(ana_params, progress=progress, total=total)
    extra = {} if frame_analysis is None else {"frame_analysis": frame_analysis}
    if pseudo_mu is not None:
        if frame_analysis is not None:
            raise ValueError("--frame-analysis applies to the standard analysis only; the "
                             "pseudo-frictional one has its own")
        analysis = _pseudo_analysis(path, ana_params, pseudo_mu, settings.get("epsilon"),
                                    contact_gap, pseudo_rule, progress, total)
        identity.update({"epsilon": PSEUDO_EPSILON, "analysis_mode": PSEUDO_MODE,
                         "pseudo_mu": analysis.pseudo_mu})
        extra = {"contact_gap": analysis.contact_gap, "pseudo_rule": analysis.rule}
    elif contact_gap is not None or pseudo_rule is not None:
        raise ValueError("--contact-gap and --pseudo-rule apply to the pseudo-frictional "
                         "analysis only (add --pseudo-frictional)")
    key = json.dumps({**row_key_settings(ana_params), "analysis_mode": identity["analysis_mode"],
                      "pseudo_mu": identity["pseudo_mu"], **extra}, sort_keys=True)
    return analysis, identity, key


#: the fields of AnalysisParams that every thinned frame's row key names; a field added since
#: is named only where it differs from its default, so rows recorded before it are still found
ROW_KEY_FIELDS = ("mu", "epsilon", "weak_as_sliding", "weak_threshold", "contacts",
                  "finite_force", "k", "l", "rattler_rule", "shear_rate")


def row_key_settings(params: AnalysisParams) -> dict:
    """The settings a row key names (:data:`ROW_KEY_FIELDS`, then any other field of
    ``params`` away from its default).

    Parameters
    ----------
    params : AnalysisParams
        The analysis settings of a row.

    Returns
    -------
    dict
        Setting name -> value, as the row key spells them.
    """
    defaults = {f.name: f.default for f in dataclasses.fields(AnalysisParams)}
    return {name: value for name, value in params.as_dict().items()
            if name in ROW_KEY_FIELDS or value != defaults.get(name)}


def frame_meta(fr, identity: dict, q: int, attrs: dict) -> dict:
    """The identity, frame and relaxation columns that open a frame's row.

    Parameters
    ----------
    fr : jamflow.io.runfile.Frame
        The frame.
    identity : dict
        The run's identity columns (:func:`run_identity` plus the analysis's).
    q : int
        The frame's position in the run, used when the frame has no ``index``.
    attrs : dict
        The run's attributes (its parameter set under ``"params"``).

    Returns
    -------
    dict
        ``identity`` with ``frame``, ``strain``, ``converged``, ``relax_steps`` and the
        columns of :func:`relaxation_columns`.
    """
    meta = dict(identity)
    meta["frame"] = int(getattr(fr, "index", q))
    meta["strain"] = float(fr.strain)
    fmeta = getattr(fr, "meta", {}) or {}
    meta["converged"] = bool(fmeta.get("converged", True))
    meta["relax_steps"] = int(fmeta.get("relax_steps", 0))
    meta.update(relaxation_columns(fmeta, fr.arrays, attrs.get("params", {}) or {}))
    return meta


def frame_network(fr):
    """The network a frame's row is computed from: one function for the kept frames of
    :func:`analyze_run` and the thinned frames of :func:`thinned_rows`, so both give the same
    row.

    Parameters
    ----------
    fr : jamflow.io.runfile.Frame
        The frame.

    Returns
    -------
    ContactNetwork
        Its contact network, with the streaming profile's origin in ``meta["origin"]``.
    """
    net = fr.network
    net.meta.setdefault("origin", tuple(fr.origin))  # ylo of the streaming profile
    return net


def thinned_rows(frame, attrs: dict, variants: list[dict]) -> dict[str, dict]:
    """The analysis columns of ``frame`` (a :class:`~jamflow.io.runfile.Frame`) for each variant
    (keyword arguments of :func:`run_analysis`), by row key: what a frame whose contacts are
    thinned away keeps, computed exactly as :func:`analyze_run` computes rows.

    Parameters
    ----------
    frame : jamflow.io.runfile.Frame
        The frame, with its contacts.
    attrs : dict
        The run's attributes.
    variants : list of dict
        Keyword arguments of :func:`run_analysis`, one dict per analysis variant.

    Returns
    -------
    dict
        Row key -> the analysis columns of the frame under that variant.
    """
    network = frame_network(frame)
    rows = {}
    for kw in variants:
        analysis, identity, key = run_analysis(attrs, **kw)
        meta = frame_meta(frame, identity, frame.index, attrs)
        full = analysis.single_frame(meta, network)
        rows[key] = {c: v for c, v in full.items() if c not in meta}
    return rows


def relaxation_columns(fmeta: dict, arrays: dict, params: dict) -> dict:
    """``force_balanced fmax_contacts tmax_contacts relax_time`` of a frame.

    Run files written before the force-balance check lack them: the residuals are then
    recomputed from the stored contacts (:mod:`jamflow.io.forcebalance`) against the run's
    ``qs_tol``, and the relaxation time is relax_steps x the model's dt (the only relaxation
    dt there was).

    Parameters
    ----------
    fmeta : dict
        The frame's stored metadata.
    arrays : dict
        The frame's stored per-contact arrays (for the recomputed residuals).
    params : dict
        The run's parameter set (``qs_tol``, ``qs_tol_rel``, ``dt``).

    Returns
    -------
    dict
        ``force_balanced`` (bool), ``fmax_contacts``, ``tmax_contacts`` (force units
        ε/σ and ε) and ``relax_time`` (time units).
    """
    if "fmax_contacts" in fmeta:
        out = {key: fmeta[key] for key in ("fmax_contacts", "tmax_contacts", "force_balanced")}
    else:
        out = balance_meta(arrays, float(params.get("qs_tol", 1e-9)),
                           float(params.get("qs_tol_rel", QS_TOL_REL)))
        out.pop("fscale_contacts")
    out["force_balanced"] = bool(out["force_balanced"])
    out["relax_time"] = float(fmeta.get("relax_time", int(fmeta.get("relax_steps", 0))
                                        * float(params.get("dt", 0.0))))
    return out


def analyze_run(
    path: str | Path,
    labels: dict | None = None,
    progress: bool = False,
    **settings,
) -> pd.DataFrame:
    """Per-frame table of a run.

    ``settings`` are the analysis settings, keywords named by
    :data:`jamflow.analysis.options.OPTIONS` (``mu``, ``epsilon``, ``weak_as_sliding``,
    ``contacts``, ``k``, ``l``, ``rattler_rule``, ``pseudo_mu``, ``contact_gap``,
    ``pseudo_rule``, ``frame_analysis``); None or left out takes the default. ``mu`` defaults
    to the run's parameter set, ``rattler_rule`` to the SI's rule for the run's protocol
    (:func:`jamflow.analysis.rattlers.default_rattler_rule`). The run's shear rate sets the
    streaming profile of the kinetic stress.

    ``pseudo_mu`` (inf or > 0) runs the pseudo-frictional analysis of a frictionless run
    instead (:mod:`jamflow.analysis.pseudofrictional`, SI Fig. 6c-d), with contacts by gap
    ``contact_gap`` (delta in units of the small diameter; None: the stored contacts) and the
    force solution ``pseudo_rule`` (default ``least_friction``). Every row says which analysis
    made it: ``analysis_mode`` ("standard" or "pseudo_frictional") and ``pseudo_mu`` (NaN for
    standard rows).

    A frame thinned by ``store_every`` contributes the row it recorded for these settings; a
    frame that recorded none is an error that names the settings it has.

    Parameters
    ----------
    path : str or Path
        The per-run HDF5 file (``jamflow simulate`` or ``jamflow ingest``).
    labels : dict, optional
        Extra constant columns for every row (``jamflow analyze --label KEY=VALUE``).
    progress : bool
        Show a progress bar over the frames.
    **settings
        The analysis settings above, by name.

    Returns
    -------
    pandas.DataFrame
        One row per frame: the run's identity, the frame's strain and relaxation columns,
        then the analysis columns (docs/guide/frame-table.md).

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    ValueError
        If a thinned frame recorded no row for these settings, or a setting does not apply
        (e.g. ``contact_gap`` without ``pseudo_mu``).
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no run file {path}")
    with open_run(path) as run:
        attrs = dict(run.attrs)
        analysis, identity, key = run_analysis(attrs, path, progress=progress, total=len(run),
                                               **settings)
        identity.update(labels or {})

        def frames():
            for q in range(len(run)):
                fr = run.frame(q)
                meta = frame_meta(fr, identity, q, attrs)
                if getattr(fr, "kept", True):
                    yield meta, frame_network(fr)
                elif key in fr.rows:
                    yield meta, fr.rows[key]
                else:
                    have = "; ".join(fr.rows) or "none"
                    raise ValueError(
                        f"{path}: frame {fr.index} was thinned (store_every) and recorded no "
                        f"row for the settings {key}; it has: {have}. Add the variant to the "
                        "campaign entry (the simulation then reruns) or analyse with those "
                        "settings")

        table = analysis.run(frames())
    return table


def _pseudo_analysis(path, ana_params, pseudo_mu, epsilon, contact_gap, rule, progress, total):
    """The pseudo-frictional FrameAnalysis of a frictionless run."""
    if ana_params.mu != 0:
        raise ValueError(f"{path}: the pseudo-frictional analysis is for frictionless runs "
                         f"(mu = 0); this one has mu = {ana_params.mu:g}")
    if epsilon is not None:
        raise ValueError("--epsilon does not apply to the pseudo-frictional analysis: its "
                         "mobilized contacts come from the force solution")
    if contact_gap is not None and ana_params.contacts != "geometric":
        raise ValueError(f"--contact-gap replaces the contact list; it does not combine with "
                         f"--contacts {ana_params.contacts}")
    return PseudoFrictionalAnalysis(ana_params, pseudo_mu, progress=progress, total=total,
                                    contact_gap=contact_gap,
                                    rule=DEFAULT_PSEUDO_RULE if rule is None else rule)
