"""Synthetic contact networks with known answers, for tests, benchmarks and examples.

The triangular lattice of unit disks is the classic test bed of rigidity percolation: intact it
is over-constrained (Z = 6), and removing bonds at random drives it through the rigidity
transition. Positions sit in a sheared periodic box so the image-shift machinery is exercised.
Overlap networks of disks at random positions (:func:`overlap_network`) are the disordered
counterpart, with particle numbers random in space as LAMMPS atom ids are.
"""

from __future__ import annotations

import numpy as np

from jamflow.io.network import Box, ContactNetwork


def triangular_lattice(nx: int, ny: int, spacing: float = 1.0, tilt_sites: int = 0):
    """Positions (nx*ny, 2) of a perfect triangular lattice in a periodic box, and the box.

    ``ny`` must be even for the lattice to close. The box is ``a = (nx d, 0)``,
    ``b = (m d, ny d sqrt(3)/2)``: a tilt of ``m = tilt_sites`` lattice spacings maps the lattice
    onto itself, so the same lattice sits in a sheared box (``|m| <= nx/2``, as LAMMPS keeps it).

    Parameters
    ----------
    nx : int
        Sites per row.
    ny : int
        Rows, even.
    spacing : float
        Lattice spacing d (σ).
    tilt_sites : int
        Tilt m of the box in lattice spacings, ``|m| <= nx/2``.

    Returns
    -------
    positions : (nx*ny, 2) float
        Site positions, row by row.
    box : Box
        The periodic box.

    Raises
    ------
    ValueError
        If ``ny`` is odd or ``|tilt_sites| > nx/2``.
    """
    if ny % 2:
        raise ValueError(f"ny must be even for a periodic triangular lattice, got {ny}")
    if abs(tilt_sites) > nx / 2:
        raise ValueError(f"|tilt_sites| must be <= nx/2 = {nx / 2}, got {tilt_sites}")
    h = spacing * np.sqrt(3) / 2
    box = Box(nx * spacing, ny * h, tilt_sites * spacing)
    jj, ii = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    x = (ii + 0.5 * (jj % 2)) * spacing
    y = jj * h
    pos = np.stack([x.ravel() % box.Lx, y.ravel()], axis=1)
    return pos, box


def lattice_contacts(positions, box: Box, distance: float, tol: float = 1e-6):
    """All pairs i < j whose minimum-image distance is ``distance`` (brute force, O(N^2)).

    Parameters
    ----------
    positions : (N, 2) float
        Site positions (σ).
    box : Box
        The periodic box.
    distance : float
        Bond length (σ).
    tol : float
        Tolerance on the distance (σ).

    Returns
    -------
    i : (P,) int
        First site of each pair.
    j : (P,) int
        Second site of each pair, ``j > i``.
    """
    n = len(positions)
    ii, jj = np.triu_indices(n, 1)
    delta = positions[jj] - positions[ii]
    shift = box.minimum_image_shift(delta)
    d = np.linalg.norm(delta + box.shift_vectors(shift), axis=1)
    sel = np.abs(d - distance) < tol
    return ii[sel], jj[sel]


def lattice_network(
    nx: int,
    ny: int,
    keep: float = 1.0,
    overlap: float = 1e-3,
    tangential_ratio: float = 0.0,
    tilt_sites: int = 0,
    rng=None,
    shuffle: bool = True,
) -> ContactNetwork:
    """A bond-diluted triangular lattice of disks as a :class:`ContactNetwork`.

    Every bond is a contact with overlap ``overlap`` (radii ``(1 + overlap)/2``), normal force
    ``k_n overlap`` with ``k_n = 1`` and tangential force ``tangential_ratio * fn`` along the
    tangent. ``keep`` is the fraction of bonds kept.

    Parameters
    ----------
    nx : int
        Sites per row.
    ny : int
        Rows, even.
    keep : float
        Probability that a bond is kept, in [0, 1].
    overlap : float
        Overlap of every contact (σ), which is also its normal force (ε/σ).
    tangential_ratio : float
        ``ft / fn`` of every contact.
    tilt_sites : int
        Tilt of the box in lattice spacings.
    rng : int or numpy.random.Generator, optional
        Seed or generator of the dilution and the shuffle.
    shuffle : bool
        Put the contacts in random order.

    Returns
    -------
    ContactNetwork
        ``nx * ny`` disks of diameter about 1, unit density, at rest.

    Raises
    ------
    ValueError
        As :func:`triangular_lattice`.
    """
    rng = np.random.default_rng(rng)
    pos, box = triangular_lattice(nx, ny, tilt_sites=tilt_sites)
    ci, cj = _neighbour_bonds(nx, ny, tilt_sites)
    sel = rng.random(ci.size) < keep
    ci, cj = ci[sel], cj[sel]
    if shuffle:
        perm = rng.permutation(ci.size)
        ci, cj = ci[perm], cj[perm]
    radius = 0.5 * (1.0 + overlap)
    fn = np.full(ci.size, overlap)
    return ContactNetwork.from_arrays(
        pos, radius, box, ci, cj, fn=fn, ft=tangential_ratio * fn,
        masses=np.pi * radius**2, velocities=np.zeros_like(pos),
    )


