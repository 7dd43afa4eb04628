"""Brute-force (k, l)-sparsity on tiny multigraphs: an independent second method for the tests.

Everything here follows the definitions, with no pebbles: an edge set F is (k, l)-sparse iff
every vertex subset W spans at most ``k|W| - l`` edges of F (W spanning at least one edge), the
rank of an edge set is its largest sparse subset, and so on. Cost is O(2^E 2^n), fine for
E <= 12 and n <= 7.
"""

from __future__ import annotations

import numpy as np


def _popcount(x: np.ndarray) -> np.ndarray:
    return np.bitwise_count(x.astype(np.uint64)).astype(np.int64)


class BruteSparsity:
    def __init__(self, n: int, edges, k: int, l: int):
        self.n, self.k, self.l = n, k, l
        self.edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
        m = self.m = len(self.edges)
        subsets_f = np.arange(1 << m, dtype=np.uint64)
        self.size = _popcount(subsets_f)
        # edges spanned by every vertex subset W, as a bit mask over edges
        span_mask = np.zeros(1 << n, dtype=np.uint64)
        n_vert = np.zeros(1 << n, dtype=np.int64)
        for w in range(1 << n):
            mask = 0
            for e, (a, b) in enumerate(self.edges):
                if (w >> a) & 1 and (w >> b) & 1:
                    mask |= 1 << e
            span_mask[w] = mask
            n_vert[w] = bin(w).count("1")
        self.span_mask = span_mask
        sparse = np.ones(1 << m, dtype=bool)
        for w in range(1 << n):
            if span_mask[w] == 0:
                continue
            spanned = _popcount(subsets_f & span_mask[w])
            sparse &= spanned <= k * n_vert[w] - l
        self.sparse = sparse
        self.n_vert = n_vert

    def rank(self, edge_mask: int) -> int:
        f = np.arange(1 << self.m, dtype=np.uint64)
        inside = (f & ~np.uint64(edge_mask)) == 0
        return int(self.size[inside & self.sparse].max())

    def greedy_independent(self) -> np.ndarray:
        chosen = 0
        out = np.zeros(self.m, dtype=bool)
        for e in range(self.m):
            if self.sparse[chosen | (1 << e)]:
                chosen |= 1 << e
                out[e] = True
        return out

    def stressed(self) -> np.ndarray:
        """Edge is on some circuit iff removing it keeps the rank (it is not a coloop)."""
        full = (1 << self.m) - 1
        r = self.rank(full)
        return np.array([self.rank(full & ~(1 << e)) == r for e in range(self.m)], dtype=bool)

    def same_cluster(self) -> np.ndarray:
        """(n, n) bool: vertices a != b lie in a common tight subgraph (>= 2 vertices)."""
        together = np.zeros((self.n, self.n), dtype=bool)
        for w in range(1 << self.n):
            if self.n_vert[w] < 2:
                continue
            if self.rank(int(self.span_mask[w])) == self.k * self.n_vert[w] - self.l:
                members = [v for v in range(self.n) if (w >> v) & 1]
                together[np.ix_(members, members)] = True
        np.fill_diagonal(together, False)
        return together

    def in_some_cluster(self) -> np.ndarray:
        return self.same_cluster().any(axis=1)
