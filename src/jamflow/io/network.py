"""The contact network of one frame of a 2D packing in a sheared periodic box.

Conventions
-----------
Box (LAMMPS triclinic convention, 2D): the cell is spanned by ``a = (Lx, 0)`` and
``b = (xy, Ly)``; ``xy`` is the tilt, and the shear strain of the box is ``xy / Ly``
(modulo the flips LAMMPS makes at ``|xy| > Lx/2``).

Contacts: contact ``c`` joins particles ``i[c]`` and ``j[c]``. Its periodic image shift
``shift[c] = (sx, sy)`` says which image of ``j`` touches ``i``::

    r_j_image = positions[j] + sx * a + sy * b
    branch[c] = r_j_image - positions[i]          # points from i to j

Forces: ``fn[c]`` is the signed normal force (positive = repulsive; negative only while a
damped contact separates fast) and ``ft[c]`` the tangential force vector, both acting *on
particle i due to j*. The total contact force on ``i``
is therefore ``-fn * n + ft`` with ``n = branch / |branch|``; particle ``j`` feels the opposite.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from jamflow._arrays import read_only

#: A contact force is "finite" (force-bearing) when its magnitude is at least this (SI section VI).
FINITE_FORCE = 1e-7



@dataclass(frozen=True)
class Box:
    """A 2D periodic, possibly sheared, box: ``Lx``, ``Ly`` and tilt ``xy`` (LAMMPS convention).

    Attributes
    ----------
    Lx : float
        Length of the first box vector ``a = (Lx, 0)`` (σ), ``> 0``.
    Ly : float
        Height of the box, the y component of ``b = (xy, Ly)`` (σ), ``> 0``.
    xy : float
        Tilt, the x component of ``b`` (σ); the shear strain is ``xy / Ly``.
    area : float
        ``Lx * Ly`` (σ²).

    Raises
    ------
    ValueError
        If ``Lx`` or ``Ly`` is not positive.
    """

    Lx: float
    Ly: float
    xy: float = 0.0

    def __post_init__(self):
        if not (self.Lx > 0 and self.Ly > 0):
            raise ValueError(f"box lengths must be positive, got Lx={self.Lx}, Ly={self.Ly}")

    @property
    def area(self) -> float:
        return float(self.Lx * self.Ly)

    @property
    def vectors(self) -> np.ndarray:
        """The lattice vectors as rows, shape (2, 2): ``[[Lx, 0], [xy, Ly]]``."""
        return np.array([[self.Lx, 0.0], [self.xy, self.Ly]])

    def minimum_image_shift(self, delta: np.ndarray) -> np.ndarray:
        """Integer image shifts ``s`` that bring ``delta + s @ vectors`` nearest to zero.

        The y image is chosen first, then x, as LAMMPS does for triclinic boxes; for
        ``|xy| <= Lx/2`` this is the nearest image of any pair closer than half the box height.

        Parameters
        ----------
        delta : (M, 2) float
            Separation vectors (σ).

        Returns
        -------
        (M, 2) int64
            The image shifts, in box vectors.
        """
        delta = np.asarray(delta, dtype=float).reshape(-1, 2)
        sy = -np.rint(delta[:, 1] / self.Ly)
        dx = delta[:, 0] + sy * self.xy
        sx = -np.rint(dx / self.Lx)
        return np.stack([sx, sy], axis=1).astype(np.int64)

    def shift_vectors(self, shift: np.ndarray) -> np.ndarray:
        """Cartesian displacement of integer image shifts.

        Parameters
        ----------
        shift : (M, 2) int
            Image shifts in box vectors.

        Returns
        -------
        (M, 2) float
            ``shift @ vectors`` (σ).
        """
        return np.asarray(shift, dtype=float) @ self.vectors

    @property
    def widths(self) -> tuple[float, float]:
        """Distances between opposite faces of the cell: ``(across b, across a)``, i.e. the
        width along x measured perpendicular to ``b`` (``Lx Ly / |b|``) and ``Ly``."""
        return float(self.Lx * self.Ly / np.hypot(self.xy, self.Ly)), float(self.Ly)

    def fractional(self, positions: np.ndarray) -> np.ndarray:
        """Cell coordinates ``s`` of Cartesian positions: ``r = s @ vectors``.

        Parameters
        ----------
        positions : (M, 2) float
            Cartesian positions (σ).

        Returns
        -------
        (M, 2) float
            Cell coordinates, in ``[0, 1)`` inside the cell.
        """
        return np.asarray(positions, dtype=float) @ np.linalg.inv(self.vectors)


def pairs_within_gap(positions, radii, box: Box, max_gap: float):
    """Every pair of disks whose surfaces are closer than ``max_gap``, in a sheared periodic box.

    The gap of a pair is ``h = |r_j + s @ box.vectors - r_i| - (R_i + R_j)`` for the image ``s``
    of ``j`` nearest to ``i`` (``positions`` need not be wrapped into the cell). A pair counts when
    ``h < max_gap``; overlapping pairs (``h < 0``) always do.

    The pairs come from a k-d tree of the positions wrapped into the cell (cell coordinates in
    [0, 1)) and its eight neighbouring images. That finds every pair exactly once as long as
    the search radius ``2 max(R) + max_gap`` is below half of both cell widths
    (:attr:`Box.widths`): then no two images of a disk lie within the radius of another disk,
    and a pair within the radius has cell-coordinate components below 1/2 in magnitude, so its
    image lies among the nine. A larger radius is refused.

    Parameters
    ----------
    positions : (N, 2) float
        Disk centres (σ), wrapped or not.
    radii : (N,) float
        Disk radii (σ); a scalar is broadcast.
    box : Box
        The periodic cell.
    max_gap : float
        Largest surface gap of a pair, in the units of the positions (>= 0).

    Returns
    -------
    i : (P,) int64
        First disk of each pair, ``i < j``; pairs sorted by (i, j).
    j : (P,) int64
        Second disk of each pair.
    shift : (P, 2) int64
        The image of ``j`` that is closest to ``i`` (module docstring convention, for the
        positions as given).
    gap : (P,) float
        ``h`` of each pair (negative = overlap).

    Raises
    ------
    ValueError
        If ``max_gap`` is negative or not finite, or the search radius is not below half the
        cell widths (the box is too small).
    """
    from scipy.spatial import cKDTree  # scipy is a dependency (pseudo-frictional LP)

    pos = np.asarray(positions, dtype=float).reshape(-1, 2)
    radii = np.broadcast_to(np.asarray(radii, dtype=float), (pos.shape[0],))
    if not (max_gap >= 0 and np.isfinite(max_gap)):
        raise ValueError(f"max_gap must be a finite number >= 0, got {max_gap}")
    n = pos.shape[0]
    empty = np.zeros(0, dtype=np.int64)
    if n < 2:
        return empty, empty.copy(), np.zeros((0, 2), np.int64), np.zeros(0)
    reach = 2.0 * float(radii.max()) + float(max_gap)
    if not reach < 0.5 * min(box.widths):
        raise ValueError(
            f"pairs within a gap of {max_gap:g}: the search radius {reach:g} (largest "
            f"diameter + gap) must be below half the cell widths {box.widths}; the box is too "
            "small for this contact rule")
    frac = box.fractional(pos)
    image = np.floor(frac).astype(np.int64)  # r = wrapped + image @ vectors
    wrapped = (frac - image) @ box.vectors
    tree = cKDTree(wrapped)
    ii, jj, ss = [], [], []
    for sx in (-1, 0, 1):
        for sy in (-1, 0, 1):
            # one of the images (s, -s) of each pair direction: s = 0, or s "positive"
            if sy < 0 or (sy == 0 and sx < 0):
                continue
            s = np.array([sx, sy])
            other = cKDTree(wrapped + box.shift_vectors(s[None, :]))
            pairs = tree.sparse_distance_matrix(other, reach, output_type="ndarray")
            a, b = pairs["i"].astype(np.int64), pairs["j"].astype(np.int64)
            keep = a < b if (sx == 0 and sy == 0) else a != b
            ii.append(a[keep])
            jj.append(b[keep])
            ss.append(np.broadcast_to(s, (int(keep.sum()), 2)))
    i = np.concatenate(ii)
    j = np.concatenate(jj)
    s_wrapped = np.concatenate(ss).astype(np.int64)
    # back to the positions as given: r_j,wrapped + s = r_j + (s - image_j), r_i,wrapped = ...
    shift = s_wrapped - image[j] + image[i]
    swap = i > j
    i[swap], j[swap] = j[swap].copy(), i[swap].copy()
    shift[swap] = -shift[swap]
    branch = pos[j] + box.shift_vectors(shift) - pos[i]
    gap = np.linalg.norm(branch, axis=1) - (radii[i] + radii[j])
    keep = gap < max_gap
    order = np.lexsort((j[keep], i[keep]))
    return (i[keep][order], j[keep][order], shift[keep][order], gap[keep][order])


@dataclass(frozen=True)
class ContactNetwork:
    """Particles and contacts of one frame. Build it with :meth:`from_arrays`.

    All arrays are read-only. Lengths in σ (the small diameter of the run), forces in ε/σ.

    Attributes
    ----------
    positions : (N, 2) float
        Disk centres.
    radii : (N,) float
        Disk radii.
    box : Box
        The sheared periodic cell.
    i : (C,) int
        First particle of each contact.
    j : (C,) int
        Second particle of each contact.
    fn : (C,) float
        Signed normal force on ``i`` (positive repulsive).
    ft : (C, 2) float
        Tangential force vector on ``i``.
    branch : (C, 2) float
        Vector from ``i`` to the touching image of ``j``.
    shift : (C, 2) int
        Image of ``j`` that touches ``i`` (see module docstring).
    masses : (N,) float or None
        Disk masses (for the kinetic stress), if known.
    velocities : (N, 2) float or None
        Disk velocities (σ/τ), if known.
    meta : dict
        Frame identifiers carried along (``origin``, ``contact_gap``, ...).
    n_particles : int
        Number of particles N.
    n_contacts : int
        Number of contacts C.
    ft_magnitude : (C,) float
        ``|ft|`` of each contact.

    Examples
    --------
    Three unit disks in a 4 x 4 box; disk 2 touches disk 0 through the periodic boundary:

    >>> net = ContactNetwork.from_arrays(
    ...     [[0.0, 0.2], [0.95, 0.2], [0.0, 3.25]], radii=0.5, box=(4.0, 4.0, 0.0),
    ...     i=[0, 0], j=[1, 2], fn=[0.05, 0.05], ft=[0.01, 0.0])
    >>> net.n_particles, net.n_contacts, net.shift.tolist()
    (3, 2, [[0, 0], [0, -1]])
    >>> net.overlap.round(3).tolist(), net.branch.round(3).tolist()
    ([0.05, 0.05], [[0.95, 0.0], [0.0, -0.95]])
    >>> net.net_contact_force().round(3).tolist()
    [[-0.05, 0.06], [0.05, -0.01], [0.0, -0.05]]
    """

    positions: np.ndarray
    radii: np.ndarray
    box: Box
    i: np.ndarray
    j: np.ndarray
    fn: np.ndarray
    ft: np.ndarray
    branch: np.ndarray
    shift: np.ndarray
    masses: np.ndarray | None = None
    velocities: np.ndarray | None = None
    meta: dict = field(default_factory=dict, compare=False)

    @classmethod
    def from_arrays(
        cls,
        positions,
        radii,
        box,
        i,
        j,
        fn,
        ft,
        branch=None,
        shift=None,
        masses=None,
        velocities=None,
        meta: dict | None = None,
    ) -> ContactNetwork:
        """Validate plain arrays and build a network (conventions: module docstring).

        Parameters
        ----------
        positions : (N, 2) array-like
            Disk centres (σ).
        radii : (N,) array-like or float
            Disk radii (σ), positive; a scalar is broadcast.
        box : Box or tuple of float
            The cell, or ``(Lx, Ly, xy)``.
        i : (C,) array-like of int
            First particle of each contact, ``0 <= i < N``.
        j : (C,) array-like of int
            Second particle of each contact, ``j != i``.
        fn : (C,) array-like
            Signed normal force on ``i`` (ε/σ, positive repulsive), finite.
        ft : (C, 2) or (C,) array-like
            Tangential force on ``i``: vectors, or signed magnitudes along the tangent
            ``t = (-n_y, n_x)``.
        branch : (C, 2) array-like, optional
            Vector from ``i`` to the touching image of ``j``; default from the positions and
            ``shift``.
        shift : (C, 2) array-like of int, optional
            Image of ``j`` touching ``i``; default the minimum image.
        masses : (N,) array-like or float, optional
            Disk masses.
        velocities : (N, 2) array-like, optional
            Disk velocities (σ/τ).
        meta : dict, optional
            Frame identifiers, copied.

        Returns
        -------
        ContactNetwork
            The network, its arrays read-only copies.

        Raises
        ------
        ValueError
            If a shape does not match, a radius is not positive, a contact index is out of
            range or joins a particle to itself, or a normal force is not finite.
        """
        if not isinstance(box, Box):
            box = Box(*map(float, box))
        positions = np.asarray(positions, dtype=float)
        n = positions.shape[0]
        if positions.ndim != 2 or positions.shape[1] != 2:
            raise ValueError(f"positions must have shape (N, 2), got {positions.shape}")
        radii = np.broadcast_to(np.asarray(radii, dtype=float), (n,)).copy()
        if np.any(radii <= 0):
            raise ValueError("radii must be positive")
        i = np.asarray(i, dtype=np.int64).reshape(-1)
        j = np.asarray(j, dtype=np.int64).reshape(-1)
        nc = i.size
        if j.size != nc:
            raise ValueError(f"i and j must have the same length, got {nc} and {j.size}")
        for name, idx in (("i", i), ("j", j)):
            if nc and (idx.min() < 0 or idx.max() >= n):
                bad = int(np.flatnonzero((idx < 0) | (idx >= n))[0])
                raise ValueError(
                    f"contact {bad}: particle index {name}={idx[bad]} out of range 0..{n - 1}"
                )
        if np.any(i == j):
            bad = int(np.flatnonzero(i == j)[0])
            raise ValueError(f"contact {bad} joins particle {i[bad]} to itself")
        fn = np.asarray(fn, dtype=float).reshape(-1)
        if fn.size != nc:
            raise ValueError(f"fn must have one entry per contact ({nc}), got {fn.size}")
        if not np.all(np.isfinite(fn)):
            raise ValueError("normal forces fn must be finite")

        if shift is None:
            delta = positions[j] - positions[i]
            shift = box.minimum_image_shift(delta)
        shift = np.asarray(shift, dtype=np.int64).reshape(nc, 2)
        if branch is None:
            branch = positions[j] + box.shift_vectors(shift) - positions[i]
        branch = np.asarray(branch, dtype=float).reshape(nc, 2)

        ft = np.asarray(ft, dtype=float)
        if ft.shape == (nc,):
            dist = np.linalg.norm(branch, axis=1)
            nrm = branch / np.where(dist > 0, dist, 1.0)[:, None]
            ft = ft[:, None] * np.stack([-nrm[:, 1], nrm[:, 0]], axis=1)
        ft = ft.reshape(nc, 2)

        if masses is not None:
            masses = read_only(np.broadcast_to(np.asarray(masses, dtype=float), (n,)).copy())
        if velocities is not None:
            velocities = read_only(np.asarray(velocities, dtype=float).reshape(n, 2))
        return cls(
            positions=read_only(positions),
            radii=read_only(radii),
            box=box,
            i=read_only(i),
            j=read_only(j),
            fn=read_only(fn),
            ft=read_only(ft),
            branch=read_only(branch),
            shift=read_only(shift),
            masses=masses,
            velocities=velocities,
            meta=dict(meta or {}),
        )

    # -- derived per-contact quantities -------------------------------------------------
    @property
    def n_particles(self) -> int:
        return int(self.positions.shape[0])

    @property
    def n_contacts(self) -> int:
        return int(self.i.size)

    @property
    def distance(self) -> np.ndarray:
        """Centre-centre distance of each contact, (C,)."""
        return np.linalg.norm(self.branch, axis=1)

    @property
    def overlap(self) -> np.ndarray:
        """Overlap ``r_i + r_j - d`` of each contact, (C,). Positive for touching disks."""
        return self.radii[self.i] + self.radii[self.j] - self.distance

    @property
    def normal(self) -> np.ndarray:
        """Unit vector from ``i`` to ``j``, (C, 2)."""
        d = self.distance
        return self.branch / np.where(d > 0, d, 1.0)[:, None]

    @property
    def ft_magnitude(self) -> np.ndarray:
        return np.linalg.norm(self.ft, axis=1)

    @property
    def force_on_i(self) -> np.ndarray:
        """Total contact force on particle ``i`` of each contact, (C, 2)."""
        return -self.fn[:, None] * self.normal + self.ft

    @property
    def force_magnitude(self) -> np.ndarray:
        """``|f| = sqrt(fn^2 + |ft|^2)`` of each contact, (C,)."""
        return np.hypot(self.fn, self.ft_magnitude)

    def net_contact_force(self) -> np.ndarray:
        """Sum of contact forces on every particle, (N, 2)."""
        f = self.force_on_i
        n = self.n_particles
        # bincount, not np.add.at (several times slower); i's terms and j's are summed apart
        total = np.empty((n, 2))
        for a in range(2):
            total[:, a] = (np.bincount(self.i, weights=f[:, a], minlength=n)
                           - np.bincount(self.j, weights=f[:, a], minlength=n))
        return total

    @property
    def small_diameter(self) -> float:
        """The smallest disk diameter, the length unit sigma of the gap rule."""
        return 2.0 * float(self.radii.min()) if self.radii.size else 1.0

    def with_gap_contacts(self, max_gap: float) -> ContactNetwork:
        """The same disks with every pair closer than ``max_gap`` as a contact (SI Fig. 6c-d).

        Parameters
        ----------
        max_gap : float
            Largest surface gap of a contact (σ), ``>= 0``.

        Returns
        -------
        ContactNetwork
            The network of the pairs, ``meta["contact_gap"] = max_gap``.

        Raises
        ------
        ValueError
            If a force-bearing contact of this network is not within ``max_gap``, or
            :func:`pairs_within_gap` refuses the gap.

        Notes
        -----

        Pairs come from :func:`pairs_within_gap` (the positions and the sheared box); a pair
        that is one of this network's contacts (same particles and image) keeps its forces,
        every other pair gets zero force. ``meta["contact_gap"]`` records ``max_gap``.
        A contact of this network that carries force but is not within ``max_gap`` (it would
        be dropped) is an error: the rule must never lose a force-bearing contact.
        """
        i, j, shift, _ = pairs_within_gap(self.positions, self.radii, self.box, max_gap)
        fn = np.zeros(i.size)
        ft = np.zeros((i.size, 2))
        if self.n_contacts:
            # this network's contacts in the same canonical form: i < j, shift of j
            ci, cj, cs = self.i.copy(), self.j.copy(), self.shift.copy()
            swap = ci > cj
            ci[swap], cj[swap] = cj[swap].copy(), ci[swap].copy()
            cs[swap] = -cs[swap]
            sign = np.where(swap, -1.0, 1.0)  # forces on the new "i" are the opposite ones
            # index of each contact among the pairs (-1: not a pair), by equal (i, j, shift) rows
            rows = np.concatenate([np.column_stack([i, j, shift]), np.column_stack([ci, cj, cs])])
            _, label = np.unique(rows, axis=0, return_inverse=True)
            label = label.ravel()
            slot = np.full(int(label.max()) + 1, -1, dtype=np.int64)
            slot[label[:i.size]] = np.arange(i.size)
            where = slot[label[i.size:]]
            lost = (where < 0) & (self.force_magnitude > 0)
            if lost.any():
                c = int(np.flatnonzero(lost)[0])
                raise ValueError(
                    f"contact {c} ({self.i[c]}-{self.j[c]}, gap {-self.overlap[c]:.3g}) carries "
                    f"force but is not within the gap {max_gap:g}")
            found = where >= 0
            # fn is a scalar along the pair (the same for i and j); ft is the force on i
            fn[where[found]] = self.fn[found]
            ft[where[found]] = sign[found, None] * self.ft[found]
        meta = dict(self.meta)
        meta["contact_gap"] = float(max_gap)
        return ContactNetwork.from_arrays(
            self.positions, self.radii, self.box, i, j, fn, ft, shift=shift,
            masses=self.masses, velocities=self.velocities, meta=meta)

    def contact_mask(self, which: str = "geometric") -> np.ndarray:
        """Which contacts count as contacts.

        Parameters
        ----------
        which : {"geometric", "force", "gap"}
            The criterion (below).

        Returns
        -------
        (C,) bool
            The contacts that count.

        Raises
        ------
        ValueError
            If ``which`` is unknown, or ``"gap"`` on a network without a gap rule.

        Notes
        -----
        ``"geometric"``: every listed contact with positive overlap (a contact list from LAMMPS
        holds only touching pairs, so this is all of them unless the list is padded).
        ``"force"``: only force-bearing contacts, ``|f| >= 1e-7`` (SI section VI).
        ``"gap"``: pairs closer than the gap of a network made by :meth:`with_gap_contacts`
        (all of its pairs); any other network has no gap rule and raises.
        """
        if which == "geometric":
            return self.overlap > 0
        if which == "force":
            return self.force_magnitude >= FINITE_FORCE
        if which == "gap":
            if "contact_gap" not in self.meta:
                raise ValueError("contact criterion 'gap' needs a network from "
                                 "ContactNetwork.with_gap_contacts (it lists the pairs by gap)")
            return -self.overlap < self.meta["contact_gap"]
        raise ValueError(f"contact criterion must be 'geometric', 'force' or 'gap', got {which!r}")
