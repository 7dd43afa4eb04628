"""The (k, l) pebble game against hand-derived cases, brute force and lattice invariants."""

from __future__ import annotations

import numpy as np
import pytest

from brute_force import BruteSparsity
from jamflow.analysis.rigidity import pebble_game

TRIANGLE = [[0, 1], [1, 2], [2, 0]]
SQUARE = [[0, 1], [1, 2], [2, 3], [3, 0]]
SQUARE_DIAG = SQUARE + [[0, 2]]
K4 = [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]]
BOWTIE = [[0, 1], [1, 2], [2, 0], [2, 3], [3, 4], [4, 2]]  # two triangles sharing vertex 2


def doubled(edges):
    return [e for e in edges for _ in range(2)]


# (n, edges, k, l, n_independent, n_floppy, n_clusters) derived by hand from k|V| - l counts
HAND = [
    # (2, 3): bar-joint frameworks in the plane
    (3, TRIANGLE, 2, 3, 3, 0, None),
    (4, SQUARE, 2, 3, 4, 1, None),
    (4, SQUARE_DIAG, 2, 3, 5, 0, None),
    (4, K4, 2, 3, 5, 0, None),
    (5, BOWTIE, 2, 3, 6, 1, None),  # a hinge
    (2, doubled([[0, 1]]), 2, 3, 1, 0, None),
    # (2, 2): frictionless disks on a torus
    (3, TRIANGLE, 2, 2, 3, 1, 0),
    (4, SQUARE_DIAG, 2, 2, 5, 1, 0),
    (4, K4, 2, 2, 6, 0, 1),
    (2, doubled([[0, 1]]), 2, 2, 2, 0, 1),
    (2, [[0, 1]] * 3, 2, 2, 2, 0, 1),
    (5, BOWTIE, 2, 2, 6, 2, 0),
    # (3, 2): frictional disks on a torus (sticking contact = double edge)
    (3, doubled(TRIANGLE), 3, 2, 6, 1, 0),
    (4, doubled(K4), 3, 2, 10, 0, 1),
    (2, [[0, 1]] * 5, 3, 2, 4, 0, 1),
    (4, doubled(SQUARE_DIAG), 3, 2, 10, 0, 1),
    # (3, 3): Henkes et al. 2016, frictional in the open plane
    (3, doubled(TRIANGLE), 3, 3, 6, 0, 1),
    (5, doubled(BOWTIE), 3, 3, 12, 0, 1),  # two rigid triangles sharing a vertex: one cluster
    (4, doubled(SQUARE), 3, 3, 8, 1, 0),
    (4, doubled(K4), 3, 3, 9, 0, 1),
]


@pytest.mark.parametrize("n,edges,k,l,n_ind,n_floppy,n_clusters", HAND)
def test_hand_derived_counts(n, edges, k, l, n_ind, n_floppy, n_clusters):
    res = pebble_game(n, np.array(edges), k, l)
    assert res.n_independent == n_ind
    assert res.n_free_pebbles == k * n - n_ind
    assert res.n_floppy_modes == n_floppy
    assert res.n_redundant == len(edges) - n_ind
    if n_clusters is not None:
        assert res.n_clusters == n_clusters


def test_k4_plane_every_edge_stressed_and_one_redundant():
    res = pebble_game(4, np.array(K4), 2, 3)
    assert res.n_redundant == 1 and not res.independent[-1]
    assert res.stressed.all()


def test_frictional_bowtie_plane_merges_into_one_cluster_but_torus_does_not():
    e = np.array(doubled(BOWTIE))
    plane = pebble_game(5, e, 3, 3)
    assert plane.vertex_cluster.tolist() == [0] * 5
    torus = pebble_game(5, e, 3, 2)
    assert torus.vertex_cluster.tolist() == [-1] * 5
    assert not torus.stressed.any()


