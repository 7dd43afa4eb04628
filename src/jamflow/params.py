"""Parameter sets of the DEM model: the rows of the SI's Table I, plus the knobs of each protocol.

Units (SI section I): length = small-disk diameter sigma_1 = 1, energy = k_n sigma^2 / 2, and
masses follow from the areal density ``rho``: a disk of radius r has mass ``rho * pi * r**2``
and moment of inertia ``m r**2 / 2``.

Interpretation choices (documented, and recorded in every run file):

* ``delta_gamma`` is Table I's strain step. For the quasi-static protocol it is the strain step
  between two relaxed frames; for the finite-rate sets it is the strain interval between frames.
* ``eta_t`` is stored explicitly (Table I writes ``eta_n / 2``); LAMMPS receives the ratio
  ``eta_t / eta_n`` as the ``x_gamma,t`` of ``tangential linear_history``.
* ``eta`` is the global damping of eqs. (7)-(8). Table I writes it in units of the mass ``m``
  (``m/0.35``, ``10 m``, ``0.1 m``); we store the number in front of ``m`` (1/0.35, 10, 0.1).
  With ``eta_mass_scaled = False`` (the default, the SI's literal reading) ``m`` is the mass
  unit, so every particle feels ``-eta * v_i`` and torque ``-eta * omega_i`` (lengths in units
  of sigma): one constant for all. With ``True`` it is each particle's own mass,
  ``-eta * m_i * v_i`` and ``-eta * m_i * omega_i``: the same damping *rate* for both species.
  ``benchmarks/damping_conventions.py`` measures the difference (small: n_m within 0.015).
* ``damping = "affine"`` (default) damps the velocity relative to the affine streaming profile
  ``v_x = gamma_dot * (y - ylo)`` of the sheared box (a base that deforms with the shear);
  ``"absolute"`` damps the absolute velocity (LAMMPS ``fix viscous``), which under Lees-Edwards
  shear holds the bulk back.
* ``rot_damping = "affine"`` (default) damps the spin relative to the vorticity
  ``-gamma_dot / 2`` of that affine flow, by the same reasoning: a base that deforms with the
  shear rotates locally at ``-gamma_dot / 2``. ``"absolute"`` damps it against zero (``fix
  viscous/sphere``), which in set III holds the mean spin at ~15 % of ``-gamma_dot / 2``. A box at
  rest (quasi-static relaxation) has no flow, so both are the same there.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from jamflow import relaxers

#: Largest dt * omega_max allowed, omega_max an upper bound on the fastest linear mode of a
#: packing's contact springs: velocity Verlet is unstable at dt * omega = 2, so a margin of at
#: least 2. On relaxed frames the real fastest mode is 0.63-0.67 of the bound
#: (``benchmarks/dt_bound.py``): dt * omega_real <= 0.67, a margin of 3 in practice.
DT_OMEGA_CONTACT = 1.0
#: Largest dt * (damping rate) allowed, for every contact and global damping rate: one explicit
#: step multiplies a damped velocity by 1 - dt * rate, so at most 1 it never reverses (it is
#: unstable at 2), a margin of 2 on an upper bound of the rate, as for the contact modes
DAMPING_DT_PRODUCT = 1.0
#: 1/m + R^2/I of a disk for the tangential contact mode, in units of 1/m (I = m R^2 / 2): a
#: tangential spring stretches with the centres' motion and with both spins
DISK_TANGENTIAL_INVERSE_MASS = 3.0

#: Table I's MD time step (every row)
TABLE_I_DT = 0.002
#: the packing fraction of hexagonal close packing, the densest of equal disks in 2D,
#: pi / (2 sqrt 3) = 0.9069: a set's phi must lie below it
PHI_HEXAGONAL = math.pi / (2 * math.sqrt(3))
#: The preparation's time step by default: Table I's dt
PREP_DT = TABLE_I_DT

#: Relaxers of a quasi-static strain step (field ``relax``): the registry's names
RELAX_METHODS = relaxers.names()
#: ``relax_dt = 0`` relaxes each phase at this fraction of its stability bound (quench: 0.094
#: for sets I and II, 0.133 for IV, 0.163 for F0; damped dynamics 0.0126, 0.133, 0.0155)
RELAX_DT_FRACTION = relaxers.RELAX_DT_FRACTION
#: dt * (damping rate) of damped relaxation's default time step (``relax_dt = 0``)
DAMPED_RELAX_DT_PRODUCT = relaxers.DAMPED_RELAX_DT_PRODUCT
#: A frame is balanced when max|F| and max|T| are below ``qs_tol`` and also below this
#: fraction of its mean normal contact force (torques: of that force times the small radius),
#: or when every contact force is below ``qs_tol`` (:mod:`jamflow.io.forcebalance`)
QS_TOL_REL = 0.01


@dataclass(frozen=True)
class ParameterSet:
    """One parameter set. The first twelve fields are Table I's columns.

    Lengths in units of the small diameter σ, energies ε, masses m, time τ (LAMMPS lj units).

    Attributes
    ----------
    name : str
        The set's name (``"I"`` .. ``"IV"``, or a user's).
    k_n : float
        Normal spring constant (ε/σ²).
    k_t : float
        Tangential spring constant (ε/σ²).
    delta_gamma : float
        Strain step of quasi-static shear (the default frame interval).
    eta_n : float
        Normal contact damping (1/τ).
    eta_t : float
        Tangential contact damping (1/τ).
    mu : float
        Friction coefficient.
    eta : float
        Global damping of eqs. (7)-(8) (module docstring).
    dt : float
        MD time step of the shear (τ).
    rho : float
        Mass density (m/σ²).
    diameter_ratio : float
        Large over small diameter.
    phi : float
        Packing fraction.
    N : int
        Number of disks, even (half small, half large).
    eta_mass_scaled : bool
        Global damping ``-eta m_i v_i`` (the same rate for both species) instead of
    ``-eta v_i`` (one constant for all).
    damping : {"affine", "absolute"}
        Translational global damping relative to the affine flow, or absolute.
    rot_damping : {"affine", "absolute"}
        Rotational global damping relative to the flow's vorticity, or absolute.
    d_small : float
        The small diameter (σ).
    skin : float
        Neighbour-list skin (σ).
    prep_anneal_steps : int
        MD steps of the preparation's anneal (0: none).
    prep_anneal_temperature : float
        Temperature of the anneal (ε).
    prep_ftol : float
        Force tolerance of the preparation's FIRE minimisations.
    prep_max_iter : int
        Iterations of each FIRE minimisation, at most.
    prep_dt : float
        MD time step of the preparation (τ); 0: :data:`PREP_DT` or less.
    qs_ramp_steps : int
        MD steps of the affine strain ramp of a quasi-static step.
    qs_tol : float
        Force (ε/σ) and torque (ε) tolerance of a relaxed frame.
    qs_tol_rel : float
        Tolerance relative to the mean normal contact force.
    qs_max_steps : int
        MD steps of one relaxation, at most.
    qs_check_every : int
        MD steps between the relaxation's convergence checks.
    relax : str
        The relaxer (:mod:`jamflow.relaxers`).
    relax_dt : float
        MD time step of the relaxation (τ); 0: the relaxer's own.
    relax_handoff : float
        ``quench_damped``: hand over to damped dynamics below this fraction of P.
    relax_damped_steps : int
        ``quench_damped``: steps of damped dynamics, at most.
    description : str
        Free text kept with the set.

    Raises
    ------
    ValueError
        On construction, a field out of range (:meth:`validate`).
    """

    name: str
    k_n: float
    k_t: float
    delta_gamma: float
    eta_n: float
    eta_t: float
    mu: float
    eta: float
    dt: float
    rho: float
    diameter_ratio: float
    phi: float
    N: int
    # --- model choices (see module docstring) ---
    eta_mass_scaled: bool = False
    damping: str = "affine"
    rot_damping: str = "affine"
    d_small: float = 1.0
    skin: float = 0.3
    # --- preparation of the unjammed packing (random insertion, FIRE, anneal, FIRE) ---
    prep_anneal_steps: int = 5000
    prep_anneal_temperature: float = 0.01
    prep_ftol: float = 1e-10
    prep_max_iter: int = 200000
    #: MD time step of the preparation (FIRE's initial step and the anneal), kept apart from the
    #: shear's ``dt`` so that one packing serves a shear at any dt; 0 (the default) means
    #: :data:`PREP_DT`, or 0.1 x the collision time when that is smaller (:attr:`prep_timestep`)
    prep_dt: float = 0.0
    # --- quasi-static protocol ---
    qs_ramp_steps: int = 10
    qs_tol: float = 1e-9
    #: and a frame is balanced only when max|F|, max|T| are also below this fraction of its
    #: mean normal contact force (or every contact force is below ``qs_tol``: force-free)
    qs_tol_rel: float = QS_TOL_REL
    qs_max_steps: int = 1_000_000
    qs_check_every: int = 10
    #: relaxer of a quasi-static strain step, a name of :mod:`jamflow.relaxers`: "quench" (no
    #: global and no contact damping; v and omega of every disk are zeroed whenever the global
    #: power F.v + T.omega turns negative), "damped" (the SI's damped dynamics, eqs. 7-8, then a
    #: tail without contact damping; the default of the built-in sets III and IV) or
    #: "quench_damped" (the quench down to ``relax_handoff`` x P, then "damped")
    relax: str = "quench"
    #: MD time step of the relaxation (the strain ramp stays at dt), at most
    #: :attr:`relax_dt_max`, used by every phase; 0 (the default) means RELAX_DT_FRACTION of
    #: each phase's own bound (:attr:`quench_timestep`, :attr:`damped_timestep`)
    relax_dt: float = 0.0
    #: ``relax: quench_damped`` hands the quench over to damped dynamics once max|F| and
    #: max|T| of the contact forces and torques are below this fraction of the pressure P
    #: before the relaxation (a force, with sigma = 1; the mean contact force is ~1.3 P here)
    relax_handoff: float = 0.1
    #: ``relax: quench_damped`` runs damped dynamics for at most this many steps; where they do
    #: not converge (near a jamming or unjamming step) the quench finishes from there
    relax_damped_steps: int = 100_000
    #: free text kept with the set (e.g. where it comes from)
    description: str = field(default="", compare=False)

    # ------------------------------------------------------------------ derived quantities
    @property
    def d_large(self) -> float:
        """The large diameter, ``d_small * diameter_ratio`` (σ)."""
        return self.d_small * self.diameter_ratio

    @property
    def masses(self) -> tuple[float, float]:
        """Masses (small, large) of the two species: rho * pi * r^2 (2D disks)."""
        return tuple(self.rho * math.pi * (d / 2) ** 2 for d in (self.d_small, self.d_large))

    @property
    def box_length(self) -> float:
        """Side of the square box holding N/2 small and N/2 large disks at packing fraction phi."""
        area = (self.N // 2) * math.pi * ((self.d_small / 2) ** 2 + (self.d_large / 2) ** 2)
        return math.sqrt(area / self.phi)

    def max_contacts(self) -> tuple[int, int]:
        """Most contacts (small, large) a disk can have: as many small disks as fit around it
        without overlapping each other (6 around a small disk, 7 around a large one at the
        ratio 1.4). The overlaps of these packings (1e-4 to 1e-2 sigma) add none: a 7th disk
        around a small one would need overlaps of 0.13 sigma."""
        rs = self.d_small / 2
        return tuple(int(math.pi / math.asin(rs / (r + rs)) + 1e-9)
                     for r in (rs, self.d_large / 2))

    def _contact_weight_max(self, inertia: str) -> float:
        """max over species p of z_p * w / m_p: ``inertia = "spring"`` has w = 1, ``"damping"``
        w = the largest m_eff(p, q) (the contact damping force is m_eff eta v)."""
        m, z = self.masses, self.max_contacts()
        out = 0.0
        for p in (0, 1):
            w = 1.0 if inertia == "spring" else max(m[p] * mq / (m[p] + mq) for mq in m)
            out = max(out, z[p] * w / m[p])
        return out

    def contact_mode_frequencies(self) -> dict[str, float]:
        """Upper bounds (1/time) on the fastest linear contact modes of a packing, by name.

        A contact between disks p and q adds k (b.u)^2 to the energy. For the normal spring
        b.u = n.(u_p - u_q), inverse mass 1/m per disk; for the tangential one
        t.(u_p - u_q) + R_p theta_p + R_q theta_q, inverse mass 1/m + R^2/I = 3/m per disk
        (:data:`DISK_TANGENTIAL_INVERSE_MASS`). In mass-weighted coordinates Cauchy-Schwarz
        gives ``(b.q)^2 <= 2 sum_p a |q_p|^2 / m_p``, so omega_max^2 <= 2 k a max_p z_p / m_p with
        z_p from :meth:`max_contacts` (a pair alone has k a / m_eff). The tangential mode
        exists only with friction (mu > 0); prestress terms (f_n / r, ~1e-4 k here) are left
        out. ``benchmarks/dt_bound.py`` checks the bound against linearized frames.
        """
        zm = self._contact_weight_max("spring")
        out = {"normal contact": math.sqrt(2 * self.k_n * zm)}
        if self.mu > 0:
            out["tangential contact"] = math.sqrt(
                2 * DISK_TANGENTIAL_INVERSE_MASS * self.k_t * zm)
        return out

    def contact_damping_rates(self) -> dict[str, float]:
        """Upper bounds (1/time) on the contact damping rates of a packing, by name: as
        :meth:`contact_mode_frequencies` with the damping coefficient m_eff eta_n (eta_t) in
        place of the spring, so 2 eta a max_p z_p m_eff / m_p."""
        zw = self._contact_weight_max("damping")
        out = {"normal contact damping": 2 * self.eta_n * zw}
        if self.mu > 0:
            out["tangential contact damping"] = (
                2 * DISK_TANGENTIAL_INVERSE_MASS * self.eta_t * zw)
        return {k: v for k, v in out.items() if v > 0}

    def contact_mode_dt_bounds(self) -> dict[str, float]:
        """dt bounds of the contact springs: dt * omega <= :data:`DT_OMEGA_CONTACT`."""
        return {f"{name} mode": DT_OMEGA_CONTACT / w
                for name, w in self.contact_mode_frequencies().items()}

    def contact_damping_dt_bounds(self, product: float = DAMPING_DT_PRODUCT
                                  ) -> dict[str, float]:
        """dt bounds of the contact damping: dt * rate <= ``product``.

        Parameters
        ----------
        product : float
            The bound on dt * rate of the damping terms.

        Returns
        -------
        dict of str to float
            Bound name -> largest dt (τ).
        """
        return {name: product / r for name, r in self.contact_damping_rates().items()}

    def global_damping_dt_bounds(self, rotational: bool = False,
                                 product: float = DAMPING_DT_PRODUCT) -> dict[str, float]:
        """dt bounds of the global damping (eqs. 7-8), translational g_i / m_i and, where it
        is integrated explicitly (``rotational``, or :attr:`rotational_damping_explicit`),
        rotational g_i / I_i: dt * rate <= ``product``.

        Parameters
        ----------
        rotational : bool
            Include the rotational damping even where it is not integrated explicitly.
        product : float
            The bound on dt * rate of the damping terms.

        Returns
        -------
        dict of str to float
            Bound name -> largest dt (τ).
        """
        rates = {"global damping": self.damping_rate_max}
        if rotational or self.rotational_damping_explicit:
            rates["global rotational damping"] = self.rotational_damping_rate_max
        return {name: product / r for name, r in rates.items() if r > 0}

    def dt_bounds(self, rotational: bool = False, product: float = DAMPING_DT_PRODUCT
                  ) -> dict[str, float]:
        """Every named upper bound on the shear's dt (contact springs, contact damping, global
        damping; ``rotational`` adds the rotational global damping as for an explicit
        integration; ``product`` is dt * rate of the damping terms); :attr:`dt_max` is the
        smallest.

        Parameters
        ----------
        rotational : bool
            Include the rotational global damping.
        product : float
            The bound on dt * rate of the damping terms.

        Returns
        -------
        dict of str to float
            Bound name -> largest dt (τ).
        """
        return {**self.contact_mode_dt_bounds(), **self.contact_damping_dt_bounds(product),
                **self.global_damping_dt_bounds(rotational, product)}

    @property
    def dt_max(self) -> float:
        """The stability bound on the shear's dt that :meth:`validate` enforces: min of
        :meth:`dt_bounds`."""
        return min(self.dt_bounds().values())

    @property
    def rotational_damping_explicit(self) -> bool:
        """Whether a finite-rate shear integrates the rotational global damping g_i / I_i
        explicitly at dt (``fix viscous/sphere``: ``rot_damping: absolute``). With
        ``rot_damping: affine`` each spin relaxes exactly towards -gdot/2 after every step, so
        the term limits no stability; its splitting error in the spin's response to a steady
        torque, 1 - x e^-x / (1 - e^-x) ~ x/2 with x = dt g_i / I_i, is an accuracy question
        that ``benchmarks/dt_convergence.py`` answers."""
        return self.rot_damping == "absolute"

    @property
    def relaxer(self):
        """The :class:`jamflow.relaxers.Relaxer` of ``relax`` (ValueError naming the key)."""
        return relaxers.get(self.relax)

    def relax_dt_bounds(self) -> dict[str, float]:
        """Named bounds on a given ``relax_dt``, the relaxer's own (the contact springs alone
        for a quench; every term, the rotational global damping included, for a relaxer with a
        damped phase)."""
        return self.relaxer.dt_bounds(self)

    @property
    def relax_dt_max(self) -> float:
        """Stability bound on a given ``relax_dt``: min of :meth:`relax_dt_bounds`."""
        return min(self.relax_dt_bounds().values())

    @property
    def quench_timestep(self) -> float:
        """MD time step of a quench (``relax: quench`` and the first phase of quench_damped)."""
        return relaxers.get("quench").timestep(self)

    @property
    def damped_timestep(self) -> float:
        """MD time step of damped dynamics (``relax: damped`` and the second phase of
        quench_damped)."""
        return relaxers.get("damped").timestep(self)

    @property
    def prep_timestep(self) -> float:
        """The preparation's MD time step: ``prep_dt``, or for 0 :data:`PREP_DT` within
        :attr:`prep_dt_max` (the same for every shear dt)."""
        if self.prep_dt > 0:
            return self.prep_dt
        return min(PREP_DT, RELAX_DT_FRACTION * self.prep_dt_max)

    @property
    def prep_dt_max(self) -> float:
        """Stability bound on the preparation's dt: every term of :meth:`dt_bounds`, the
        rotational global damping included."""
        return min(self.dt_bounds(rotational=True).values())

    @property
    def relax_timestep(self) -> float:
        """The time step the relaxation starts with (the relaxer's)."""
        return self.relaxer.timestep(self)

    @property
    def damping_rate_max(self) -> float:
        """Largest translational global damping rate g_i / m_i (1/time) over both species."""
        return max(g / m for g, m in zip(self.damping_coefficients(), self.masses, strict=True))

    @property
    def rotational_damping_rate_max(self) -> float:
        """Largest rotational global damping rate g_i / I_i (1/time), I = m r^2 / 2 (disks).

        The torque is -g_i omega with the translational coefficient g_i (eq. 8; lengths in
        units of sigma); the small disks, lightest and smallest, set it: 8 eta with
        mass-scaled damping, 2 eta / (m r^2) ~ 10 eta with one eta for all.
        """
        return max(self.rotational_damping_rates())

    def rotational_damping_rates(self) -> tuple[float, float]:
        """Rotational global damping rates g_i / I_i (small, large), I = m r^2 / 2."""
        radii = (self.d_small / 2, self.d_large / 2)
        return tuple(g / (0.5 * m * r * r) for g, m, r in
                     zip(self.damping_coefficients(), self.masses, radii, strict=True))

    def damping_coefficients(self) -> tuple[float, float]:
        """Global damping coefficients (small, large) in force per velocity (eqs. 7-8)."""
        if self.eta_mass_scaled:
            return tuple(self.eta * m for m in self.masses)
        return (self.eta, self.eta)

    # ------------------------------------------------------------------ validation
    def validate(self) -> ParameterSet:
        """Raise ``ValueError`` naming the offending field; return ``self`` when valid."""

        def bad(name: str, why: str):
            raise ValueError(
                f"parameter set {self.name!r}: field {name!r} = {getattr(self, name)!r} {why}"
            )

        for f in fields(self):
            v = getattr(self, f.name)
            if f.type in ("float", float) and not isinstance(v, int | float):
                bad(f.name, "must be a number")
            if isinstance(v, float) and not math.isfinite(v):
                bad(f.name, "must be finite")
        if not isinstance(self.N, int) or isinstance(self.N, bool):
            bad("N", "must be an integer")
        if self.N < 2:
            bad("N", "must be at least 2")
        if self.N % 2:
            bad("N", "must be even (a 50:50 bidisperse mixture)")
        if not 0 < self.phi < PHI_HEXAGONAL:
            bad("phi", f"must lie in (0, {PHI_HEXAGONAL:.4f}): pi / (2 sqrt 3) = "
                f"{PHI_HEXAGONAL:.4f} is the hexagonal close packing of disks in 2D, and "
                "disordered packings jam far below it (about 0.84 here)")
        for name in ("k_n", "k_t", "dt", "rho", "d_small", "delta_gamma"):
            if not getattr(self, name) > 0:
                bad(name, "must be positive")
        for name in ("eta_n", "eta_t", "mu", "eta", "relax_dt"):
            if getattr(self, name) < 0:
                bad(name, "must be non-negative")
        if self.eta_t > 0 and self.eta_n == 0:
            bad("eta_t", "needs eta_n > 0 (LAMMPS takes the ratio eta_t/eta_n)")
        if not self.diameter_ratio >= 1:
            bad("diameter_ratio", "must be >= 1 (sigma_2 / sigma_1)")
        if self.damping not in ("affine", "absolute"):
            bad("damping", "must be 'affine' or 'absolute'")
        if self.rot_damping not in ("affine", "absolute"):
            bad("rot_damping", "must be 'affine' or 'absolute'")
        if not isinstance(self.eta_mass_scaled, bool):
            bad("eta_mass_scaled", "must be true or false")
        if self.skin <= 0:
            bad("skin", "must be positive")
        for name in ("prep_max_iter", "qs_ramp_steps", "qs_max_steps", "qs_check_every",
                     "relax_damped_steps"):
            v = getattr(self, name)
            if not isinstance(v, int) or v < 1:
                bad(name, "must be a positive integer")
        if not isinstance(self.prep_anneal_steps, int) or self.prep_anneal_steps < 0:
            bad("prep_anneal_steps", "must be a non-negative integer")
        if self.prep_anneal_temperature < 0:
            bad("prep_anneal_temperature", "must be non-negative")
        if not self.qs_tol > 0:
            bad("qs_tol", "must be positive")
        if not self.prep_ftol > 0:
            bad("prep_ftol", "must be positive")
        if self.dt > self.dt_max:
            bad("dt", f"is above the stability bound {self.dt_max:.4g} "
                f"({_bounds_text(self.dt_bounds())})")
        if not 0 <= self.prep_dt <= self.prep_dt_max:
            bad("prep_dt", f"must lie in [0, {self.prep_dt_max:.4g}] (the stability bound, "
                f"{_bounds_text(self.dt_bounds(rotational=True))}; 0: the default)")
        if self.relax not in RELAX_METHODS:
            bad("relax", f"must be one of {', '.join(map(repr, RELAX_METHODS))} (the relaxers "
                "of jamflow.relaxers)")
        for name, why in self.relaxer.validate(self):
            bad(name, why)
        if not 0 < self.qs_tol_rel < 1:
            bad("qs_tol_rel", "must lie in (0, 1)")
        if self.relax_dt > self.relax_dt_max:
            bad("relax_dt", f"is above the stability bound {self.relax_dt_max:.4g} of "
                f"relax = {self.relax!r} ({_bounds_text(self.relax_dt_bounds())})")
        if self.box_length < 2 * self.d_large + 2 * self.skin:
            bad("N", f"gives a box of side {self.box_length:.3g}, too small for the cut-off")
        return self

    # ------------------------------------------------------------------ conversion
    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ParameterSet:
        """Build from a full mapping (e.g. read back from a run file). Unknown keys are errors.

        Parameters
        ----------
        data : dict
            Every field by name.

        Returns
        -------
        ParameterSet
            The validated set.

        Raises
        ------
        ValueError
            If a key is unknown or a field invalid.
        """
        _check_keys(data, where="parameter set")
        return cls(**_coerce(data))


def _bounds_text(bounds: dict[str, float]) -> str:
    """'smallest of: tangential contact mode 0.0522, ...', smallest first."""
    items = sorted(bounds.items(), key=lambda kv: kv[1])
    return "smallest of: " + ", ".join(f"{name} {dt:.4g}" for name, dt in items)


FIELD_NAMES = tuple(f.name for f in fields(ParameterSet))
#: the fields with a default (those that a run file written before they existed lacks)
FIELD_DEFAULTS = {f.name: f.default for f in fields(ParameterSet)
                  if f.default is not dataclasses.MISSING}
_FIELD_TYPES = {f.name: f.type for f in fields(ParameterSet)}


def _check_keys(data: dict, where: str) -> None:
    unknown = sorted(set(data) - set(FIELD_NAMES))
    if unknown:
        raise ValueError(
            f"{where}: unknown field(s) {', '.join(map(repr, unknown))}; "
            f"known fields are {', '.join(FIELD_NAMES)}"
        )


def _coerce(data: dict[str, Any]) -> dict[str, Any]:
    """Convert values (possibly strings from the command line) to the field types."""
    out = {}
    for key, value in data.items():
        typ = _FIELD_TYPES[key]
        try:
            if typ in ("int", int):
                if isinstance(value, str):
                    value = float(value) if any(c in value for c in ".eE") else int(value)
                if isinstance(value, float):
                    if not value.is_integer():
                        raise ValueError("not an integer")
                    value = int(value)
                elif isinstance(value, bool) or not isinstance(value, int):
                    raise ValueError("not an integer")
            elif typ in ("float", float):
                if isinstance(value, bool):
                    raise ValueError("not a number")
                value = float(value)
            elif typ in ("bool", bool):
                if isinstance(value, str):
                    low = value.strip().lower()
                    if low not in ("true", "false", "yes", "no", "1", "0"):
                        raise ValueError("not a boolean")
                    value = low in ("true", "yes", "1")
                elif not isinstance(value, bool):
                    raise ValueError("not a boolean")
            else:
                value = str(value)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"field {key!r}: cannot use {value!r} ({exc})") from None
        out[key] = value
    return out