def _neighbour_bonds(nx: int, ny: int, tilt_sites: int = 0):
    """Bonds of the periodic triangular lattice by index arithmetic, O(N).

    Site (i, j) sits at x = i + (j % 2)/2; its upper neighbours are (i, j+1) and (i -/+ 1, j+1)
    for even/odd j. Crossing the top edge goes through b, which moves x by ``tilt_sites``.
    """
    i = np.tile(np.arange(nx), ny)
    j = np.repeat(np.arange(ny), nx)
    site = j * nx + i
    wrap = np.where(j == ny - 1, tilt_sites, 0)
    up_row = (j + 1) % ny
    side = np.where(j % 2 == 0, -1, 1)
    ci = np.concatenate([site, site, site])
    cj = np.concatenate([
        j * nx + (i + 1) % nx,
        up_row * nx + (i - wrap) % nx,
        up_row * nx + (i + side - wrap) % nx,
    ])
    return ci, cj


def overlap_network(
    n: int, z: float, tangential_ratio: float = 0.0, rng=None, bidisperse: bool = True
) -> ContactNetwork:
    """Overlap network of ``n`` disks at uniformly random positions in a square periodic box.

    The SI's 50:50 mixture (diameters 1 and 1.4) when ``bidisperse``, else diameter 1; the box
    side is set so that the mean number of overlaps per disk is about ``z``: for a Poisson
    gas the pair (a, b) overlaps with probability ``pi (r_a + r_b)^2 / L^2``. Disk numbers are
    random in space (as LAMMPS atom ids are) and contacts come in random order. Normal forces
    are the overlaps (k_n = 1); tangential forces are ``tangential_ratio * fn``.

    Parameters
    ----------
    n : int
        Number of disks.
    z : float
        Target mean number of overlaps per disk.
    tangential_ratio : float
        ``ft / fn`` of every contact.
    rng : int or numpy.random.Generator, optional
        Seed or generator.
    bidisperse : bool
        The SI's 50:50 mixture of diameters 1 and 1.4 (else all diameter 1).

    Returns
    -------
    ContactNetwork
        The overlapping pairs as contacts, unit density, at rest.
    """
    from scipy.spatial import cKDTree  # scipy is a dependency (pseudo-frictional LP)

    rng = np.random.default_rng(rng)
    diam = np.where(np.arange(n) % 2, 1.4, 1.0) if bidisperse else np.ones(n)
    diam = rng.permutation(diam)
    radius = diam / 2
    # <(r_a + r_b)^2> over independent a, b
    mean_pair_area = np.pi * (2 * np.mean(radius**2) + 2 * np.mean(radius) ** 2)
    side = float(np.sqrt(n * mean_pair_area / z))
    pos = rng.random((n, 2)) * side
    tree = cKDTree(pos, boxsize=side)
    pairs = tree.query_pairs(2 * radius.max(), output_type="ndarray")
    delta = pos[pairs[:, 1]] - pos[pairs[:, 0]]
    delta -= side * np.round(delta / side)
    dist = np.linalg.norm(delta, axis=1)
    overlap = radius[pairs[:, 0]] + radius[pairs[:, 1]] - dist
    pairs, overlap = pairs[overlap > 0], overlap[overlap > 0]
    perm = rng.permutation(len(pairs))
    pairs, overlap = pairs[perm], overlap[perm]
    return ContactNetwork.from_arrays(
        pos, radius, Box(side, side, 0.0), pairs[:, 0], pairs[:, 1], fn=overlap,
        ft=tangential_ratio * overlap, masses=np.pi * radius**2, velocities=np.zeros_like(pos),
    )


def write_lattice_run(path, n_frames: int = 3, nx: int = 6, ny: int = 6,
                      strain_step: float = 0.01, mu: float = 1.0):
    """A small run file of intact lattice frames (:func:`lattice_network`), for examples.

    Every frame is the same lattice, labelled with the strain ``k * strain_step`` (a file to
    read, not a sheared packing), under the run attributes of a quasi-static run of friction
    ``mu``.

    Parameters
    ----------
    path : str or Path
        The run file to write (replaced if it exists).
    n_frames : int
        Frames to write.
    nx : int
        Lattice sites along x.
    ny : int
        Lattice rows, even.
    strain_step : float
        Strain between frames.
    mu : float
        Friction coefficient recorded in the run's parameters.

    Returns
    -------
    Path
        ``path``.
    """
    from pathlib import Path

    from jamflow.io.runfile import FrameData, RunWriter

    path = Path(path)
    net = lattice_network(nx, ny, shuffle=False)
    n = net.n_particles
    attrs = {"protocol": "quasistatic", "rate": 0.0, "seed": 0, "params": {"mu": mu},
             "status": "running"}
    with RunWriter.create(path, attrs) as writer:
        for k in range(n_frames):
            strain = k * strain_step
            arrays = {
                "id": np.arange(1, n + 1), "type": np.ones(n, np.int64), "radius": net.radii,
                "mass": net.masses, "pos": net.positions, "image": np.zeros((n, 2), np.int64),
                "vel": np.zeros((n, 2)), "omega": np.zeros(n), "ci": net.i, "cj": net.j,
                "fn": net.fn, "ft": net.ft, "branch": net.branch, "shift": net.shift,
            }
            writer.append(FrameData(k, strain, 100 * k, net.box, arrays,
                                    meta={"converged": True, "relax_steps": 0}))
        writer.set_attrs(status="complete")
    return path
