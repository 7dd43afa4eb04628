"""The fastest linear mode of a frame's contact springs (the check behind the dt bound).

Around a frame, each contact c between disks i and j (unit normal n from i to j, tangent
t = z x n) is a normal spring k_n on n.(u_j - u_i) and, with friction, a tangential spring k_t
on the relative sliding of the contact point, t.(u_j - u_i) - a_i theta_i - a_j theta_j, with
arms a = r - delta/2 as in LAMMPS's pair granular. With the disks' degrees of freedom
(x, y, theta) and inertias (m, m, I = m r^2 / 2), the linearized dynamics are
M q'' = -K q, K = sum_c k b_c b_c^T; the frequencies are the square roots of the eigenvalues of
M^-1/2 K M^-1/2. The prestress terms (f_n / r) are left out: they are ~1e-4 of k in these
packings. :meth:`jamflow.params.ParameterSet.contact_mode_frequencies` bounds the largest one.
"""

from __future__ import annotations

import numpy as np


def contact_stiffness_rows(radius: np.ndarray, ci: np.ndarray, cj: np.ndarray,
                           branch: np.ndarray, tangential: bool) -> np.ndarray:
    """Constraint rows b (R, 3N) of the contacts: normal rows first, then (``tangential``)
    the tangential ones. ``radius`` (N,); ``ci``, ``cj`` (C,); ``branch`` (C, 2) from ci to
    the touching image of cj. Columns are (x, y, theta) of disk 0, 1, ...

    Parameters
    ----------
    radius : (N,) float
        Disk radii (σ).
    ci : (C,) int
        First disk of each contact.
    cj : (C,) int
        Second disk of each contact.
    branch : (C, 2) float
        Vector from ``ci`` to the touching image of ``cj`` (σ).
    tangential : bool
        Add the tangential rows.

    Returns
    -------
    (R, 3N) float
        The constraint rows, R = C or 2C.
    """
    n, c = radius.shape[0], ci.shape[0]
    dist = np.linalg.norm(branch, axis=1)
    nrm = branch / dist[:, None]
    tan = np.stack([-nrm[:, 1], nrm[:, 0]], axis=1)
    overlap = radius[ci] + radius[cj] - dist
    rows = np.zeros((2 * c if tangential else c, 3 * n))
    idx = np.arange(c)
    for d in (0, 1):
        rows[idx, 3 * ci + d] = -nrm[:, d]
        rows[idx, 3 * cj + d] = nrm[:, d]
    if tangential:
        for d in (0, 1):
            rows[c + idx, 3 * ci + d] = -tan[:, d]
            rows[c + idx, 3 * cj + d] = tan[:, d]
        rows[c + idx, 3 * ci + 2] = -(radius[ci] - overlap / 2)
        rows[c + idx, 3 * cj + 2] = -(radius[cj] - overlap / 2)
    return rows


def fastest_contact_mode(radius: np.ndarray, mass: np.ndarray, ci: np.ndarray, cj: np.ndarray,
                         branch: np.ndarray, k_n: float, k_t: float, tangential: bool = True
                         ) -> float:
    """The largest angular frequency (1/time) of the linearized contact springs of a frame
    (arrays as in :func:`contact_stiffness_rows`, ``mass`` (N,)); 0 without contacts.

    Parameters
    ----------
    radius : (N,) float
        Disk radii (σ).
    mass : (N,) float
        Disk masses (m).
    ci : (C,) int
        First disk of each contact.
    cj : (C,) int
        Second disk of each contact.
    branch : (C, 2) float
        Vector from ``ci`` to the touching image of ``cj`` (σ).
    k_n : float
        Normal spring constant (ε/σ²).
    k_t : float
        Tangential spring constant (ε/σ²).
    tangential : bool
        Include the tangential springs.

    Returns
    -------
    float
        The largest angular frequency (1/τ).
    """
    if ci.size == 0:
        return 0.0
    rows = contact_stiffness_rows(radius, ci, cj, branch, tangential)
    c = ci.shape[0]
    k = np.full(rows.shape[0], float(k_n))
    k[c:] = k_t
    inertia = np.repeat(mass, 3).astype(float)
    inertia[2::3] = 0.5 * mass * radius**2
    weighted = rows / np.sqrt(inertia)[None, :]
    # K~ = B^T diag(k) B has the nonzero eigenvalues of diag(sqrt k) B B^T diag(sqrt k), the
    # smaller matrix when there are fewer rows than degrees of freedom
    scaled = weighted * np.sqrt(k)[:, None]
    gram = scaled @ scaled.T if scaled.shape[0] <= scaled.shape[1] else scaled.T @ scaled
    return float(np.sqrt(max(np.linalg.eigvalsh(gram)[-1], 0.0)))
