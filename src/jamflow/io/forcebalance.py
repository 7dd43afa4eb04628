"""Force balance of a frame, recomputed from its own stored contacts (independent of LAMMPS).

A quasi-static frame counts as relaxed when every disk's net *contact* force and net contact
torque are below ``qs_tol``. LAMMPS's own stopping test reads its per-atom totals ``fx fy tqz``;
this module rebuilds the same sums from the contact list alone (normal force, tangential force,
branch vector and radii), so a frame stored with a wrong flag, a lost contact or a stray
global-damping term is caught.

Torque arm: LAMMPS's ``pair granular`` applies the tangential force at the distance
``r_i - delta/2`` from the centre of disk i (``delta`` the overlap), so the contact torque on i
is ``(r_i - delta/2) * (n x f_t)`` with ``n`` the unit branch vector i -> j and ``f_t`` the
tangential force on i; disk j gets ``(r_j - delta/2) * (n x f_t)`` (force and arm both flip).

Balance relative to the force scale (issue 24): a frame whose residual forces sit at ``qs_tol``
while its contact forces are barely larger is not in balance, it is an unfinished relaxation
(set II at P ~ 1e-8 was called rigid that way). So :meth:`Balance.balanced` asks for max|F| and
max|T| below ``tol`` *and* below ``rel`` (:data:`jamflow.params.QS_TOL_REL`, 0.01) x the mean
normal contact force (torques: x that force times the small radius), or for a frame that is
unambiguously force-free: every contact's normal force below ``tol`` (then max|F| <= z tol).
LAMMPS's stopping test is the same expression at half of each threshold
(:func:`jamflow.simulate.inputs.balanced`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: the relative tolerance when none is given (:data:`jamflow.params.QS_TOL_REL`)
DEFAULT_REL = 0.01


@dataclass(frozen=True)
class Balance:
    """The largest net contact force and torque of a frame (0 for a frame with no contacts),
    with its force scale: ``fscale`` the mean normal contact force, ``fcmax`` the largest
    absolute normal contact force and ``arm`` the small radius (the torque scale is
    fscale * arm).

    Attributes
    ----------
    fmax : float
        Largest net contact force on a disk (ε/σ).
    tmax : float
        Largest net contact torque on a disk (ε).
    fscale : float
        Mean normal contact force (ε/σ).
    fcmax : float
        Largest absolute normal contact force (ε/σ).
    arm : float
        The small radius (σ).
    """

    fmax: float
    tmax: float
    fscale: float = 0.0
    fcmax: float = 0.0
    arm: float = 0.5

    def force_free(self, tol: float) -> bool:
        """Every contact's normal force below ``tol``.

        Parameters
        ----------
        tol : float
            Force tolerance (ε/σ).

        Returns
        -------
        bool
            ``fcmax < tol``.
        """
        return bool(self.fcmax < tol)

    def relative(self) -> tuple[float, float]:
        """max|F| / fscale and max|T| / (fscale arm) (inf without a force scale)."""
        if not self.fscale > 0:
            return float("inf"), float("inf")
        return self.fmax / self.fscale, self.tmax / (self.fscale * self.arm)

    def balanced(self, tol: float, rel: float = DEFAULT_REL) -> bool:
        """Below ``tol`` and (below ``rel`` of the force scale, or force-free).

        Parameters
        ----------
        tol : float
            Absolute tolerance of max|F| (ε/σ) and max|T| (ε), and of every contact force
            for a force-free frame.
        rel : float
            Tolerance relative to the force scale.

        Returns
        -------
        bool
            The frame is in force balance.
        """
        if not (self.fmax < tol and self.tmax < tol):
            return False
        rf, rt = self.relative()
        return bool((rf < rel and rt < rel) or self.force_free(tol))


def contact_sums(radius: np.ndarray, ci: np.ndarray, cj: np.ndarray, fn: np.ndarray,
                 ft: np.ndarray, branch: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Net contact force (N, 2) and torque (N,) on every disk.

    ``radius`` (N,); per contact (C,): ``ci``, ``cj`` disk rows, ``fn`` the normal force on ci
    (> 0 repulsive), ``ft`` (C, 2) the tangential force on ci, ``branch`` (C, 2) from ci to the
    touching image of cj.

    Parameters
    ----------
    radius : (N,) float
        Disk radii (σ).
    ci : (C,) int
        First disk of each contact.
    cj : (C,) int
        Second disk of each contact.
    fn : (C,) float
        Normal force on ``ci`` (ε/σ, > 0 repulsive).
    ft : (C, 2) float
        Tangential force on ``ci`` (ε/σ).
    branch : (C, 2) float
        Vector from ``ci`` to the touching image of ``cj`` (σ).

    Returns
    -------
    force : (N, 2) float
        Net contact force on each disk (ε/σ).
    torque : (N,) float
        Net contact torque on each disk (ε).
    """
    n = radius.shape[0]
    force = np.zeros((n, 2))
    torque = np.zeros(n)
    if ci.size == 0:
        return force, torque
    dist = np.linalg.norm(branch, axis=1)
    nrm = branch / np.where(dist > 0, dist, 1.0)[:, None]
    f_on_i = -fn[:, None] * nrm + ft
    np.add.at(force, ci, f_on_i)
    np.add.at(force, cj, -f_on_i)
    overlap = radius[ci] + radius[cj] - dist
    n_cross_ft = nrm[:, 0] * ft[:, 1] - nrm[:, 1] * ft[:, 0]
    np.add.at(torque, ci, (radius[ci] - overlap / 2) * n_cross_ft)
    np.add.at(torque, cj, (radius[cj] - overlap / 2) * n_cross_ft)
    return force, torque


