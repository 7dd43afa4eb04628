"""The (k, l) pebble game with stressed-region contraction, for the range ``1 <= l <= k``.

Why contraction is exact
------------------------
A redundant edge closes a tight block (the vertices a failed pebble search reaches). In the
range ``1 <= l <= k`` two tight sets that share a vertex have a tight union, so the blocks of all
redundant edges seen so far merge into vertex-disjoint *stressed regions*, each tight. For a
tight set C the future greedy decisions are those of the contracted matroid M / cl(C), and
M / cl(C) is again a count matroid: the graph with C shrunk to a single vertex of weight ``l``
(sparsity asks ``|F(X)| <= w(X) - l`` with ``w = k`` on ordinary vertices). Proof sketch: for
any X that meets C, ``|E(X)| <= |E(X u C)| - |E(C)| + |E(X n C)|`` by supermodularity of spans,
so only sets that contain C or miss it constrain F, and for X containing C the budget left is
``k|X \\ C|``. So the game runs on a multigraph whose vertices are the regions (weight l, kept
in a union-find) and the unstressed vertices (weight k):

- an edge with both ends in one region is redundant with no search (``O(alpha)``); this is the
  shortcut that rejects the second copy of a sticking double edge inside a rigid region;
- a failed search visits only contracted vertices; its block merges into one region, whose
  out-edges are all internal (the block is closed), so the search cost is paid for by the
  vertices it removes from the contracted graph;
- a search for a free pebble crosses a whole region in one step.

The union of the blocks is exactly the set of stressed regions, so an edge is stressed iff its
two ends lie in one region (all independent edges inside a union of intersecting tight blocks
lie on a circuit; see ``_pebble_core.play``). Rigid clusters (maximal tight sets) are unions of
regions and vertices: the decomposition of ``_pebble_core.rigid_components`` runs on the
contracted graph, with weighted capacities.

Memory layout
-------------
Edge endpoints stay original vertex indices in ``eu``/``ev``; a contracted vertex is the
union-find root of an original one. The union-find parents are an (n,) int32 array, small
enough to stay in cache for the random lookups of an edge's two ends. All other per-vertex
state lives in one int32 row ``st[v]`` of 16 (for k <= 3) entries, one 64-byte cache line:
free pebbles, region size, search scratch, and the out-edges (at most k; each holds one of its
tail's pebbles) with their head vertices. A search step then touches one cache line per vertex
and never the (E,) edge arrays. Cache misses are still what sets the cost at large N when edges
arrive in random order, so ``pebble_game`` feeds this game its edges in a spatial order
(:mod:`jamflow.analysis.rigidity._locality`). Out-edge lists are kept for roots only; a root's
weight is ``l`` if it is a region (size >= 2) and ``k`` otherwise, and ``peb + nout == weight``
holds for every root.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# columns of the per-vertex state rows
PEB, NOUT, STAMP, PRED, PEDGE, ORIGIN, SIZE, LABEL, MARK = range(9)
OUT0 = 9  # out-edge ids in OUT0 .. OUT0+k-1, their head vertices in OUT0+k .. OUT0+2k-1
_STAMP_LIMIT = 2**31 - 8


def state_width(k: int) -> int:
    """Row length of the state array: the fields above rounded up to 64-byte lines."""
    return -(-(OUT0 + 2 * k) // 16) * 16


@njit(cache=True, inline="always")
def _root(uf, v):
    """Union-find root with path halving."""
    while uf[v] != v:
        p = uf[uf[v]]
        uf[v] = p
        v = p
    return v


@njit(cache=True, inline="always")
def _next_epoch(st, epoch):
    """Search stamps are int32: on wrap-around clear them (once per ~2e9 searches)."""
    epoch += 1
    if epoch >= _STAMP_LIMIT:
        st[:, STAMP] = 0
        epoch = 1
    return epoch


@njit(cache=True)
def _reverse_out_edge(st, k, eu, ev, f, old_tail, new_tail):
    """Edge f now leaves root ``new_tail``, which holds its old head, not ``old_tail``.

    Its new head is its other end, ``eu[f] + ev[f] - old head``: no per-edge orientation array
    is kept (the rows hold every out-edge's head).
    """
    last = st[old_tail, NOUT] - 1
    new_head = 0
    for j in range(last + 1):
        if st[old_tail, OUT0 + j] == f:
            new_head = np.int64(eu[f]) + np.int64(ev[f]) - st[old_tail, OUT0 + k + j]
            st[old_tail, OUT0 + j] = st[old_tail, OUT0 + last]
            st[old_tail, OUT0 + k + j] = st[old_tail, OUT0 + k + last]
            st[old_tail, NOUT] = last
            break
    j = st[new_tail, NOUT]
    st[new_tail, OUT0 + j] = f
    st[new_tail, OUT0 + k + j] = new_head
    st[new_tail, NOUT] = j + 1


@njit(cache=True)
def _search(a, b, k, uf, st, eu, ev, epoch, queue, move_pebble):
    """Breadth-first search from roots {a, b} along out-edges, stopping at the first root other
    than a and b that holds a free pebble.

    With ``move_pebble`` the pebble is brought to a or b (the path to it is reversed); without,
    the search only looks. A full end has no out-edges, so nothing is ever routed to it.
    Returns ``(found, n_visited)``; when nothing is found ``queue[:n_visited]`` holds exactly
    the roots reachable from {a, b} (stamped ``epoch``), a and b included.
    """
    st[a, STAMP] = epoch
    st[b, STAMP] = epoch
    st[a, ORIGIN] = a
    st[b, ORIGIN] = b
    queue[0] = a
    queue[1] = b
    qt = 2
    qh = 0
    while qh < qt:
        w = queue[qh]
        qh += 1
        for j in range(st[w, NOUT]):
            x = _root(uf, st[w, OUT0 + k + j])
            if st[x, STAMP] == epoch:
                continue
            st[x, STAMP] = epoch
            st[x, PRED] = w
            st[x, PEDGE] = st[w, OUT0 + j]
            st[x, ORIGIN] = st[w, ORIGIN]
            queue[qt] = x
            qt += 1
            if st[x, PEB] > 0:  # x is neither a nor b: both are stamped
                if move_pebble:
                    root = st[x, ORIGIN]
                    st[x, PEB] -= 1
                    y = x
                    while y != root:  # reverse the path root -> ... -> x
                        f = st[y, PEDGE]
                        t = st[y, PRED]
                        _reverse_out_edge(st, k, eu, ev, f, t, y)
                        y = t
                    st[root, PEB] += 1
                return True, qt
    return False, qt


@njit(cache=True)
def play_contracted(n, eu, ev, k, l, width, want_clusters=True):
    """Insert the edges in order on the region-contracted graph (``1 <= l <= k``).

    ``eu, ev`` are (E,) int32; ``width`` is :func:`state_width`. Returns ``(independent (E,),
    label (n,), n_clusters, search_visits, region (n,))``; ``label`` is the
    rigid-cluster label of each vertex (-1 outside every tight set of >= 2 vertices), 0 ..
    n_clusters - 1 in no particular order (``_locality.caller_labels`` numbers them in order of
    each cluster's smallest vertex); ``search_visits`` counts the contracted
    vertices visited by all searches (the work, as opposed to the time, which also pays for
    cache misses); ``region`` is each vertex's stressed region (its union-find root, int32; a
    vertex in no region is its own root). With ``want_clusters=False`` the decomposition is
    skipped (labels all -1, no clusters).
    """
    m = eu.size
    st = np.zeros((n, width), np.int32)
    uf = np.arange(n, dtype=np.int32)
    for v in range(n):
        st[v, PEB] = k
        st[v, SIZE] = 1
        st[v, LABEL] = -1
    active = np.zeros(m, np.bool_)
    queue = np.empty(max(n, 2), np.int32)
    epoch = 0
    visits = 0
    for e in range(m):
        ra = _root(uf, eu[e])
        rb = _root(uf, ev[e])
        if ra == rb:
            continue  # both ends in one stressed region: redundant, no search
        ok = True
        nv = 0
        while st[ra, PEB] + st[rb, PEB] < l + 1:
            epoch = _next_epoch(st, epoch)
            found, nv = _search(ra, rb, k, uf, st, eu, ev, epoch, queue, True)
            visits += nv
            if not found:
                ok = False
                break
        if ok:
            if st[ra, PEB] >= st[rb, PEB]:
                t = ra
                hv = ev[e]
            else:
                t = rb
                hv = eu[e]
            st[t, PEB] -= 1
            j = st[t, NOUT]
            st[t, OUT0 + j] = e
            st[t, OUT0 + k + j] = hv
            st[t, NOUT] = j + 1
            active[e] = True
            continue
        # Redundant: queue[:nv] is the block (closed, its l free pebbles on ra and rb). Merge it
        # into one region of weight l; every out-edge of the block is internal and is dropped.
        big = ra
        for q in range(nv):
            if st[queue[q], SIZE] > st[big, SIZE]:
                big = queue[q]
        total = 0
        for q in range(nv):
            r = queue[q]
            total += st[r, SIZE]
            uf[r] = big
        st[big, SIZE] = total
        st[big, PEB] = l
        st[big, NOUT] = 0

    for v in range(n):  # full path compression: from here on uf[v] is v's root
        uf[v] = _root(uf, v)
    label = np.full(n, -1, np.int32)
    if not want_clusters:
        return active, label, 0, visits, uf
    n_root_clusters, comp_visits = _contracted_components(n, eu, ev, k, l, active, uf, st,
                                                          epoch, queue)
    for v in range(n):
        label[v] = st[uf[v], LABEL]
    return active, label, n_root_clusters, visits + comp_visits, uf


@njit(cache=True, inline="always")
def _is_out_edge(st, k, x, f):
    for j in range(st[x, NOUT]):
        if st[x, OUT0 + j] == f:
            return True
    return False


@njit(cache=True)
def _contracted_components(n, eu, ev, k, l, active, uf, st, epoch, queue):
    """Maximal tight sets of the contracted graph, as ``st[root, LABEL]`` (-1: none).

    The decomposition of ``_pebble_core.rigid_components`` on contracted vertices: the reach R
    of an edge's ends with l pebbles locked on them, plus every root that cannot reach a free
    pebble, found from R outwards (see the loop). A region that joins no larger tight set is a
    cluster on its own. The result does not depend on the order in which edges are tested, so
    they are taken root by root (cache friendly) rather than in insertion order. Mutates the
    pebble state (the game is over). Returns ``(n_clusters, roots visited by the searches)``.
    """
    m = eu.size
    i32 = np.int32
    # incidence lists of the contracted graph: active edges between two different roots,
    # each entry (edge, other root)
    off = np.zeros(n + 1, np.int64)
    for e in range(m):
        if active[e]:
            ra = _root(uf, eu[e])
            rb = _root(uf, ev[e])
            if ra != rb:
                off[ra + 1] += 1
                off[rb + 1] += 1
    for v in range(n):
        off[v + 1] += off[v]
    fill = off[:-1].copy()
    inc = np.empty(off[n], i32)
    nbr = np.empty(off[n], i32)
    for e in range(m):
        if active[e]:
            ra = _root(uf, eu[e])
            rb = _root(uf, ev[e])
            if ra != rb:
                inc[fill[ra]] = e
                nbr[fill[ra]] = rb
                fill[ra] += 1
                inc[fill[rb]] = e
                nbr[fill[rb]] = ra
                fill[rb] += 1
    visits = 0
    anc = np.empty(max(n, 1), i32)  # K minus R, in order of joining
    fq = np.empty(max(n, 1), i32)  # forward-search queue
    n_clusters = 0
    base = 0  # membership marks of the current test (see below)
    for a in range(n):
        for p0 in range(off[a], off[a + 1]):
            b = nbr[p0]
            if b < a or st[a, LABEL] != -1 or st[b, LABEL] != -1:
                continue  # each edge once, from its lower root
            if st[a, PEB] + st[b, PEB] > l:
                continue  # a tight set holding a and b carries exactly l free pebbles
            while st[a, PEB] + st[b, PEB] < l:
                epoch = _next_epoch(st, epoch)
                found, nv = _search(a, b, k, uf, st, eu, ev, epoch, queue, True)
                visits += nv
                if not found:
                    raise RuntimeError("pebble game invariant broken: cannot gather l pebbles")
            if st[a, PEB] + st[b, PEB] > l:
                continue
            epoch = _next_epoch(st, epoch)
            hit, nr = _search(a, b, k, uf, st, eu, ev, epoch, queue, False)
            visits += nr
            if hit:
                continue
            if base >= _STAMP_LIMIT:
                st[:, MARK] = 0
                base = 0
            base += 3
            r_mark = base + 1  # in R
            k_mark = base + 2  # joined K
            x_mark = base + 3  # reaches a free pebble
            for q in range(nr):
                st[queue[q], MARK] = r_mark
            # R is the smallest tight set holding a and b; its maximal tight superset K adds
            # every root that cannot reach a free pebble (R is closed, so such a root's paths
            # all end in R). Each such root has a path into R through K, so K grows from R
            # over in-edges: a candidate (pebble-less, unlabelled in-neighbour of K) is
            # classified by a forward search that stops at the first free pebble (or at a
            # root already known to reach one, or a labelled root: the maximal tight sets are
            # disjoint, so it reaches one too). No pebble: the whole searched set joins K.
            # Pebble: the path to it is excluded. A search thus costs about the distance to a
            # free pebble, not the size of the pebble-less region upstream of R.
            nk = 0
            h = 0
            while h < nr + nk:
                x = queue[h] if h < nr else anc[h - nr]
                h += 1
                for p in range(off[x], off[x + 1]):
                    w = nbr[p]
                    mw = st[w, MARK]
                    if mw == r_mark or mw == k_mark or mw == x_mark:
                        continue
                    if st[w, PEB] > 0 or st[w, LABEL] != -1:
                        continue
                    if _is_out_edge(st, k, x, inc[p]):
                        continue  # not an in-edge of x
                    epoch = _next_epoch(st, epoch)
                    st[w, STAMP] = epoch
                    st[w, PRED] = w
                    fq[0] = w
                    ft = 1
                    fh = 0
                    hit = -1
                    while fh < ft and hit < 0:
                        u = fq[fh]
                        fh += 1
                        for j in range(st[u, NOUT]):
                            y = _root(uf, st[u, OUT0 + k + j])
                            my = st[y, MARK]
                            if my == r_mark or my == k_mark:
                                continue
                            if my == x_mark or st[y, PEB] > 0 or st[y, LABEL] != -1:
                                hit = u
                                break
                            if st[y, STAMP] == epoch:
                                continue
                            st[y, STAMP] = epoch
                            st[y, PRED] = u
                            fq[ft] = y
                            ft += 1
                    visits += ft
                    if hit >= 0:
                        u = hit
                        while True:
                            st[u, MARK] = x_mark
                            if u == w:
                                break
                            u = st[u, PRED]
                    else:
                        for q in range(ft):
                            st[fq[q], MARK] = k_mark
                            anc[nk] = fq[q]
                            nk += 1
            c = n_clusters
            n_clusters += 1
            for q in range(nr):
                st[queue[q], LABEL] = c
            for q in range(nk):
                st[anc[q], LABEL] = c
    for v in range(n):
        if uf[v] == v and st[v, SIZE] >= 2 and st[v, LABEL] == -1:
            st[v, LABEL] = n_clusters
            n_clusters += 1
    return n_clusters, visits