def test_pendant_and_redundant_regions_labelled():
    # K4 with double edges (3,2)-rigid plus a dangling vertex 4 on one double edge
    e = np.array(doubled(K4) + doubled([[3, 4]]))
    res = pebble_game(5, e, 3, 2)
    assert res.vertex_cluster.tolist() == [0, 0, 0, 0, -1]
    assert res.edge_cluster.tolist() == [0] * 12 + [-1, -1]
    assert res.stressed.tolist() == [True] * 12 + [False, False]
    assert res.cluster_sizes.tolist() == [4]
    assert res.n_floppy_modes == 3 * 5 - 10 - 2 - 2 + 2 - 2  # 15 - 12 independent - l = 1
    assert res.n_floppy_modes == 1


def test_upper_range_clusters_raise_clearly():
    res = pebble_game(5, np.array(BOWTIE), 2, 3)
    with pytest.raises(NotImplementedError, match="lower range"):
        res.vertex_cluster  # noqa: B018


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(n_vertices=3, edges=[[0, 3]], k=2, l=2), "out of range"),
        (dict(n_vertices=3, edges=[[1, 1]], k=2, l=2), "self-loop"),
        (dict(n_vertices=3, edges=[[0, 1]], k=2, l=4), "0 <= l < 2k"),
        (dict(n_vertices=3, edges=[[0, 1]], k=2, l=-1), "0 <= l < 2k"),
        (dict(n_vertices=3, edges=[[0, 1, 2]], k=2, l=2), "shape"),
    ],
)
def test_bad_input_raises_value_error(kwargs, match):
    with pytest.raises(ValueError, match=match):
        pebble_game(**kwargs)


def test_empty_graph():
    res = pebble_game(4, np.zeros((0, 2), int), 3, 2)
    assert res.n_free_pebbles == 12 and res.n_floppy_modes == 10
    assert res.n_clusters == 0


KL_ALL = [(1, 0), (1, 1), (2, 0), (2, 1), (2, 2), (2, 3), (3, 2), (3, 3), (3, 4), (3, 5)]


def random_multigraph(rng, n, m, max_mult=3):
    edges = []
    while len(edges) < m:
        a, b = rng.choice(n, size=2, replace=False)
        mult = rng.integers(1, max_mult + 1)
        edges += [[a, b]] * int(mult)
    edges = np.array(edges[:m])
    return edges[rng.permutation(m)]


@pytest.mark.parametrize("k,l", KL_ALL)
def test_against_brute_force_on_random_multigraphs(k, l):
    rng = np.random.default_rng(1000 * k + l)
    for _ in range(25):
        n = int(rng.integers(2, 7))
        m = int(rng.integers(1, 11))
        edges = random_multigraph(rng, n, m)
        res = pebble_game(n, edges, k, l)
        brute = BruteSparsity(n, edges, k, l)
        np.testing.assert_array_equal(res.independent, brute.greedy_independent())
        np.testing.assert_array_equal(res.stressed, brute.stressed())
        if l <= k and l >= 1:
            lab = res.vertex_cluster
            together = (lab[:, None] == lab[None, :]) & (lab[:, None] >= 0)
            np.fill_diagonal(together, False)
            np.testing.assert_array_equal(together, brute.same_cluster())
            np.testing.assert_array_equal(lab >= 0, brute.in_some_cluster())
            assert sorted(set(lab[lab >= 0].tolist())) == list(range(res.n_clusters))


def periodic_lattice(L, kind):
    """Edges of an L x L periodic square or triangular lattice (as a graph on a torus)."""
    idx = np.arange(L * L).reshape(L, L)
    steps = [(1, 0), (0, 1)] + ([(1, -1)] if kind == "triangular" else [])
    edges = []
    for dx, dy in steps:
        edges.append(np.stack([idx.ravel(), np.roll(np.roll(idx, -dx, 0), -dy, 1).ravel()], 1))
    return np.concatenate(edges)


