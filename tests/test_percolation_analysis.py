"""Winding percolation and the per-frame analysis on lattices with known answers."""

import numpy as np
import pytest

from jamflow.analysis import ROW_COLUMNS, AnalysisParams, FrameAnalysis, analyze_frame
from jamflow.analysis.percolation import cluster_percolation
from jamflow.analysis.synthetic import lattice_network, triangular_lattice
from jamflow.io.network import ContactNetwork


def rows_and_cols(nx, ny):
    return np.tile(np.arange(nx), ny), np.repeat(np.arange(ny), nx)


@pytest.mark.parametrize("tilt", [0, 2, -3])
def test_windings_of_hand_built_clusters(tilt):
    nx, ny = 12, 12
    net = lattice_network(nx, ny, tilt_sites=tilt, shuffle=False)
    col, row = rows_and_cols(nx, ny)
    n = net.n_particles
    cases = {
        "whole": (np.zeros(n, int), (True, True, True)),
        "row strip": (np.where(row < 3, 0, -1), (True, False, False)),
        "patch": (np.where((row < 4) & (col < 4), 0, -1), (False, False, False)),
    }
    if tilt == 0:
        cases["column strip"] = (np.where(col < 3, 0, -1), (False, True, False))
    for name, (label, expected) in cases.items():
        perc = cluster_percolation(n, net.i, net.j, net.shift, label, 1)
        got = (bool(perc.spans_x[0]), bool(perc.spans_y[0]), bool(perc.spans_both[0]))
        assert got == expected, name


def test_diagonal_winding_is_rank_one():
    # a ring of 6 disks that closes through the image (+1, +1): infinite along a diagonal only
    box = (6.0, 6.0, 0.0)
    pos = np.array([[q + 0.5, q + 0.5] for q in range(6)], float)
    i = np.arange(6)
    j = (i + 1) % 6
    net = ContactNetwork.from_arrays(pos, 0.72, box, i, j, fn=np.ones(6), ft=np.zeros(6))
    assert net.shift[-1].tolist() == [1, 1]
    perc = cluster_percolation(6, net.i, net.j, net.shift, np.zeros(6, int), 1)
    assert perc.spans_x[0] and perc.spans_y[0] and not perc.spans_both[0]


def test_intact_frictional_lattice_counts():
    nx = ny = 10
    n = nx * ny
    net = lattice_network(nx, ny, tilt_sites=3, rng=1)
    res = analyze_frame(net, AnalysisParams(mu=1.0))
    r = res.row
    assert set(ROW_COLUMNS) <= set(r)
    assert r["Z"] == pytest.approx(6.0) and r["Z_NR"] == pytest.approx(6.0)
    assert r["n_rattlers"] == 0 and r["n_m"] == 0.0 and r["Z_mu"] == pytest.approx(6.0)
    # every contact sticks: 2 bonds each; (3, 2) keeps 3N - 2 of them independent
    assert r["n_bonds"] == 6 * n
    assert r["n_independent"] == 3 * n - 2
    assert r["n_redundant"] == 3 * n + 2
    assert r["n_floppy"] == 0
    assert r["percolating"] and r["P_inf"] == 1.0 and r["n_clusters"] == 1
    # isotropic compression: sigma = P * identity with P = z fn d / (2 * 2 A/N) ... by hand
    area = net.box.area
    p_expected = 3 * n * (1e-3 * 1.0) / (2 * area)  # 3N contacts, fn d, trace/2
    assert r["pressure"] == pytest.approx(p_expected)
    assert r["sxy"] == pytest.approx(0.0, abs=1e-15)


