"""Rattler removal (SI section III) and mobilized contacts (SI section VI), by hand."""

import numpy as np
import pytest

from jamflow.analysis import AnalysisParams, analyze_frame
from jamflow.analysis.mobilization import default_epsilon, force_ratio, mobilized_contacts
from jamflow.analysis.rattlers import (
    default_rattler_rule,
    find_rattlers,
    min_contact_angle,
    two_contact_angles,
)
from jamflow.analysis.stress import stress_tensor
from jamflow.io.network import ContactNetwork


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


# ---------------------------------------------------------------- rattler rules per protocol


def ring(n, box=60.0, extra_angle=None):
    """A closed ring of n unit-distance disks (a regular n-gon): every particle has exactly two
    contacts at the polygon's interior angle (n - 2) pi / n."""
    radius = 0.5 / np.sin(np.pi / n)
    a = 2 * np.pi * np.arange(n) / n
    pos = box / 2 + radius * np.stack([np.cos(a), np.sin(a)], axis=1)
    i = np.arange(n)
    j = (i + 1) % n
    return ContactNetwork.from_arrays(pos, 0.5005, (box, box, 0.0), i, j, fn=np.ones(n),
                                      ft=np.zeros(n))


def test_angle_rule_empties_a_finite_rate_like_ring_and_one_contact_keeps_it():
    # 24-gon: interior angle 165 deg, below theta_min(0.1) = 168.58 deg but above
    # theta_min(1) = 90 deg. In a moving frame such a particle is not in force balance, and
    # the angle rule (SI III) removes it; the finite-rate rule (SI Fig. 3) does not
    net = ring(24)
    theta = np.degrees(two_contact_angles(net)[1])
    np.testing.assert_allclose(theta, 165.0, atol=1e-9)
    rattler, kept = find_rattlers(net, 0.1, rule="angle")
    assert rattler.all() and not kept.any()
    rattler, kept = find_rattlers(net, 0.1, rule="one_contact")
    assert not rattler.any() and kept.all()
    # at mu = 1 (theta_min = 90 deg) both rules keep the ring
    assert not find_rattlers(net, 1.0, rule="angle")[0].any()
    # without friction both rules remove particles with fewer than three contacts
    for rule in ("angle", "one_contact"):
        assert find_rattlers(net, 0.0, rule=rule)[0].all()


def test_angle_rule_on_the_ring_through_the_analysis_gives_nan_not_zero():
    net = ring(24)
    empty = analyze_frame(net, AnalysisParams(mu=0.1, rattler_rule="angle")).row
    assert empty["n_nonrattlers"] == 0 and empty["Z"] == pytest.approx(2.0)
    for key in ("Z_NR", "n_m", "Z_mu"):
        assert np.isnan(empty[key]), key
    kept = analyze_frame(net, AnalysisParams(mu=0.1, rattler_rule="one_contact")).row
    # 24 sticking contacts = 48 constraints on 72 degrees of freedom
    assert kept["n_nonrattlers"] == 24 and kept["Z_NR"] == pytest.approx(2.0)
    assert kept["n_m"] == 0.0 and kept["Z_mu"] == pytest.approx(2.0)
    assert kept["n_floppy"] == 3 * 24 - 48 - 2


def test_one_contact_rule_is_recursive():
    # ring of 24 with a dangling chain of 3 attached at particle 0 (which then has 3
    # contacts): the chain goes link by link under both rules; the ring's two-contact particles
    # stay under one_contact and go under the angle rule (mu = 0.1), and then particle 0 too
    base = ring(24)
    pos = list(base.positions)
    out = base.positions[0] - 30.0
    out = out / np.linalg.norm(out)
    i, j = list(base.i), list(base.j)
    for q in range(3):
        pos.append(base.positions[0] + (q + 1) * out)
        i.append(0 if q == 0 else len(pos) - 2)
        j.append(len(pos) - 1)
    net = ContactNetwork.from_arrays(np.array(pos), 0.5005, (60.0, 60.0, 0.0), i, j,
                                     fn=np.ones(len(i)), ft=np.zeros(len(i)))
    rattler, kept = find_rattlers(net, 0.1, rule="one_contact")
    assert rattler.tolist() == [False] * 24 + [True] * 3
    assert kept.sum() == 24
    rattler, _ = find_rattlers(net, 0.1, rule="angle")
    assert rattler.all()


