"""Rattler removal (SI section III) and mobilized contacts (SI section VI), by hand."""

import numpy as np
import pytest

from jamflow.mobilization import default_epsilon, mobilized_contacts
from jamflow.network import ContactNetwork
from jamflow.rattlers import find_rattlers, min_contact_angle, two_contact_angles


def star(angles_deg, mu_contacts=None, box=50.0):
    """Particle 0 at the centre, touching one disk per angle (unit distance)."""
    th = np.radians(angles_deg)
    pos = np.vstack([[25.0, 25.0], 25.0 + np.stack([np.cos(th), np.sin(th)], 1)])
    m = len(angles_deg)
    return ContactNetwork.from_arrays(pos, 0.5005, (box, box, 0.0), np.zeros(m, int),
                                      np.arange(1, m + 1), fn=np.ones(m), ft=np.zeros(m))


def test_min_contact_angle_values():
    assert min_contact_angle(1.0) == pytest.approx(np.pi / 2)
    assert min_contact_angle(0.1) == pytest.approx(np.pi - 2 * np.arctan(0.1))
    assert min_contact_angle(0.0) == pytest.approx(np.pi)
    # the SI's form: mu < tan(pi/2 - theta/2) exactly when theta < theta_min
    for mu in (0.1, 0.5, 1.0, 3.0):
        t = min_contact_angle(mu)
        assert np.tan(np.pi / 2 - (t - 1e-6) / 2) > mu > np.tan(np.pi / 2 - (t + 1e-6) / 2)


@pytest.mark.parametrize(
    "angle,mu,is_rattler",
    [(180, 0.1, False), (170, 0.1, False), (165, 0.1, True), (120, 1.0, False),
     (95, 1.0, False), (85, 1.0, True), (180, 0.0, True)],
)
def test_two_contact_particle(angle, mu, is_rattler):
    net = star([0, angle])
    rattler, kept = find_rattlers(net, mu)
    # the two outer disks have one contact each: always rattlers, which then strips the centre
    assert rattler[1] and rattler[2]
    assert not kept.any()
    # judge the centre alone, with its neighbours pinned by extra contacts: use a chain
    rattler_center = _center_is_rattler(angle, mu)
    assert rattler_center == is_rattler


def _center_is_rattler(angle, mu):
    """Centre particle with two contacts to two well-connected 'walls' (rigid triangles)."""
    th = np.radians([0.0, angle])
    c = np.array([25.0, 25.0])
    pos = [c]
    i, j = [], []
    for t in th:
        p = c + np.array([np.cos(t), np.sin(t)])
        base = len(pos)
        pos.append(p)
        # a hexagonal ring around p keeps p and its ring well connected (>= 3 contacts each)
        for q in range(6):
            a = t + np.pi / 6 + q * np.pi / 3
            pos.append(p + np.array([np.cos(a), np.sin(a)]))
        ring = list(range(base + 1, base + 7))
        for q in range(6):
            i += [base, ring[q]]
            j += [ring[q], ring[(q + 1) % 6]]
        i.append(0)
        j.append(base)
    pos = np.array(pos)
    net = ContactNetwork.from_arrays(pos, 0.5005, (60.0, 60.0, 0.0), i, j,
                                     fn=np.ones(len(i)), ft=np.zeros(len(i)))
    rattler, _ = find_rattlers(net, mu)
    # ring particles have 3 contacts (centre, two ring neighbours): never rattlers
    assert not rattler[1:].any() or mu == 0.0
    return bool(rattler[0])


def test_recursive_removal_of_a_dangling_chain():
    # a rigid hexagon-with-centre cluster plus a chain of 3 particles hanging from it
    ang = np.radians(np.arange(6) * 60)
    pos = [[20.0, 20.0]] + [[20 + np.cos(a), 20 + np.sin(a)] for a in ang]
    i = [0] * 6 + list(range(1, 7))
    j = list(range(1, 7)) + [2, 3, 4, 5, 6, 1]
    for q in range(3):  # chain along +x from particle 1
        pos.append([21.0 + q + 1, 20.0])
        i.append(1 if q == 0 else len(pos) - 2)
        j.append(len(pos) - 1)
    net = ContactNetwork.from_arrays(np.array(pos), 0.5005, (40.0, 40.0, 0.0), i, j,
                                     fn=np.ones(len(i)), ft=np.zeros(len(i)))
    rattler, kept = find_rattlers(net, 1.0)
    # the chain end has one contact; once gone the next has one, and so on
    assert rattler.tolist() == [False] * 7 + [True] * 3
    assert kept.sum() == 12


def test_force_criterion_changes_who_counts():
    net = star([0, 120, 240])
    net = ContactNetwork.from_arrays(net.positions, net.radii, net.box, net.i, net.j,
                                     fn=[1.0, 1.0, 1e-9], ft=np.zeros(3))
    counted = net.contact_mask("force")
    assert counted.tolist() == [True, True, False]


def test_two_contact_angles_for_fig1b():
    net = star([0, 150])
    pid, theta, fn = two_contact_angles(net)
    assert pid.tolist() == [0]
    assert theta[0] == pytest.approx(np.radians(150))
    assert fn.tolist() == [[1.0, 1.0]]


def test_mobilized_contacts_threshold_and_weak_option():
    pos = np.array([[1.0, 1.0], [2.0, 1.0], [3.0, 1.0], [4.0, 1.0], [5.0, 1.0]])
    i, j = [0, 1, 2, 3], [1, 2, 3, 4]
    fn = np.array([1.0, 1.0, 1e-9, 2.0])
    ratio = np.array([0.1, 0.1 - 1e-9, 0.0, 0.1 - 1e-7])
    net = ContactNetwork.from_arrays(pos, 0.5001, (20, 20, 0), i, j, fn=fn, ft=ratio * fn)
    mob = mobilized_contacts(net, 0.1, 1e-8)
    assert mob.tolist() == [True, True, False, False]
    mob = mobilized_contacts(net, 0.1, 1e-8, weak_as_sliding=True)
    assert mob.tolist() == [True, True, True, False]
    assert mobilized_contacts(net, 0.1, 1e-6).tolist() == [True, True, False, True]
    assert not mobilized_contacts(net, 0.0, 1e-8).any()
    assert default_epsilon(1.0) == 1e-12 and default_epsilon(0.1) == 1e-8
