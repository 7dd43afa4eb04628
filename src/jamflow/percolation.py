"""Percolation of rigid clusters in a sheared periodic box, by winding numbers (SI section IV).

Walk each cluster breadth-first through its contacts, giving every particle the lattice image
(an integer pair, in units of the box vectors ``a = (Lx, 0)`` and ``b = (xy, Ly)``) in which the
walk reaches it. Each contact that closes a cycle with a different image, ``w = img[i] + shift
- img[j] != 0``, is a cycle that winds around the torus by ``w``. A cluster spans x (y) when
some winding has a non-zero a (b) component, and spans both directions when its windings have
rank 2. This is exactly the SI's count of copies among 3 x 3 images (9: no winding, 3: rank 1,
1: rank 2) but costs O(E). Because the image shifts are expressed in box vectors, a tilted box
needs no special care: the shift of a contact follows the tilt.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from jamflow._graph import incidence


@njit(cache=True)
def _windings(n, ci, cj, sx, sy, label, n_clusters):
    m = ci.size
    inside = np.empty(m, np.bool_)
    for c in range(m):
        inside[c] = label[ci[c]] >= 0 and label[ci[c]] == label[cj[c]]
    off, inc = incidence(n, ci, cj, inside)
    seen = np.zeros(n, np.bool_)
    ix = np.zeros(n, np.int64)
    iy = np.zeros(n, np.int64)
    # per cluster: first non-zero winding (w0) and whether an independent one was found
    w0x = np.zeros(n_clusters, np.int64)
    w0y = np.zeros(n_clusters, np.int64)
    has_w0 = np.zeros(n_clusters, np.bool_)
    spans_x = np.zeros(n_clusters, np.bool_)
    spans_y = np.zeros(n_clusters, np.bool_)
    rank2 = np.zeros(n_clusters, np.bool_)
    queue = np.empty(n, np.int64)
    for root in range(n):
        if label[root] < 0 or seen[root]:
            continue
        cl = label[root]
        seen[root] = True
        ix[root] = 0
        iy[root] = 0
        queue[0] = root
        qh = 0
        qt = 1
        while qh < qt:
            v = queue[qh]
            qh += 1
            for p in range(off[v], off[v + 1]):
                c = inc[p]
                # image of the far end, seen from v
                if ci[c] == v:
                    u = cj[c]
                    tx = ix[v] + sx[c]
                    ty = iy[v] + sy[c]
                else:
                    u = ci[c]
                    tx = ix[v] - sx[c]
                    ty = iy[v] - sy[c]
                if not seen[u]:
                    seen[u] = True
                    ix[u] = tx
                    iy[u] = ty
                    queue[qt] = u
                    qt += 1
                    continue
                wx = tx - ix[u]
                wy = ty - iy[u]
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
    """Per-cluster spanning flags, each (C,) bool: wraps along a, along b, and in both."""

    spans_x: np.ndarray
    spans_y: np.ndarray
    spans_both: np.ndarray


def cluster_percolation(n, ci, cj, shift, label, n_clusters) -> ClusterPercolation:
    """Winding analysis of rigid clusters.

    Parameters
    ----------
    n : int
        Number of particles.
    ci, cj : (C,) int
        Contacts; only those whose two ends carry the same label >= 0 are walked.
    shift : (C, 2) int
        Image of ``cj`` that touches ``ci``, in box vectors.
    label : (n,) int
        Cluster label of each particle, -1 for none.
    n_clusters : int
    """
    shift = np.asarray(shift, dtype=np.int64).reshape(-1, 2)
    sx, sy, both = _windings(
        int(n),
        np.ascontiguousarray(ci, dtype=np.int64),
        np.ascontiguousarray(cj, dtype=np.int64),
        np.ascontiguousarray(shift[:, 0]),
        np.ascontiguousarray(shift[:, 1]),
        np.ascontiguousarray(label, dtype=np.int64),
        int(n_clusters),
    )
    return ClusterPercolation(spans_x=sx, spans_y=sy, spans_both=both)
