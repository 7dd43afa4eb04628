"""ContactNetwork: image shifts in a sheared box, force conventions, validation."""

import numpy as np
import pytest

from jamflow.analysis.stress import pressure, stress_tensor
from jamflow.io.network import Box, ContactNetwork


def test_image_shift_follows_tilt():
    box = Box(10.0, 8.0, 3.0)
    # j sits just below the top edge, i just above the bottom: they touch through +b
    pos = np.array([[5.0, 0.2], [5.0 + 3.0 - 10.0 + 0.1, 7.9]])
    pos[1, 0] %= 10.0
    net = ContactNetwork.from_arrays(pos, 0.5, box, [0], [1], fn=[0.0], ft=[0.0])
    # r_j + sx a + sy b  with sy = -1 brings j below i; x moves by -xy = -3
    assert net.shift.tolist() == [[0, -1]]
    np.testing.assert_allclose(net.branch[0], [0.1, -0.3], atol=1e-12)
    np.testing.assert_allclose(net.distance, np.hypot(0.1, 0.3))


def test_force_convention_and_newtons_third_law():
    box = Box(10.0, 10.0)
    pos = np.array([[1.0, 1.0], [1.9, 1.0]])
    net = ContactNetwork.from_arrays(pos, 0.5, box, [0], [1], fn=[0.2], ft=[[0.0, 0.05]])
    f = net.net_contact_force()
    np.testing.assert_allclose(f[0], [-0.2, 0.05])  # pushed away from j, plus tangential
    np.testing.assert_allclose(f.sum(axis=0), 0.0)
    np.testing.assert_allclose(net.overlap, [0.1])
    # signed tangential magnitude is the same as the vector along t = (-n_y, n_x)
    net2 = ContactNetwork.from_arrays(pos, 0.5, box, [0], [1], fn=[0.2], ft=[0.05])
    np.testing.assert_allclose(net2.ft, net.ft)


def test_stress_of_one_contact_by_hand():
    box = Box(4.0, 5.0)
    pos = np.array([[1.0, 1.0], [1.6, 1.8]])  # d = 1.0, n = (0.6, 0.8)
    fn, ftm = 0.3, 0.1
    net = ContactNetwork.from_arrays(pos, 0.55, box, [0], [1], fn=[fn], ft=[ftm])
    n = np.array([0.6, 0.8])
    t = np.array([-0.8, 0.6])
    f_on_i = -fn * n + ftm * t
    expected = -np.outer(n * 1.0, f_on_i) / 20.0
    sigma = stress_tensor(net)
    np.testing.assert_allclose(sigma, expected)
    # the tangential part is traceless (n . t = 0): P = fn d / (2 V)
    assert pressure(sigma) == pytest.approx(fn * 1.0 / (2 * 20.0))
    assert sigma[0, 1] != pytest.approx(sigma[1, 0])  # friction makes it asymmetric


def test_kinetic_stress():
    box = Box(2.0, 2.0)
    net = ContactNetwork.from_arrays(
        [[0.5, 0.5], [1.5, 1.5]], 0.4, box, [], [], fn=[], ft=np.zeros((0, 2)),
        masses=[2.0, 1.0], velocities=[[1.0, 0.5], [0.0, -1.0]],
    )
    # sum m v v / V: xx = 2*1/4, xy = 2*0.5/4, yy = (2*0.25 + 1*1)/4
    np.testing.assert_allclose(stress_tensor(net), [[0.5, 0.25], [0.25, 0.375]])


@pytest.mark.parametrize(
    "kw,match",
    [
        (dict(i=[0], j=[2]), "out of range"),
        (dict(i=[1], j=[1]), "itself"),
        (dict(i=[0], j=[1], fn=[float("nan")]), "fn"),  # signed fn is fine, NaN is not
        (dict(i=[0, 1], j=[1]), "same length"),
    ],
)
def test_bad_contacts_rejected(kw, match):
    args = dict(positions=[[0, 0], [1, 0]], radii=0.5, box=(5, 5, 0), fn=[0.0], ft=[0.0])
    args.update(kw)
    if len(np.atleast_1d(args["i"])) != len(np.atleast_1d(args["fn"])) and "fn" not in kw:
        args["fn"] = [0.0] * len(np.atleast_1d(args["i"]))
        args["ft"] = [0.0] * len(np.atleast_1d(args["i"]))
    with pytest.raises(ValueError, match=match):
        ContactNetwork.from_arrays(**args)


