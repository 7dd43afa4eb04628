"""Compiled passes of the per-frame analysis, all in one locality order (issue 25).

Why
---
At N = 10^6 a frame's arrays (about 200 MB) are far larger than the caches. A pass that visits
particles or contacts in id order, when ids are random in space (LAMMPS atom ids after a few
sorts, a shuffled copy), misses the cache on nearly every access of a neighbour. So the frame
is renumbered once, along the boustrophedon path of the pebble game's locality order
(:func:`jamflow.analysis.rigidity._locality.spatial_order`, on the positions wrapped into the cell),
and its contacts are sorted (stably) by their lower end in that numbering. Every stage -- the
geometry, rattlers, mobilization, the graph, the game, clusters, percolation, stress and force
sums -- then runs in that order, where a particle's neighbours are close in memory, and the
per-particle and per-contact results are mapped back to the caller's numbering at the end.

Nothing the analysis reports depends on the order: rattler removal is the unique largest
fixpoint of a monotone rule, the game's counts and clusters are properties of the matroid, the
winding numbers of a cluster generate the same lattice from any spanning tree, and the sums
change only by round-off. Cluster labels are renumbered in order of each cluster's smallest
caller particle, as before.

The geometry is computed once here (:func:`local_contacts`): distance, overlap, normal, force on
``i``, ``|f_t|``, ``|f|`` and the force ratio, with the same floating-point expressions as the
properties of :class:`jamflow.io.network.ContactNetwork`, so masks built from them are identical.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# the contact sort's first pass scatters into at most 2**_RADIX_BITS buckets (as the game's)
_RADIX_BITS = 10


@njit(cache=True)
def wrapped_cell_points(positions, lx, ly, xy):
    """Positions wrapped into the cell, in sheared cell coordinates scaled by (Lx, Ly): (n, 2).

    Neighbours across a periodic boundary land on opposite sides (unavoidable), but unwrapped
    positions that drifted many boxes away no longer stretch the cells of the spatial order.
    Returns ``(points, bad)``; ``bad`` is the first particle with a non-finite position or -1.
    """
    n = positions.shape[0]
    out = np.empty((n, 2), np.float64)
    for v in range(n):
        x = positions[v, 0]
        y = positions[v, 1]
        if not (np.isfinite(x) and np.isfinite(y)):
            return out, v
        fy = y / ly
        fx = (x - fy * xy) / lx
        fx -= np.floor(fx)
        fy -= np.floor(fy)
        out[v, 0] = fx * lx
        out[v, 1] = fy * ly
    return out, -1


# bits of the per-contact flags of local_contacts
COUNTED, SLIDING = 1, 2
# contact rules of local_contacts (the order of analysis.CONTACT_RULES)
RULE_GEOMETRIC, RULE_FORCE, RULE_GAP = 0, 1, 2


@njit(cache=True)
def local_contacts(rank, radii_l, ci, cj, fn, ft, branch, shift, rule, max_gap, finite_force,
                   sliding_ratio, weak_threshold, radix_bits):
    """Every per-contact quantity of the frame, computed once, and the contacts in local order.

    ``rank`` (n,) int32 is each particle's local number, ``radii_l`` the radii in local order.
    The geometry is computed in the caller's contact order, where the contact arrays are read
    front to back, with the expressions of ``ContactNetwork``'s properties (``distance`` is
    ``sqrt(bx^2 + by^2)``, as ``np.linalg.norm`` of a row; ``force_on_i`` is ``-fn * n + ft``;
    ``|f| = hypot(fn, |ft|)``; ``overlap = (r_i + r_j) - d``; the force ratio is
    ``mobilization.force_ratio``'s), so every mask equals the one of the network's properties
    bit for bit. Only what the later stages need is then moved into local order, sorted stably
    by the contact's lower end: one scatter into at most ``2**radix_bits`` buckets by the high
    bits of the key, then a counting sort on the low bits inside each bucket, which stays in
    cache (as ``_locality.edges_in_local_order``). Gathering the contact arrays through a
    permutation instead costs a cache miss per contact and array at 10^6.

    ``sliding_ratio``: a contact slides when ``|f_t| / |f_n| > sliding_ratio`` (``mu - epsilon``;
    ``inf``: never), or when ``|f_n| < weak_threshold`` (``-1``: not used).

    Returns, in local contact order: ``perm (C,) int32`` (the caller's contact at each
    position), ``li, lj (C,) int32`` (the ends in local numbers; ``i`` stays ``i``),
    ``flags (C,) uint8`` (:data:`COUNTED`, :data:`SLIDING`), ``sx, sy (C,) int32`` (image
    shifts); ``net (n, 2)``, the sum of the contact forces on each local particle (as
    ``ContactNetwork.net_contact_force``); in the caller's order ``fmag (C,)`` (``|f|``); and
    the contact part of ``sum_c b_a f_b`` ``(2, 2)``.
    """
    n = rank.size
    m = ci.size
    bits = 1
    while (1 << bits) < n:
        bits += 1
    hi_shift = max(bits - radix_bits, 0)
    n_buckets = ((max(n, 1) - 1) >> hi_shift) + 1
    low_mask = (1 << hi_shift) - 1
    # pre-pass: the local ends (the only random reads, into the (n,) int32 rank), bucket sizes
    a_l = np.empty(m, np.int32)
    b_l = np.empty(m, np.int32)
    bucket_start = np.zeros(n_buckets + 1, np.int64)
    for c in range(m):
        a = rank[ci[c]]
        b = rank[cj[c]]
        a_l[c] = a
        b_l[c] = b
        bucket_start[(min(a, b) >> hi_shift) + 1] += 1
    for q in range(n_buckets):
        bucket_start[q + 1] += bucket_start[q]
    fill = bucket_start[:-1].copy()
    # main pass, in caller order: the geometry, then the record of each contact written to its
    # bucket (<= 2**radix_bits write streams)
    fmag = np.empty(m, np.float64)
    sbb = np.zeros((2, 2), np.float64)
    t_perm = np.empty(m, np.int32)
    t_li = np.empty(m, np.int32)
    t_lj = np.empty(m, np.int32)
    t_flag = np.empty(m, np.uint8)
    t_fx = np.empty(m, np.float64)
    t_fy = np.empty(m, np.float64)
    t_d = np.empty(m, np.float64)
    t_sx = np.empty(m, np.int32)
    t_sy = np.empty(m, np.int32)
    for c in range(m):
        x = branch[c, 0]
        y = branch[c, 1]
        f = fn[c]
        tx = ft[c, 0]
        ty = ft[c, 1]
        d = np.sqrt(x * x + y * y)
        dd = d if d > 0 else 1.0
        fx = -f * (x / dd) + tx
        fy = -f * (y / dd) + ty
        tmag = np.sqrt(tx * tx + ty * ty)
        fm = np.hypot(f, tmag)
        af = abs(f)
        # the geometric and gap rules need the radii, read in local order (second pass)
        counted = rule == RULE_FORCE and fm >= finite_force
        if af > 0:
            ratio = tmag / af
        elif tmag > 0:
            ratio = np.inf
        else:
            ratio = 0.0
        sliding = ratio > sliding_ratio or af < weak_threshold
        fmag[c] = fm
        sbb[0, 0] += x * fx
        sbb[0, 1] += x * fy
        sbb[1, 0] += y * fx
        sbb[1, 1] += y * fy
        a = a_l[c]
        b = b_l[c]
        q = min(a, b) >> hi_shift
        p = fill[q]
        fill[q] = p + 1
        t_perm[p] = c
        t_li[p] = a
        t_lj[p] = b
        t_flag[p] = (COUNTED if counted else 0) | (SLIDING if sliding else 0)
        t_fx[p] = fx
        t_fy[p] = fy
        t_d[p] = d
        qx = shift[c, 0]
        qy = shift[c, 1]
        if abs(qx) > 2**31 - 1 or abs(qy) > 2**31 - 1:
            raise ValueError("an image shift does not fit in int32")
        t_sx[p] = qx
        t_sy[p] = qy
    # second pass: a counting sort inside each bucket on the low bits of the lower end (a
    # bucket's records stay in cache), summing the net contact force on each local particle
    # on the way (a particle's contacts are all in its bucket or the next ones)
    net = np.zeros((n, 2), np.float64)
    perm = np.empty(m, np.int32)
    li = np.empty(m, np.int32)
    lj = np.empty(m, np.int32)
    flags = np.empty(m, np.uint8)
    sx = np.empty(m, np.int32)
    sy = np.empty(m, np.int32)
    count = np.zeros(low_mask + 2, np.int64)
    for q in range(n_buckets):
        s = bucket_start[q]
        t = bucket_start[q + 1]
        count[:] = 0
        for p in range(s, t):
            count[(min(t_li[p], t_lj[p]) & low_mask) + 1] += 1
        for d in range(low_mask + 1):
            count[d + 1] += count[d]
        for p in range(s, t):
            a = t_li[p]
            b = t_lj[p]
            d = min(a, b) & low_mask
            r = s + count[d]
            count[d] += 1
            perm[r] = t_perm[p]
            li[r] = a
            lj[r] = b
            fl = t_flag[p]
            if rule != RULE_FORCE:
                overlap = radii_l[a] + radii_l[b] - t_d[p]
                if (overlap > 0) if rule == RULE_GEOMETRIC else (-overlap < max_gap):
                    fl |= COUNTED
            flags[r] = fl
            sx[r] = t_sx[p]
            sy[r] = t_sy[p]
            net[a, 0] += t_fx[p]
            net[a, 1] += t_fy[p]
            net[b, 0] -= t_fx[p]
            net[b, 1] -= t_fy[p]
    return perm, li, lj, flags, sx, sy, net, fmag, sbb


@njit(cache=True)
def net_force_mean(net, rattler_l):
    """Mean ``|sum of contact forces|`` over the non-rattlers (NaN without any)."""
    s = 0.0
    k = 0
    for x in range(rattler_l.size):
        if not rattler_l[x]:
            s += np.sqrt(net[x, 0] * net[x, 0] + net[x, 1] * net[x, 1])
            k += 1
    return s / k if k else np.nan


@njit(cache=True)
def build_graph(rattler_l, kept_l, mob_l, li, lj, sx, sy, frictional):
    """The game's graph in local order: non-rattlers numbered in local order, kept contacts.

    Returns ``nr_index (n,) int64`` (-1 for rattlers); ``tu, tv (E,) int32``, the edges (a
    sticking frictional contact is a double edge, back to back); and per kept contact its ends
    ``gi, gj (K,) int32`` and image shift ``gsx, gsy (K,) int32`` (percolation). The edges stay
    sorted by their lower end: the numbering of non-rattlers is monotone in local order.
    """
    n = rattler_l.size
    m = li.size
    nr_index = np.full(n, -1, np.int64)
    q = 0
    for x in range(n):
        if not rattler_l[x]:
            nr_index[x] = q
            q += 1
    n_kept = 0
    n_edges = 0
    for p in range(m):
        if kept_l[p]:
            n_kept += 1
            n_edges += 1 if (not frictional or mob_l[p]) else 2
    gi = np.empty(n_kept, np.int32)
    gj = np.empty(n_kept, np.int32)
    gsx = np.empty(n_kept, np.int32)
    gsy = np.empty(n_kept, np.int32)
    tu = np.empty(n_edges, np.int32)
    tv = np.empty(n_edges, np.int32)
    s = 0
    e = 0
    for p in range(m):
        if not kept_l[p]:
            continue
        a = nr_index[li[p]]
        b = nr_index[lj[p]]
        gi[s] = a
        gj[s] = b
        gsx[s] = sx[p]
        gsy[s] = sy[p]
        s += 1
        tu[e] = a
        tv[e] = b
        e += 1
        if frictional and not mob_l[p]:
            tu[e] = a
            tv[e] = b
            e += 1
    return nr_index, tu, tv, gi, gj, gsx, gsy


@njit(cache=True)
def caller_cluster_labels(rank, nr_index, label_nr, n_clusters):
    """Cluster labels by caller particle, numbered in order of each cluster's smallest caller
    particle (the numbering of the game played in caller order). Returns ``(vertex_cluster
    (n,) int64, to_caller (n_clusters,) int64)``: the caller's label of each local one."""
    n = rank.size
    to_caller = np.full(max(n_clusters, 1), -1, np.int64)
    out = np.full(n, -1, np.int64)
    nxt = 0
    for v in range(n):
        q = nr_index[rank[v]]
        if q < 0:
            continue
        c = label_nr[q]
        if c < 0:
            continue
        if to_caller[c] < 0:
            to_caller[c] = nxt
            nxt += 1
        out[v] = to_caller[c]
    return out, to_caller[:n_clusters]


@njit(cache=True)
def contacts_to_caller(perm, counted_l, kept_l, mob_l):
    """The three per-contact masks in the caller's contact order."""
    m = perm.size
    counted = np.empty(m, np.bool_)
    kept = np.empty(m, np.bool_)
    mob = np.empty(m, np.bool_)
    for p in range(m):
        c = perm[p]
        counted[c] = counted_l[p]
        kept[c] = kept_l[p]
        mob[c] = mob_l[p]
    return counted, kept, mob


@njit(cache=True)
def kept_force_stats(kept_l, fmag, finite_force):
    """Over the kept contacts: their number, ``sum |f|`` and how many have ``|f| >= finite``."""
    n = 0
    s = 0.0
    n_finite = 0
    for p in range(kept_l.size):
        if kept_l[p]:
            n += 1
            s += fmag[p]
            if fmag[p] >= finite_force:
                n_finite += 1
    return n, s, n_finite
