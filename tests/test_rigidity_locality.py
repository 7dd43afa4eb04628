"""The contracted game played in a local order: results must not depend on that order.

``pebble_game`` plays the contracted game vertex block by vertex block, with vertices numbered
along a path through space when ``positions`` are given (``jamflow.analysis.rigidity._locality``),
and recomputes ``independent`` in the caller's order by replaying the stressed edges region by
region. The plain game on the original graph, in the caller's order, is the reference.
"""

from __future__ import annotations

import numpy as np
import pytest

from jamflow.analysis.rigidity import _locality, pebble_game
from test_rigidity_contracted import (
    assert_same_result,
    diluted_triangular,
    doubled_sticking,
    near_rigid_multigraph,
)


@pytest.mark.parametrize("radix_bits", [1, 3, _locality.RADIX_BITS])
@pytest.mark.parametrize("k,l", [(2, 2), (3, 2), (3, 3), (2, 1)])
def test_any_work_order_gives_the_plain_result(monkeypatch, radix_bits, k, l):
    monkeypatch.setattr(_locality, "RADIX_BITS", radix_bits)  # 1 bit: many sort passes
    rng = np.random.default_rng(500 + 10 * k + l + radix_bits)
    for _ in range(60):
        n = int(rng.integers(3, 90))
        edges = near_rigid_multigraph(rng, n, k, l)
        ref = pebble_game(n, edges, k, l, algorithm="plain")
        assert_same_result(pebble_game(n, edges, k, l), ref)
        # random positions: a random local numbering, so the local order mixes the caller's
        assert_same_result(pebble_game(n, edges, k, l, positions=rng.random((n, 2))), ref)


def test_lattice_with_positions_and_scrambled_ids_matches_plain():
    """A packing-like input: spatially random vertex ids, contacts in random order."""
    rng = np.random.default_rng(11)
    side = 40
    n = side * side
    edges = doubled_sticking(rng, diluted_triangular(rng, side, 0.62))
    ids = rng.permutation(n)
    grid = np.stack(np.meshgrid(np.arange(side), np.arange(side), indexing="xy"), -1)
    positions = np.empty((n, 2))
    positions[ids] = grid.reshape(-1, 2)  # vertex ids[v] sits where lattice site v sits
    scrambled = ids[edges][rng.permutation(len(edges))]
    ref = pebble_game(n, scrambled, 3, 2, algorithm="plain")
    res = pebble_game(n, scrambled, 3, 2, positions=positions)
    assert_same_result(res, ref)
    assert res.n_clusters >= 1 and res.n_stressed > 0


def test_independent_is_computed_once_and_read_only():
    edges = np.repeat(np.array([[0, 1], [1, 2], [2, 0], [0, 3], [1, 3], [2, 3]]), 2, axis=0)
    res = pebble_game(4, edges, 3, 2)
    first = res.independent
    assert first is res.independent  # cached
    assert not first.flags.writeable
    assert res.n_independent == first.sum() == 3 * 4 - 2  # doubled K4 is (3,2)-tight + 2
    assert res.n_redundant == 2 and not first[-1]


def test_callers_edge_array_is_left_alone():
    edges = np.array([[0, 1], [1, 2]], dtype=np.int32)
    res = pebble_game(3, edges, 2, 2)
    assert edges.flags.writeable
    edges[0] = [1, 2]  # changing the input afterwards does not change the result
    assert res.edge_cluster.tolist() == [-1, -1] and res.independent.tolist() == [True, True]


def test_spatial_order_is_a_boustrophedon_over_cells():
    # a 3 x 3 grid, one point per cell: rows bottom to top, every other row right to left
    xy = np.array([(x, y) for y in range(3) for x in range(3)], dtype=float)
    shuffled = np.random.default_rng(0).permutation(9)
    rank = _locality.spatial_order(xy[shuffled], 9)
    assert sorted(rank.tolist()) == list(range(9))
    path = np.empty((9, 2))
    path[rank] = xy[shuffled]
    assert path.tolist() == [[0, 0], [1, 0], [2, 0], [2, 1], [1, 1], [0, 1], [0, 2], [1, 2],
                             [2, 2]]
    # degenerate inputs still give permutations
    assert _locality.spatial_order(np.zeros((5, 2)), 5).tolist() == [0, 1, 2, 3, 4]
    assert _locality.spatial_order(np.zeros((0, 2)), 0).size == 0


def test_bad_positions_are_named():
    edges = np.array([[0, 1]])
    with pytest.raises(ValueError, match=r"positions must have shape \(n_vertices, d\)"):
        pebble_game(3, edges, 2, 2, positions=np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"positions\[1\] = \[nan, 0.0\] is not finite"):
        pebble_game(2, edges, 2, 2, positions=np.array([[0.0, 0.0], [np.nan, 0.0]]))


def test_overlap_network_has_exactly_the_overlapping_pairs():
    from jamflow.analysis.synthetic import overlap_network

    net = overlap_network(300, 5.0, rng=4)
    pos, rad = net.positions, net.radii
    side = net.box.Lx
    # brute force over all pairs, minimum image in the square periodic box
    ii, jj = np.triu_indices(300, 1)
    d = pos[jj] - pos[ii]
    d -= side * np.round(d / side)
    touching = np.linalg.norm(d, axis=1) < rad[ii] + rad[jj]
    want = set(zip(ii[touching].tolist(), jj[touching].tolist(), strict=True))
    got = {(min(a, b), max(a, b)) for a, b in zip(net.i.tolist(), net.j.tolist(), strict=True)}
    assert got == want
    assert np.all(net.fn > 0)
    # the SI's 50:50 mixture of diameters 1 and 1.4
    assert sorted(set(np.round(2 * rad, 12).tolist())) == [1.0, 1.4]
    assert (np.isclose(2 * rad, 1.4)).sum() == 150


def test_overlap_network_mean_contact_number_follows_the_target():
    from jamflow.analysis.synthetic import overlap_network

    for z in (3.0, 6.0):
        net = overlap_network(4096, z, rng=5)
        assert abs(2 * net.n_contacts / net.n_particles - z) < 0.15


def test_result_pickles_before_and_after_independent():
    import pickle

    edges = np.repeat(np.array([[0, 1], [1, 2], [2, 0], [0, 3], [1, 3], [2, 3]]), 2, axis=0)
    res = pebble_game(4, edges, 3, 2)
    ref = pebble_game(4, edges, 3, 2, algorithm="plain").independent
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(res)).independent, ref)
    res.independent  # noqa: B018 (computes and caches it)
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(res)).independent, ref)