def test_fully_mobilized_lattice_is_isostatic_by_counting():
    nx = ny = 10
    n = nx * ny
    # every contact at the Coulomb limit: single edges, n_m = 3, Z_mu = 6 - 3 = 3 (isostatic)
    net = lattice_network(nx, ny, tangential_ratio=1.0, rng=2)
    r = analyze_frame(net, AnalysisParams(mu=1.0)).row
    assert r["n_m"] == pytest.approx(3.0) and r["Z_mu"] == pytest.approx(3.0)
    assert r["n_bonds"] == 3 * n
    # 3N bonds on 3N degrees of freedom less l = 2: two redundant, no floppy mode
    assert r["n_redundant"] == 2 and r["n_floppy"] == 0


def test_frictionless_game_on_lattice():
    net = lattice_network(8, 8, rng=3)
    r = analyze_frame(net, AnalysisParams(mu=0.0)).row
    assert (r["k"], r["l"]) == (2, 2)
    assert r["n_bonds"] == 3 * 64 and r["n_independent"] == 2 * 64 - 2
    assert r["Z_mu"] == r["Z_NR"] == pytest.approx(6.0)


@pytest.mark.parametrize("keep", [0.45, 0.6, 0.75])
def test_diluted_lattice_invariants(keep):
    net = lattice_network(16, 16, keep=keep, tangential_ratio=0.0, tilt_sites=4, rng=7)
    res = analyze_frame(net, AnalysisParams(mu=1.0))
    r = res.row
    n_nr = r["n_nonrattlers"]
    # Maxwell counting on the non-rattler graph: floppy - redundant = k N_NR - l - bonds
    assert r["n_floppy"] - r["n_redundant"] == 3 * n_nr - 2 - r["n_bonds"]
    # rattlers: none of the kept particles has fewer than 2 kept contacts
    deg = np.bincount(np.concatenate([net.i[res.kept], net.j[res.kept]]),
                      minlength=net.n_particles)
    assert np.all(deg[~res.rattler] >= 2)
    assert np.all(deg[res.rattler] == 0)
    # labels are consistent with the game on the non-rattler graph
    assert np.all(res.vertex_cluster[res.rattler] == -1)
    assert r["largest_cluster_size"] == (np.bincount(res.vertex_cluster[res.vertex_cluster >= 0]
                                                     ).max() if r["n_clusters"] else 0)
    if r["percolating"]:
        assert r["P_inf"] == pytest.approx(r["largest_cluster_size"] / net.n_particles)
    else:
        assert r["P_inf"] == 0.0


def test_shuffled_contacts_give_the_same_row():
    net = lattice_network(14, 14, keep=0.62, tangential_ratio=0.0, rng=11)
    ref = analyze_frame(net, AnalysisParams(mu=1.0)).row
    perm = np.random.default_rng(0).permutation(net.n_contacts)
    sh = ContactNetwork.from_arrays(net.positions, net.radii, net.box, net.i[perm], net.j[perm],
                                    fn=net.fn[perm], ft=net.ft[perm], shift=net.shift[perm])
    got = analyze_frame(sh, AnalysisParams(mu=1.0)).row
    for key in ref:
        assert got[key] == pytest.approx(ref[key]), key


def test_frame_analysis_loop_collects_rows():
    frames = [({"frame": q, "strain": 0.01 * q}, lattice_network(8, 8, keep=0.5 + 0.1 * q,
                                                                  rng=q)) for q in range(4)]
    table = FrameAnalysis(AnalysisParams(mu=1.0)).run(frames)
    assert list(table["frame"]) == [0, 1, 2, 3]
    assert set(ROW_COLUMNS) <= set(table.columns)
    for q, (meta, net) in enumerate(frames):
        one = analyze_frame(net, AnalysisParams(mu=1.0)).row
        assert table.loc[q, "Z_mu"] == pytest.approx(one["Z_mu"])
        assert table.loc[q, "strain"] == pytest.approx(meta["strain"])


def test_lattice_positions_are_valid():
    pos, box = triangular_lattice(6, 6, tilt_sites=2)
    assert np.all((pos[:, 0] >= 0) & (pos[:, 0] < box.Lx))


