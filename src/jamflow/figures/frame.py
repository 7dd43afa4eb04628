"""Figures of one frame: Fig. 1b (normal force against contact angle) and the packing picture.

Both take a :class:`jamflow.io.network.ContactNetwork`; the packing picture also needs the
frame's analysis result, any object with the attributes of ``jamflow.analysis.frame.FrameResult``:
``rattler`` (N,) bool, ``vertex_cluster`` (N,) int (-1 = in no rigid cluster, or a rattler),
``largest_cluster`` (int label or -1) and optionally ``mobilized`` (C,) bool.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.colors import to_rgba
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon

from jamflow.figures._common import UNIT_FORCE, empty_panel, new_figure, save, sci
from jamflow.io.network import FINITE_FORCE, ContactNetwork

# -- Fig. 1b -----------------------------------------------------------------------------


def theta_min(mu: float) -> float:
    """Smallest angle between two contacts that allows finite forces (SI Fig. 1a).

    Force balance with two contacts needs the total force at angle ``pi/2 - theta/2`` from
    the normal; Coulomb allows at most ``atan(mu)``. So ``mu = tan(pi/2 - theta/2)`` at
    the threshold, i.e. ``theta_min = pi - 2 atan(mu)``.

    Parameters
    ----------
    mu : float
        Friction coefficient, ``>= 0``.

    Returns
    -------
    float
        The angle (radians).

    Raises
    ------
    ValueError
        If ``mu < 0``.
    """
    if mu < 0:
        raise ValueError(f"friction coefficient mu must be >= 0, got {mu}")
    return float(np.pi - 2.0 * np.arctan(mu))


def two_contact_angles(
    network: ContactNetwork, counted: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Particles with exactly two counted contacts, the angle between them, their normal forces.

    ``counted`` (C,) bool selects the contacts that count (default: the geometric contacts,
    ``network.contact_mask("geometric")``).

    Returns ``(particle_ids (P,) int, theta (P,) float in [0, pi], fn_pairs (P, 2) float)``,
    where ``theta`` is the angle at the particle centre between the directions to its two
    contact partners (taking the touching periodic image) and ``fn_pairs`` the normal force
    magnitudes of those two contacts, in contact order.

    Parameters
    ----------
    network : ContactNetwork
        The frame.
    counted : (C,) bool, optional
        The contacts that count.

    Raises
    ------
    ValueError
        If ``counted`` has the wrong length.
    """
    nc = network.n_contacts
    if counted is None:
        counted = network.contact_mask("geometric")
    counted = np.asarray(counted, dtype=bool).reshape(-1)
    if counted.size != nc:
        raise ValueError(f"counted mask has {counted.size} entries, network has {nc} contacts")
    cid = np.flatnonzero(counted)
    # Each contact seen from both ends: from i the partner lies at +branch, from j at -branch.
    owner = np.concatenate([network.i[cid], network.j[cid]])
    vec = np.concatenate([network.branch[cid], -network.branch[cid]])
    which = np.concatenate([cid, cid])
    deg = np.bincount(owner, minlength=network.n_particles)
    two = np.flatnonzero(deg == 2)
    if two.size == 0:
        return two, np.zeros(0), np.zeros((0, 2))
    sel = np.isin(owner, two)
    order = np.lexsort((which[sel], owner[sel]))  # by particle, then by contact index
    o = owner[sel][order].reshape(-1, 2)
    v = vec[sel][order].reshape(-1, 2, 2)
    w = which[sel][order].reshape(-1, 2)
    assert np.all(o[:, 0] == o[:, 1])
    u1, u2 = v[:, 0], v[:, 1]
    # atan2(|u1 x u2|, u1 . u2) is accurate near 0 and pi, unlike arccos of the dot product.
    cross = u1[:, 0] * u2[:, 1] - u1[:, 1] * u2[:, 0]
    dot = np.einsum("ij,ij->i", u1, u2)
    theta = np.arctan2(np.abs(cross), dot)
    return o[:, 0].copy(), theta, network.fn[w]


