"""Orders of work for the contracted game: what is close in space is played close in time.

Why
---
The game's work is linear in the number of edges (``search_visits``), but its time is set by
memory latency: each edge touches the state rows of its two ends, and a search touches the rows
of the vertices it visits. With edges in random order and vertex numbers that are random in
space (LAMMPS atom ids, for example) every one of those is a cache miss once the state (64
bytes a vertex) outgrows the L2 cache: about 450 ns an edge at N = 10^6 against 130 ns at
N = 4096. Played in the order of their ends, with vertices numbered along a path through
space, the working set is a front of a few thousand vertices, which stays in cache, and the game
itself does less work (a region grows from one side instead of from everywhere at once). So
the edges are played sorted by their lower end, in local numbers.

What depends on the order
-------------------------
Counts, ``stressed`` and the rigid clusters are properties of the matroid, independent of the
insertion order, so they come from the local order. ``independent`` is the greedy basis in the
caller's order; it is recomputed on demand by :func:`caller_order_replay`, which plays only the
stressed edges, region by region, in the caller's order. That is exact because every edge
outside the stressed regions is a coloop (in every basis) and the edge set of each stressed
region is a separator of the matroid (a circuit is connected and all its edges are stressed, so
it lies in one region), and because the (k, l) count matroid of a disjoint union of graphs is
the direct sum of theirs for ``l >= 1``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# the edge sort's first pass scatters into at most 2**RADIX_BITS buckets (edges_in_local_order)
RADIX_BITS = 10

# Local numbers
# -------------
# ``rank`` (n,) int32 maps a caller's vertex to its local number (an empty array: the identity).
# Everything after ``local_edges`` works on local numbers only: ``tu, tv`` are the edges' ends
# in local numbers, in the caller's edge order.


@njit(cache=True)
def local_edges(edges, n, rank):
    """The ends of an (E, 2) integer edge array in local numbers, checked in one pass.

    Returns ``(tu (E,) int32, tv (E,) int32, bad, why)``: ``bad`` is the first offending edge
    (-1 if none) and ``why`` 1 for an index outside 0..n-1, 2 for a self-loop.
    """
    m = edges.shape[0]
    relabel = rank.size > 0
    tu = np.empty(m, np.int32)
    tv = np.empty(m, np.int32)
    for e in range(m):
        a = edges[e, 0]
        b = edges[e, 1]
        if a < 0 or a >= n or b < 0 or b >= n:
            return tu, tv, e, 1
        if a == b:
            return tu, tv, e, 2
        tu[e] = rank[a] if relabel else a
        tv[e] = rank[b] if relabel else b
    return tu, tv, -1, 0


@njit(cache=True)
def spatial_order(points, n_cells_hint):
    """Vertex numbers along a boustrophedon path over square cells: (n,) int32 ``rank``.

    ``points`` is (n, d) float, d >= 2 (only the first two coordinates are used); about
    ``n_cells_hint`` cells cover the bounding box. ``rank[v]`` is v's position on the path,
    a permutation of 0..n-1. A counting sort: O(n + cells).
    """
    n = points.shape[0]
    rank = np.empty(n, np.int32)
    if n == 0:
        return rank
    x0 = points[0, 0]
    x1 = x0
    y0 = points[0, 1]
    y1 = y0
    for v in range(n):
        x0 = min(x0, points[v, 0])
        x1 = max(x1, points[v, 0])
        y0 = min(y0, points[v, 1])
        y1 = max(y1, points[v, 1])
    w = x1 - x0
    h = y1 - y0
    cells = max(n_cells_hint, 1)
    if w > 0 and h > 0:  # about square cells
        nx = min(max(int(round(np.sqrt(cells * w / h))), 1), cells)
        ny = max(int(round(cells / nx)), 1)
    elif w > 0:  # all points on a horizontal (or vertical, below) line
        nx, ny = cells, 1
    elif h > 0:
        nx, ny = 1, cells
    else:
        nx, ny = 1, 1
    sx = nx / w if w > 0 else 0.0
    sy = ny / h if h > 0 else 0.0
    cell = np.empty(n, np.int64)
    count = np.zeros(nx * ny + 1, np.int64)
    for v in range(n):
        ix = min(int((points[v, 0] - x0) * sx), nx - 1)
        iy = min(int((points[v, 1] - y0) * sy), ny - 1)
        if iy % 2:
            ix = nx - 1 - ix  # odd rows run backwards: consecutive cells stay neighbours
        c = iy * nx + ix
        cell[v] = c
        count[c + 1] += 1
    for c in range(nx * ny):
        count[c + 1] += count[c]
    for v in range(n):
        rank[v] = count[cell[v]]
        count[cell[v]] += 1
    return rank


@njit(cache=True)
def edges_in_local_order(n, tu, tv, radix_bits):
    """The edges sorted (stably) by their lower local end: ``(lu (E,) int32, lv (E,) int32)``.

    Edges with the same lower end keep the caller's order (so the copies of a double edge stay
    back to back). Nothing maps sorted edges back: the game's per-edge outputs in the caller's
    order follow from its per-vertex ones (:func:`stressed_in_caller_order`).

    One scatter into at most ``2**radix_bits`` buckets (:data:`RADIX_BITS`) by the high bits
    of the lower end, then a counting sort on the low bits inside each bucket, which is small
    enough to stay in cache. A single counting sort on the whole key scatters to N places at
    random and, at N = 10^6, costs half as much as the game itself.
    """
    m = tu.size
    # edges that arrive sorted (analyze_frame sorts the whole frame's contacts once) are
    # returned as they are: the stable sort would not move them
    in_order = True
    for e in range(1, m):
        if min(tu[e], tv[e]) < min(tu[e - 1], tv[e - 1]):
            in_order = False
            break
    if in_order:
        return tu, tv  # the game only reads them
    bits = 1
    while (1 << bits) < n:
        bits += 1
    hi_shift = max(bits - radix_bits, 0)
    n_buckets = ((max(n, 1) - 1) >> hi_shift) + 1
    low_mask = (1 << hi_shift) - 1
    bucket_start = np.zeros(n_buckets + 1, np.int64)
    for e in range(m):
        bucket_start[(min(tu[e], tv[e]) >> hi_shift) + 1] += 1
    for q in range(n_buckets):
        bucket_start[q + 1] += bucket_start[q]
    fill = bucket_start[:-1].copy()
    lu = np.empty(m, np.int32)
    lv = np.empty(m, np.int32)
    for e in range(m):
        q = min(tu[e], tv[e]) >> hi_shift
        p = fill[q]
        fill[q] = p + 1
        lu[p] = tu[e]
        lv[p] = tv[e]
    if hi_shift == 0:
        return lu, lv
    largest = 0
    for q in range(n_buckets):
        largest = max(largest, bucket_start[q + 1] - bucket_start[q])
    su = np.empty(largest, np.int32)  # one bucket at a time, in cache
    sv = np.empty(largest, np.int32)
    count = np.zeros(low_mask + 2, np.int64)
    for q in range(n_buckets):
        s = bucket_start[q]
        t = bucket_start[q + 1]
        count[:] = 0
        for p in range(s, t):
            count[(min(lu[p], lv[p]) & low_mask) + 1] += 1
        for d in range(low_mask + 1):
            count[d + 1] += count[d]
        for p in range(s, t):
            d = min(lu[p], lv[p]) & low_mask
            r = count[d]
            count[d] += 1
            su[r] = lu[p]
            sv[r] = lv[p]
        for p in range(s, t):
            lu[p] = su[p - s]
            lv[p] = sv[p - s]
    return lu, lv


@njit(cache=True)
def stressed_in_caller_order(tu, tv, region):
    """(E,) bool: both ends of the edge in one stressed region (``region`` per local vertex,
    its union-find root; see ``_contracted.play_contracted``)."""
    out = np.empty(tu.size, np.bool_)
    for e in range(tu.size):
        out[e] = region[tu[e]] == region[tv[e]]
    return out


@njit(cache=True)
def caller_order_replay(n, tu, tv, stressed, region):
    """The stressed edges, grouped by region and in the caller's order inside each region.

    ``region`` (n,) int32 is the region (union-find root) of each local vertex. The vertices of
    the regions of two or more vertices are numbered consecutively region by region, in local
    order inside a region (its spatial locality is kept). Returns ``(edge_ids (S,) int64,
    cu (S,) int32, cv (S,) int32, n_vertices)``: the replay game on ``n_vertices`` vertices with
    edges ``cu, cv`` decides the independence of the caller's edges ``edge_ids``.
    """
    m = tu.size
    size = np.zeros(n, np.int64)
    for x in range(n):
        size[region[x]] += 1
    start = np.zeros(n + 1, np.int64)  # first compact number of each region (by root)
    for r in range(n):
        start[r + 1] = start[r] + (size[r] if size[r] >= 2 else 0)
    n_vertices = start[n]
    compact = np.full(n, -1, np.int32)
    for x in range(n):
        r = region[x]
        if size[r] >= 2:
            compact[x] = start[r]
            start[r] += 1
    ecount = np.zeros(n + 1, np.int64)  # counting sort of the edges on their region's root
    for e in range(m):
        if stressed[e]:
            ecount[region[tu[e]] + 1] += 1
    for r in range(n):
        ecount[r + 1] += ecount[r]
    n_stressed = ecount[n]
    edge_ids = np.empty(n_stressed, np.int64)
    cu = np.empty(n_stressed, np.int32)
    cv = np.empty(n_stressed, np.int32)
    for e in range(m):  # stable: the caller's order inside each region
        if stressed[e]:
            r = region[tu[e]]
            p = ecount[r]
            ecount[r] = p + 1
            edge_ids[p] = e
            cu[p] = compact[tu[e]]
            cv[p] = compact[tv[e]]
    return edge_ids, cu, cv, n_vertices


@njit(cache=True)
def caller_labels(label_local, rank, n_clusters):
    """Cluster labels, numbered in order of each cluster's smallest caller vertex.

    ``label_local`` (n,) holds the labels of the local vertices (-1: no cluster). Returns
    ``(label (n,) int64, by caller vertex; label_of_local (n,) int64, the same labels by local
    vertex)``.
    """
    n = label_local.size
    relabel = rank.size > 0
    renum = np.full(max(n_clusters, 1), -1, np.int64)
    label = np.full(n, -1, np.int64)
    label_of_local = np.full(n, -1, np.int64)
    next_label = 0
    for v in range(n):
        x = rank[v] if relabel else v
        c = label_local[x]
        if c < 0:
            continue
        if renum[c] < 0:
            renum[c] = next_label
            next_label += 1
        label[v] = renum[c]
        label_of_local[x] = renum[c]
    return label, label_of_local