def test_params_validation():
    with pytest.raises(ValueError, match="mu"):
        AnalysisParams(mu=-1)
    with pytest.raises(ValueError, match="lower range"):
        AnalysisParams(mu=1, k=2, l=3)
    with pytest.raises(ValueError, match="contacts"):
        AnalysisParams(mu=1, contacts="all")
    assert AnalysisParams(mu=0.1).resolved_epsilon == 1e-8
    assert AnalysisParams(mu=1.0, k=3, l=3).kl == (3, 3)


PER_NONRATTLER = ("Z_NR", "n_m", "Z_mu", "floppy_per_particle", "redundant_fraction",
                  "largest_cluster_fraction_nr", "P_inf_nr", "mean_contact_force",
                  "mean_total_force")


def test_all_rattler_frame_has_undefined_ratios():
    # a dilute lattice: every particle ends up a rattler
    net = lattice_network(8, 8, keep=0.15, rng=5)
    r = analyze_frame(net, AnalysisParams(mu=1.0)).row
    assert r["n_nonrattlers"] == 0 and r["n_contacts"] > 0 and r["Z"] > 0
    assert r["P_inf"] == 0.0 and r["n_floppy"] == 0
    # Z_NR, n_m, Z_mu and every other per-non-rattler number are undefined, not 0: a 0 would
    # put the frame into the Z_mu = 0 bin
    for key in PER_NONRATTLER:
        assert np.isnan(r[key]), key


def test_nan_rows_survive_the_frame_table():
    # an empty frame between two full ones: its NaNs reach the table, its neighbours' numbers
    # are untouched
    full = lattice_network(8, 8, keep=1.0, rng=1)
    empty = lattice_network(8, 8, keep=0.15, rng=5)
    frames = [({"frame": q}, net) for q, net in enumerate([full, empty, full])]
    table = FrameAnalysis(AnalysisParams(mu=1.0)).run(frames)
    ref = analyze_frame(full, AnalysisParams(mu=1.0)).row
    for key in PER_NONRATTLER:
        assert np.isnan(table.loc[1, key]), key
        assert table.loc[0, key] == pytest.approx(ref[key]) == table.loc[2, key], key
    assert table["Z_mu"].isna().tolist() == [False, True, False]
    assert table.loc[1, "n_nonrattlers"] == 0 and table.loc[1, "Z"] > 0


def copies_among_3x3_images(n, ci, cj, shift, members):
    """The SI's method (section IV), built independently with networkx: the cluster together
    with its 8 neighbouring images on a 3 x 3 periodic supercell; 9 connected copies = no
    spanning, 3 = one direction, 1 = both."""
    import networkx as nx

    g = nx.Graph()
    inside = members[ci] & members[cj]
    for v in np.flatnonzero(members):
        for ix in range(3):
            for iy in range(3):
                g.add_node((int(v), ix, iy))
    for a, b, (sx, sy) in zip(ci[inside], cj[inside], shift[inside], strict=True):
        for ix in range(3):
            for iy in range(3):
                g.add_edge((int(a), ix, iy), (int(b), (ix + sx) % 3, (iy + sy) % 3))
    return nx.number_connected_components(g)


# (3, 3) clusters are rigid without wrapping, so these samples cover all three outcomes:
# finite (9 copies), spanning x only or y only (3) and spanning both (1)
@pytest.mark.parametrize("keep,seed,expected", [
    (0.40, 1, 9), (0.42, 2, 9), (0.42, 1, 3), (0.42, 5, 3), (0.50, 2, 1), (0.60, 6, 1),
])
def test_winding_percolation_agrees_with_the_3x3_image_count(keep, seed, expected):
    net = lattice_network(12, 12, keep=keep, tilt_sites=3, rng=seed)
    res = analyze_frame(net, AnalysisParams(mu=1.0, k=3, l=3))
    members = res.vertex_cluster == res.largest_cluster
    copies = copies_among_3x3_images(net.n_particles, net.i, net.j, net.shift, members)
    assert copies == expected
    r = res.row
    assert copies == (1 if r["percolating"] else 3 if (r["spans_x"] or r["spans_y"]) else 9)
    assert r["P_inf"] == (r["largest_cluster_size"] / net.n_particles if copies == 1 else 0.0)


