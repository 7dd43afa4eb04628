"""The per-frame rigidity analysis: one contact network in, one table row out.

For one frame (SI sections II-VI):

1. choose the contacts that count (all geometric ones, or only force-bearing ones);
2. remove rattlers recursively (:mod:`jamflow.analysis.rattlers`);
3. find mobilized contacts among the rest (:mod:`jamflow.analysis.mobilization`);
4. count Z, Z_NR, n_m and Z_mu = Z_NR - n_m;
5. build the graph of non-rattlers -- a sticking contact is a double edge, a mobilized one a
   single edge; frictionless (mu = 0) contacts are single edges -- and play the (k, l) pebble
   game, (3, 2) frictional or (2, 2) frictionless by default (:mod:`jamflow.analysis.rigidity`);
6. rigid clusters, redundant and stressed bonds, floppy modes;
7. percolation of the largest cluster by winding numbers and P_inf
   (:mod:`jamflow.analysis.percolation`);
8. stress tensor and force statistics.

In a quasi-static frame (``meta["protocol"] == "quasistatic"`` in :class:`FrameAnalysis`)
rigidity needs finite forces: a frame with pressure below 1e-7 (:data:`JAMMED_PRESSURE`) is
unjammed, so its rigid cluster does not percolate (``percolating`` False, ``P_inf`` 0; the
cluster's own columns keep what the game found). The SI (section V, Fig. 5a) calls rigidity
without finite forces "an artifact of inadequate numerical relaxation": overlaps that the
relaxation left at forces of the balance tolerance, not a network that carries load.

All of it runs in one locality order of the frame (``jamflow.analysis._frame_passes``): particles
along a path through space, contacts sorted by their lower end, the geometry computed once; the
results are mapped back to the network's numbering and equal those of the stages run one by
one in that numbering (``tests/test_frame_fast.py``).

:class:`FrameAnalysis` runs this over many frames in the prepare / single_frame / conclude
pattern of MDAnalysis' ``AnalysisBase`` and collects the rows into a pandas DataFrame.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field

import numpy as np

from jamflow._arrays import read_only
from jamflow.analysis import _frame_passes
from jamflow.analysis.mobilization import default_epsilon
from jamflow.analysis.percolation import _windings_local
from jamflow.analysis.rattlers import _remove_rattlers, check_rattler_rule, min_contact_angle
from jamflow.analysis.rigidity import PebbleGameResult, check_kl, pebble_game, pebble_game_local
from jamflow.analysis.rigidity._locality import spatial_order
from jamflow.analysis.stress import kinetic_stress, pressure
from jamflow.io.network import FINITE_FORCE, ContactNetwork

#: Pressure below which a quasi-static frame carries no finite forces, so it is unjammed and
#: has no percolating rigid cluster (SI Fig. 5a defines finite forces as P > 1e-7).
JAMMED_PRESSURE = FINITE_FORCE

#: contact criteria of :meth:`jamflow.io.network.ContactNetwork.contact_mask`
CONTACT_RULES = ("geometric", "force", "gap")


@dataclass(frozen=True)
class AnalysisParams:
    """Settings of the per-frame analysis.

    Attributes
    ----------
    mu : float
        Friction coefficient of the contacts (0 = frictionless).
    epsilon : float or None
        Mobilization threshold: mobilized when ``|f_t|/|f_n| > mu - epsilon``. ``None`` takes the
        SI's value for ``mu`` (1e-12 for mu = 1, 1e-8 for mu = 0.1).
    weak_as_sliding : bool
        Also count contacts with ``|f_n| < weak_threshold`` as sliding (SI section V.B).
    weak_threshold : float
        Normal force (ε/σ) below which a contact is weak, 1e-7 by default.
    contacts : {"geometric", "force", "gap"}
        Which contacts count for rattlers, Z and the graph: every touching pair, only those
        with ``|f| >= finite_force``, or every pair of a network built by
        :meth:`~jamflow.io.network.ContactNetwork.with_gap_contacts` (contacts by gap).
    finite_force : float
        Threshold of a finite (force-bearing) contact, 1e-7 in the SI.
    k : int or None
        Pebbles per vertex of the game; ``None`` (with ``l``) picks 3 with friction and 2
        without.
    l : int or None
        Trivial motions of the game, ``l <= k``; ``None`` (with ``k``) picks 2.
    rattler_rule : {"angle", "one_contact"}
        Rattler removal with friction (:mod:`jamflow.analysis.rattlers`): the SI uses ``angle`` for
        quasi-static (force-balanced) frames and ``one_contact`` for finite-rate ones; see
        :func:`jamflow.analysis.rattlers.default_rattler_rule`.
    shear_rate : float
        Lees-Edwards shear rate of the frames (0 at rest): the kinetic stress is taken relative
        to its streaming profile (:func:`jamflow.analysis.stress.stress_tensor`). A property of the
        run, not a choice of the analysis.

    Raises
    ------
    ValueError
        If a setting is out of range: ``mu`` negative or not finite, ``epsilon`` negative, an
        unknown ``contacts`` or ``rattler_rule``, only one of ``k`` and ``l``, or ``l > k``.
    """

    mu: float
    epsilon: float | None = None
    weak_as_sliding: bool = False
    weak_threshold: float = FINITE_FORCE
    contacts: str = "geometric"
    finite_force: float = FINITE_FORCE
    k: int | None = None
    l: int | None = None
    rattler_rule: str = "angle"
    shear_rate: float = 0.0

    def __post_init__(self):
        check_rattler_rule(self.rattler_rule)
        if not math.isfinite(self.shear_rate):
            raise ValueError(f"shear_rate must be finite, got {self.shear_rate}")
        if not (self.mu >= 0 and math.isfinite(self.mu)):
            raise ValueError(f"mu must be a finite number >= 0, got {self.mu}")
        if self.epsilon is not None and not self.epsilon >= 0:
            raise ValueError(f"epsilon must be >= 0, got {self.epsilon}")
        if self.contacts not in CONTACT_RULES:
            raise ValueError(f"contacts must be one of {CONTACT_RULES}, got {self.contacts!r}")
        if (self.k is None) != (self.l is None):
            raise ValueError("give both k and l, or neither")
        if self.k is not None:
            check_kl(self.k, self.l)
            if self.l > self.k:
                raise ValueError(
                    f"(k, l) = ({self.k}, {self.l}): rigid clusters need the lower range l <= k"
                )

    @property
    def frictional(self) -> bool:
        return self.mu > 0

    @property
    def kl(self) -> tuple[int, int]:
        if self.k is not None:
            return int(self.k), int(self.l)
        return (3, 2) if self.frictional else (2, 2)

    @property
    def resolved_epsilon(self) -> float:
        return default_epsilon(self.mu) if self.epsilon is None else float(self.epsilon)

    def as_dict(self) -> dict:
        d = asdict(self)
        d["epsilon"] = self.resolved_epsilon
        d["k"], d["l"] = self.kl
        return d


@dataclass(frozen=True, eq=False)
class FrameResult:
    """Everything the analysis found in one frame. Arrays are read-only.

    Attributes
    ----------
    row : dict
        The per-frame numbers (see ``ROW_COLUMNS``).
    rattler : (N,) bool
        Particle removed as a rattler (recursively).
    counted : (C,) bool
        Contacts that count (geometric or force-bearing).
    kept : (C,) bool
        Counted contacts between non-rattlers: the edges of the graph.
    mobilized : (C,) bool
        Mobilized among the kept contacts (False elsewhere).
    vertex_cluster : (N,) int
        Rigid-cluster label of each particle; -1 for rattlers and particles in no cluster.
    largest_cluster : int
        Label of the largest cluster, or -1.
    percolating : bool
        The largest cluster spans the box in both directions.
    game : PebbleGameResult
        The pebble game on the non-rattler graph, as it was played: in the frame's locality
        order (``jamflow.analysis._frame_passes``), its vertices 0..N_NR-1 are the non-rattlers
        numbered along a path through space and its edges the kept contacts sorted by their lower
        end (a sticking contact twice). Its counts are the row's; ``vertex_cluster`` above is its
        labelling in the network's numbering.
    """

    row: dict
    rattler: np.ndarray
    counted: np.ndarray
    kept: np.ndarray
    mobilized: np.ndarray
    vertex_cluster: np.ndarray
    largest_cluster: int
    percolating: bool
    game: PebbleGameResult = field(repr=False)


ROW_COLUMNS = (
    "n_particles n_contacts n_rattlers n_nonrattlers Z Z_NR n_m Z_mu "
    "k l n_bonds n_independent n_redundant n_stressed redundant_fraction n_floppy "
    "floppy_per_particle n_clusters largest_cluster_size largest_cluster_fraction "
    "largest_cluster_fraction_nr spans_x spans_y percolating P_inf P_inf_nr "
    "sxx sxy syx syy pressure shear_stress mean_contact_force mean_total_force "
    "finite_force_fraction"
).split()



def _lap(timings: dict | None, stage: str, t0: float) -> float:
    if timings is None:
        return t0
    t = time.process_time()
    timings[stage] = timings.get(stage, 0.0) + (t - t0)
    return t


def analyze_frame(network: ContactNetwork, params: AnalysisParams,
                  timings: dict | None = None) -> FrameResult:
    """Run the rigidity analysis of one frame: rattlers, mobilized contacts, the pebble game,
    rigid clusters, percolation and stress (the steps of the module docstring).

    Every stage runs in one locality order of the frame (``jamflow.analysis._frame_passes``:
    particles along a path through space, contacts by their lower end); the per-particle and
    per-contact results are mapped back to the network's numbering.

    Parameters
    ----------
    network : ContactNetwork
        The frame: N disks, C contacts with their forces (ε/σ), in a sheared periodic box.
    params : AnalysisParams
        Friction coefficient and the choices of the analysis.
    timings : dict, optional
        If given, receives the CPU seconds of each stage, added to what it holds
        (``benchmarks/bench_frame.py``).

    Returns
    -------
    FrameResult
        The table row (``row``, columns ``ROW_COLUMNS``) and the per-particle and per-contact
        arrays behind it.

    Raises
    ------
    ValueError
        If a position is not finite, or ``params.contacts == "gap"`` and the network was not
        built by :meth:`~jamflow.io.network.ContactNetwork.with_gap_contacts`.

    Examples
    --------
    An intact triangular lattice (Z = 6) with friction is one rigid, percolating cluster;
    diluted to half its bonds it loses most particles as rattlers and is floppy:

    >>> from jamflow.analysis.synthetic import lattice_network
    >>> res = analyze_frame(lattice_network(6, 6), AnalysisParams(mu=1.0))
    >>> res.row["Z"], res.row["n_clusters"], res.row["percolating"], res.row["P_inf"]
    (6.0, 1, True, 1.0)
    >>> res = analyze_frame(lattice_network(6, 6, keep=0.5, rng=1), AnalysisParams(mu=1.0))
    >>> res.row["n_rattlers"], res.row["n_floppy"], res.row["percolating"]
    (29, 5, False)

    Contacts at the Coulomb limit (``|f_t| = mu |f_n|``) are mobilized, one constraint each:

    >>> net = lattice_network(6, 6, tangential_ratio=1.0)
    >>> res = analyze_frame(net, AnalysisParams(mu=1.0))
    >>> res.row["n_m"], res.row["Z_mu"], int(res.mobilized.sum())
    (3.0, 3.0, 108)
    """
    t = time.process_time() if timings is not None else 0.0
    n = network.n_particles
    m = network.n_contacts
    box = network.box
    rule = CONTACT_RULES.index(params.contacts)
    max_gap = 0.0
    if params.contacts == "gap":
        if "contact_gap" not in network.meta:
            network.contact_mask("gap")  # raises its error
        max_gap = float(network.meta["contact_gap"])

    # -- one locality order for the whole frame
    pts, bad = _frame_passes.wrapped_cell_points(network.positions, box.Lx, box.Ly, box.xy)
    if bad >= 0:
        raise ValueError(f"positions[{bad}] = {network.positions[bad].tolist()} is not finite")
    rank = spatial_order(pts, n)
    del pts
    t = _lap(timings, "order", t)
    # -- geometry, once, in the caller's contact order; then the contacts in local order
    if params.frictional:
        sliding_ratio = params.mu - params.resolved_epsilon
        weak = params.weak_threshold if params.weak_as_sliding else -1.0
    else:
        sliding_ratio, weak = math.inf, -1.0
    radii_l = np.empty(n)
    radii_l[rank] = network.radii
    perm, li, lj, flags, sx, sy, net, fmag, sbb = _frame_passes.local_contacts(
        rank, radii_l, network.i, network.j, network.fn, network.ft, network.branch,
        network.shift, rule, max_gap, params.finite_force, sliding_ratio, weak,
        _frame_passes._RADIX_BITS)
    counted_l = (flags & _frame_passes.COUNTED).astype(bool)
    t = _lap(timings, "geometry", t)

    # -- rattlers, in local order
    frictionless = not params.frictional
    rattler_l, kept_l = _remove_rattlers(
        n, li, lj, perm, network.branch, counted_l, 3 if frictionless else 2,
        0.0 if frictionless else min_contact_angle(params.mu),
        not frictionless and params.rattler_rule == "angle",
    )
    n_nr = n - int(rattler_l.sum())
    n_counted = int(counted_l.sum())
    t = _lap(timings, "rattlers", t)

    # -- mobilization (mobilization.mobilized_contacts: the sliding flag of a kept contact)
    if params.frictional:
        mob_l = (flags & _frame_passes.SLIDING).astype(bool)
        mob_l &= kept_l
    else:
        mob_l = np.zeros(m, dtype=bool)
    del flags
    n_mob = int(mob_l.sum())
    t = _lap(timings, "mobilization", t)

    # -- the graph of non-rattlers and the game, vertices in local order (the game's own)
    nr_index, tu, tv, gi, gj, gsx, gsy = _frame_passes.build_graph(
        rattler_l, kept_l, mob_l, li, lj, sx, sy, params.frictional)
    n_kept = int(gi.size)
    del li, lj, sx, sy
    t = _lap(timings, "graph", t)
    k, l = params.kl
    if 1 <= l <= k:
        game = pebble_game_local(n_nr, tu, tv, k, l)
    else:  # l = 0: the plain game
        game = pebble_game(n_nr, np.stack([tu, tv], axis=1), k, l)
    del tu, tv
    t = _lap(timings, "game", t)

    z_all = 2.0 * n_counted / n if n else 0.0
    # per-non-rattler numbers of a frame without non-rattlers are undefined: NaN, not 0 (a 0
    # would put the frame into the Z_mu = 0 bin)
    z_nr = 2.0 * n_kept / n_nr if n_nr else math.nan
    n_m = n_mob / n_nr if n_nr else math.nan

    # -- clusters, numbered as the game in caller order numbers them (smallest particle first)
    labels_nr = np.asarray(game.vertex_cluster)
    vertex_cluster, to_caller = _frame_passes.caller_cluster_labels(
        rank, nr_index, labels_nr, game.n_clusters)
    sizes = np.bincount(labels_nr[labels_nr >= 0], minlength=game.n_clusters)
    sizes_caller = np.zeros_like(sizes)
    sizes_caller[to_caller] = sizes
    largest = int(np.argmax(sizes_caller)) if sizes.size else -1
    largest_size = int(sizes_caller[largest]) if sizes.size else 0
    t = _lap(timings, "clusters", t)

    spans_x = spans_y = percolating = False
    if largest >= 0:
        largest_local = int(np.flatnonzero(to_caller == largest)[0])
        psx, psy, pboth = _windings_local(n_nr, gi, gj, gsx, gsy, labels_nr,
                                          game.n_clusters, largest_local)
        spans_x = bool(psx[largest_local])
        spans_y = bool(psy[largest_local])
        percolating = bool(pboth[largest_local])
    del gi, gj, gsx, gsy
    t = _lap(timings, "percolation", t)

    # -- stress (stress.stress_tensor) and force statistics
    area = box.area
    sigma = -sbb / area
    if network.masses is not None and network.velocities is not None:
        sigma = sigma + kinetic_stress(network, params.shear_rate)
    mean_total = _frame_passes.net_force_mean(net, rattler_l)
    del net
    t = _lap(timings, "stress_forces", t)

    # -- back to the caller's numbering
    rattler = rattler_l[rank]
    counted, kept, mobilized = _frame_passes.contacts_to_caller(perm, counted_l, kept_l, mob_l)
    n_kf, sum_kf, n_finite = _frame_passes.kept_force_stats(kept, fmag, params.finite_force)
    t = _lap(timings, "map_back", t)

    n_bonds = game.n_edges
    n_floppy = game.n_floppy_modes if n_nr else 0
    row = dict(
        n_particles=n,
        n_contacts=n_counted,
        n_rattlers=n - n_nr,
        n_nonrattlers=n_nr,
        Z=z_all,
        Z_NR=z_nr,
        n_m=n_m,
        Z_mu=z_nr - n_m,
        k=k,
        l=l,
        n_bonds=n_bonds,
        n_independent=game.n_independent,
        n_redundant=game.n_redundant,
        n_stressed=game.n_stressed,
        # ratios over an empty set are undefined (NaN), not 0: a frame whose particles are all
        # rattlers has no floppy-mode density, and binning skips NaN
        redundant_fraction=game.n_redundant / n_bonds if n_bonds else math.nan,
        n_floppy=n_floppy,
        floppy_per_particle=n_floppy / n_nr if n_nr else math.nan,
        n_clusters=game.n_clusters,
        largest_cluster_size=largest_size,
        largest_cluster_fraction=largest_size / n if n else 0.0,
        largest_cluster_fraction_nr=largest_size / n_nr if n_nr else math.nan,
        spans_x=spans_x,
        spans_y=spans_y,
        percolating=percolating,
        P_inf=largest_size / n if percolating else 0.0,
        P_inf_nr=(largest_size / n_nr if percolating else 0.0) if n_nr else math.nan,
        sxx=float(sigma[0, 0]),
        sxy=float(sigma[0, 1]),
        syx=float(sigma[1, 0]),
        syy=float(sigma[1, 1]),
        pressure=pressure(sigma),
        # the stress that resists a positive shear (d xy/dt > 0) is positive: -sxy in the
        # compression-positive (LAMMPS pressure tensor) convention of sigma
        shear_stress=-float(sigma[0, 1]),
        mean_contact_force=sum_kf / n_kf if n_kf else math.nan,
        mean_total_force=float(mean_total),
        # over the contacts between non-rattlers, as mean_contact_force: the share of the
        # network the rigidity analysis sees that carries finite forces (rattlers' contacts,
        # force-free in a balanced frame, would dilute it)
        finite_force_fraction=n_finite / n_kf if n_kf else math.nan,
    )
    _lap(timings, "row", t)
    return FrameResult(
        row=row,
        rattler=read_only(rattler),
        counted=read_only(counted),
        kept=read_only(kept),
        mobilized=read_only(mobilized),
        vertex_cluster=read_only(vertex_cluster),
        largest_cluster=largest,
        percolating=percolating,
        game=game,
    )


def quasistatic_rigidity(row: dict) -> dict:
    """The percolation columns of a quasi-static frame's ``row``: unchanged when it carries
    finite forces (pressure >= :data:`JAMMED_PRESSURE`), else not percolating and P_inf = 0.

    A quasi-static state without finite forces is unjammed (SI Fig. 5a); the rigid cluster
    the pebble game finds in the overlaps its relaxation left at the balance tolerance is no
    rigidity (SI section V). ``largest_cluster_*`` and ``spans_*`` keep the game's cluster.

    Parameters
    ----------
    row : dict
        A row of :func:`analyze_frame` (needs ``pressure`` and ``n_nonrattlers``).

    Returns
    -------
    dict
        The columns to overwrite: empty for a jammed frame, else ``percolating``, ``P_inf``
        and ``P_inf_nr``.
    """
    if row["pressure"] >= JAMMED_PRESSURE:
        return {}
    return dict(percolating=False, P_inf=0.0,
                P_inf_nr=0.0 if row["n_nonrattlers"] else math.nan)


class FrameAnalysis:
    """Analyse a sequence of frames, one table row each (MDAnalysis ``AnalysisBase`` pattern).

    ``run`` takes an iterable of ``(meta, network)`` pairs; ``meta`` is a dict of frame
    identifiers (strain, frame index, convergence flags...) copied into the row ahead of the
    analysis numbers. In place of a network a pair may carry a dict: the analysis columns
    recorded for a frame whose contacts were thinned away (``store_every``), taken as they
    are. Subclasses may extend :meth:`prepare`, :meth:`single_frame` and :meth:`conclude`
    to add columns; :func:`load_frame_analysis` finds one by name for the workflow.

    Parameters
    ----------
    params : AnalysisParams
        The settings of every frame's analysis.
    progress : bool
        Show a tqdm progress bar.
    total : int, optional
        Number of frames, for the progress bar.

    Examples
    --------
    >>> from jamflow.analysis.synthetic import lattice_network
    >>> frames = (({"seed": s}, lattice_network(6, 6, keep=0.6, rng=s)) for s in range(3))
    >>> table = FrameAnalysis(AnalysisParams(mu=1.0)).run(frames)
    >>> table[["seed", "n_rattlers", "percolating", "P_inf"]]
       seed  n_rattlers  percolating     P_inf
    0     0           9         True  0.750000
    1     1           6         True  0.833333
    2     2           1         True  0.972222
    """

    def __init__(self, params: AnalysisParams, progress: bool = False, total: int | None = None):
        self.params = params
        self.progress = progress
        self.total = total

    def prepare(self):
        """Start a run of the analysis: called once by :meth:`run` before the first frame.

        The base class starts the list of rows, ``self.rows``. A subclass may override it to
        set up state of its own (counters, accumulators); it must call ``super().prepare()``.
        """
        self.rows: list[dict] = []

    def single_frame(self, meta: dict, network: ContactNetwork) -> dict:
        """The row of one frame: ``meta`` followed by the analysis numbers.

        Parameters
        ----------
        meta : dict
            The frame's identity columns (set, protocol, rate, seed, strain, frame, ...).
        network : ContactNetwork
            The frame's contacts.

        Returns
        -------
        dict
            The row: ``meta``, then the columns ``ROW_COLUMNS`` (a quasi-static frame without
            finite forces does not percolate, ``quasistatic_rigidity``).

        Notes
        -----
        The place for a per-frame quantity of your own: a subclass overrides it, calls
        ``super().single_frame(meta, network)`` and adds columns to the row it returns. Named
        in a config (``analysis: {frame_analysis: "module:Class"}``) or given to ``jamflow
        analyze --frame-analysis``, the subclass makes every row of the standard analysis, so
        its columns reach the per-frame tables and, if numeric, the aggregate. Rows of frames
        thinned by ``store_every`` are made by the same method when the simulation runs.
        """
        result = analyze_frame(network, self.params)
        row = dict(meta)
        row.update(result.row)
        if meta.get("protocol") == "quasistatic":
            row.update(quasistatic_rigidity(row))
        return row

    def conclude(self):
        """Finish a run: called once by :meth:`run` after the last frame.

        The base class turns ``self.rows`` into the table ``self.results`` (a pandas
        DataFrame), which :meth:`run` returns. A subclass may override it to add columns that
        need every frame (e.g. a difference to the previous frame) after calling
        ``super().conclude()``, or to replace ``self.results``.
        """
        import pandas as pd

        self.results = pd.DataFrame(self.rows)

    def run(self, frames: Iterable[tuple[dict, ContactNetwork]]):
        """Analyse every frame and collect the rows.

        Parameters
        ----------
        frames : iterable of (dict, ContactNetwork or dict)
            ``(meta, network)`` pairs; a dict in place of the network is a thinned frame's
            recorded row.

        Returns
        -------
        pandas.DataFrame
            One row per frame, in order (also kept as ``self.results``).
        """
        self.prepare()
        iterator = frames
        if self.progress:
            from tqdm import tqdm

            iterator = tqdm(frames, total=self.total, unit="frame", desc="analyse")
        for meta, network in iterator:
            if isinstance(network, dict):  # a thinned frame's recorded row
                self.rows.append({**meta, **network})
            else:
                self.rows.append(self.single_frame(meta, network))
        self.conclude()
        return self.results


def load_frame_analysis(spec: str | None) -> type[FrameAnalysis]:
    """The :class:`FrameAnalysis` subclass named ``spec``, ``"module:Class"``
    (``"mypkg.analysis:MyAnalysis"``); None is :class:`FrameAnalysis` itself.

    A ValueError says why a name cannot be used: not of the form ``module:Class``, a module
    that cannot be imported, no such class, or a class that is not a FrameAnalysis subclass.
    """
    if spec is None:
        return FrameAnalysis
    import importlib

    module_name, sep, class_name = str(spec).partition(":")
    if not sep or not module_name or not class_name.isidentifier():
        raise ValueError(f"{spec!r} is not of the form 'module:Class'")
    try:
        module = importlib.import_module(module_name)
    except Exception as exc:  # noqa: BLE001 - any failure of the user's module
        raise ValueError(f"cannot import {module_name!r} ({exc}); is it on PYTHONPATH?") from None
    cls = getattr(module, class_name, None)
    if cls is None:
        raise ValueError(f"module {module_name!r} has no {class_name!r}")
    if not (isinstance(cls, type) and issubclass(cls, FrameAnalysis)):
        raise ValueError(f"{spec!r} is not a subclass of jamflow.analysis.frame.FrameAnalysis")
    return cls
