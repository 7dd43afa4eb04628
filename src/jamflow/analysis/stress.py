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
    """The affine streaming velocity ``(gdot (y - ylo), 0)`` at ``positions`` (N, 2) -> (N, 2)."""
    positions = np.asarray(positions, dtype=float)
    u = np.zeros_like(positions)
    u[:, 0] = shear_rate * (positions[:, 1] - ylo)
    return u


def stress_tensor(network: ContactNetwork, kinetic: bool = True, shear_rate: float = 0.0,
                  ylo: float | None = None) -> np.ndarray:
    """Stress tensor, (2, 2): ``[[sxx, sxy], [syx, syy]]`` in units of epsilon / sigma^2.

    ``shear_rate``: the Lees-Edwards rate of the run, whose streaming profile the kinetic term
    takes off (0 for a box at rest). ``ylo`` defaults to ``network.meta["origin"][1]`` (or 0).
    """
    area = network.box.area
    contact = -np.einsum("ca,cb->ab", network.branch, network.force_on_i) / area
    if kinetic and network.masses is not None and network.velocities is not None:
        contact = contact + kinetic_stress(network, shear_rate, ylo)
    return contact


def kinetic_stress(network: ContactNetwork, shear_rate: float = 0.0, ylo: float | None = None
                   ) -> np.ndarray:
    """The kinetic term ``(1/V) sum_i m_i v_ia v_ib`` of :func:`stress_tensor`, (2, 2), with
    peculiar velocities (the streaming profile at ``shear_rate`` taken off). Needs masses and
    velocities."""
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
    """P = (sxx + syy) / 2 in 2D."""
    return float(0.5 * (sigma[0, 0] + sigma[1, 1]))
