"""A plain reference of the per-frame analysis, for the fast path of ``analyze_frame``.

Everything here works in the network's own numbering, one stage after the other, with loops
written for clarity: rattlers removed until nothing changes, mobilization per contact, the
plain pebble game (``algorithm="plain"``) in the caller's edge order, percolation by a
breadth-first walk in plain Python with the rank of the windings from numpy, and sums by
``np.add.at`` / Python loops. Only for small frames (a few thousand contacts).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from jamflow.analysis.rigidity import pebble_game
from jamflow.io.network import ContactNetwork


def contact_mask(net: ContactNetwork, rule: str) -> np.ndarray:
    out = np.zeros(net.n_contacts, bool)
    for c in range(net.n_contacts):
        bx, by = net.branch[c]
        d = math.sqrt(bx * bx + by * by)
        overlap = net.radii[net.i[c]] + net.radii[net.j[c]] - d
        fmag = math.hypot(net.fn[c], math.sqrt(net.ft[c, 0] ** 2 + net.ft[c, 1] ** 2))
        if rule == "geometric":
            out[c] = overlap > 0
        elif rule == "force":
            out[c] = fmag >= 1e-7
        else:
            out[c] = -overlap < net.meta["contact_gap"]
    return out


def rattlers(net: ContactNetwork, mu: float, counted: np.ndarray, rule: str):
    """Remove particles that fail the rule, all at once, until none does (the fixpoint)."""
    n = net.n_particles
    alive = counted.copy()
    rattler = np.zeros(n, bool)
    theta_min = math.pi - 2 * math.atan(mu)
    need = 3 if mu == 0 else 2
    while True:
        contacts = [[] for _ in range(n)]
        for c in np.flatnonzero(alive):
            contacts[net.i[c]].append((c, 1.0))
            contacts[net.j[c]].append((c, -1.0))
        remove = []
        for v in range(n):
            if rattler[v]:
                continue
            deg = len(contacts[v])
            bad = deg < need
            if not bad and mu > 0 and rule == "angle" and deg == 2:
                (c1, s1), (c2, s2) = contacts[v]
                u = s1 * net.branch[c1]
                w = s2 * net.branch[c2]
                cos = float(u @ w) / math.sqrt(float(u @ u) * float(w @ w))
                bad = math.acos(min(1.0, max(-1.0, cos))) < theta_min
            if bad:
                remove.append(v)
        if not remove:
            return rattler, alive
        for v in remove:
            rattler[v] = True
            for c, _ in contacts[v]:
                alive[c] = False


def windings_flags(n, ci, cj, shift, members):
    """(spans_x, spans_y, spans_both) of the cluster ``members`` by a breadth-first walk."""
    inside = set(int(v) for v in members)
    adj = {v: [] for v in inside}
    for c in range(len(ci)):
        a, b = int(ci[c]), int(cj[c])
        if a in inside and b in inside:
            adj[a].append((b, shift[c]))
            adj[b].append((a, -shift[c]))
    img = {}
    windings = []
    for root in sorted(inside):
        if root in img:
            continue
        img[root] = np.zeros(2, np.int64)
        todo = deque([root])
        while todo:
            v = todo.popleft()
            for u, s in adj[v]:
                t = img[v] + s
                if u not in img:
                    img[u] = t
                    todo.append(u)
                else:
                    windings.append(t - img[u])
    w = np.array(windings, np.int64).reshape(-1, 2)
    return (bool((w[:, 0] != 0).any()), bool((w[:, 1] != 0).any()),
            bool(w.size and np.linalg.matrix_rank(w.astype(float)) == 2))


def analyze(net: ContactNetwork, mu: float, epsilon: float, weak_as_sliding=False,
            weak_threshold=1e-7, contacts="geometric", rattler_rule="angle", kl=None,
            shear_rate=0.0):
    """The row of ``analyze_frame`` and its per-particle / per-contact arrays, plainly."""
    n, m = net.n_particles, net.n_contacts
    counted = contact_mask(net, contacts)
    rattler, kept = rattlers(net, mu, counted, rattler_rule)
    nonr = ~rattler
    n_nr = int(nonr.sum())
    mob = np.zeros(m, bool)
    if mu > 0:
        for c in range(m):
            ft = math.sqrt(net.ft[c, 0] ** 2 + net.ft[c, 1] ** 2)
            fn = abs(net.fn[c])
            ratio = ft / fn if fn > 0 else (math.inf if ft > 0 else 0.0)
            mob[c] = kept[c] and (ratio > mu - epsilon
                                  or (weak_as_sliding and fn < weak_threshold))
    new = -np.ones(n, np.int64)
    new[nonr] = np.arange(n_nr)
    edges = []
    kept_idx = np.flatnonzero(kept)
    for c in kept_idx:
        e = (new[net.i[c]], new[net.j[c]])
        edges.append(e)
        if mu > 0 and not mob[c]:
            edges.append(e)
    k, l = kl or ((3, 2) if mu > 0 else (2, 2))
    game = pebble_game(n_nr, np.array(edges, np.int64).reshape(-1, 2), k, l, algorithm="plain")
    labels = np.asarray(game.vertex_cluster)
    vertex_cluster = -np.ones(n, np.int64)
    vertex_cluster[nonr] = labels
    sizes = np.bincount(labels[labels >= 0], minlength=game.n_clusters)
    largest = int(np.argmax(sizes)) if sizes.size else -1
    size = int(sizes[largest]) if sizes.size else 0
    sx = sy = both = False
    if largest >= 0:
        sx, sy, both = windings_flags(n, net.i[kept_idx], net.j[kept_idx],
                                      net.shift[kept_idx], np.flatnonzero(vertex_cluster
                                                                          == largest))
    # sums: Python loops over contacts and particles
    sigma = np.zeros((2, 2))
    net_force = np.zeros((n, 2))
    fmag = np.zeros(m)
    for c in range(m):
        b = net.branch[c]
        d = math.sqrt(b[0] ** 2 + b[1] ** 2)
        f = -net.fn[c] * b / d + net.ft[c]
        sigma -= np.outer(b, f)
        np.add.at(net_force, net.i[c], f)
        np.add.at(net_force, net.j[c], -f)
        fmag[c] = math.hypot(net.fn[c], math.sqrt(net.ft[c, 0] ** 2 + net.ft[c, 1] ** 2))
    if net.masses is not None and net.velocities is not None:
        ylo = float(net.meta.get("origin", (0.0, 0.0))[1])
        for v in range(n):
            vel = net.velocities[v] - np.array([shear_rate * (net.positions[v, 1] - ylo), 0.0])
            sigma += net.masses[v] * np.outer(vel, vel)
    sigma /= net.box.area
    kf = fmag[kept]
    total = np.linalg.norm(net_force, axis=1)[nonr]
    z_nr = 2.0 * kept.sum() / n_nr if n_nr else math.nan
    n_m = mob.sum() / n_nr if n_nr else math.nan
    n_bonds = game.n_edges
    n_floppy = game.n_floppy_modes if n_nr else 0
    row = dict(
        n_particles=n, n_contacts=int(counted.sum()), n_rattlers=n - n_nr, n_nonrattlers=n_nr,
        Z=2.0 * counted.sum() / n if n else 0.0, Z_NR=z_nr, n_m=n_m, Z_mu=z_nr - n_m, k=k, l=l,
        n_bonds=n_bonds, n_independent=game.n_independent, n_redundant=game.n_redundant,
        n_stressed=game.n_stressed,
        redundant_fraction=game.n_redundant / n_bonds if n_bonds else math.nan,
        n_floppy=n_floppy, floppy_per_particle=n_floppy / n_nr if n_nr else math.nan,
        n_clusters=game.n_clusters, largest_cluster_size=size,
        largest_cluster_fraction=size / n if n else 0.0,
        largest_cluster_fraction_nr=size / n_nr if n_nr else math.nan,
        spans_x=sx, spans_y=sy, percolating=both, P_inf=size / n if both else 0.0,
        P_inf_nr=(size / n_nr if both else 0.0) if n_nr else math.nan,
        sxx=sigma[0, 0], sxy=sigma[0, 1], syx=sigma[1, 0], syy=sigma[1, 1],
        pressure=0.5 * (sigma[0, 0] + sigma[1, 1]), shear_stress=-sigma[0, 1],
        mean_contact_force=kf.mean() if kf.size else math.nan,
        mean_total_force=total.mean() if total.size else math.nan,
        finite_force_fraction=(kf >= 1e-7).mean() if kf.size else math.nan,
    )
    arrays = dict(rattler=rattler, counted=counted, kept=kept, mobilized=mob,
                  vertex_cluster=vertex_cluster, largest_cluster=largest)
    return row, arrays