def fig1b(
    network: ContactNetwork | Sequence[ContactNetwork],
    stem: str | Path,
    *,
    mu: float,
    counted: np.ndarray | str | None = None,
    title: str | None = None,
    pooled: str | None = None,
):
    """Normal-force magnitude against the angle between the two contacts, for every particle
    with exactly two (counted) contacts, pooled over one or several frames, with the line
    ``theta_min(mu)`` and the finite-force line 1e-7 (SI Fig. 1b).

    ``network``: one ContactNetwork or a sequence of them (the frames pooled). ``counted``:
    which contacts count, a (C,) bool mask (one network only) or ``"geometric"``/``"force"``
    (``ContactNetwork.contact_mask`` of each network); default geometric. ``pooled``
    describes the frames in the caption (default: the first frame's identity).

    The two populations of the SI are drawn apart: particles whose contacts make an angle
    below theta_min (gid ``fn-below``, red), which cannot carry finite forces in balance, and
    those above it (``fn-above``, blue). Both contacts of each particle are drawn (two points
    at the same theta). Forces are on a log axis; exact zeros are open triangles (``fn-zero``)
    at a floor one decade below the smallest positive force, stated in the legend. The title
    counts the particles on each side and how many of them have a finite force.

    Parameters
    ----------
    network : ContactNetwork or sequence of ContactNetwork
        The frame(s) pooled.
    stem : str or Path
        Output path without suffix: ``<stem>.png`` and ``<stem>.pdf`` are written.
    mu : float
        Friction coefficient (the ``theta_min`` line).
    counted : (C,) bool or str, optional
        Which contacts count.
    title : str, optional
        The figure's title.
    pooled : str, optional
        Caption text describing the frames.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (also saved).

    Raises
    ------
    ValueError
        If a mask is given with several networks.
    """
    nets = [network] if isinstance(network, ContactNetwork) else list(network)
    if not isinstance(counted, (str, type(None))) and len(nets) != 1:
        raise ValueError("a counted mask needs exactly one network; pass 'geometric' or 'force'")
    thetas, forces = [], []
    for net in nets:
        mask = net.contact_mask(counted or "geometric") if isinstance(counted, (str, type(None))) \
            else counted
        _, theta, fn = two_contact_angles(net, mask)
        thetas.append(theta)
        forces.append(np.abs(fn))
    theta = np.concatenate(thetas) if thetas else np.zeros(0)
    fn = np.concatenate(forces) if forces else np.zeros((0, 2))
    tmin = theta_min(mu)
    below = theta < tmin
    finite = np.any(fn >= FINITE_FORCE, axis=1)

    fig = new_figure(8.6, 4.6)
    ax, zoom = fig.subplots(1, 2, sharey=True, gridspec_kw={"width_ratios": [3, 2]})
    ax.set_xlabel(r"angle between the two contacts $\theta$ (rad)")
    ax.set_ylabel(rf"normal force $|f_n|$ ({UNIT_FORCE})")
    head = title or rf"Fig. 1b: two-contact particles, $\mu = {mu:g}$"
    where = pooled or (frame_caption(nets[0]) if len(nets) == 1 else f"{len(nets)} frames")
    def particles(n: int) -> str:
        return f"{n} particle{'s' * (n != 1)}"

    counts = (
        rf"$\theta < \theta_{{min}}$: {particles(int(below.sum()))} "
        f"({int((below & finite).sum())} with a finite force)\n"
        rf"$\theta \geq \theta_{{min}}$: {particles(int((~below).sum()))} "
        f"({int((~below & finite).sum())} with a finite force); finite: "
        rf"$|f_n| \geq {sci(FINITE_FORCE)}$"
    )
    ax.set_title(f"{head}\n{where}\n{counts}", fontsize=8, loc="left")
    if theta.size == 0:
        zoom.remove()
        empty_panel(ax, "no particle has exactly two contacts in these frames")
        return save(fig, stem)
    x = np.repeat(theta, 2)
    y = fn.reshape(-1)
    side = np.repeat(below, 2)
    pos = y > 0
    floor = y[pos].min() / 10.0 if np.any(pos) else FINITE_FORCE * 1e-3
    for panel in (ax, zoom):
        tag = "" if panel is ax else "zoom|"
        for mask, color, gid, text in (
            (pos & side, "tab:red", "fn-below", r"$\theta < \theta_{min}$"),
            (pos & ~side, "tab:blue", "fn-above", r"$\theta \geq \theta_{min}$"),
        ):
            if mask.any():
                panel.scatter(x[mask], y[mask], s=9, c=color, alpha=0.7, lw=0, gid=tag + gid,
                              label=rf"$|f_n|$, {text} ({int(mask.sum())} contacts)")
        if np.any(~pos):
            panel.scatter(x[~pos], np.full((~pos).sum(), floor), s=14, marker="v",
                          facecolors="none", edgecolors="0.3",
                          label=rf"$f_n = 0$ (drawn at ${sci(floor)}$)", gid=tag + "fn-zero")
        panel.axvline(tmin, color="k", ls="--", lw=1, gid=tag + "theta_min",
                      label=rf"$\theta_{{min}} = \pi - 2\arctan\mu = {tmin:.3f}$")
        panel.axhline(FINITE_FORCE, color="0.5", ls=":", lw=1, gid=tag + "finite-force",
                      label=rf"finite-force threshold ${sci(FINITE_FORCE)}$")
    ax.set_yscale("log")
    ax.set_xlim(-0.05, np.pi + 0.05)  # a margin so that points at 0 and pi stay visible
    ax.set_xticks(
        [0, np.pi / 4, np.pi / 2, 3 * np.pi / 4, np.pi],
        ["0", r"$\pi/4$", r"$\pi/2$", r"$3\pi/4$", r"$\pi$"],
    )
    ax.legend(fontsize=7, frameon=True, framealpha=0.85, loc="best")
    # the zoom: theta from a little below theta_min to pi, where the populations meet
    lo = max(0.0, min(tmin - 0.5 * (np.pi - tmin), np.pi - 0.05))
    zoom.set_xlim(lo, np.pi + 0.02 * (np.pi - lo))
    zoom.set_xlabel(r"$\theta$ (rad), zoom near $\theta_{min}$")
    zoom.set_title(rf"zoom: $\theta \geq {lo:.3f}$", fontsize=8, loc="left")
    zoom.set_gid("zoom")
    return save(fig, stem)