def test_3x3_count_on_hand_built_strips():
    net = lattice_network(12, 12, tilt_sites=2, shuffle=False)
    col, row = rows_and_cols(12, 12)
    for mask, copies in ((np.ones(144, bool), 1), (row < 3, 3), ((row < 4) & (col < 4), 9)):
        assert copies_among_3x3_images(144, net.i, net.j, net.shift, mask) == copies
        perc = cluster_percolation(144, net.i, net.j, net.shift, np.where(mask, 0, -1), 1)
        rank = 2 if perc.spans_both[0] else int(perc.spans_x[0] or perc.spans_y[0])
        assert {2: 1, 1: 3, 0: 9}[rank] == copies


def test_finite_force_fraction_counts_the_contacts_between_non_rattlers():
    # a triangle (kept: two contacts each, one_contact rule) and a fourth disk hanging on one
    # contact (a rattler). Finite forces on two triangle contacts and on the rattler's: over
    # all contacts 3/4, over the non-rattlers' contacts 2/3, as mean_contact_force is taken
    pos = np.array([[5.0, 5.0], [6.0, 5.0], [5.5, 5.0 + np.sqrt(0.75)], [4.0, 5.0]])
    i, j = np.array([0, 1, 2, 0]), np.array([1, 2, 0, 3])
    fn = np.array([1e-3, 2e-3, 1e-9, 5e-3])
    net = ContactNetwork.from_arrays(pos, 0.51, (10.0, 10.0, 0.0), i, j, fn=fn, ft=np.zeros(4))
    r = analyze_frame(net, AnalysisParams(mu=1.0, rattler_rule="one_contact")).row
    assert r["n_rattlers"] == 1
    assert r["finite_force_fraction"] == pytest.approx(2 / 3)
    assert r["mean_contact_force"] == pytest.approx((1e-3 + 2e-3 + 1e-9) / 3)
    # every particle a rattler: no contact between non-rattlers, the fraction is undefined
    alone = ContactNetwork.from_arrays(pos[[0, 3]], 0.51, (10.0, 10.0, 0.0), np.array([0]),
                                       np.array([1]), fn=np.array([1e-3]), ft=np.zeros(1))
    assert np.isnan(analyze_frame(alone, AnalysisParams(mu=1.0)).row["finite_force_fraction"])


@pytest.mark.parametrize("overlap, jammed", [(1e-10, False), (1e-5, True)])
def test_quasistatic_rigidity_needs_finite_forces(overlap, jammed):
    """A whole triangular lattice is one spanning (3,2)-rigid cluster. At rest (quasi-static)
    with forces at the balance tolerance (overlap 1e-10: P ~ 3e-10 < 1e-7) it is an unjammed
    state and must not count as rigid; with finite forces, or in a finite-rate frame, it does."""
    net = lattice_network(8, 8, overlap=overlap, shuffle=False)
    frames = [({"protocol": protocol}, net) for protocol in ("quasistatic", "finite_rate")]
    qs, fr = FrameAnalysis(AnalysisParams(mu=1.0)).run(frames).to_dict("records")
    assert (qs["pressure"] >= 1e-7) == jammed
    for row in (qs, fr):  # the game's cluster is the whole lattice either way
        assert row["largest_cluster_fraction"] == 1.0 and row["spans_x"] and row["spans_y"]
    assert fr["P_inf"] == 1.0 and fr["percolating"]
    assert qs["P_inf"] == (1.0 if jammed else 0.0)
    assert qs["P_inf_nr"] == qs["P_inf"] and qs["percolating"] == jammed