@pytest.mark.parametrize("kind,z", [("square", 4), ("triangular", 6)])
def test_periodic_lattices_intact(kind, z):
    L = 8
    n = L * L
    edges = periodic_lattice(L, kind)
    assert len(edges) == z * n // 2
    res = pebble_game(n, edges, 2, 2)
    # Maxwell: a generically rigid torus graph keeps 2N - 2 independent edges
    assert res.n_independent == 2 * n - 2
    assert res.n_floppy_modes == 0
    assert res.n_clusters == 1 and res.cluster_sizes.tolist() == [n]
    # every edge is equivalent under the lattice symmetries and some are redundant
    assert res.stressed.all()
    # frictional game with all contacts sticking (double edges)
    fr = pebble_game(n, np.repeat(edges, 2, axis=0), 3, 2)
    assert fr.n_independent == min(3 * n - 2, z * n)
    assert fr.n_floppy_modes == max(0, 3 * n - 2 - z * n) - 0
    assert fr.n_clusters == (1 if z * n >= 3 * n - 2 else 0)


@pytest.mark.parametrize(
    "kind,k,l,mult",
    [
        ("triangular", 2, 2, 1),
        ("triangular", 3, 2, 2),
        ("square", 3, 2, 2),
        ("triangular", 3, 3, 2),
    ],
)
@pytest.mark.parametrize("keep", [0.55, 0.7, 0.85])
def test_diluted_lattices_consistency_and_shuffle_invariance(kind, k, l, mult, keep):
    rng = np.random.default_rng(int(keep * 100) + 7 * k + l)
    L = 12
    n = L * L
    edges = periodic_lattice(L, kind)
    edges = edges[rng.random(len(edges)) < keep]
    edges = np.repeat(edges, mult, axis=0)
    res = pebble_game(n, edges, k, l)
    # Maxwell counting: free pebbles = k n - independent, at least l stay free
    assert res.n_free_pebbles == k * n - res.n_independent >= l
    lab = res.vertex_cluster
    ind = res.independent
    ec = res.edge_cluster
    for c in range(res.n_clusters):
        members = lab == c
        inside = members[edges[:, 0]] & members[edges[:, 1]]
        # a rigid cluster is tight: it spans exactly k|C| - l independent edges
        assert (inside & ind).sum() == k * members.sum() - l
        assert np.all(ec[inside] == c)
    # every redundant edge lies inside a rigid cluster and is stressed
    assert np.all(res.stressed[~ind])
    assert np.all(ec[~ind] >= 0)
    # stressed edges lie inside rigid clusters
    assert np.all(ec[res.stressed] >= 0)
    for seed in range(3):
        perm = np.random.default_rng(seed).permutation(len(edges))
        sh = pebble_game(n, edges[perm], k, l)
        assert sh.n_free_pebbles == res.n_free_pebbles
        np.testing.assert_array_equal(sh.stressed, res.stressed[perm])
        same = sh.vertex_cluster[:, None] == sh.vertex_cluster[None, :]
        same_ref = lab[:, None] == lab[None, :]
        np.testing.assert_array_equal(same, same_ref)
        np.testing.assert_array_equal(sh.vertex_cluster >= 0, lab >= 0)


def test_plane_rank_matches_generic_rigidity_matrix():
    """(2, 3) independence = rank of the rigidity matrix at generic positions (Laman)."""
    rng = np.random.default_rng(5)
    for _ in range(10):
        n = 25
        pairs = np.array([(a, b) for a in range(n) for b in range(a + 1, n)])
        edges = pairs[rng.choice(len(pairs), size=int(rng.integers(20, 60)), replace=False)]
        pos = rng.random((n, 2))
        R = np.zeros((len(edges), 2 * n))
        d = pos[edges[:, 0]] - pos[edges[:, 1]]
        rows = np.arange(len(edges))
        R[rows, 2 * edges[:, 0]] = d[:, 0]
        R[rows, 2 * edges[:, 0] + 1] = d[:, 1]
        R[rows, 2 * edges[:, 1]] = -d[:, 0]
        R[rows, 2 * edges[:, 1] + 1] = -d[:, 1]
        res = pebble_game(n, edges, 2, 3)
        assert res.n_independent == np.linalg.matrix_rank(R)
        # and the greedy independent set itself has full rank
        assert np.linalg.matrix_rank(R[res.independent]) == res.n_independent
