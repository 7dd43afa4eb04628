"""The fast per-frame analysis (one locality order, ``jamflow.analysis._frame_passes``) against
plain references.

``tests/reference_frame.py`` recomputes every stage in the network's own numbering with plain
loops (rattlers to the fixpoint, mobilization per contact, the plain pebble game in caller
order, breadth-first winding walk, brute-force sums). Frames are random overlap networks in
sheared boxes with mixed sticking / sliding / weak / negative normal forces, their shuffled and
unwrapped copies, and the stored frames. The two-level sort is forced at small N by lowering
the radix bits.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import reference_frame as ref
from jamflow.analysis import ROW_COLUMNS, AnalysisParams, analyze_frame
from jamflow.analysis import _frame_passes as _frame
from jamflow.analysis.percolation import _windings_local, cluster_percolation
from jamflow.analysis.rigidity._locality import spatial_order
from jamflow.analysis.synthetic import overlap_network
from jamflow.io.network import ContactNetwork

ROOT = Path(__file__).resolve().parents[1]
SUMS = {"sxx", "sxy", "syx", "syy", "pressure", "shear_stress", "mean_contact_force",
        "mean_total_force"}


def random_frame(n, z, mu, seed, tilt=0.0, unwrap=False):
    """An overlap network with varied forces: ratios |ft|/fn around mu (some exactly at mu,
    some above), a few weak and negative normal forces, random velocities, a sheared box."""
    rng = np.random.default_rng(seed)
    net = overlap_network(n, z, rng=rng)
    m = net.n_contacts
    fn = net.fn.copy()
    fn[rng.random(m) < 0.05] = 0.0
    fn[rng.random(m) < 0.03] *= -1.0
    fn[rng.random(m) < 0.05] = 1e-9  # weak
    scale = mu if mu > 0 else 1.0
    ratio = rng.uniform(0.0, 1.3 * scale, m)
    ratio[rng.random(m) < 0.1] = mu  # exactly at the cone: sliding only by epsilon
    ft_mag = ratio * np.abs(fn)
    ft_mag[(fn == 0) & (rng.random(m) < 0.5)] = 1e-3  # tangential force without normal one
    pos = net.positions.copy()
    branch = net.branch.copy()
    side = net.box.Lx
    # shear the whole configuration affinely: the box tilts with it, contacts stretch
    pos[:, 0] += tilt * pos[:, 1]
    branch[:, 0] += tilt * branch[:, 1]
    shift = net.shift.copy()
    if unwrap:  # move some particles by whole box vectors; their contacts' shifts follow
        move = rng.integers(-3, 4, size=(n, 2)) * (rng.random((n, 1)) < 0.3)
        pos += move[:, :1] * np.array([side, 0.0]) + move[:, 1:] * np.array([tilt * side, side])
        shift = shift + move[net.i] - move[net.j]
    dist = np.linalg.norm(branch, axis=1)
    t = np.stack([-branch[:, 1], branch[:, 0]], axis=1) / dist[:, None]
    sign = np.where(rng.random(m) < 0.5, 1.0, -1.0)
    ft = (sign * ft_mag)[:, None] * t
    return ContactNetwork.from_arrays(
        pos, net.radii, (side, side, tilt * side), net.i, net.j, fn, ft, branch=branch,
        shift=shift, masses=net.masses, velocities=rng.normal(0, 1e-3, (n, 2)),
        meta={"origin": (0.0, 0.0)})


def shuffled(net: ContactNetwork, seed):
    rng = np.random.default_rng(seed)
    pid = rng.permutation(net.n_particles)  # new id of each particle
    inv = np.argsort(pid)
    cord = rng.permutation(net.n_contacts)
    return ContactNetwork.from_arrays(
        net.positions[inv], net.radii[inv], net.box, pid[net.i][cord], pid[net.j][cord],
        net.fn[cord], net.ft[cord], branch=net.branch[cord], shift=net.shift[cord],
        masses=net.masses[inv], velocities=net.velocities[inv], meta=net.meta), pid, cord


def assert_rows_equal(got, want):
    assert set(got) == set(ROW_COLUMNS)
    for key in ROW_COLUMNS:
        a, b = got[key], want[key]
        if isinstance(b, float) and math.isnan(b):
            assert math.isnan(a), key
        elif key in SUMS:
            assert a == pytest.approx(b, rel=1e-12, abs=1e-15), key
        else:
            assert a == b, key


def assert_arrays_equal(res, arrays):
    for name in ("rattler", "counted", "kept", "mobilized", "vertex_cluster"):
        np.testing.assert_array_equal(getattr(res, name), arrays[name], err_msg=name)
    assert res.largest_cluster == arrays["largest_cluster"]


CASES = [  # n, z, mu, tilt, options
    (300, 3.2, 1.0, 0.0, {}),
    (400, 5.0, 1.0, 0.3, {}),
    (400, 6.5, 0.1, -0.2, {}),
    (400, 5.5, 0.1, 0.1, {"weak_as_sliding": True}),
    (300, 6.0, 0.0, 0.2, {}),
    (300, 4.5, 1.0, 0.0, {"rattler_rule": "one_contact", "contacts": "force"}),
    (300, 7.0, 0.1, 0.4, {"k": 3, "l": 3}),
]


@pytest.mark.parametrize("radix_bits", [10, 2])
@pytest.mark.parametrize("case", range(len(CASES)))
def test_fast_frame_equals_plain_reference(case, radix_bits, monkeypatch):
    monkeypatch.setattr(_frame, "_RADIX_BITS", radix_bits)
    n, z, mu, tilt, opts = CASES[case]
    net = random_frame(n, z, mu, seed=10 + case, tilt=tilt, unwrap=case % 2 == 1)
    params = AnalysisParams(mu=mu, shear_rate=1e-3, **opts)
    kl = (opts["k"], opts["l"]) if "k" in opts else None
    want, arrays = ref.analyze(
        net, mu, params.resolved_epsilon, opts.get("weak_as_sliding", False),
        contacts=opts.get("contacts", "geometric"),
        rattler_rule=opts.get("rattler_rule", "angle"), kl=kl, shear_rate=1e-3)
    res = analyze_frame(net, params)
    assert_rows_equal(res.row, want)
    assert_arrays_equal(res, arrays)
    # a shuffled copy: the same row, the arrays permuted
    other, pid, cord = shuffled(net, seed=case)
    res2 = analyze_frame(other, params)
    assert_rows_equal(res2.row, want)
    np.testing.assert_array_equal(res2.rattler[pid], res.rattler)
    np.testing.assert_array_equal(res2.kept, res.kept[cord])
    np.testing.assert_array_equal(res2.mobilized, res.mobilized[cord])
    np.testing.assert_array_equal(res2.counted, res.counted[cord])
    # clusters are numbered by their smallest particle id: the same partition, relabelled
    a, b = res.vertex_cluster, res2.vertex_cluster[pid]
    assert ((a >= 0) == (b >= 0)).all()
    pairs = set(zip(a[a >= 0].tolist(), b[b >= 0].tolist(), strict=True))
    assert len(pairs) == len({p for p, _ in pairs}) == len({q for _, q in pairs})


def test_the_cases_cover_what_they_claim():
    """The random frames must exercise every branch the comparison is meant to check."""
    seen = {"percolating": False, "not percolating": False, "sliding": False,
            "rattlers": False, "redundant": False}
    for case, (n, z, mu, tilt, opts) in enumerate(CASES):
        net = random_frame(n, z, mu, seed=10 + case, tilt=tilt, unwrap=case % 2 == 1)
        row = analyze_frame(net, AnalysisParams(mu=mu, **opts)).row
        seen["percolating"] |= bool(row["percolating"])
        seen["not percolating"] |= not row["percolating"]
        seen["sliding"] |= row["n_m"] > 0
        seen["rattlers"] |= row["n_rattlers"] > 0
        seen["redundant"] |= row["n_redundant"] > 0
    assert all(seen.values()), seen


def test_gap_contacts_equal_reference():
    net = random_frame(300, 5.0, 1.0, seed=3).with_gap_contacts(0.05)
    params = AnalysisParams(mu=1.0, contacts="gap")
    want, arrays = ref.analyze(net, 1.0, params.resolved_epsilon, contacts="gap")
    res = analyze_frame(net, params)
    assert_rows_equal(res.row, want)
    assert_arrays_equal(res, arrays)


@pytest.mark.parametrize("radix_bits", [1, 3, 10])
def test_local_contacts_sorted_stable_and_complete(radix_bits):
    net = random_frame(500, 5.0, 1.0, seed=4)
    rank = spatial_order(net.positions, net.n_particles)
    radii_l = np.empty(net.n_particles)
    radii_l[rank] = net.radii
    perm, li, lj, flags, sx, sy, total, fmag, sbb = _frame.local_contacts(
        rank, radii_l, net.i, net.j, net.fn, net.ft, net.branch, net.shift, 0, 0.0, 1e-7,
        0.9, -1.0, radix_bits)
    assert sorted(perm.tolist()) == list(range(net.n_contacts))
    key = np.minimum(li, lj)
    assert (np.diff(key) >= 0).all()
    same = np.diff(key) == 0
    assert (np.diff(perm)[same] > 0).all()  # stable: caller order within one lower end
    np.testing.assert_array_equal(li, rank[net.i[perm]])
    np.testing.assert_array_equal(lj, rank[net.j[perm]])
    np.testing.assert_array_equal(sx, net.shift[perm, 0])
    np.testing.assert_array_equal((flags & _frame.COUNTED) > 0, (net.overlap > 0)[perm])
    ratio = net.ft_magnitude / np.where(net.fn != 0, np.abs(net.fn), np.nan)
    sliding = np.where(net.fn != 0, ratio > 0.9, net.ft_magnitude > 0)
    np.testing.assert_array_equal((flags & _frame.SLIDING) > 0, sliding[perm])
    np.testing.assert_array_equal(fmag, net.force_magnitude)
    # brute-force sums: net force by np.add.at, the contact stress by a loop
    f = net.force_on_i
    want = np.zeros((net.n_particles, 2))
    np.add.at(want, net.i, f)
    np.add.at(want, net.j, -f)
    np.testing.assert_allclose(total[rank], want, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(net.net_contact_force(), want, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(sbb, sum(np.outer(b, g) for b, g in zip(net.branch, f, strict=True)),
                               rtol=1e-12)


@pytest.mark.parametrize("seed", range(16))
def test_union_find_windings_equal_breadth_first_walk(seed):
    """Random multigraphs with random image shifts and cluster labels, in random edge order."""
    rng = np.random.default_rng(seed)
    n = 40
    m = 90
    ci = rng.integers(0, n, m)
    cj = (ci + rng.integers(1, n, m)) % n
    shift = rng.choice([-1, 0, 0, 0, 1], size=(m, 2))
    if seed % 2:  # mostly untwisted: windings must come out of long cycles
        shift[rng.random(m) < 0.8] = 0
    label = rng.integers(-1, 3, n)
    sx, sy, both = _windings_local(n, ci.astype(np.int32), cj.astype(np.int32),
                                   shift[:, 0].astype(np.int32), shift[:, 1].astype(np.int32),
                                   label, 3)
    perc = cluster_percolation(n, ci, cj, shift, label, 3)
    for c in range(3):
        inside = np.flatnonzero(label == c)
        keep = (label[ci] == c) & (label[cj] == c)
        want = ref.windings_flags(n, ci[keep], cj[keep], shift[keep], inside)
        assert (bool(sx[c]), bool(sy[c]), bool(both[c])) == want
        assert (bool(perc.spans_x[c]), bool(perc.spans_y[c]), bool(perc.spans_both[c])) == want
    one = _windings_local(n, ci.astype(np.int32), cj.astype(np.int32),
                          shift[:, 0].astype(np.int32), shift[:, 1].astype(np.int32), label, 3, 1)
    assert not one[0][[0, 2]].any() and one[0][1] == sx[1] and one[2][1] == both[1]


def test_windings_see_a_diagonal_and_a_double_winding():
    # ring 0-1-2-0 closing through (1, 1): rank 1; adding a ring through (1, 0): rank 2
    ci = np.array([0, 1, 2, 3, 4, 5], np.int32)
    cj = np.array([1, 2, 0, 4, 5, 3], np.int32)
    sx = np.array([0, 0, 1, 0, 0, 2], np.int32)
    sy = np.array([0, 0, 1, 0, 0, 0], np.int32)
    label = np.array([0, 0, 0, 1, 1, 1])
    x, y, both = _windings_local(6, ci, cj, sx, sy, label, 2)
    assert x.tolist() == [True, True] and y.tolist() == [True, False]
    assert both.tolist() == [False, False]
    label[:] = 0
    ci2 = np.append(ci, np.int32(0))
    cj2 = np.append(cj, np.int32(3))
    x, y, both = _windings_local(6, ci2, cj2, np.append(sx, np.int32(0)),
                                 np.append(sy, np.int32(0)), label, 1)
    assert both.tolist() == [True]


def stored_frames():
    from jamflow.figures.frame import load_network_npz

    out = []
    for path in sorted((ROOT / "benchmarks" / "data").glob("*.npz")):
        out.append(pytest.param(load_network_npz(path)[0], id=path.stem))
    return out


@pytest.mark.parametrize("net", stored_frames())
def test_stored_frames_equal_plain_reference(net):
    mu = float(net.meta["mu"])
    params = AnalysisParams(mu=mu)
    want, arrays = ref.analyze(net, mu, params.resolved_epsilon)
    res = analyze_frame(net, params)
    assert_rows_equal(res.row, want)
    assert_arrays_equal(res, arrays)
    assert_rows_equal(analyze_frame(shuffled(net, 1)[0], params).row, want)


def test_stored_run_frames_equal_plain_reference():
    from jamflow.analysis.run import frame_network
    from jamflow.io.runfile import open_run

    with open_run(ROOT / "tests" / "data" / "run_v1.h5") as run:
        for q in range(run.n_frames):
            fr = run.frame(q)
            if not getattr(fr, "kept", True):
                continue
            net = frame_network(fr)
            for mu in (1.0, 0.1):
                params = AnalysisParams(mu=mu)
                want, arrays = ref.analyze(net, mu, params.resolved_epsilon)
                res = analyze_frame(net, params)
                assert_rows_equal(res.row, want)
                assert_arrays_equal(res, arrays)


def test_tiled_stored_frame_keeps_its_numbers():
    """bench_frame's tiling: a 2 x 2 copy, in tile order and shuffled, has the frame's Z, Z_NR,
    n_m, Z_mu, rattler fraction and P_inf exactly."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import bench_frame
    finally:
        sys.path.pop(0)
    rng = np.random.default_rng(0)
    for path in sorted((ROOT / "benchmarks" / "data").glob("*.npz")):
        net = bench_frame.load_frame(path)
        params = bench_frame.params_for(path.name, net)
        want = bench_frame.checked(analyze_frame(net, params).row)
        for shuffle in (False, True):
            big = bench_frame.tile(net, 2, shuffle, rng)
            assert big.n_particles == 4 * net.n_particles
            # every copied contact still joins its two disks' images in the big box
            image = big.positions[big.j] + big.box.shift_vectors(big.shift)
            np.testing.assert_allclose(image - big.positions[big.i], big.branch, atol=1e-9)
            assert bench_frame.checked(analyze_frame(big, params).row) == want