def _table_row(name, k_n, k_t, dg, eta_n, mu, eta, phi, N, description) -> ParameterSet:
    return ParameterSet(
        name=name,
        k_n=k_n,
        k_t=k_t,
        delta_gamma=dg,
        eta_n=eta_n,
        eta_t=eta_n / 2,
        mu=mu,
        eta=eta,
        dt=TABLE_I_DT,
        rho=1.0,
        diameter_ratio=1.4,
        phi=phi,
        N=N,
        description=description,
    )


#: The built-in sets: Table I rows I-IV, and F0 (frictionless, otherwise II) for SI Fig. 6a.
#: F0 sits at phi = 0.84, near the frictionless jamming density of this 1:1.4 mixture: at
#: Table I's 0.81 frictionless disks never jam under shear, and Fig. 6a shows the counts
#: around Z = 4.
BUILTIN_SETS: dict[str, ParameterSet] = {
    "I": _table_row("I", 2.0, 2.0, 1e-4, 3.0, 1.0, 1 / 0.35, 0.81, 16384,
                    "Table I row I: mu = 1 finite-rate shear"),
    "II": _table_row("II", 2.0, 2.0, 1e-3, 3.0, 1.0, 1 / 0.35, 0.81, 2000,
                     "Table I row II: mu = 1 quasi-static shear"),
    "III": _table_row("III", 1.0, 1.0, 1e-4, 0.1, 0.1, 10.0, 0.83, 4096,
                      "Table I row III: mu = 0.1 finite-rate shear"),
    "IV": _table_row("IV", 1.0, 1.0, 1e-3, 0.1, 0.1, 0.1, 0.83, 4096,
                     "Table I row IV: mu = 0.1 quasi-static shear"),
}
# mu = 0.1: the SI's damped dynamics relax a quasi-static step (at their stability bound,
# 0.133 for IV, shown equivalent to Table I's 0.002: benchmarks/relax_dt_equivalence.py); the
# quench leaves n_m 0.38 lower (benchmarks/relax_compare.py)
for _name in ("III", "IV"):
    BUILTIN_SETS[_name] = dataclasses.replace(BUILTIN_SETS[_name], relax="damped")