def frame_contact_sums(arrays) -> tuple[np.ndarray, np.ndarray]:
    """:func:`contact_sums` of a frame given as its arrays (keys ``radius ci cj fn ft
    branch``, as in :class:`jamflow.io.runfile.FrameData`).

    Parameters
    ----------
    arrays : mapping of str to array
        The frame's arrays.

    Returns
    -------
    force : (N, 2) float
        Net contact force on each disk (ε/σ).
    torque : (N,) float
        Net contact torque on each disk (ε).
    """
    return contact_sums(*(np.asarray(arrays[k]) for k in ("radius", "ci", "cj", "fn")),
                        np.asarray(arrays["ft"]).reshape(-1, 2),
                        np.asarray(arrays["branch"]).reshape(-1, 2))


def frame_balance(arrays) -> Balance:
    """:class:`Balance` of a frame given as its arrays (see :func:`frame_contact_sums`).

    Parameters
    ----------
    arrays : mapping of str to array
        The frame's arrays (``radius ci cj fn ft branch``).

    Returns
    -------
    Balance
        Its residuals and force scale.
    """
    force, torque = frame_contact_sums(arrays)
    fmax = float(np.linalg.norm(force, axis=1).max()) if force.size else 0.0
    tmax = float(np.abs(torque).max()) if torque.size else 0.0
    fn = np.asarray(arrays["fn"], dtype=float)
    radius = np.asarray(arrays["radius"], dtype=float)
    return Balance(fmax, tmax, fscale=float(fn.mean()) if fn.size else 0.0,
                   fcmax=float(np.abs(fn).max()) if fn.size else 0.0,
                   arm=float(radius.min()) if radius.size else 0.5)


def balance_meta(arrays: dict[str, np.ndarray], tol: float,
                 rel: float = DEFAULT_REL) -> dict[str, float | bool]:
    """The frame-meta entries ``fmax_contacts``, ``tmax_contacts``, ``fscale_contacts`` (the
    mean normal contact force) and ``force_balanced`` (:meth:`Balance.balanced`).

    Parameters
    ----------
    arrays : dict of str to numpy.ndarray
        The frame's arrays (``radius ci cj fn ft branch``).
    tol : float
        Absolute force tolerance (ε/σ), the run's ``qs_tol``.
    rel : float
        Tolerance relative to the force scale.

    Returns
    -------
    dict
        The four entries.
    """
    b = frame_balance(arrays)
    return {"fmax_contacts": b.fmax, "tmax_contacts": b.tmax, "fscale_contacts": b.fscale,
            "force_balanced": b.balanced(tol, rel)}
