"""numba kernels of the (k, l) pebble game on multigraphs.

State of the game
-----------------
``peb[v]``            free pebbles on vertex v (0..k)
``active[e]``         edge e has been inserted and is covered by a pebble (independent)
``tail[e], head[e]``  orientation of an active edge: covered by a pebble of ``tail[e]``
``off, inc``          CSR incidence lists: the edges touching v are ``inc[off[v]:off[v+1]]``

Out-edges of ``w`` are the active incident edges with ``tail == w``; each vertex keeps them in
``outs[w, :nout[w]]`` (at most k: every out-edge holds one of its pebbles). A directed search
moves a pebble from a vertex ``x`` to the search root by reversing the path root -> ... -> x.

Invariant used throughout (Lee & Streinu 2008): for any vertex set V',
``peb(V') + span(V') + out(V') = k |V'|``, where ``span`` counts active edges inside V' and
``out`` active edges leaving it. So a set reachable from {a, b} that holds no free pebble other
than those on a and b is closed (out = 0) and, when those are l pebbles, spans k|V'| - l
independent edges: it is tight.

All searches are breadth-first (they find the nearest free pebble, which keeps reversed paths
short) and use epoch stamps instead of clearing the visit arrays, so a search costs only the
vertices it reaches.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from jamflow.analysis._graph import incidence


@njit(cache=True)
def _move_out_edge(f, old_tail, new_tail, outs, nout):
    """Edge f now leaves ``new_tail`` instead of ``old_tail`` (out-lists of at most k edges)."""
    for j in range(nout[old_tail]):
        if outs[old_tail, j] == f:
            nout[old_tail] -= 1
            outs[old_tail, j] = outs[old_tail, nout[old_tail]]
            break
    outs[new_tail, nout[new_tail]] = f
    nout[new_tail] += 1


@njit(cache=True)
def _find_pebble_pair(a, b, k, peb, tail, head, outs, nout, stamp, epoch, parent, origin,
                      queue):
    """Bring one free pebble to ``a`` or ``b`` (whichever is nearer and not full).

    One breadth-first search from both ends at once: it costs about as much as the cheaper
    of two separate searches, which matters when one end sits deep in a rigid region with no
    pebble nearby. Returns ``(found, n_visited)``; after a failure the visited vertices
    ``queue[:n_visited]`` (stamped ``epoch``) are exactly those reachable from {a, b}.
    """
    qt = 0
    if peb[a] < k:
        stamp[a] = epoch
        origin[a] = a
        queue[qt] = a
        qt += 1
    if peb[b] < k:
        stamp[b] = epoch
        origin[b] = b
        queue[qt] = b
        qt += 1
    qh = 0
    while qh < qt:
        w = queue[qh]
        qh += 1
        for j in range(nout[w]):
            e = outs[w, j]
            x = head[e]
            if stamp[x] == epoch:
                continue
            stamp[x] = epoch
            parent[x] = e
            origin[x] = origin[w]
            queue[qt] = x
            qt += 1
            if peb[x] > 0 and x != a and x != b:
                root = origin[x]
                peb[x] -= 1
                y = x
                while y != root:
                    f = parent[y]
                    t = tail[f]
                    tail[f] = y
                    head[f] = t
                    _move_out_edge(f, t, y, outs, nout)
                    y = t
                peb[root] += 1
                return True, qt
    return False, qt


@njit(cache=True)
def _reach_pair(a, b, peb, head, outs, nout, stamp, epoch, queue):
    """Vertices reachable along out-edges from {a, b}, stopping at a free pebble elsewhere.

    Returns ``(n_reached, hit)``: the reached vertices are ``queue[:n_reached]``; ``hit`` is
    True when the search stopped at a vertex other than ``a``/``b`` holding a free pebble.
    """
    stamp[a] = epoch
    stamp[b] = epoch
    queue[0] = a
    queue[1] = b
    qt = 2
    qh = 0
    while qh < qt:
        w = queue[qh]
        qh += 1
        for j in range(nout[w]):
            x = head[outs[w, j]]
            if stamp[x] == epoch:
                continue
            stamp[x] = epoch
            queue[qt] = x
            qt += 1
            if peb[x] > 0:  # x is neither a nor b: both are stamped
                return qt, True
    return qt, False


@njit(cache=True)
def _find_root(parent, v):
    root = v
    while parent[root] != root:
        root = parent[root]
    while parent[v] != root:  # path compression
        nxt = parent[v]
        parent[v] = root
        v = nxt
    return root


@njit(cache=True)
def play(n, eu, ev, k, l):
    """Insert the edges in order. Returns the final state and the independent/stressed flags.

    Returns ``(independent (E,), stressed (E,), peb (n,), tail (E,), head (E,), off, inc)``.
    """
    m = eu.size
    off, inc = incidence(n, eu, ev, np.ones(m, np.bool_))
    peb = np.full(n, k, np.int64)
    active = np.zeros(m, np.bool_)
    tail = eu.copy()
    head = ev.copy()
    stressed = np.zeros(m, np.bool_)
    stamp = np.zeros(n, np.int64)
    parent = np.zeros(n, np.int64)
    origin = np.zeros(n, np.int64)
    queue = np.empty(n, np.int64)
    # out-edges of every vertex: at most k, one per pebble it has spent; searches walk these
    # instead of the full incidence lists
    outs = np.empty((n, k), np.int64)
    nout = np.zeros(n, np.int64)
    # Stressed regions, as a union-find over vertices. Each region is a union of intersecting
    # failed-search blocks. In the lower range (l <= k) two tight sets that share a vertex
    # share a tight intersection, their union is tight and no independent edge runs between
    # their two differences (count both sides with k|V| - l). So a region is tight and all of
    # its independent edges are stressed: an edge with both ends in one region is redundant
    # and adds no new stressed edge, and needs no search at all.
    use_regions = l <= k
    region = np.arange(n)
    epoch = 0
    for e in range(m):
        a = eu[e]
        b = ev[e]
        if use_regions and _find_root(region, a) == _find_root(region, b):
            stressed[e] = True
            continue
        ok = True
        while peb[a] + peb[b] < l + 1:
            epoch += 1
            found, nv = _find_pebble_pair(a, b, k, peb, tail, head, outs, nout, stamp, epoch,
                                          parent, origin, queue)
            if not found:
                ok = False
                break
        if ok:
            if peb[a] >= peb[b]:
                tail[e] = a
                head[e] = b
                peb[a] -= 1
            else:
                tail[e] = b
                head[e] = a
                peb[b] -= 1
            outs[tail[e], nout[tail[e]]] = e
            nout[tail[e]] += 1
            active[e] = True
            continue
        # Redundant: the failed search visited exactly the vertices reachable from {a, b},
        # the smallest tight block that contains a and b; its independent edges plus e are
        # e's fundamental circuit. The same circuit is the fundamental circuit for the final
        # basis too, because the block is already tight and no later edge inside it can be
        # independent.
        stressed[e] = True
        nr = nv
        for q in range(nr):
            w = queue[q]
            for j in range(nout[w]):
                f = outs[w, j]
                if stamp[head[f]] == epoch:
                    stressed[f] = True
        if use_regions:
            ra = _find_root(region, a)
            for q in range(nr):
                rw = _find_root(region, queue[q])
                if rw != ra:
                    region[rw] = ra
    return active, stressed, peb, tail, head, off, inc


@njit(cache=True)
def rigid_components(n, eu, ev, k, l, active, peb, tail, head, off, inc):
    """Maximal (k, l)-tight components of the independent edges, lower range ``l <= k``.

    For every independent edge (a, b) whose ends are both still unlabelled: collect l pebbles
    on a and b; the ends lie in a common tight subgraph iff no further free pebble is reachable
    from them. If so, the component is every vertex that cannot reach a free pebble while the
    l pebbles on a and b stay locked (SI section II, "rigid cluster decomposition"). Those
    vertices are the reach of {a, b} plus those of its ancestors whose every directed path stays
    among pebble-less ancestors.

    Works on copies of ``peb``, ``tail`` and ``head``; returns ``(label (n,), n_clusters)``.
    """
    m = eu.size
    peb = peb.copy()
    tail = tail.copy()
    head = head.copy()
    label = np.full(n, -1, np.int64)
    outs = np.empty((n, k), np.int64)
    nout = np.zeros(n, np.int64)
    for e in range(m):
        if active[e]:
            outs[tail[e], nout[tail[e]]] = e
            nout[tail[e]] += 1
    stamp = np.zeros(n, np.int64)      # search epochs
    inset = np.zeros(n, np.int64)      # membership of R (== 2*c+1) and A (== 2*c+2) for test c
    excluded = np.zeros(n, np.bool_)
    parent = np.zeros(n, np.int64)
    origin = np.zeros(n, np.int64)
    queue = np.empty(n, np.int64)
    anc = np.empty(n, np.int64)
    epoch = 0
    n_clusters = 0
    test = 0
    for e in range(m):
        if not active[e]:
            continue
        a = eu[e]
        b = ev[e]
        if label[a] != -1 or label[b] != -1:
            # a labelled vertex belongs to a maximal component; if a and b shared a tight
            # subgraph, b would already carry the same label, so e lies in no new component.
            continue
        while peb[a] + peb[b] < l:
            epoch += 1
            found, _ = _find_pebble_pair(a, b, k, peb, tail, head, outs, nout, stamp, epoch,
                                         parent, origin, queue)
            if not found:
                raise RuntimeError("pebble game invariant broken: cannot gather l pebbles")
        if peb[a] + peb[b] > l:
            continue  # a tight set holding a and b carries exactly l free pebbles
        epoch += 1
        nr, hit = _reach_pair(a, b, peb, head, outs, nout, stamp, epoch, queue)
        if hit:
            continue
        test += 1
        r_mark = 2 * test + 1
        a_mark = 2 * test + 2
        for q in range(nr):
            inset[queue[q]] = r_mark
        # ancestors of R through pebble-less, unlabelled vertices: a reverse breadth-first
        # search whose queue is R (queue[:nr]) followed by the ancestors found (anc[:na])
        na = 0
        h = 0
        while h < nr + na:
            x = queue[h] if h < nr else anc[h - nr]
            h += 1
            for p in range(off[x], off[x + 1]):
                f = inc[p]
                if not active[f] or head[f] != x:
                    continue
                w = tail[f]
                if inset[w] == r_mark or inset[w] == a_mark:
                    continue
                if peb[w] > 0 or label[w] != -1:
                    continue
                inset[w] = a_mark
                excluded[w] = False
                anc[na] = w
                na += 1
        # exclusion fixpoint: an ancestor with an out-edge leaving R u A can reach a free
        # pebble (every pebble-less closed set would violate sparsity), and so can every
        # ancestor that points to an excluded one.
        stack_top = 0
        for q in range(na):
            w = anc[q]
            for j in range(nout[w]):
                y = head[outs[w, j]]
                if inset[y] != r_mark and inset[y] != a_mark:
                    excluded[w] = True
                    break
            if excluded[w]:
                queue[nr + stack_top] = w  # reuse the tail of queue as a stack
                stack_top += 1
        while stack_top > 0:
            stack_top -= 1
            x = queue[nr + stack_top]
            for p in range(off[x], off[x + 1]):
                f = inc[p]
                if not active[f] or head[f] != x:
                    continue
                w = tail[f]
                if inset[w] == a_mark and not excluded[w]:
                    excluded[w] = True
                    queue[nr + stack_top] = w
                    stack_top += 1
        c = n_clusters
        n_clusters += 1
        for q in range(nr):
            label[queue[q]] = c
        for q in range(na):
            if not excluded[anc[q]]:
                label[anc[q]] = c
    return label, n_clusters