BUILTIN_SETS["F0"] = dataclasses.replace(
    BUILTIN_SETS["II"], name="F0", mu=0.0, phi=0.84,
    description="frictionless (mu = 0) at phi = 0.84, otherwise set II",
)


#: The largest finite-rate dt that ``benchmarks/dt_convergence.py`` found *converged* (every
#: observable within one standard error over seeds of Table I's dt = 0.002, N = 1024, 4 seeds,
#: rates 2e-3 and 5e-4; docs/guide/timestep.md), per Table I set; a campaign entry asks for it with
#: ``dt: converged``. Set I: 0.02, 10x fewer steps (0.04 still agrees within the scatter, the
#: shear stress 2 % low); set III: 0.005 (at 0.01 n_m is 0.005 low, 1.3 standard errors).
CONVERGED_DT: dict[str, float] = {"I": 0.02, "III": 0.005}
#: what a set must share with the studied one for its converged dt to hold: the contact law,
#: the damping and the packing (N, the preparation and the bookkeeping may differ)
DT_STUDY_FIELDS = ("k_n", "k_t", "eta_n", "eta_t", "mu", "eta", "rho", "diameter_ratio",
                   "phi", "d_small", "eta_mass_scaled", "damping", "rot_damping")


def converged_dt(ps: ParameterSet) -> float:
    """The study's converged dt of the Table I set whose physics ``ps`` has
    (:data:`DT_STUDY_FIELDS`); ValueError when no study covers it.

    Parameters
    ----------
    ps : ParameterSet
        The parameter set.

    Returns
    -------
    float
        The converged dt (τ).

    Raises
    ------
    ValueError
        If no timestep study covers the set.
    """
    for name, dt in CONVERGED_DT.items():
        ref = BUILTIN_SETS[name]
        if all(getattr(ps, f) == getattr(ref, f) for f in DT_STUDY_FIELDS):
            return dt
    studied = ", ".join(CONVERGED_DT) or "none yet"
    raise ValueError(
        f"dt: converged: no timestep study covers set {ps.name!r} (studied: {studied}; the "
        f"set must keep their {', '.join(DT_STUDY_FIELDS)}); give dt a number, or run "
        "benchmarks/dt_convergence.py for it")