# -- contacts by gap (SI Fig. 6c-d) ------------------------------------------------------


def brute_force_gap_pairs(pos, radii, box, max_gap):
    """Every pair i < j over the 11 x 11 images of j, nearest image by direct search (no
    minimum-image formula, no tree): {(i, j, sx, sy): gap}."""
    vec = box.vectors
    shifts = np.array([(a, b) for a in range(-5, 6) for b in range(-5, 6)])
    out = {}
    n = len(pos)
    for i in range(n):
        for j in range(i + 1, n):
            d = pos[j][None, :] + shifts @ vec - pos[i][None, :]
            dist = np.linalg.norm(d, axis=1)
            k = int(np.argmin(dist))
            gap = dist[k] - radii[i] - radii[j]
            if gap < max_gap:
                out[(i, j, int(shifts[k, 0]), int(shifts[k, 1]))] = gap
    return out


@pytest.mark.parametrize("tilt", [0.0, 0.31, -0.45, 0.5])
def test_gap_pairs_match_brute_force_in_a_sheared_box(tilt):
    from jamflow.io.network import pairs_within_gap

    rng = np.random.default_rng(7)
    box = Box(9.0, 8.0, tilt * 9.0)
    n = 90
    radii = np.where(rng.random(n) < 0.5, 0.5, 0.7)
    # positions anywhere, also outside the cell and several cells away (unwrapped, as with
    # image flags), so the pair finder must wrap them itself
    frac = rng.uniform(-1.5, 2.5, size=(n, 2))
    pos = frac @ box.vectors
    for max_gap in (0.0, 1e-3, 0.05, 0.3):
        want = brute_force_gap_pairs(pos, radii, box, max_gap)
        i, j, shift, gap = pairs_within_gap(pos, radii, box, max_gap)
        got = {(a, b, int(x), int(y)): g for a, b, (x, y), g in zip(i, j, shift, gap, strict=True)}
        assert set(got) == set(want), (tilt, max_gap)
        assert len(got) == i.size  # no pair twice
        for key, g in want.items():
            assert got[key] == pytest.approx(g, abs=1e-12)
    assert len(want) > 50  # the test has pairs through the tilted boundaries to check
    assert any(k[3] != 0 and k[2] != 0 for k in want)  # diagonal images included


def test_gap_contacts_keep_the_forces_of_the_listed_contacts():
    box = Box(10.0, 10.0, 2.0)
    # 0-1 overlap through the tilted top boundary (listed with j, i reversed); 0-2 a near
    # contact at gap 1e-4; 0-3 far apart
    pos = np.array([[5.0, 0.3], [5.0 + 2.0 + 0.2 - 10.0 + 10.0, 9.45], [6.0001, 0.3],
                    [2.0, 5.0]])
    radii = np.full(4, 0.5)
    net = ContactNetwork.from_arrays(pos, radii, box, [1], [0], fn=[0.3], ft=[[0.01, 0.02]])
    assert net.overlap[0] > 0
    gapnet = net.with_gap_contacts(1e-3)
    pairs = list(zip(gapnet.i.tolist(), gapnet.j.tolist(), strict=True))
    assert pairs == [(0, 1), (0, 2)]
    assert gapnet.meta["contact_gap"] == 1e-3
    assert gapnet.contact_mask("gap").all() and not gapnet.contact_mask("geometric")[1]
    # the listed contact, seen from the other disk: same fn, opposite ft, opposite image
    np.testing.assert_allclose(gapnet.fn, [0.3, 0.0])
    np.testing.assert_allclose(gapnet.ft[0], [-0.01, -0.02])
    np.testing.assert_array_equal(gapnet.shift[0], -net.shift[0])
    np.testing.assert_allclose(gapnet.net_contact_force(), net.net_contact_force(), atol=1e-15)
    assert gapnet.with_gap_contacts(1e-5).n_contacts == 1  # the near contact drops out
    with pytest.raises(ValueError, match="needs a network from"):
        net.contact_mask("gap")


def test_gap_rule_refuses_a_box_too_small_for_its_radius():
    from jamflow.io.network import pairs_within_gap

    with pytest.raises(ValueError, match="half the cell widths"):
        pairs_within_gap(np.zeros((3, 2)) + [[0, 0], [1, 0], [0, 1]], 0.5, Box(3.0, 3.0, 1.5),
                         0.6)
