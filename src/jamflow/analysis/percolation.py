"""Percolation of rigid clusters in a sheared periodic box, by winding numbers (SI section IV).

Walk each cluster through its contacts (a spanning forest; ``_windings_local`` grows it by
union-find, one pass over the contacts), giving every particle the lattice image
(an integer pair, in units of the box vectors ``a = (Lx, 0)`` and ``b = (xy, Ly)``) in which the
walk reaches it. Each contact that closes a cycle with a different image, ``w = img[i] + shift
- img[j] != 0``, is a cycle that winds around the torus by ``w``. A cluster spans x (y) when
some winding has a non-zero a (b) component, and spans both directions when its windings have
rank 2. This is exactly the SI's count of copies among 3 x 3 images (9: no winding, 3: rank 1,
1: rank 2) but costs O(E alpha(N)). Because the image shifts are expressed in box vectors, a
tilted box needs no special care: the shift of a contact follows the tilt.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _find(parent, ox, oy, v):
    """Root of v and the image of v relative to it; path halving keeps the offsets exact
    (each node's offset is relative to its parent)."""
    tx = 0
    ty = 0
    while parent[v] != v:
        p = parent[v]
        g = parent[p]
        if g != p:
            # point v at its grandparent: its offset becomes the sum of the two
            ox[v] += ox[p]
            oy[v] += oy[p]
            parent[v] = g
        tx += ox[v]
        ty += oy[v]
        v = parent[v]
    return v, tx, ty


@njit(cache=True)
def _windings_local(n, ci, cj, sx, sy, label, n_clusters, only=-1):
    """Per-cluster (spans_x, spans_y, rank 2) from one pass over the contacts in their order
    (with ``only >= 0``, of that cluster alone: the others' flags stay False).

    A union-find whose nodes keep their lattice image relative to their parent replaces the
    breadth-first walk: an edge between two trees joins them (fixing the image of one root
    relative to the other), an edge within a tree closes a cycle whose winding is ``img[i] +
    shift - img[j]``. The windings of the non-tree edges of any spanning forest generate the
    same lattice, so the flags are those of the breadth-first walk of the module docstring
    (``tests/reference_frame.py`` keeps that walk as the reference). With the contacts in the
    frame's locality order (``analyze_frame``) every access stays near the previous one; a
    breadth-first front instead spreads over the whole cluster, and cost N^1.35 at 10^6.
    """
    parent = np.arange(n)
    size = np.ones(n, np.int64)
    ox = np.zeros(n, np.int64)  # image of a node minus the image of its parent
    oy = np.zeros(n, np.int64)
    w0x = np.zeros(n_clusters, np.int64)
    w0y = np.zeros(n_clusters, np.int64)
    has_w0 = np.zeros(n_clusters, np.bool_)
    spans_x = np.zeros(n_clusters, np.bool_)
    spans_y = np.zeros(n_clusters, np.bool_)
    rank2 = np.zeros(n_clusters, np.bool_)
    for c in range(ci.size):
        a = ci[c]
        b = cj[c]
        cl = label[a]
        if cl < 0 or label[b] != cl or (only >= 0 and cl != only):
            continue
        ra, ax, ay = _find(parent, ox, oy, a)
        rb, bx, by = _find(parent, ox, oy, b)
        # image of b reached through this contact: img[a] + shift
        tx = ax + sx[c]
        ty = ay + sy[c]
        if ra != rb:
            # make img[b] = img[a] + shift: offset of rb relative to ra is tx - bx
            if size[ra] < size[rb]:
                parent[ra] = rb
                ox[ra] = bx - tx
                oy[ra] = by - ty
                size[rb] += size[ra]
            else:
                parent[rb] = ra
                ox[rb] = tx - bx
                oy[rb] = ty - by
                size[ra] += size[rb]
            continue
        wx = tx - bx
        wy = ty - by
        if wx == 0 and wy == 0:
            continue
        if wx != 0:
            spans_x[cl] = True
        if wy != 0:
            spans_y[cl] = True
        if not has_w0[cl]:
            has_w0[cl] = True
            w0x[cl] = wx
            w0y[cl] = wy
        elif w0x[cl] * wy - w0y[cl] * wx != 0:
            rank2[cl] = True
    return spans_x, spans_y, rank2


@dataclass(frozen=True)
class ClusterPercolation:
    """Per-cluster spanning flags of :func:`cluster_percolation`, for its C clusters.

    Attributes
    ----------
    spans_x : (C,) bool
        The cluster winds around the box along its first box vector ``a``.
    spans_y : (C,) bool
        The cluster winds around the box along the second box vector ``b``.
    spans_both : (C,) bool
        The windings of the cluster have rank 2: it percolates in both directions.
    """

    spans_x: np.ndarray
    spans_y: np.ndarray
    spans_both: np.ndarray


def cluster_percolation(n, ci, cj, shift, label, n_clusters) -> ClusterPercolation:
    """Winding analysis of rigid clusters.

    Parameters
    ----------
    n : int
        Number of particles.
    ci : (C,) int
        First particle of each contact; only contacts whose two ends carry the same label
        >= 0 are walked.
    cj : (C,) int
        Second particle of each contact.
    shift : (C, 2) int
        Image of ``cj`` that touches ``ci``, in box vectors.
    label : (n,) int
        Cluster label of each particle, -1 for none.
    n_clusters : int
        Number of clusters; labels are ``0 .. n_clusters - 1``.

    Returns
    -------
    ClusterPercolation
        The spanning flags of each cluster.
    """
    shift = np.asarray(shift, dtype=np.int64).reshape(-1, 2)
    sx, sy, both = _windings_local(
        int(n),
        np.ascontiguousarray(ci, dtype=np.int64),
        np.ascontiguousarray(cj, dtype=np.int64),
        np.ascontiguousarray(shift[:, 0]),
        np.ascontiguousarray(shift[:, 1]),
        np.ascontiguousarray(label, dtype=np.int64),
        int(n_clusters),
    )
    return ClusterPercolation(spans_x=sx, spans_y=sy, spans_both=both)