def get_parameter_set(
    name: str,
    overrides: dict[str, Any] | None = None,
    extra_sets: dict[str, dict[str, Any]] | None = None,
) -> ParameterSet:
    """Look up a set by name, apply ``overrides`` and validate it.

    ``extra_sets`` maps new set names to field dicts; an entry may say ``base: II`` to start
    from a built-in (or earlier extra) set and change only some fields, otherwise it must give
    every Table I column. An extra set with a built-in name replaces it.

    Parameters
    ----------
    name : str
        Set name: a built-in (``"I"`` .. ``"IV"``, ``"F0"``...) or one of ``extra_sets``.
    overrides : dict, optional
        Field -> value replacing the set's (strings are coerced).
    extra_sets : dict of str to dict, optional
        Further sets by name.

    Returns
    -------
    ParameterSet
        The validated set.

    Raises
    ------
    ValueError
        If the name is unknown, an extra set is malformed, or a field is invalid (the message
        names it).

    Examples
    --------
    >>> ps = get_parameter_set("II", overrides={"N": 64, "mu": 0.1})
    >>> ps.name, ps.N, ps.mu, ps.dt
    ('II', 64, 0.1, 0.002)
    """
    sets: dict[str, ParameterSet] = dict(BUILTIN_SETS)
    for set_name, spec in (extra_sets or {}).items():
        if not isinstance(spec, dict):
            raise ValueError(f"extra set {set_name!r}: expected a mapping of fields")
        spec = dict(spec)
        base = spec.pop("base", None)
        _check_keys(spec, where=f"extra set {set_name!r}")
        if base is not None:
            if base not in sets:
                raise ValueError(f"extra set {set_name!r}: unknown base set {base!r}")
            ps = dataclasses.replace(sets[base], name=str(set_name), **_coerce(spec))
        else:
            missing = [
                f.name
                for f in fields(ParameterSet)
                if f.default is dataclasses.MISSING
                and f.default_factory is dataclasses.MISSING
                and f.name != "name"
                and f.name not in spec
            ]
            if missing:
                raise ValueError(
                    f"extra set {set_name!r}: missing field(s) {', '.join(missing)} "
                    "(or give 'base: <set>' to inherit them)"
                )
            ps = ParameterSet(name=str(set_name), **_coerce(spec))
        sets[str(set_name)] = ps
    if name not in sets:
        raise ValueError(f"unknown parameter set {name!r}; known sets: {', '.join(sets)}")
    ps = sets[name]
    if overrides:
        overrides = dict(overrides)
        _check_keys(overrides, where=f"override of set {name!r}")
        ps = dataclasses.replace(ps, **_coerce(overrides))
    return ps.validate()


