"""Recursive rattler removal (SI section III and the Fig. 3 caption).

Two rules, both applied recursively (removing a rattler removes its contacts, which can turn
neighbours into rattlers, so the test is repeated until nothing changes):

- ``"angle"`` (SI section III, for configurations in force balance): with friction (mu > 0) a
  particle is a rattler with fewer than two contacts, or with exactly two contacts at an angle
  ``theta`` with ``mu < tan(pi/2 - theta/2)``, i.e. ``theta < theta_min = pi - 2 atan(mu)``
  (two forces inside their Coulomb cones can only cancel if the contacts are nearly opposite,
  SI Fig. 1a);
- ``"one_contact"`` (SI Fig. 3 caption, finite-rate shear: "we remove all particles with one
  contact"): with friction a rattler has fewer than two contacts; two-contact particles stay.
  A moving frame is not in force balance, so the angle argument does not apply to it.

Without friction (mu = 0) both rules remove particles with fewer than three contacts (d + 1 in
2D). :func:`default_rattler_rule` gives the SI's choice per protocol.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from jamflow.analysis._graph import incidence
from jamflow.io.network import ContactNetwork

RATTLER_RULES = ("angle", "one_contact")


def default_rattler_rule(protocol: str, rate: float = 0.0) -> str:
    """The SI's rule for a run: ``one_contact`` for frames sheared at a finite rate (a
    ``finite_rate`` run, or an ingested one with a rate), ``angle`` for quasi-static ones.

    Parameters
    ----------
    protocol : str
        The run's protocol: ``"quasistatic"``, ``"finite_rate"`` or another (ingested) one.
    rate : float
        Shear rate of the run (1/τ), used only for a protocol other than the two above.

    Returns
    -------
    str
        ``"angle"`` or ``"one_contact"``.
    """
    if protocol == "finite_rate":
        return "one_contact"
    if protocol == "quasistatic":
        return "angle"
    return "one_contact" if rate and rate > 0 else "angle"


def check_rattler_rule(rule: str) -> str:
    """Validate a rattler rule.

    Parameters
    ----------
    rule : str
        One of ``("angle", "one_contact")``.

    Returns
    -------
    str
        ``rule`` unchanged.

    Raises
    ------
    ValueError
        If ``rule`` is not one of ``("angle", "one_contact")``.
    """
    if rule not in RATTLER_RULES:
        raise ValueError(f"rattler_rule must be one of {RATTLER_RULES}, got {rule!r}")
    return rule


def min_contact_angle(mu: float) -> float:
    """theta_min(mu) = pi - 2 atan(mu): the smallest angle between two contacts that can balance.

    Parameters
    ----------
    mu : float
        Friction coefficient, ``>= 0``.

    Returns
    -------
    float
        The angle in radians, in ``(0, pi]``.

    Raises
    ------
    ValueError
        If ``mu < 0``.
    """
    if mu < 0:
        raise ValueError(f"friction coefficient mu must be >= 0, got {mu}")
    return float(np.pi - 2.0 * np.arctan(mu))


@njit(cache=True)
def _remove_rattlers(n, ci, cj, perm, branch, counted, min_contacts, theta_min, check_angle):
    """Rattlers and kept contacts. Contact ``c`` joins ``ci[c]`` and ``cj[c]``; its branch
    vector is ``branch[perm[c]]`` (``perm`` empty: ``branch[c]``), so a frame renumbered into
    local order (``analyze_frame``) reads the caller's branch array for the few two-contact
    angle tests instead of carrying a permuted copy. The result is the largest set of
    particles that passes the rule (removal only lowers degrees), the same in any order."""
    m = ci.size
    permuted = perm.size > 0
    off, inc = incidence(n, ci, cj, counted)
    deg = off[1:] - off[:-1]
    alive = counted.copy()
    rattler = np.zeros(n, np.bool_)
    queue = np.empty(n + 2 * m + 1, np.int64)
    qt = 0
    for v in range(n):
        queue[qt] = v
        qt += 1
    qh = 0
    while qh < qt:
        v = queue[qh]
        qh += 1
        if rattler[v]:
            continue
        remove = deg[v] < min_contacts
        if not remove and check_angle and deg[v] == 2:
            # the two remaining contact directions, seen from v
            ux = 0.0
            uy = 0.0
            wx = 0.0
            wy = 0.0
            found = 0
            for p in range(off[v], off[v + 1]):
                c = inc[p]
                if not alive[c]:
                    continue
                sgn = 1.0 if ci[c] == v else -1.0
                row = perm[c] if permuted else c
                if found == 0:
                    ux = sgn * branch[row, 0]
                    uy = sgn * branch[row, 1]
                else:
                    wx = sgn * branch[row, 0]
                    wy = sgn * branch[row, 1]
                found += 1
            cosang = (ux * wx + uy * wy) / np.sqrt((ux * ux + uy * uy) * (wx * wx + wy * wy))
            cosang = min(1.0, max(-1.0, cosang))
            remove = np.arccos(cosang) < theta_min
        if not remove:
            continue
        rattler[v] = True
        for p in range(off[v], off[v + 1]):
            c = inc[p]
            if not alive[c]:
                continue
            alive[c] = False
            other = cj[c] if ci[c] == v else ci[c]
            deg[other] -= 1
            deg[v] -= 1
            if not rattler[other]:
                queue[qt] = other
                qt += 1
    return rattler, alive


def find_rattlers(network: ContactNetwork, mu: float, counted: np.ndarray | None = None,
                  rule: str = "angle"):
    """Remove rattlers recursively.

    Parameters
    ----------
    network : ContactNetwork
        The frame.
    mu : float
        Friction coefficient; ``mu = 0`` uses the frictionless rule (fewer than 3 contacts).
    counted : (C,) bool, optional
        Which contacts count (see ``ContactNetwork.contact_mask``); default all.
    rule : {"angle", "one_contact"}
        With friction: also remove two-contact particles at angles below ``theta_min(mu)``
        (``angle``), or only particles with fewer than two contacts (``one_contact``).

    Returns
    -------
    rattler : (N,) bool
        Particle removed as a rattler.
    kept : (C,) bool
        Counted contacts between two non-rattlers.

    Raises
    ------
    ValueError
        If ``mu < 0`` or ``rule`` is unknown.
    """
    if mu < 0:
        raise ValueError(f"friction coefficient mu must be >= 0, got {mu}")
    check_rattler_rule(rule)
    if counted is None:
        counted = np.ones(network.n_contacts, dtype=bool)
    counted = np.asarray(counted, dtype=bool)
    frictionless = mu == 0
    rattler, kept = _remove_rattlers(
        network.n_particles,
        np.ascontiguousarray(network.i),
        np.ascontiguousarray(network.j),
        np.zeros(0, np.int32),
        np.ascontiguousarray(network.branch),
        counted,
        3 if frictionless else 2,
        0.0 if frictionless else min_contact_angle(mu),
        not frictionless and rule == "angle",
    )
    return rattler, kept


def two_contact_angles(network: ContactNetwork, counted: np.ndarray | None = None):
    """Particles with exactly two counted contacts: their contact angle and normal forces
    (the data of SI Fig. 1b).

    Parameters
    ----------
    network : ContactNetwork
        The frame.
    counted : (C,) bool, optional
        Which contacts count; default all.

    Returns
    -------
    particle : (P,) int
        The P particles with exactly two counted contacts.
    theta : (P,) float
        Angle between their two branch vectors, radians in ``[0, pi]``.
    fn : (P, 2) float
        Normal forces (ε/σ) of their two contacts.
    """
    if counted is None:
        counted = np.ones(network.n_contacts, dtype=bool)
    idx = np.flatnonzero(counted)
    ends = np.concatenate([network.i[idx], network.j[idx]])
    deg = np.bincount(ends, minlength=network.n_particles)
    two = np.flatnonzero(deg == 2)
    if two.size == 0:
        return two, np.zeros(0), np.zeros((0, 2))
    contact_of = np.concatenate([idx, idx])
    sign = np.concatenate([np.ones(idx.size), -np.ones(idx.size)])
    order = np.argsort(ends, kind="stable")
    ends_sorted = ends[order]
    start = np.searchsorted(ends_sorted, two)
    first = order[start]
    second = order[start + 1]
    u = network.branch[contact_of[first]] * sign[first, None]
    w = network.branch[contact_of[second]] * sign[second, None]
    cosang = np.sum(u * w, axis=1) / (np.linalg.norm(u, axis=1) * np.linalg.norm(w, axis=1))
    theta = np.arccos(np.clip(cosang, -1.0, 1.0))
    fn = np.stack([network.fn[contact_of[first]], network.fn[contact_of[second]]], axis=1)
    return two, theta, fn