# -- packing picture ---------------------------------------------------------------------

COLOR_RATTLER = "0.72"
COLOR_FLOPPY = "white"
COLOR_LARGEST = "tab:red"
# Muted colours for the other rigid clusters; no red, so the largest one stands out.
_CLUSTER_PALETTE = (
    # tab20's light colours without its light red and light grey, then two mid tones.
    "#aec7e8", "#ffbb78", "#98df8a", "#c5b0d5", "#c49c94", "#f7b6d2", "#dbdb8d", "#9edae5",
    "#17becf", "#bcbd22",
)  # fmt: skip


#: Above this many particles the disk and contact layers of PDFs are rasterised.
RASTERIZE_ABOVE = 3000

_SHIFTS = np.array([(0, 0)] + [(sx, sy) for sx in (-1, 0, 1) for sy in (-1, 0, 1) if sx or sy])


def _fractional_vectors(network: ContactNetwork, v: np.ndarray) -> np.ndarray:
    """Cartesian vectors (M, 2) in units of the cell vectors a, b: v = f0 a + f1 b."""
    return np.linalg.solve(network.box.vectors.T, np.asarray(v, float).T).T


def _fractional(network: ContactNetwork, pos: np.ndarray) -> np.ndarray:
    return _fractional_vectors(network, pos)


def _images_near_cell(network: ContactNetwork, fracs: list[np.ndarray], reach: float):
    """Yield ``(shift (2,), mask (M,))`` for the 9 cell images, (0, 0) first with all True.

    For the other shifts, ``mask`` keeps items of which some point (one array of ``fracs``,
    fractional coordinates (M, 2)) lies within perpendicular distance ``reach`` of the cell:
    anything of size ``<= reach`` around those points that touches the cell is kept.
    """
    b = network.box
    # A fractional offset d along a is a perpendicular distance d * area / |b| from the
    # b-sides of the cell; along b it is d * Ly from the a-sides.
    pad = np.array([reach * np.linalg.norm(b.vectors[1]) / b.area, reach / b.Ly]) * 1.001
    for shift in _SHIFTS:
        if not shift.any():
            yield shift, np.ones(fracs[0].shape[0], dtype=bool)
            continue
        m = np.zeros(fracs[0].shape[0], dtype=bool)
        for f in fracs:
            g = f + shift
            m |= np.all((g > -pad) & (g < 1 + pad), axis=1)
        yield shift, m


def wrap_positions(network: ContactNetwork) -> np.ndarray:
    """Positions folded into the primary (sheared) cell, (N, 2).

    Parameters
    ----------
    network : ContactNetwork
        The frame.

    Returns
    -------
    (N, 2) float
        The folded positions (σ).
    """
    frac = _fractional(network, network.positions)
    frac -= np.floor(frac)
    return frac @ network.box.vectors


