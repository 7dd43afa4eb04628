"""The "pseudo-frictional" analysis of frictionless frames (SI section VII, Fig. 6 c-d).

SI Fig. 6 (c) and (d) show redundant bonds and floppy modes of the procedure of its ref. [9]
(Vinutha & Sastry, PRE 99, 012123 (2019), after Vinutha & Sastry, Nat. Phys. 12, 578 (2016)):
configurations sheared quasi-statically *without* friction, below the frictionless jamming
density, are analysed *as if* their contacts were frictional. The SI's point is that this
procedure misses the signature of jamming that the real frictional and frictionless analyses
show (no redundant bonds before jamming, no floppy modes after it once rattlers are removed).

What is taken from the papers and what is assumed here (docs/guide/pseudo-frictional.md says
the same):

- **Input**: force-free frames of a frictionless quasi-static run (pressure P < 1e-7,
  :data:`FORCE_FREE_PRESSURE`). A frame with finite forces is a jammed frictionless packing,
  not an input of the procedure: its row keeps P and the stress but has NaN graph columns
  (``pseudo_force_free = False``).
- **Contacts by gap** (``contact_gap = delta``): every pair with surface gap
  ``h_ij = |r_ij| - (R_i + R_j) < delta sigma`` (sigma the small diameter) in the sheared box,
  from the stored positions (:meth:`jamflow.io.network.ContactNetwork.with_gap_contacts`). A
  force-free frame's own contact list holds only the overlaps left where the quench stopped,
  which measure the relaxation, not the structure. Without ``contact_gap`` the frame's
  listed contacts are used (``params.contacts``), as before.
- Infinite friction (``pseudo_mu = inf``, Fig. 6c): every contact is a sticking frictional
  contact, a double edge (normal + tangential constraint) in the (3, 2) pebble game; rattlers
  follow the frictional rule in the limit mu -> inf: fewer than two contacts, recursively (two
  contacts at any angle can balance with unbounded friction). Nothing is mobilized, so
  Z_mu = Z_NR.
- Finite friction (``pseudo_mu = 1``, Fig. 6d): rattlers follow the SI's rule for that mu
  (fewer than two contacts, or two at an angle below pi - 2 atan mu). Which contacts are
  mobilized needs frictional forces the frictionless run never had; one declared force
  solution decides (``rule``, an *assumption*):

  - ``least_friction`` (default): the vertex of the Coulomb linear program that minimises the
    total friction ``sum |f_t|`` over the balanced networks with ``f_n >= 0``,
    ``|f_t| <= mu f_n`` and mean ``f_n`` = 1 (a basic solution). Friction is used only where the
    geometry needs it; the contacts whose Coulomb constraint is active there
    (``|f_t| = mu f_n > 0``) are mobilized.
  - ``forced``: a contact is mobilized when **every** balanced network loads it to the Coulomb
    limit (one support LP, :func:`forced_forces`). With generic geometry no contact is forced,
    so this rule gives n_m = 0 in practice.

  Mobilized contacts are single edges, the others double edges, and the (3, 2) game follows.
- A contact that carries no force in the solution (``pseudo_n_forceless`` of them) stays a
  sticking double edge and counts in Z: it is a geometric contact, and its force says nothing
  about sliding (as zero-force contacts in the standard analysis without
  ``weak_as_sliding``). When no nonzero balanced network exists (``pseudo_balanced = False``:
  friction mu cannot stabilise the frame), nothing is mobilized, and panel (d) differs from
  (c) only by its rattler rule.

Extra columns of a pseudo-frictional row: ``analysis_mode = "pseudo_frictional"``,
``pseudo_mu`` (inf or the finite mu), ``pseudo_rule``, ``contact_gap`` (delta, NaN for the
listed contacts), ``pseudo_force_free``, ``pseudo_balanced``, ``pseudo_n_forceless`` and
``pseudo_residual`` (largest force/torque imbalance of the solved network, in units of its
mean normal force: a check on the solver).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import numpy as np

from jamflow.analysis.frame import (
    ROW_COLUMNS,
    AnalysisParams,
    FrameAnalysis,
    FrameResult,
    analyze_frame,
)
from jamflow.analysis.rattlers import find_rattlers
from jamflow.analysis.stress import pressure, stress_tensor
from jamflow.io.network import FINITE_FORCE, ContactNetwork

PSEUDO_MODE = "pseudo_frictional"
STANDARD_MODE = "standard"

#: The force solutions that decide which contacts are mobilized (module docstring).
PSEUDO_RULES = ("least_friction", "forced")
DEFAULT_PSEUDO_RULE = "least_friction"

#: A frame is an input of the pseudo-frictional procedure only when it is force-free: its
#: pressure below the SI's finite-force threshold (SI section VI).
FORCE_FREE_PRESSURE = FINITE_FORCE

#: Mobilization threshold of the pseudo-frictional game: the solved forces of a mobilized
#: contact sit exactly on the Coulomb limit, every other loaded contact at least
#: CAP_TOLERANCE (relative) below it, so any epsilon between reads them alike.
PSEUDO_EPSILON = 1e-12
#: Relative slack of the Coulomb constraint under which the least-friction vertex has it
#: active (mobilized).
CAP_TOLERANCE = 1e-9
#: Force (the mean normal force is 1) below which a component of the least-friction vertex
#: is zero: rounding of the simplex, far below any load it computes.
LOAD_TOLERANCE = 1e-12

#: ``AnalysisParams`` and the rattler rule take a finite mu; the largest float stands in for
#: mu = inf: theta_min = pi - 2 atan(mu) is exactly 0 and no finite force ratio exceeds it.
MU_INFINITE_STANDIN = sys.float_info.max

#: Columns that describe the real frame (stress and force statistics) rather than the
#: pseudo-frictional graph; they are taken from the frame's own (frictionless) forces.
PHYSICAL_COLUMNS = (
    "sxx", "sxy", "syx", "syy", "pressure", "shear_stress", "mean_contact_force",
    "mean_total_force", "finite_force_fraction",
)


def parse_pseudo_mu(value) -> float:
    """``"inf"``, ``inf`` or a number > 0 -> float; anything else is a ValueError naming it.

    Parameters
    ----------
    value : str or float
        ``"inf"``, ``inf`` or a number > 0.

    Returns
    -------
    float
        The pseudo-frictional friction coefficient (``inf`` allowed).

    Raises
    ------
    ValueError
        If ``value`` is anything else.
    """
    try:
        mu = float(value)
    except (TypeError, ValueError):
        mu = math.nan
    if not mu > 0:  # also NaN
        raise ValueError(f"pseudo-frictional mu must be 'inf' or a number > 0, got {value!r}")
    return mu


def check_pseudo_rule(rule: str) -> str:
    """Validate a pseudo-frictional force rule.

    Parameters
    ----------
    rule : str
        ``"least_friction"`` or ``"forced"``.

    Returns
    -------
    str
        ``rule`` unchanged.

    Raises
    ------
    ValueError
        If ``rule`` is neither.
    """
    if rule not in PSEUDO_RULES:
        raise ValueError(f"pseudo-frictional rule must be one of {PSEUDO_RULES}, got {rule!r}")
    return rule


def parse_contact_gap(value) -> float | None:
    """``None`` (the frame's listed contacts) or a gap delta > 0 in units of sigma.

    Parameters
    ----------
    value : float, str or None
        The gap delta (units of the small diameter σ), or None.

    Returns
    -------
    float or None
        delta as a float, or None.

    Raises
    ------
    ValueError
        If ``value`` is not a number > 0.
    """
    if value is None:
        return None
    try:
        delta = float(value)
    except (TypeError, ValueError):
        delta = math.nan
    if not (delta > 0 and math.isfinite(delta)):
        raise ValueError(f"contact gap must be a number > 0 (units of the small diameter), "
                         f"got {value!r}")
    return delta


@dataclass(frozen=True)
class PseudoForces:
    """A force network for the kept contacts of a frictionless frame, with friction mu.

    K is the number of kept contacts (``np.flatnonzero(kept)`` order).

    Attributes
    ----------
    fn : (K,) float
        Normal force (>= 0), scaled so that its mean is 1 when ``balanced``.
    ft : (K,) float
        Tangential force on particle ``i`` along ``t = (-n_y, n_x)``, ``|ft| <= mu fn``.
    can_bear : (K,) bool
        The solution puts a nonzero force on the contact (rule ``forced``: some balanced
        network does).
    mobilized : (K,) bool
        ``|ft| = mu fn > 0`` in the solution (rule ``forced``: in every balanced network);
        never for mu = inf.
    balanced : bool
        A nonzero balanced network exists.
    residual : float
        max ``|net force|`` or ``|net torque / radius|`` over particles of (fn, ft), relative to the
        mean normal force (0 when not balanced).
    """

    fn: np.ndarray
    ft: np.ndarray
    can_bear: np.ndarray
    mobilized: np.ndarray
    balanced: bool
    residual: float


def balance_matrix(network: ContactNetwork, kept: np.ndarray):
    """Equilibrium matrix of the kept contacts, sparse (3N, 2K).

    Row ``3p, 3p+1`` is the x, y net force on particle p, row ``3p+2`` its net torque divided
    by its radius; column ``k`` is the normal force ``fn`` of the k-th kept contact, column
    ``K + k`` its tangential force ``ft`` (network conventions: the force on ``i`` is
    ``-fn n + ft t``, on ``j`` the opposite; the torque of ``ft`` about either centre is
    ``+r ft``, so torque balance of a disk is ``sum ft = 0`` over its contacts).

    Parameters
    ----------
    network : ContactNetwork
        The frame (N particles).
    kept : (C,) bool
        The contacts that carry forces (K of them).

    Returns
    -------
    scipy.sparse.csr_matrix
        The (3N, 2K) matrix.
    """
    from scipy.sparse import coo_matrix

    idx = np.flatnonzero(kept)
    nk = idx.size
    ci = network.i[idx]
    cj = network.j[idx]
    n = network.normal[idx]
    t = np.stack([-n[:, 1], n[:, 0]], axis=1)
    col_n = np.arange(nk)
    col_t = nk + col_n
    rows = np.concatenate([
        3 * ci, 3 * ci + 1, 3 * cj, 3 * cj + 1,  # normal force on i, j
        3 * ci, 3 * ci + 1, 3 * cj, 3 * cj + 1, 3 * ci + 2, 3 * cj + 2,  # tangential, torque
    ])
    cols = np.concatenate([col_n] * 4 + [col_t] * 6)
    vals = np.concatenate([
        -n[:, 0], -n[:, 1], n[:, 0], n[:, 1],
        t[:, 0], t[:, 1], -t[:, 0], -t[:, 1], np.ones(nk), np.ones(nk),
    ])
    return coo_matrix((vals, (rows, cols)), shape=(3 * network.n_particles, 2 * nk)).tocsr()


def solve_pseudo_forces(network: ContactNetwork, kept: np.ndarray, mu: float,
                        rule: str = DEFAULT_PSEUDO_RULE) -> PseudoForces:
    """The force solution of ``rule`` on the kept contacts (``least_friction`` or
    ``forced``; module docstring).

    Parameters
    ----------
    network : ContactNetwork
        The frame.
    kept : (C,) bool
        The contacts that may carry force (K of them).
    mu : float
        Pseudo-frictional friction coefficient, ``inf`` or > 0.
    rule : {"least_friction", "forced"}
        The force solution.

    Returns
    -------
    PseudoForces
        The forces and flags of the kept contacts.

    Raises
    ------
    RuntimeError
        If the linear program fails.
    """
    if check_pseudo_rule(rule) == "forced":
        return forced_forces(network, kept, mu)
    return least_friction_forces(network, kept, mu)


def _kept_system(network, kept, mu):
    """The parsed ``mu``, the number of kept contacts and their balance matrix (None when no
    contact is kept): the common start of the force solutions."""
    mu = parse_pseudo_mu(mu)
    kept = np.asarray(kept, dtype=bool)
    nk = int(kept.sum())
    return mu, nk, (balance_matrix(network, kept) if nk else None)


def _no_forces(nk: int) -> PseudoForces:
    z = np.zeros(nk)
    return PseudoForces(z, z.copy(), z.astype(bool), z.astype(bool), False, 0.0)


def _normalised(a_mat, fn, ft, can_bear, mobilized) -> PseudoForces:
    """Scale a solution to mean normal force 1 and measure its imbalance."""
    scale = fn.mean()
    fn, ft = fn / scale, ft / scale
    residual = float(np.abs(a_mat @ np.concatenate([fn, ft])).max())
    return PseudoForces(fn, ft, can_bear, mobilized, True, residual)


def least_friction_forces(network: ContactNetwork, kept: np.ndarray, mu: float
                          ) -> PseudoForces:
    """The balanced network with the least total friction, a vertex of the Coulomb LP.

    Variables ``fn >= 0`` and ``ft = p - q`` with ``p, q >= 0`` per kept contact (K of them);
    force and torque balance on every particle (:func:`balance_matrix`), ``sum fn = K``, and
    for finite mu ``p + q <= mu fn``; minimise ``sum (p + q) = sum |ft|``. HiGHS returns a
    basic optimal solution (``VERTEX_ATTEMPTS``), a vertex of this polytope: few loaded
    contacts (at most as many variables as the constraints have rank are nonzero), each either
    sticking (``|ft| < mu fn``) or on its Coulomb limit.
    For mu = inf there is no Coulomb constraint (``fn >= 0``, ``ft`` free, the closure of
    the mu -> inf cones): nothing is mobilized, and the solution only says whether a balanced
    network exists and which contacts it loads.
    Contacts whose Coulomb constraint has relative slack below :data:`CAP_TOLERANCE` are
    mobilized, and their ``ft`` is set to exactly ``+-mu fn``. Infeasible (no nonzero
    balanced network): ``balanced = False`` and no force anywhere.

    Parameters
    ----------
    network : ContactNetwork
        The frame.
    kept : (C,) bool
        The contacts that may carry force (K of them).
    mu : float
        Friction coefficient, ``inf`` or > 0.

    Returns
    -------
    PseudoForces
        The least-friction balanced network (or no forces if none is balanced).

    Raises
    ------
    RuntimeError
        If the LP of a balanced frame fails.
    """
    from scipy.sparse import csr_matrix, eye, hstack, vstack

    mu, nk, a_mat = _kept_system(network, kept, mu)
    if nk == 0:
        return _no_forces(0)
    # feasibility first, in the cone-edge form that HiGHS decides reliably; the vertex LP below
    # is then only ever solved on a feasible polytope
    if not _balanced_network_exists(*_cone_edges(a_mat, nk, mu)):
        return _no_forces(nk)
    a_n, a_t = a_mat[:, :nk], a_mat[:, nk:]
    norm_row = csr_matrix(np.concatenate([np.ones(nk), np.zeros(2 * nk)])[None, :])
    a_eq = vstack([hstack([a_n, a_t, -a_t]), norm_row]).tocsr()
    b_eq = np.zeros(a_eq.shape[0])
    b_eq[-1] = nk
    cost = np.concatenate([np.zeros(nk), np.ones(2 * nk)])
    problem = dict(A_eq=a_eq, b_eq=b_eq, bounds=[(0.0, None)] * (3 * nk))
    if math.isfinite(mu):
        ident = eye(nk, format="csr")
        problem.update(A_ub=hstack([-mu * ident, ident, ident]).tocsr(), b_ub=np.zeros(nk))
    res = _linprog(cost, VERTEX_ATTEMPTS, **problem)
    if res.status != 0:
        raise RuntimeError("pseudo-frictional force network: the least-friction LP of a "
                           f"balanced frame failed ({res.message})")
    fn, p, q = res.x[:nk], res.x[nk:2 * nk], res.x[2 * nk:]
    ft = p - q
    # rounding of the simplex: a load far below the mean of 1 is none
    fn = np.where(fn > LOAD_TOLERANCE, fn, 0.0)
    ft = np.where(np.abs(ft) > LOAD_TOLERANCE, ft, 0.0)
    if math.isfinite(mu):
        # the Coulomb bound again after the rounding: a contact whose normal load rounded
        # to none carries no friction either (else |ft|/fn = inf reads as mobilized)
        ft = np.clip(ft, -mu * fn, mu * fn)
    can_bear = (fn > 0) | (ft != 0)
    if math.isfinite(mu):
        slack = mu * fn - np.abs(ft)
        mobilized = (fn > 0) & (slack <= CAP_TOLERANCE * mu * fn)
        ft = np.where(mobilized, np.sign(ft) * mu * fn, ft)
    else:
        mobilized = np.zeros(nk, dtype=bool)
    return _normalised(a_mat, fn, ft, can_bear, mobilized)


def _cone_edges(a_mat, nk: int, mu: float):
    """The balance equations on the edges of the Coulomb cones: columns ``(cone, free)``.

    For finite mu each contact force is ``f = a (-n + mu t) + b (-n - mu t)`` with
    ``a, b >= 0`` (so ``fn = a + b``, ``ft = mu (a - b)``): ``cone`` is (3N, 2K) and ``free``
    None. For mu = inf ``cone`` holds the ``fn >= 0`` columns and ``free`` the ``ft`` ones.
    """
    from scipy.sparse import hstack

    a_n, a_t = a_mat[:, :nk], a_mat[:, nk:]
    if math.isinf(mu):
        return a_n.tocsr(), a_t.tocsr()
    return hstack([a_n + mu * a_t, a_n - mu * a_t]).tocsr(), None


def _balanced_network_exists(cone, free=None) -> bool:
    """Whether a nonzero ``x >= 0`` (with ``y`` free) has ``cone x + free y = 0``: one
    feasibility LP (``sum x = len(x)``), which the interior point proves infeasible fast and
    reliably in this form."""
    from scipy.sparse import csr_matrix, hstack, vstack

    nv = cone.shape[1]
    n_free = 0 if free is None else free.shape[1]
    cone_free = hstack([cone] + ([free] if free is not None else [])).tocsr()
    norm_row = csr_matrix(np.concatenate([np.ones(nv), np.zeros(n_free)])[None, :])
    rhs = np.zeros(cone_free.shape[0] + 1)
    rhs[-1] = nv
    res = _linprog(np.zeros(nv + n_free), A_eq=vstack([cone_free, norm_row]).tocsr(), b_eq=rhs,
                   bounds=[(0.0, None)] * nv + [(None, None)] * n_free)
    return res.status == 0


def forced_forces(network: ContactNetwork, kept: np.ndarray, mu: float) -> PseudoForces:
    """Which kept contacts must be mobilized (or can bear force) in a balanced network.

    The balanced force networks with friction mu form a polyhedral cone; each contact force is
    written on the edges of its Coulomb cone (``_cone_edges``). One linear program,
    ``max sum_v min(x_v, 1)`` over the cone (x = the sign-constrained variables), returns a
    point where every variable that is positive somewhere in the cone is >= 1 and every other
    is 0: sums of scaled cone points stay in the cone, so the optimum is the number of such
    variables. A contact is mobilized when exactly one of its a, b can be positive, and can
    bear force when either can. A feasibility LP (``_balanced_network_exists``) goes
    first. scipy's HiGHS solves both (numpy has no LP
    solver; the LPs of this module are the one place jamflow needs scipy).

    Parameters
    ----------
    network : ContactNetwork
        The frame.
    kept : (C,) bool
        The contacts that may carry force (K of them).
    mu : float
        Friction coefficient, ``inf`` or > 0.

    Returns
    -------
    PseudoForces
        A balanced network in the relative interior of the cone, its ``mobilized`` the contacts
        mobilized in every balanced network.

    Raises
    ------
    RuntimeError
        If the LP fails.
    """
    from scipy.sparse import hstack

    mu, nk, a_mat = _kept_system(network, kept, mu)
    if nk == 0:
        return _no_forces(0)
    cone, free = _cone_edges(a_mat, nk, mu)
    nv = cone.shape[1]
    n_free = 0 if free is None else free.shape[1]
    cone_free = hstack([cone] + ([free] if free is not None else [])).tocsr()
    bounds_x = [(0.0, None)] * nv + [(None, None)] * n_free
    # 1. is there a nonzero balanced network at all? (it settles the unbalanced case, where the
    #    support LP below would have to prove its optimum is 0)
    if not _balanced_network_exists(cone, free):
        return _no_forces(nk)
    # 2. the support: x = tau + s with 0 <= tau <= 1, s >= 0; maximise sum(tau)
    a_eq = hstack([cone, cone_free]).tocsr()
    c = np.concatenate([-np.ones(nv), np.zeros(nv + n_free)])
    res = _linprog(c, A_eq=a_eq, b_eq=np.zeros(a_eq.shape[0]),
                   bounds=[(0.0, 1.0)] * nv + bounds_x)
    if res.status != 0:
        raise RuntimeError(f"pseudo-frictional force network: the LP failed ({res.message})")
    tau = res.x[:nv]
    x = tau + res.x[nv:2 * nv]
    positive = tau > 0.5
    x = np.where(positive, x, 0.0)  # exactly zero where the cone forces zero
    if math.isinf(mu):
        fn, ft = x, res.x[2 * nv:]
        can_bear = positive
        mobilized = np.zeros(nk, dtype=bool)
    else:
        a, b = x[:nk], x[nk:]
        fn, ft = a + b, mu * (a - b)
        can_bear = positive[:nk] | positive[nk:]
        mobilized = positive[:nk] ^ positive[nk:]
    ft = np.where(can_bear, ft, 0.0)
    if not can_bear.any():
        return _no_forces(nk)
    return _normalised(a_mat, fn, ft, can_bear, mobilized)


#: HiGHS attempts (method, options) passed through scipy, in order, until one gives an
#: optimum or a proof of infeasibility. The support LPs of the ``forced`` rule take the
#: interior point without crossover first (fast on these degenerate cones; any optimal point
#: will do, tau is 0 or 1 on all of them). The least-friction LP needs a vertex: the interior
#: point with its crossover to a basis (fast, and it proves infeasibility where the dual
#: simplex often stops on numerical trouble), then the dual simplex. HiGHS's presolve
#: sometimes ends these degenerate problems with status "unknown"; the same method without
#: presolve then decides them.
SUPPORT_ATTEMPTS = (("highs-ipm", {"run_crossover": "off"}),
                    ("highs-ipm", {"run_crossover": "off", "presolve": False}),
                    ("highs-ds", {}), ("highs-ds", {"presolve": False}))
VERTEX_ATTEMPTS = (("highs-ipm", {"run_crossover": "on"}),
                   ("highs-ipm", {"run_crossover": "on", "presolve": False}),
                   ("highs-ds", {}), ("highs-ds", {"presolve": False}))


def _linprog(c, attempts=SUPPORT_ATTEMPTS, **problem):
    """scipy's HiGHS with the first of ``attempts`` that gives an optimum (status 0) or a
    proof of infeasibility (2)."""
    import warnings

    from scipy.optimize import OptimizeWarning, linprog

    for method, options in attempts:
        with warnings.catch_warnings():  # scipy warns that it passes run_crossover verbatim
            warnings.filterwarnings("ignore", "Unrecognized options", OptimizeWarning)
            res = linprog(c, method=method, options=options, **problem)
        if res.status in (0, 2):
            return res
    raise RuntimeError(f"pseudo-frictional force network: the LP failed ({res.message})")


def _subnetwork(network: ContactNetwork, contacts: np.ndarray, fn=None, ft=None):
    """The network restricted to ``contacts`` (bool (C,)), with their forces or others."""
    idx = np.flatnonzero(contacts)
    return ContactNetwork.from_arrays(
        network.positions, network.radii, network.box, network.i[idx], network.j[idx],
        network.fn[idx] if fn is None else fn, network.ft[idx] if ft is None else ft,
        branch=network.branch[idx], shift=network.shift[idx], masses=network.masses,
        velocities=network.velocities, meta=network.meta,
    )


@dataclass(frozen=True, eq=False)
class PseudoFrictionalResult:
    """One pseudo-frictional frame.

    Attributes
    ----------
    row : dict
        The table row.
    network : ContactNetwork or None
        The frame's contacts of the procedure (C' of them: the pairs within the gap, or the
        counted listed contacts), with the frame's own forces; the contact indices of
        ``frame`` and ``forces`` refer to it. None for a frame that is not force-free.
    frame : FrameResult or None
        The standard per-frame result of the pseudo-frictional graph ((C',) masks).
    forces : PseudoForces or None
        The solved force network on ``network``'s kept contacts (``frame.kept``).
    """

    row: dict
    network: ContactNetwork | None
    frame: FrameResult | None
    forces: PseudoForces | None


def _stress_columns(network: ContactNetwork) -> dict:
    """The stress columns of a row (as :func:`jamflow.analysis.frame.analyze_frame` writes them)."""
    sigma = stress_tensor(network)
    return dict(sxx=float(sigma[0, 0]), sxy=float(sigma[0, 1]), syx=float(sigma[1, 0]),
                syy=float(sigma[1, 1]), pressure=pressure(sigma), shear_stress=-float(sigma[0, 1]))


def pseudo_contacts(network: ContactNetwork, params: AnalysisParams,
                    contact_gap: float | None) -> tuple[ContactNetwork, str]:
    """The contacts the procedure analyses and the criterion that counts all of them: the
    pairs within ``contact_gap`` sigma ("gap"), or the listed contacts that
    ``params.contacts`` counts.

    Parameters
    ----------
    network : ContactNetwork
        The frame.
    params : AnalysisParams
        Its ``contacts`` criterion applies without a gap.
    contact_gap : float or None
        Gap delta (units of the small diameter σ), or None for the listed contacts.

    Returns
    -------
    network : ContactNetwork
        The contacts to analyse.
    criterion : str
        The contact criterion that counts all of them (``"gap"`` or ``params.contacts``).
    """
    if contact_gap is not None:
        return network.with_gap_contacts(contact_gap * network.small_diameter), "gap"
    return _subnetwork(network, network.contact_mask(params.contacts)), params.contacts


def analyze_pseudo_frictional(
    network: ContactNetwork, pseudo_mu: float, params: AnalysisParams | None = None,
    contact_gap: float | None = None, rule: str = DEFAULT_PSEUDO_RULE,
) -> PseudoFrictionalResult:
    """Analyse a frictionless frame as frictional with friction ``pseudo_mu`` (inf or > 0).

    ``contact_gap`` (delta, units of the small diameter) takes every pair with gap below
    ``delta sigma`` as a contact; None takes the frame's listed contacts that
    ``params.contacts`` counts. ``rule`` is the force solution that decides mobilization
    (:data:`PSEUDO_RULES`). ``params`` supplies that contact criterion and an explicit (k, l);
    the rest is set by the procedure (module docstring): (3, 2) unless (k, l) is given, no
    ``weak_as_sliding``. Returns the same row as :func:`jamflow.analysis.frame.analyze_frame` plus
    the pseudo-frictional columns; the stress and force columns (:data:`PHYSICAL_COLUMNS`) are
    those of the frame's own forces. A frame with P >= :data:`FORCE_FREE_PRESSURE` is not
    analysed: its row has the stress columns and NaN elsewhere.

    Parameters
    ----------
    network : ContactNetwork
        A frictionless frame.
    pseudo_mu : float
        Pseudo-frictional friction coefficient, ``inf`` or > 0.
    params : AnalysisParams, optional
        The contact criterion and an explicit (k, l); default frictionless settings.
    contact_gap : float, optional
        Gap delta (units of the small diameter σ); None: the listed contacts.
    rule : {"least_friction", "forced"}
        The force solution that decides mobilization.

    Returns
    -------
    PseudoFrictionalResult
        The row and, for a force-free frame, the network, the frame result and the forces.

    Raises
    ------
    ValueError
        If ``pseudo_mu``, ``contact_gap`` or ``rule`` is invalid.
    RuntimeError
        If the force solution and the threshold disagree on the mobilized contacts, or an LP
        fails.
    """
    pseudo_mu = parse_pseudo_mu(pseudo_mu)
    contact_gap = parse_contact_gap(contact_gap)
    rule = check_pseudo_rule(rule)
    base = params if params is not None else AnalysisParams(mu=0.0)
    ident = dict(analysis_mode=PSEUDO_MODE, pseudo_mu=pseudo_mu, pseudo_rule=rule,
                 contact_gap=math.nan if contact_gap is None else contact_gap)
    stress = _stress_columns(network)
    if not stress["pressure"] < FORCE_FREE_PRESSURE:
        row = {name: math.nan for name in ROW_COLUMNS}
        row.update(n_particles=network.n_particles, **stress)
        row.update(ident, pseudo_force_free=False, pseudo_balanced=False,
                   pseudo_n_forceless=math.nan, pseudo_residual=math.nan)
        return PseudoFrictionalResult(row=row, network=None, frame=None, forces=None)
    frame, counted_by = pseudo_contacts(network, base, contact_gap)
    rule_mu = MU_INFINITE_STANDIN if math.isinf(pseudo_mu) else pseudo_mu
    _, kept = find_rattlers(frame, rule_mu, frame.contact_mask(counted_by))
    forces = solve_pseudo_forces(frame, kept, pseudo_mu, rule)
    k, l = (base.k, base.l) if base.k is not None else (3, 2)
    game_params = AnalysisParams(mu=rule_mu, epsilon=PSEUDO_EPSILON, contacts=counted_by,
                                 k=k, l=l)
    every = np.ones(frame.n_contacts, dtype=bool)
    # the frame's own frictionless forces with ft = 0: nothing mobilized, every kept contact a
    # double edge -- the whole analysis for mu = inf, the physical columns for finite mu
    own = analyze_frame(_subnetwork(frame, every, ft=np.zeros((frame.n_contacts, 2))),
                        game_params)
    row = dict(own.row)
    result = own
    if not math.isinf(pseudo_mu):
        # the solved forces put mobilized contacts exactly on the Coulomb limit (and the
        # others at least CAP_TOLERANCE below it), so the standard threshold
        # |ft|/fn > mu - PSEUDO_EPSILON picks them as single edges
        fn = np.zeros(frame.n_contacts)
        ft = np.zeros(frame.n_contacts)
        fn[kept] = forces.fn
        ft[kept] = forces.ft
        result = analyze_frame(_subnetwork(frame, every, fn=fn, ft=ft), game_params)
        if int(result.mobilized.sum()) != int(forces.mobilized.sum()):
            raise RuntimeError("pseudo-frictional analysis: the mobilized contacts of the "
                               "force solution and of the threshold disagree")
        row = dict(result.row)
        row.update({name: own.row[name] for name in PHYSICAL_COLUMNS})
    row.update(ident, pseudo_force_free=True, pseudo_balanced=forces.balanced,
               pseudo_n_forceless=int((~forces.can_bear).sum()),
               pseudo_residual=forces.residual)
    return PseudoFrictionalResult(row=row, network=frame, frame=result, forces=forces)


class PseudoFrictionalAnalysis(FrameAnalysis):
    """:class:`jamflow.analysis.frame.FrameAnalysis` whose rows are pseudo-frictional ones.

    Parameters
    ----------
    params : AnalysisParams
        The contact criterion and an explicit (k, l).
    pseudo_mu : float
        Pseudo-frictional friction coefficient, ``inf`` or > 0.
    progress : bool
        Show a tqdm progress bar.
    total : int, optional
        Number of frames, for the progress bar.
    contact_gap : float, optional
        Gap delta (units of the small diameter σ); None: the listed contacts.
    rule : {"least_friction", "forced"}
        The force solution that decides mobilization.

    Raises
    ------
    ValueError
        If ``pseudo_mu``, ``contact_gap`` or ``rule`` is invalid.
    """

    def __init__(self, params: AnalysisParams, pseudo_mu: float, progress: bool = False,
                 total: int | None = None, contact_gap: float | None = None,
                 rule: str = DEFAULT_PSEUDO_RULE):
        super().__init__(params, progress=progress, total=total)
        self.pseudo_mu = parse_pseudo_mu(pseudo_mu)
        self.contact_gap = parse_contact_gap(contact_gap)
        self.rule = check_pseudo_rule(rule)

    def single_frame(self, meta: dict, network: ContactNetwork) -> dict:
        row = dict(meta)
        row.update(analyze_pseudo_frictional(network, self.pseudo_mu, self.params,
                                             self.contact_gap, self.rule).row)
        return row