def test_rule_names_and_protocol_defaults():
    assert default_rattler_rule("finite_rate") == "one_contact"
    assert default_rattler_rule("quasistatic") == "angle"
    assert default_rattler_rule("ingested", 1e-3) == "one_contact"
    assert default_rattler_rule("ingested", 0.0) == "angle"
    with pytest.raises(ValueError, match="rattler_rule"):
        find_rattlers(ring(6), 0.1, rule="two_contacts")
    with pytest.raises(ValueError, match="rattler_rule"):
        AnalysisParams(mu=0.1, rattler_rule="none")


# ---------------------------------------------------------------- signed normal forces


def test_mobilization_uses_the_magnitude_of_a_negative_normal_force():
    pos = np.array([[1.0, 1.0], [2.0, 1.0], [3.0, 1.0], [4.0, 1.0], [5.0, 1.0]])
    i, j = [0, 1, 2, 3], [1, 2, 3, 4]
    # attractive (damped, separating) contacts: |f_t|/|f_n| = 0.1 (at the cap) and 0.05
    fn = np.array([-0.5, -1.0, -1e-9, 1.0])
    ft = np.array([0.05, 0.05, 0.0, 0.05])
    net = ContactNetwork.from_arrays(pos, 0.5001, (20, 20, 0), i, j, fn=fn, ft=ft)
    np.testing.assert_allclose(force_ratio(net), [0.1, 0.05, 0.0, 0.05])
    assert mobilized_contacts(net, 0.1, 1e-8).tolist() == [True, False, False, False]
    # a weak contact is judged on |f_n| too
    assert mobilized_contacts(net, 0.1, 1e-8, weak_as_sliding=True).tolist() == [
        True, False, True, False]


def test_stress_includes_attractive_contacts():
    # two contacts along x, one repulsive (fn = 1) one attractive (fn = -0.25): the contact
    # stress is (1/V) sum fn d n n, signs kept
    pos = np.array([[1.0, 1.0], [2.0, 1.0], [3.0, 1.0]])
    net = ContactNetwork.from_arrays(pos, 0.5001, (10.0, 10.0, 0.0), [0, 1], [1, 2],
                                     fn=[1.0, -0.25], ft=[0.0, 0.0])
    sigma = stress_tensor(net, kinetic=False)
    assert sigma[0, 0] == pytest.approx((1.0 - 0.25) / 100.0, rel=1e-14)
    assert sigma[1, 1] == sigma[0, 1] == sigma[1, 0] == 0.0


# ---------------------------------------------------------------- peculiar kinetic stress


def _moving(vel, masses, box=(10.0, 8.0, 0.0), rng=0):
    r = np.random.default_rng(rng)
    pos = np.column_stack([r.uniform(0, box[0], len(masses)), r.uniform(2.0, 2.0 + box[1],
                                                                        len(masses))])
    return ContactNetwork.from_arrays(pos, 0.1, box, np.zeros(0, int), np.zeros(0, int),
                                      fn=np.zeros(0), ft=np.zeros((0, 2)), masses=masses,
                                      velocities=vel(pos), meta={"origin": (0.0, 2.0)})


def test_affine_velocity_field_has_no_kinetic_stress():
    gdot, ylo = 3e-3, 2.0
    masses = np.linspace(0.5, 1.5, 40)
    net = _moving(lambda p: np.column_stack([gdot * (p[:, 1] - ylo), np.zeros(len(p))]), masses)
    # with the streaming profile the stress of a purely affine flow is the full m v v
    full = stress_tensor(net)
    assert full[0, 0] > 0
    np.testing.assert_array_equal(stress_tensor(net, shear_rate=gdot), np.zeros((2, 2)))
    # affine flow plus a uniform peculiar velocity c: m c c / V exactly
    c = np.array([0.02, -0.01])
    net = _moving(lambda p: np.column_stack([gdot * (p[:, 1] - ylo), np.zeros(len(p))]) + c,
                  masses)
    np.testing.assert_allclose(stress_tensor(net, shear_rate=gdot),
                               masses.sum() * np.outer(c, c) / 80.0, rtol=1e-12)
    # analyze_frame takes the rate from its parameters
    row = analyze_frame(net, AnalysisParams(mu=1.0, shear_rate=gdot)).row
    assert row["sxy"] == pytest.approx(masses.sum() * c[0] * c[1] / 80.0, rel=1e-12)
