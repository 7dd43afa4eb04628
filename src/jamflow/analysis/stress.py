"""The stress tensor of a packing from its contacts and velocities.

    sigma_ab = (1/V) sum_i m_i v_ia v_ib  -  (1/V) sum_contacts r_a f_b

with ``r`` the branch vector from particle i to j and ``f`` the contact force on i (see
:mod:`jamflow.io.network`), ``V`` the box area. Compression is positive: for a repulsive contact
``-r (x) f = f_n d n (x) n``. The SI writes the same sum as ``f (x) r`` without the 1/V on the
kinetic term; we divide both terms by V and put the branch index first, which is the ordering of
LAMMPS's pressure tensor (``P_xy = sum b_x f_y / V``), so ``sigma`` equals LAMMPS's ``pxy`` etc.
With friction the contact term is not symmetric; ``sxy`` and ``syx`` are both reported.

The kinetic term uses *peculiar* velocities: under Lees-Edwards shear at rate ``gdot`` the
streaming profile ``u_x = gdot (y - ylo)`` (the affine flow of the sheared cell) is taken off,
as LAMMPS's ``compute temp/deform`` does for ``compute pressure``; a purely affine velocity
field carries no kinetic stress. ``ylo`` is the box's lower y bound (the run file's frame
origin, in ``network.meta["origin"]``).
"""

from __future__ import annotations

import numpy as np

from jamflow.io.network import ContactNetwork


def streaming_velocity(positions: np.ndarray, shear_rate: float, ylo: float = 0.0
                       ) -> np.ndarray:
    """The affine streaming velocity ``(gdot (y - ylo), 0)`` of Lees-Edwards shear.

    Parameters
    ----------
    positions : (N, 2) float
        Particle positions (σ).
    shear_rate : float
        Shear rate ``gdot`` (1/τ).
    ylo : float
        Lower y bound of the box (σ), where the streaming velocity is zero.

    Returns
    -------
    (N, 2) float
        The streaming velocity (σ/τ) at each position.
    """
    positions = np.asarray(positions, dtype=float)
    u = np.zeros_like(positions)
    u[:, 0] = shear_rate * (positions[:, 1] - ylo)
    return u


def stress_tensor(network: ContactNetwork, kinetic: bool = True, shear_rate: float = 0.0,
                  ylo: float | None = None) -> np.ndarray:
    """Stress tensor ``[[sxx, sxy], [syx, syy]]``, compression positive (module docstring).

    Parameters
    ----------
    network : ContactNetwork
        The frame, with its contact forces; masses and velocities for the kinetic term.
    kinetic : bool
        Add the kinetic term (if the network has masses and velocities).
    shear_rate : float
        The Lees-Edwards rate of the run (1/τ), whose streaming profile the kinetic term takes
        off (0 for a box at rest).
    ylo : float, optional
        Lower y bound of the box (σ); default ``network.meta["origin"][1]``, or 0.

    Returns
    -------
    (2, 2) float
        The stress tensor in ε/σ².

    Examples
    --------
    >>> from jamflow.analysis.synthetic import lattice_network
    >>> net = lattice_network(6, 6)      # 108 bonds of length 1 at f_n = 1e-3, at rest
    >>> round(pressure(stress_tensor(net)), 6)   # 108 * 1e-3 / (2 * area 31.18)
    0.001732
    """
    area = network.box.area
    contact = -np.einsum("ca,cb->ab", network.branch, network.force_on_i) / area
    if kinetic and network.masses is not None and network.velocities is not None:
        contact = contact + kinetic_stress(network, shear_rate, ylo)
    return contact


def kinetic_stress(network: ContactNetwork, shear_rate: float = 0.0, ylo: float | None = None
                   ) -> np.ndarray:
    """The kinetic term ``(1/V) sum_i m_i v_ia v_ib`` of :func:`stress_tensor`, with
    peculiar velocities (the streaming profile at ``shear_rate`` taken off).

    Parameters
    ----------
    network : ContactNetwork
        The frame; needs masses and velocities.
    shear_rate : float
        The Lees-Edwards rate of the run (1/τ).
    ylo : float, optional
        Lower y bound of the box (σ); default ``network.meta["origin"][1]``, or 0.

    Returns
    -------
    (2, 2) float
        The kinetic stress in ε/σ².
    """
    v = network.velocities
    if shear_rate:
        if ylo is None:
            ylo = float(network.meta.get("origin", (0.0, 0.0))[1])
        v = v - streaming_velocity(network.positions, shear_rate, ylo)
    m = network.masses
    # elementwise products and pairwise sums, not einsum's generic loop nor BLAS dot (which
    # may start threads): sequential passes over (N,)
    vx = v[:, 0]
    vy = v[:, 1]
    mvx = m * vx
    xy = float(np.sum(mvx * vy))
    k = np.array([[float(np.sum(mvx * vx)), xy], [xy, float(np.sum(m * vy * vy))]])
    return k / network.box.area


def pressure(sigma: np.ndarray) -> float:
    """P = (sxx + syy) / 2 in 2D.

    Parameters
    ----------
    sigma : (2, 2) float
        A stress tensor (ε/σ²).

    Returns
    -------
    float
        The pressure (ε/σ²).
    """
    return float(0.5 * (sigma[0, 0] + sigma[1, 1]))
