"""The (k, l) pebble game on multigraphs: independence, rigid clusters and stressed regions.

This implements the pebble game of Jacobs & Hendrickson (1997) in the general (k, l) form of
Lee & Streinu (2008), as described in SI section II. Each vertex starts with ``k`` pebbles; an
edge is independent when ``l + 1`` pebbles can be gathered on its two ends. ``(2, 2)`` is the
frictionless game and ``(3, 2)`` the frictional one used by the SI for periodic boxes (a
sticking contact is a double edge, a sliding one a single edge); ``(3, 3)`` is Henkes et al.
(2016); ``(2, 3)`` is the bar-joint framework in the open plane.

For ``1 <= l <= k`` the game runs on the graph whose stressed regions are contracted to single
vertices (``jamflow.analysis.rigidity._contracted``: near-linear work), with its edges played in a
spatial order (``jamflow.analysis.rigidity._locality``: near-linear time); ``independent`` in the
caller's order is then recomputed on demand. The other ``(k, l)`` use the plain game
(``jamflow.analysis.rigidity._pebble_core``). Both give identical results.

>>> import numpy as np
>>> from jamflow.analysis.rigidity import pebble_game
>>> triangle = np.array([[0, 1], [1, 2], [2, 0]])
>>> res = pebble_game(3, triangle, k=2, l=3)        # a rigid triangle in the plane
>>> res.n_floppy_modes, res.independent.tolist()
(0, [True, True, True])
>>> res = pebble_game(3, triangle, k=2, l=2)        # on a torus, a triangle is floppy
>>> res.n_floppy_modes, res.vertex_cluster.tolist()
(1, [-1, -1, -1])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jamflow._arrays import read_only
from jamflow.analysis.rigidity import _contracted, _locality, _pebble_core

__all__ = ["PebbleGameResult", "pebble_game", "pebble_game_local", "check_kl"]


def check_kl(k: int, l: int) -> tuple[int, int]:
    """Validate ``(k, l)``: integers with ``k >= 1`` and ``0 <= l < 2k`` (the matroidal range).

    Parameters
    ----------
    k : int
        Pebbles per vertex (degrees of freedom of a body: 2 for a point, 3 for a disk).
    l : int
        Trivial motions of the whole graph (2 translations on a torus, 3 in the open plane).

    Returns
    -------
    tuple of int
        ``(k, l)`` as Python ints.

    Raises
    ------
    ValueError
        If either is not an integer or ``(k, l)`` is outside ``k >= 1, 0 <= l < 2k``.
    """
    if int(k) != k or int(l) != l:
        raise ValueError(f"(k, l) must be integers, got ({k!r}, {l!r})")
    k, l = int(k), int(l)
    if k < 1 or not (0 <= l < 2 * k):
        raise ValueError(
            f"(k, l) = ({k}, {l}) is outside the range 0 <= l < 2k where the pebble game works"
        )
    return k, l


@dataclass(frozen=True, eq=False)
class PebbleGameResult:
    """Outcome of :func:`pebble_game`. All arrays are read-only.

    Not built by hand: :func:`pebble_game` returns it.

    Attributes
    ----------
    k : int
        Pebbles per vertex of the game played.
    l : int
        Trivial motions of the game played.
    n_vertices : int
        Vertices of the graph (``n`` below).
    n_edges : int
        Edges of the graph (``E`` below), parallel edges counted each.
    independent : (E,) bool
        Edge was covered by a pebble when the edges were inserted in the given order. For the
        contracted game it is computed on first access, by replaying only the stressed edges in
        the given order (every other edge is independent in any order); nothing else needs it.
    stressed : (E,) bool
        Edge lies on a circuit of the (k, l)-sparsity matroid, i.e. in an over-constrained
        region: every redundant edge and every independent edge of the smallest tight block a
        redundant edge closes. Independent of insertion order.
    n_independent : int
        Independent edges (the rank of the edge set in the sparsity matroid).
    n_redundant : int
        ``n_edges - n_independent``.
    n_stressed : int
        Edges with ``stressed`` set.
    n_free_pebbles : int
        ``k * n - n_independent``.
    n_floppy_modes : int
        ``n_free_pebbles - l``: floppy modes beyond the ``l`` trivial motions.
    vertex_cluster : (n,) int
        Rigid-cluster label (0..C-1) of each vertex, clusters numbered in order of their
        smallest vertex; -1 for a vertex in no tight subgraph with at least two vertices.
        Lower range ``l <= k`` only.
    edge_cluster : (E,) int
        Label shared by both ends of an edge, or -1. Lower range only.
    n_clusters : int
        Rigid clusters ``C`` (lower range only).
    cluster_sizes : (C,) int
        Vertices per cluster.
    search_visits : int
        Vertices visited by all pebble searches of the contracted game (its work; -1 for the
        plain game). A cost diagnostic, used by ``benchmarks/bench_rigidity.py``.
    """

    k: int
    l: int
    n_vertices: int
    n_edges: int
    stressed: np.ndarray
    _n_independent: int
    _independent: np.ndarray | None
    # contracted game: the stressed region (union-find root) of each local vertex, from which
    # independent is replayed on first access; None for the plain game
    _region: np.ndarray | None
    _vertex_cluster: np.ndarray | None
    _n_clusters: int
    # the edges' ends (E,) in the game's local numbers and the cluster label (n,) of each local
    # vertex, for edge_cluster
    _end_u: np.ndarray
    _end_v: np.ndarray
    _label_of_end: np.ndarray | None
    search_visits: int = -1

    @property
    def independent(self) -> np.ndarray:
        if self._independent is None:
            # a cache on a frozen result: the value is a function of the inputs alone
            object.__setattr__(self, "_independent", read_only(self._replay_independent()))
        return self._independent

    def _replay_independent(self) -> np.ndarray:
        """The greedy basis in the caller's order: the stressed edges replayed region by
        region (see ``jamflow.analysis.rigidity._locality``); every other edge is a coloop."""
        ids, cu, cv, n_s = _locality.caller_order_replay(
            self.n_vertices, self._end_u, self._end_v, self.stressed, self._region
        )
        independent = np.ones(self.n_edges, np.bool_)
        width = _contracted.state_width(self.k)
        independent[ids] = _contracted.play_contracted(
            n_s, cu, cv, self.k, self.l, width, False
        )[0]
        return independent

    @property
    def n_independent(self) -> int:
        return self._n_independent

    @property
    def n_redundant(self) -> int:
        return self.n_edges - self.n_independent

    @property
    def n_stressed(self) -> int:
        return int(self.stressed.sum())

    @property
    def n_free_pebbles(self) -> int:
        return self.k * self.n_vertices - self.n_independent

    @property
    def n_floppy_modes(self) -> int:
        return self.n_free_pebbles - self.l

    def _need_clusters(self):
        if self._vertex_cluster is None:
            raise NotImplementedError(
                f"rigid clusters are implemented for the lower range l <= k only; "
                f"(k, l) = ({self.k}, {self.l}) is in the upper range, where clusters may share "
                f"a vertex"
            )

    @property
    def vertex_cluster(self) -> np.ndarray:
        self._need_clusters()
        return self._vertex_cluster

    @property
    def n_clusters(self) -> int:
        self._need_clusters()
        return self._n_clusters

    @property
    def edge_cluster(self) -> np.ndarray:
        self._need_clusters()
        lab = self._label_of_end
        if self.n_edges == 0:
            return read_only(np.zeros(0, np.int64))
        la = lab[self._end_u]
        lb = lab[self._end_v]
        return read_only(np.where(la == lb, la, -1))

    @property
    def cluster_sizes(self) -> np.ndarray:
        self._need_clusters()
        lab = self._vertex_cluster
        return read_only(np.bincount(lab[lab >= 0], minlength=self._n_clusters))


ALGORITHMS = ("auto", "contracted", "plain")


def _vertex_rank(positions, n: int, contracted: bool) -> np.ndarray:
    """(n,) int32 local number of each vertex along a path through space; empty: identity.

    ``positions`` are checked for both games; only the contracted game uses an order.
    """
    if positions is None:
        return np.zeros(0, np.int32)
    pts = np.asarray(positions, dtype=float)
    if pts.ndim != 2 or pts.shape[0] != n or pts.shape[1] < 2:
        raise ValueError(
            f"positions must have shape (n_vertices, d) with d >= 2, i.e. ({n}, 2), got "
            f"{pts.shape}"
        )
    if not np.all(np.isfinite(pts[:, :2])):
        bad = int(np.flatnonzero(~np.isfinite(pts[:, :2]).all(axis=1))[0])
        raise ValueError(f"positions[{bad}] = {pts[bad].tolist()} is not finite")
    if not contracted:
        return np.zeros(0, np.int32)
    return _locality.spatial_order(np.ascontiguousarray(pts[:, :2]), n)


def pebble_game(
    n_vertices: int, edges, k: int = 3, l: int = 2, algorithm: str = "auto", positions=None
) -> PebbleGameResult:
    """Play the (k, l) pebble game on a multigraph.

    Parameters
    ----------
    n_vertices : int
        Number of vertices ``n``; vertices are ``0 .. n - 1``.
    edges : array-like, (E, 2) int
        Edge list, inserted in the given order. Parallel edges are allowed (a sticking
        frictional contact is two parallel edges); self-loops are not.
    k : int
        Pebbles per vertex, ``k >= 1`` (3 for frictional disks, 2 for frictionless ones).
    l : int
        Trivial motions, ``0 <= l < 2k`` (2 in a periodic box, 3 in the open plane).
    algorithm : {"auto", "contracted", "plain"}
        ``"contracted"`` (range ``1 <= l <= k``, which holds (2, 2), (3, 2) and (3, 3)) plays
        the game on the graph whose stressed regions are shrunk to single vertices: an edge
        inside a region is rejected with no search and a search crosses a region in one step
        (near-linear cost). ``"plain"`` is the direct game on the original graph, for every
        ``0 <= l < 2k``. ``"auto"`` picks ``"contracted"`` where it applies. Both give the same
        result.
    positions : array-like, (n, d) float, d >= 2, optional
        Where the vertices are (the first two coordinates are used). Only the order of the
        contracted game's work depends on it: vertices are numbered along a path through space
        so that edges close in space are played close in time, which keeps the game's state in
        cache. Without it the vertex numbers themselves are taken as that order (right for
        lattices, wrong for LAMMPS atom ids). The result does not depend on it.

    Returns
    -------
    PebbleGameResult
        Independence, stressed edges, floppy modes and (lower range) rigid clusters.

    Raises
    ------
    ValueError
        If ``(k, l)``, ``n_vertices``, ``edges`` (shape, non-integer, out-of-range index,
        self-loop), ``algorithm`` or ``positions`` (shape, non-finite) are invalid.

    Examples
    --------
    A square with one diagonal is rigid in the plane, the bare square is not; the second
    diagonal is redundant and stresses every edge:

    >>> import numpy as np
    >>> square = [[0, 1], [1, 2], [2, 3], [3, 0]]
    >>> pebble_game(4, square, k=2, l=3).n_floppy_modes
    1
    >>> res = pebble_game(4, square + [[0, 2]], k=2, l=3)
    >>> res.n_floppy_modes, res.n_independent
    (0, 5)
    >>> res = pebble_game(4, square + [[0, 2], [1, 3]], k=2, l=3)
    >>> res.n_redundant, bool(res.stressed.all())
    (1, True)
    """
    k, l = check_kl(k, l)
    if int(n_vertices) != n_vertices or n_vertices < 0:
        raise ValueError(f"n_vertices must be a non-negative integer, got {n_vertices!r}")
    n = int(n_vertices)
    edges = np.asarray(edges)
    if edges.size == 0:
        edges = np.zeros((0, 2), np.int64)
    if edges.ndim != 2 or edges.shape[1] != 2:
        raise ValueError(f"edges must have shape (E, 2), got {edges.shape}")
    if not np.issubdtype(edges.dtype, np.integer):
        if not np.all(np.mod(edges, 1) == 0):
            raise ValueError("edges must hold integer vertex indices")
    if algorithm not in ALGORITHMS:
        raise ValueError(f"algorithm must be one of {ALGORITHMS}, got {algorithm!r}")
    contract_ok = 1 <= l <= k
    if algorithm == "contracted" and not contract_ok:
        raise ValueError(
            f"algorithm='contracted' needs 1 <= l <= k (stressed regions then are disjoint and "
            f"tight); got (k, l) = ({k}, {l})"
        )
    if n >= 2**31 or edges.shape[0] >= 2**31:
        raise ValueError("the pebble game indexes vertices and edges with int32")
    if not np.issubdtype(edges.dtype, np.integer) or edges.dtype.itemsize > 8:
        edges = edges.astype(np.int64)
    contracted = contract_ok and algorithm != "plain"
    rank = _vertex_rank(positions, n, contracted)
    tu, tv, bad, why = _locality.local_edges(edges, n, rank)
    if bad >= 0 and why == 1:
        raise ValueError(
            f"edge {bad} = {edges[bad].tolist()} has a vertex index out of range 0..{n - 1}"
        )
    if bad >= 0:
        raise ValueError(f"edge {bad} = {edges[bad].tolist()} is a self-loop")
    return _play(n, tu, tv, k, l, contracted, rank)


def pebble_game_local(n_vertices: int, tu: np.ndarray, tv: np.ndarray, k: int, l: int
                      ) -> PebbleGameResult:
    """:func:`pebble_game` (contracted, ``1 <= l <= k``) on edges already checked and in local
    numbers, the vertex numbers themselves the order of work (``positions=None``).
    ``analyze_frame`` builds its graph this way, in the frame's locality order, and skips the
    conversion pass.

    Parameters
    ----------
    n_vertices : int
        Number of vertices ``n``.
    tu : (E,) int32
        First end of each edge, ``0 <= tu < n``; not checked.
    tv : (E,) int32
        Second end of each edge, ``0 <= tv < n``, ``tv != tu``; not checked.
    k : int
        Pebbles per vertex.
    l : int
        Trivial motions, ``1 <= l <= k``.

    Returns
    -------
    PebbleGameResult
        As :func:`pebble_game` with ``edges = (tu, tv)``.

    Raises
    ------
    ValueError
        If ``(k, l)`` is invalid or outside ``1 <= l <= k``.
    """
    k, l = check_kl(k, l)
    if not 1 <= l <= k:
        raise ValueError(f"pebble_game_local needs 1 <= l <= k, got ({k}, {l})")
    return _play(int(n_vertices), np.ascontiguousarray(tu, np.int32),
                 np.ascontiguousarray(tv, np.int32), k, l, True, np.zeros(0, np.int32))


def _play(n, tu, tv, k, l, contracted, rank) -> PebbleGameResult:
    m = tu.size
    region = independent = None
    if contracted:
        width = _contracted.state_width(k)
        lu, lv = _locality.edges_in_local_order(n, tu, tv, _locality.RADIX_BITS)
        active_l, label_l, n_clusters, visits, region = _contracted.play_contracted(
            n, lu, lv, k, l, width
        )
        n_independent = int(active_l.sum())
        del lu, lv, active_l
        stressed = _locality.stressed_in_caller_order(tu, tv, region)
        label, label_of_end = _locality.caller_labels(label_l, rank, n_clusters)
        label = read_only(label)
    else:
        visits = -1  # the plain game does not count its search work
        e64, v64 = tu.astype(np.int64), tv.astype(np.int64)
        independent, stressed, peb, tail, head, off, inc = _pebble_core.play(n, e64, v64, k, l)
        n_independent = int(independent.sum())
        label = label_of_end = None
        n_clusters = 0
        if l <= k:
            label, n_clusters = _pebble_core.rigid_components(
                n, e64, v64, k, l, independent, peb, tail, head, off, inc
            )
            # the same numbering as the contracted game's: by smallest vertex
            label = label_of_end = read_only(
                _locality.caller_labels(label, rank, n_clusters)[0]
            )
    return PebbleGameResult(
        k=k,
        l=l,
        n_vertices=n,
        n_edges=m,
        stressed=read_only(stressed),
        _n_independent=n_independent,
        _independent=None if independent is None else read_only(independent),
        _region=None if region is None else read_only(region),
        _vertex_cluster=label,
        _n_clusters=int(n_clusters),
        _end_u=read_only(tu),
        _end_v=read_only(tv),
        _label_of_end=label_of_end,
        search_visits=int(visits),
    )
