"""Shared numba graph helper: CSR incidence lists of an edge list."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def incidence(n, ci, cj, mask):
    """CSR incidence of the edges with ``mask[e]``: edges touching v are ``inc[off[v]:off[v+1]]``.

    Returns ``(off (n+1,), inc (2 * mask.sum(),))``; each edge appears once at each end.
    """
    m = ci.size
    off = np.zeros(n + 1, np.int64)
    for e in range(m):
        if mask[e]:
            off[ci[e] + 1] += 1
            off[cj[e] + 1] += 1
    for v in range(n):
        off[v + 1] += off[v]
    fill = off[:-1].copy()
    inc = np.empty(off[n], np.int64)
    for e in range(m):
        if mask[e]:
            inc[fill[ci[e]]] = e
            fill[ci[e]] += 1
            inc[fill[cj[e]]] = e
            fill[cj[e]] += 1
    return off, inc
