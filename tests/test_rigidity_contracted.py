"""The region-contracted pebble game against the plain game, brute force and Maxwell counting.

``pebble_game(..., algorithm="plain")`` is the direct game on the original graph (a separate
implementation); ``"contracted"`` shrinks stressed regions to single vertices and finds the
rigid clusters on the contracted graph. Both must give identical results.
"""

from __future__ import annotations

import numpy as np
import pytest

from brute_force import BruteSparsity
from jamflow.analysis.rigidity import pebble_game

KL_CONTRACTED = [(1, 1), (2, 1), (2, 2), (3, 1), (3, 2), (3, 3)]


def same_partition(lab_a, lab_b):
    """Two cluster labellings describe the same partition of the labelled vertices."""
    if not np.array_equal(lab_a >= 0, lab_b >= 0):
        return False
    m = lab_a >= 0
    pairs = set(zip(lab_a[m].tolist(), lab_b[m].tolist(), strict=True))
    return len(pairs) == len(set(lab_a[m].tolist())) == len(set(lab_b[m].tolist()))


def assert_same_result(res, ref):
    np.testing.assert_array_equal(res.independent, ref.independent)
    np.testing.assert_array_equal(res.stressed, ref.stressed)
    assert res.n_clusters == ref.n_clusters
    assert same_partition(res.vertex_cluster, ref.vertex_cluster)
    # both number clusters by their smallest vertex, so the labels agree exactly
    np.testing.assert_array_equal(res.vertex_cluster, ref.vertex_cluster)
    np.testing.assert_array_equal(res.edge_cluster >= 0, ref.edge_cluster >= 0)