def particle_colors(result, n: int) -> np.ndarray:
    """Face colour of every particle, (N, 4) RGBA: rattler grey, largest cluster red, other
    clusters from a muted palette by label, particles in no rigid cluster white.

    Parameters
    ----------
    result : FrameResult
        The frame's analysis (``rattler``, ``vertex_cluster``, ``largest_cluster``).
    n : int
        Number of particles.

    Returns
    -------
    (N, 4) float
        RGBA colours.

    Raises
    ------
    ValueError
        If ``result`` does not have ``n`` particles.
    """
    rattler = np.asarray(result.rattler, dtype=bool).reshape(-1)
    vc = np.asarray(result.vertex_cluster, dtype=np.int64).reshape(-1)
    if rattler.size != n or vc.size != n:
        raise ValueError(
            f"result has rattler ({rattler.size}) / vertex_cluster ({vc.size}) entries; "
            f"the network has {n} particles"
        )
    largest = int(result.largest_cluster)
    colors = np.tile(to_rgba(COLOR_FLOPPY), (n, 1))
    in_cluster = vc >= 0
    # Colour the other clusters by the rank of their label (the largest one excluded), so the
    # first other cluster gets the palette's first colour, as in the legend.
    others = in_cluster & (vc != largest)
    labels = np.unique(vc[others])
    rank = np.searchsorted(labels, vc[others])
    pal = np.array([to_rgba(c) for c in _CLUSTER_PALETTE])
    colors[others] = pal[rank % len(pal)]
    if largest >= 0:
        colors[vc == largest] = to_rgba(COLOR_LARGEST)
    colors[rattler] = to_rgba(COLOR_RATTLER)
    return colors