def resolve_parameter_set(
    param_set: str | ParameterSet,
    overrides: dict[str, Any] | None = None,
    extra_sets: dict[str, dict[str, Any]] | None = None,
) -> ParameterSet:
    """A validated set from a name (as :func:`get_parameter_set`) or from a
    :class:`ParameterSet` with ``overrides`` applied.

    Parameters
    ----------
    param_set : str or ParameterSet
        A set by name, or a set.
    overrides : dict, optional
        Field -> value replacing the set's.
    extra_sets : dict of str to dict, optional
        Further sets by name (with a name only).

    Returns
    -------
    ParameterSet
        The validated set.

    Raises
    ------
    ValueError
        As :func:`get_parameter_set`.
    """
    if not isinstance(param_set, ParameterSet):
        return get_parameter_set(param_set, overrides, extra_sets)
    if overrides:
        overrides = dict(overrides)
        _check_keys(overrides, where="override")
        param_set = dataclasses.replace(param_set, **_coerce(overrides))
    return param_set.validate()


def parse_overrides(items: list[str] | None) -> dict[str, str]:
    """``["mu=0.5", "N=64"]`` -> ``{"mu": "0.5", "N": "64"}`` (values are coerced later).

    Parameters
    ----------
    items : list of str or None
        ``key=value`` strings.

    Returns
    -------
    dict of str to str
        Key -> value text.

    Raises
    ------
    ValueError
        If an item is not ``key=value``.
    """
    out: dict[str, str] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--set-override {item!r}: expected key=value")
        out[key.strip()] = value.strip()
    return out


def load_sets_file(path: str | Path) -> dict[str, dict[str, Any]]:
    """Read extra parameter sets from JSON or YAML: ``{name: {field: value, ...}, ...}``.

    A top-level ``sets:`` key is accepted too (so a campaign config can be passed directly).

    Parameters
    ----------
    path : str or Path
        A ``.json``, ``.yaml`` or ``.yml`` file.

    Returns
    -------
    dict of str to dict
        Set name -> fields.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If it cannot be parsed or is not a mapping of sets.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"sets file {path} does not exist")
    text = path.read_text()
    if path.suffix.lower() in (".yaml", ".yml"):
        try:
            import yaml
        except ImportError as exc:  # pragma: no cover - PyYAML comes with snakemake
            raise ValueError(f"{path}: reading YAML needs PyYAML") from exc
        data = yaml.safe_load(text)
    else:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"{path}: invalid JSON at line {exc.lineno}: {exc.msg}") from None
    if isinstance(data, dict) and "sets" in data and isinstance(data["sets"], dict):
        data = data["sets"]
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping of set names to fields")
    return data