def near_rigid_multigraph(rng, n, k, l):
    """Random multigraph with about k n - l edges: many tight blocks, hinges and dangling parts.

    Edges prefer nearby vertices (|a - b| small) so that local dense blocks form; multiplicity
    up to 3 gives double edges and over-constrained pairs.
    """
    m_target = int(rng.integers(k * n - l - n // 2, k * n + n // 2 + 2))
    edges = []
    while len(edges) < m_target:
        a = int(rng.integers(n))
        b = int((a + rng.integers(1, max(2, n // 3))) % n)
        if a == b:
            continue
        edges += [[a, b]] * int(rng.integers(1, 4))
    edges = np.array(edges[:m_target])
    return edges[rng.permutation(len(edges))]


@pytest.mark.parametrize("k,l", KL_CONTRACTED)
def test_contracted_matches_plain_on_random_multigraphs(k, l):
    rng = np.random.default_rng(77 + 10 * k + l)
    for _ in range(120):
        n = int(rng.integers(3, 60))
        edges = near_rigid_multigraph(rng, n, k, l)
        res = pebble_game(n, edges, k, l, algorithm="contracted")
        ref = pebble_game(n, edges, k, l, algorithm="plain")
        assert_same_result(res, ref)


@pytest.mark.parametrize("k,l", KL_CONTRACTED)
def test_contracted_matches_brute_force_on_small_multigraphs(k, l):
    rng = np.random.default_rng(5 + 10 * k + l)
    for _ in range(30):
        n = int(rng.integers(2, 7))
        edges = near_rigid_multigraph(rng, n, k, l)[:11]
        res = pebble_game(n, edges, k, l, algorithm="contracted")
        brute = BruteSparsity(n, edges, k, l)
        np.testing.assert_array_equal(res.independent, brute.greedy_independent())
        np.testing.assert_array_equal(res.stressed, brute.stressed())
        lab = res.vertex_cluster
        together = (lab[:, None] == lab[None, :]) & (lab[:, None] >= 0)
        np.fill_diagonal(together, False)
        np.testing.assert_array_equal(together, brute.same_cluster())


def diluted_triangular(rng, side, keep):
    idx = np.arange(side * side).reshape(side, side)
    edges = []
    for dx, dy in [(1, 0), (0, 1), (1, -1)]:
        edges.append(np.stack([idx.ravel(), np.roll(np.roll(idx, -dx, 0), -dy, 1).ravel()], 1))
    edges = np.concatenate(edges)
    edges = edges[rng.random(len(edges)) < keep]
    return edges[rng.permutation(len(edges))]


def doubled_sticking(rng, pairs, mobilized=0.1):
    """Frictional edges: a random ``mobilized`` fraction of contacts single, the rest double
    (sticking), the two copies back to back as analyze_frame inserts them."""
    return np.repeat(pairs, np.where(rng.random(len(pairs)) < mobilized, 1, 2), axis=0)


@pytest.mark.parametrize("k,l,mobilized", [(3, 2, 0.1), (2, 2, None), (3, 3, 0.1)])
@pytest.mark.parametrize("keep", [0.45, 0.6, 0.66, 0.72, 0.85])
def test_large_diluted_lattices_against_plain_and_maxwell(k, l, mobilized, keep):
    rng = np.random.default_rng(int(keep * 1000) + k + l)
    side = 48
    n = side * side
    pairs = diluted_triangular(rng, side, keep)
    if mobilized is None:
        edges = pairs
    else:
        edges = doubled_sticking(rng, pairs, mobilized)
    res = pebble_game(n, edges, k, l, algorithm="contracted")
    assert_same_result(res, pebble_game(n, edges, k, l, algorithm="plain"))
    # Maxwell counting on every cluster: tight, k|C| - l independent edges inside
    lab = res.vertex_cluster
    for c in range(res.n_clusters):
        members = lab == c
        inside = members[edges[:, 0]] & members[edges[:, 1]]
        assert (inside & res.independent).sum() == k * members.sum() - l
    # every redundant edge is stressed and lies inside a cluster
    assert np.all(res.stressed[~res.independent])
    assert np.all(res.edge_cluster[res.stressed] >= 0)
    assert res.n_free_pebbles == k * n - res.n_independent >= l


def test_vertex_relabelling_and_edge_shuffle():
    rng = np.random.default_rng(3)
    side = 40
    n = side * side
    edges = doubled_sticking(rng, diluted_triangular(rng, side, 0.62))
    res = pebble_game(n, edges, 3, 2)
    perm = rng.permutation(n)
    rel = pebble_game(n, perm[edges], 3, 2)
    # a relabelling changes nothing but the names: same greedy basis in the same order
    np.testing.assert_array_equal(rel.independent, res.independent)
    np.testing.assert_array_equal(rel.stressed, res.stressed)
    assert same_partition(rel.vertex_cluster[perm], res.vertex_cluster)
    # shuffled insertion: different basis, same rank, stressed set and clusters
    order = rng.permutation(len(edges))
    sh = pebble_game(n, edges[order], 3, 2)
    assert sh.n_independent == res.n_independent
    np.testing.assert_array_equal(sh.stressed, res.stressed[order])
    assert same_partition(sh.vertex_cluster, res.vertex_cluster)


def test_cluster_labels_numbered_by_smallest_vertex():
    # two disjoint doubled K4 (each (3,2)-tight), the later one on the smaller indices
    k4 = np.array([[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]])
    edges = np.repeat(np.concatenate([k4 + 4, k4]), 2, axis=0)
    for algorithm in ["contracted", "plain"]:
        res = pebble_game(8, edges, 3, 2, algorithm=algorithm)
        assert res.vertex_cluster.tolist() == [0, 0, 0, 0, 1, 1, 1, 1]


def test_contracted_needs_lower_range():
    with pytest.raises(ValueError, match="1 <= l <= k"):
        pebble_game(3, np.array([[0, 1]]), 2, 3, algorithm="contracted")
    with pytest.raises(ValueError, match="1 <= l <= k"):
        pebble_game(3, np.array([[0, 1]]), 2, 0, algorithm="contracted")
    with pytest.raises(ValueError, match="algorithm"):
        pebble_game(3, np.array([[0, 1]]), 2, 2, algorithm="fast")
