"""The stress tensor of a packing from its contacts and velocities.

    sigma_ab = (1/V) sum_i m_i v_ia v_ib  -  (1/V) sum_contacts r_a f_b

with ``r`` the branch vector from particle i to j and ``f`` the contact force on i (see
:mod:`jamflow.network`), ``V`` the box area. Compression is positive: for a repulsive contact
``-r (x) f = f_n d n (x) n``. The SI writes the same sum as ``f (x) r`` without the 1/V on the
kinetic term; we divide both terms by V and put the branch index first, which is the ordering of
LAMMPS's pressure tensor (``P_xy = sum b_x f_y / V``), so ``sigma`` equals LAMMPS's ``pxy`` etc.
With friction the contact term is not symmetric; ``sxy`` and ``syx`` are both reported.
The kinetic term uses the velocities as stored (LAMMPS includes the streaming velocity).
"""

from __future__ import annotations

import numpy as np

from jamflow.network import ContactNetwork


def stress_tensor(network: ContactNetwork, kinetic: bool = True) -> np.ndarray:
    """Stress tensor, (2, 2): ``[[sxx, sxy], [syx, syy]]`` in units of epsilon / sigma^2."""
    area = network.box.area
    contact = -np.einsum("ca,cb->ab", network.branch, network.force_on_i) / area
    if kinetic and network.masses is not None and network.velocities is not None:
        v = network.velocities
        contact = contact + np.einsum("i,ia,ib->ab", network.masses, v, v) / area
    return contact


def pressure(sigma: np.ndarray) -> float:
    """P = (sxx + syy) / 2 in 2D."""
    return float(0.5 * (sigma[0, 0] + sigma[1, 1]))