def packing_picture(
    network: ContactNetwork,
    result,
    stem: str | Path,
    *,
    title: str | None = None,
    draw_contacts: bool = True,
):
    """The packing of one frame: disks coloured by rigid cluster, the largest cluster in red
    with a thick outline, particles in no rigid cluster white, rattlers grey; contacts as
    centre-to-centre lines (mobilized contacts dashed orange when ``result.mobilized`` is
    given). The periodic cell is drawn with its images clipped to it, so disks that cross the
    boundary appear on both sides.

    The first ``N`` disks of the collection with gid ``"particles"`` are the primary images
    in particle order (their face colours are ``particle_colors``).

    Parameters
    ----------
    network : ContactNetwork
        The frame.
    result : FrameResult
        Its analysis.
    stem : str or Path
        Output path without suffix: ``<stem>.png`` and ``<stem>.pdf`` are written.
    title : str, optional
        The figure's title.
    draw_contacts : bool
        Draw the contacts.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (also saved).

    Raises
    ------
    ValueError
        If ``result.mobilized`` does not match the contacts.
    """
    n = network.n_particles
    colors = particle_colors(result, n)
    vc = np.asarray(result.vertex_cluster, dtype=np.int64)
    largest = int(result.largest_cluster)
    rattler = np.asarray(result.rattler, dtype=bool)
    pos = wrap_positions(network)
    vec = network.box.vectors
    frac = _fractional(network, pos)  # (N, 2) in [0, 1)
    big = n > RASTERIZE_ABOVE
    # Line widths follow the disk size on paper (about 360 pt of plot width), so that large
    # packings are not buried under their contact lines.
    lw = min(1.0, 360.0 / (network.box.Lx + abs(network.box.xy)) / 20.0)

    # About 5 inches of plot width (the legend sits to the right); height follows the cell.
    aspect = network.box.Ly / (network.box.Lx + abs(network.box.xy))
    fig = new_figure(7.2, min(max(5.0 * aspect + 1.1, 3.0), 12.0))
    ax = fig.add_subplot()
    ax.set_aspect("equal")
    corners = np.array([[0, 0], vec[0], vec[0] + vec[1], vec[1]])
    cell = Polygon(corners, closed=True, fill=False, ec="k", lw=1.0, gid="cell")
    ax.add_patch(cell)

    if draw_contacts and network.n_contacts:
        mob = getattr(result, "mobilized", None)
        mob = np.zeros(network.n_contacts, bool) if mob is None else np.asarray(mob, bool)
        if mob.size != network.n_contacts:
            raise ValueError(
                f"result.mobilized has {mob.size} entries; the network has "
                f"{network.n_contacts} contacts"
            )
        # Segment from i (in the cell) to the touching image of j; its images are kept when
        # an end lies within one segment length of the cell (else it cannot cross it).
        p_i = pos[network.i]
        seg = np.stack([p_i, p_i + network.branch], axis=1)  # (C, 2, 2)
        f_end = frac[network.i] + _fractional_vectors(network, network.branch)
        reach = float(network.distance.max()) if network.n_contacts else 0.0
        segs, keep = [], []
        for shift, m in _images_near_cell(network, [frac[network.i], f_end], reach):
            segs.append(seg[m] + shift @ vec)
            keep.append(np.flatnonzero(m))
        segs, keep = np.concatenate(segs), np.concatenate(keep)
        is_mob = mob[keep]
        in_l = (vc[network.i] == largest) & (vc[network.j] == largest) & (largest >= 0)
        same_largest = in_l[keep]
        for mask, style, gid in (
            (~is_mob & ~same_largest, {"colors": "0.25", "linewidths": 0.6 * lw}, "contacts"),
            (~is_mob & same_largest, {"colors": "darkred", "linewidths": lw}, "contacts-largest"),
            (is_mob, {"colors": "tab:orange", "linewidths": lw, "linestyles": "--"}, "mobilized"),
        ):
            if mask.any():
                lc = LineCollection(segs[mask], zorder=3, gid=gid, **style)
                lc.set_clip_path(cell)
                lc.set_rasterized(big)
                ax.add_collection(lc)

    # Disk images: the primary cell (all N, in particle order) first, then the images of the
    # 8 neighbouring cells that reach into the primary one.
    in_largest = (vc == largest) & (largest >= 0)
    offsets, idx = [], []
    for shift, m in _images_near_cell(network, [frac], float(network.radii.max())):
        offsets.append(pos[m] + shift @ vec)
        idx.append(np.flatnonzero(m))
    offsets, idx = np.concatenate(offsets), np.concatenate(idx)
    diam = 2.0 * network.radii[idx]
    disks = EllipseCollection(
        diam,
        diam,
        np.zeros_like(diam),
        units="xy",
        offsets=offsets,
        offset_transform=ax.transData,
        facecolors=colors[idx],
        edgecolors=np.where(in_largest[idx, None], to_rgba("darkred"), to_rgba("0.2")),
        linewidths=np.where(in_largest[idx], 1.2, 0.4) * lw,
        zorder=2,
        gid="particles",
    )
    disks.set_clip_path(cell)
    # Vector output of 10^4 disks and lines makes PDFs of tens of MB; raster those layers.
    disks.set_rasterized(big)
    ax.add_collection(disks)

    xs, ys = corners[:, 0], corners[:, 1]
    pad = 0.02 * max(np.ptp(xs), np.ptp(ys))
    ax.set_xlim(xs.min() - pad, xs.max() + pad)
    ax.set_ylim(ys.min() - pad, ys.max() + pad)
    ax.set_xlabel(r"$x$ ($\sigma$)")
    ax.set_ylabel(r"$y$ ($\sigma$)")

    n_largest = int(np.sum(vc == largest)) if largest >= 0 else 0
    n_clusters = int(np.unique(vc[vc >= 0]).size)
    n_floppy = int(np.sum((vc < 0) & ~rattler))
    legend = [
        Patch(fc=COLOR_LARGEST, ec="darkred", label=f"largest rigid cluster ({n_largest})"),
        Patch(
            fc=_CLUSTER_PALETTE[0],
            ec="0.2",
            label=f"other rigid clusters ({max(n_clusters - (largest >= 0), 0)})",
        ),
        Patch(fc=COLOR_FLOPPY, ec="0.2", label=f"in no rigid cluster ({n_floppy})"),
        Patch(fc=COLOR_RATTLER, ec="0.2", label=f"rattlers ({int(rattler.sum())})"),
    ]
    if draw_contacts and network.n_contacts:
        n_mob = int(np.sum(mob))
        legend += [
            Line2D([], [], color="darkred", lw=lw, label="contact in the largest cluster"),
            Line2D([], [], color="0.25", lw=0.6 * lw, label="other contact"),
            Line2D([], [], color="tab:orange", lw=lw, ls="--",
                   label=f"mobilized contact ({n_mob})"),
        ]
    ax.legend(
        handles=legend, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False
    )
    head = title or "Packing with rigid clusters"
    perc = getattr(result, "percolating", None)
    extra = "" if perc is None else f", percolating = {bool(perc)}"
    ax.set_title(
        f"{head}\n{frame_caption(network)}, contacts = {network.n_contacts}{extra}",
        fontsize=8.5,
        loc="left",
    )
    return save(fig, stem)


