"""Mobilized (sliding) contacts (SI sections V.B and VI).

A contact is mobilized when ``|f_t| / |f_n| > mu - epsilon``. The SI uses ``epsilon = 1e-12``
for mu = 1 and ``1e-8`` for mu = 0.1. Optionally contacts with ``|f_n| < 1e-7`` also count as
sliding: they are only weakly in touch and their force ratio means nothing.

``f_n`` is signed (positive repulsive). In a moving frame the normal damping can make it
negative; the ratio uses its magnitude ``|f_n|``, as the SI writes it and as LAMMPS caps
``|F_t| <= mu |F_n|`` with the total (spring + damping) normal force.
"""

from __future__ import annotations

import numpy as np

from jamflow.io.network import FINITE_FORCE, ContactNetwork

#: SI section VI: the thresholds used for the two friction coefficients of the paper.
DEFAULT_EPSILON = {1.0: 1e-12, 0.1: 1e-8}


def default_epsilon(mu: float) -> float:
    """The SI's epsilon for ``mu`` (1e-12 for mu >= 1, 1e-8 below).

    Parameters
    ----------
    mu : float
        Friction coefficient.

    Returns
    -------
    float
        The mobilization threshold of :func:`mobilized_contacts`.
    """
    return DEFAULT_EPSILON.get(float(mu), 1e-12 if mu >= 1.0 else 1e-8)


def force_ratio(network: ContactNetwork) -> np.ndarray:
    """``|f_t| / |f_n|`` per contact; ``inf`` where ``f_n = 0 < |f_t|``, 0 where both vanish.

    Parameters
    ----------
    network : ContactNetwork
        The frame, with its contact forces.

    Returns
    -------
    (C,) float
        The force ratio of each contact.
    """
    ft = network.ft_magnitude
    fn = np.abs(network.fn)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(fn > 0, ft / np.where(fn > 0, fn, 1.0), np.where(ft > 0, np.inf, 0.0))
    return ratio


def mobilized_contacts(
    network: ContactNetwork,
    mu: float,
    epsilon: float,
    weak_as_sliding: bool = False,
    weak_threshold: float = FINITE_FORCE,
) -> np.ndarray:
    """Which contacts are mobilized: ``|f_t| / |f_n| > mu - epsilon``. For mu = 0 no contact
    is (frictionless).

    Parameters
    ----------
    network : ContactNetwork
        The frame, with its contact forces (ε/σ).
    mu : float
        Friction coefficient, ``>= 0``.
    epsilon : float
        Mobilization threshold, ``>= 0`` (:func:`default_epsilon`).
    weak_as_sliding : bool
        Also count contacts with ``|f_n| < weak_threshold`` as mobilized (SI section V.B).
    weak_threshold : float
        Normal force (ε/σ) below which a contact is weak.

    Returns
    -------
    (C,) bool
        Mobilized contacts.

    Raises
    ------
    ValueError
        If ``mu`` or ``epsilon`` is negative.
    """
    if mu < 0:
        raise ValueError(f"friction coefficient mu must be >= 0, got {mu}")
    if epsilon < 0:
        raise ValueError(f"mobilization threshold epsilon must be >= 0, got {epsilon}")
    if mu == 0:
        return np.zeros(network.n_contacts, dtype=bool)
    mob = force_ratio(network) > mu - epsilon
    if weak_as_sliding:
        mob |= np.abs(network.fn) < weak_threshold
    return mob