def frame_caption(network: ContactNetwork) -> str:
    """Set, rate, seed, frame and strain of a frame, from whichever of them ``network.meta``
    holds, and N.

    Parameters
    ----------
    network : ContactNetwork
        The frame.

    Returns
    -------
    str
        The caption.
    """
    m = network.meta
    parts = []
    if "set" in m:
        parts.append(f"set {m['set']}")
    parts.append(f"N = {network.n_particles}")
    if "mu" in m:
        parts.append(f"mu = {float(m['mu']):g}")
    if m.get("protocol") == "quasistatic":
        parts.append("quasi-static")
    elif "rate" in m:
        parts.append(f"rate {float(m['rate']):.0e}")
    for key, fmt in (("seed", "{}"), ("frame", "{}"), ("strain", "{:.4g}")):
        if key in m:
            parts.append(f"{key} {fmt.format(m[key])}")
    return ", ".join(parts)


# -- network files for the command line --------------------------------------------------

_NETWORK_KEYS = ("positions", "radii", "box", "i", "j", "fn", "ft")
_OPTIONAL_KEYS = ("branch", "shift", "masses", "velocities")
_RESULT_KEYS = ("rattler", "vertex_cluster", "largest_cluster")
_META_KEYS = ("set", "protocol", "rate", "seed", "frame", "strain", "mu")


def save_network_npz(path: str | Path, network: ContactNetwork, result=None) -> None:
    """Write a network (and optionally the result's per-particle labels) to one ``.npz``.

    Parameters
    ----------
    path : str or Path
        The ``.npz`` file.
    network : ContactNetwork
        The frame.
    result : FrameResult, optional
        Its analysis, whose labels are stored too.
    """
    b = network.box
    arrays = {
        "positions": network.positions,
        "radii": network.radii,
        "box": np.array([b.Lx, b.Ly, b.xy]),
        "i": network.i,
        "j": network.j,
        "fn": network.fn,
        "ft": network.ft,
        "branch": network.branch,
        "shift": network.shift,
    }
    for key in ("masses", "velocities"):  # the kinetic stress (read back by load_network_npz)
        if getattr(network, key) is not None:
            arrays[key] = getattr(network, key)
    for key in _META_KEYS:
        if key in network.meta:
            arrays[f"meta_{key}"] = np.array(network.meta[key])
    if result is not None:
        arrays["rattler"] = np.asarray(result.rattler, bool)
        arrays["vertex_cluster"] = np.asarray(result.vertex_cluster, np.int64)
        arrays["largest_cluster"] = np.array(int(result.largest_cluster))
        if getattr(result, "mobilized", None) is not None:
            arrays["mobilized"] = np.asarray(result.mobilized, bool)
    np.savez_compressed(path, **arrays)


def load_network_npz(path: str | Path):
    """Read a file written by :func:`save_network_npz`.

    Returns ``(network, labels)``; ``labels`` is a ``SimpleNamespace`` with ``rattler``,
    ``vertex_cluster``, ``largest_cluster`` (and ``mobilized`` if stored), or ``None``.

    Parameters
    ----------
    path : str or Path
        A file of :func:`save_network_npz`.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If arrays or labels are missing.
    """
    from types import SimpleNamespace

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"network file not found: {path}")
    with np.load(path) as z:
        missing = [k for k in _NETWORK_KEYS if k not in z.files]
        if missing:
            raise ValueError(f"network file {path}: missing array(s) {', '.join(missing)}")
        kw = {k: z[k] for k in _NETWORK_KEYS}
        kw.update({k: z[k] for k in _OPTIONAL_KEYS if k in z.files})
        meta = {k: z[f"meta_{k}"].item() for k in _META_KEYS if f"meta_{k}" in z.files}
        network = ContactNetwork.from_arrays(box=tuple(kw.pop("box")), meta=meta, **kw)
        labels = None
        present = [k for k in _RESULT_KEYS if k in z.files]
        if present:
            if len(present) != len(_RESULT_KEYS):
                absent = sorted(set(_RESULT_KEYS) - set(present))
                raise ValueError(f"network file {path}: labels incomplete, missing {absent}")
            labels = SimpleNamespace(
                rattler=z["rattler"],
                vertex_cluster=z["vertex_cluster"],
                largest_cluster=int(z["largest_cluster"]),
                mobilized=z["mobilized"] if "mobilized" in z.files else None,
            )
    return network, labels
