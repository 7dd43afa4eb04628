"""What a campaign will cost before it starts: runs, frames, CPU hours and disk.

The figures are models with measured constants, not guesses:

* **CPU**: a run costs ``N * steps / atom_steps_per_second`` core-seconds. Finite rate: the MD
  steps to ``strain_max`` (``strain_max / (rate * dt)``, frame by frame). Quasi-static: per
  strain step the affine ramp (``qs_ramp_steps``), the relaxation (``relax_steps`` per frame,
  at most the set's ``qs_max_steps``) and the dump step. Each (entry, seed) also prepares one
  packing: at most ``prep_max_iter`` FIRE iterations plus ``prep_anneal_steps``, counted as
  MD steps (an upper bound). Ranks are taken to scale perfectly, so core-hours do not depend
  on them; the wall time of one run is its core-hours over its ranks.
* **Frames**: jamflow converts every frame's LAMMPS text dumps (``DUMP_BYTES_PER_PARTICLE``
  and ``_PER_CONTACT`` bytes at ``DUMP_SECONDS_PER_BYTE``) while LAMMPS runs, and analyses
  every frame once per analysis variant (``ANALYSIS_SECONDS_PER_PARTICLE`` per particle, in
  the analyze jobs, or in the simulate job for frames thinned by ``store_every``). These
  core-hours are reported apart; the conversion and the thinned frames' analysis bound the
  simulate job's wall time from below: ``wall h/run`` is the larger of LAMMPS on its ranks and
  this work on one core.
* **Disk**: a frame that keeps its arrays takes :func:`frame_bytes` (the lean layout of
  :mod:`jamflow.io.runfile`: its per-particle and per-contact bytes from the layout itself, plus
  a measured per-frame overhead); a frame thinned by ``store_every`` takes
  :data:`THINNED_FRAME_BYTES` plus ``ROW_BYTES`` per recorded analysis variant.

The defaults come from this repository's benchmarks; pass your own measurements:

* :data:`DAMPING_SPEEDS`: LAMMPS atom-steps per second per core, by what the global damping
  costs (``benchmarks/bench_simulate.py --compare``): the finite-rate default (affine
  translation and spin) with the compiled ``fix damp/affine``, the same with atom-style
  variables (no C++ compiler), and native fixes only (absolute damping; quasi-static runs,
  whose quench has no global damping). Each run is priced at its own implementation
  (:func:`damping_implementation`) unless one speed is given for all.
* ``RELAX_STEPS_PER_FRAME`` = 2e4: the quench relaxes a strain step to 1e-9 in a median of
  1.5e3 (IV), 4.1e3 (II) and 2.1e4 (F0) steps in the default campaign and 1.2e4 in II at
  N = 2000, at most 8.1e4 (``benchmarks/bench_relax.py``, ``benchmarks/qs_jump.py``,
  docs/cluster.md); pass ``relax_steps`` per campaign from your own runs' ``relax_steps``.
* ``CONTACTS_PER_PARTICLE`` = 2.0: C/N = Z/2 with Z = 4, above the frictional packings'
  Z of 3-3.5 (rattlers included), so the disk figure errs on the large side.
* :data:`FRAME_OVERHEAD_BYTES`, :data:`THINNED_FRAME_BYTES`, ``ROW_BYTES``: measured by
  ``benchmarks/bench_storage.py`` (HDF5 group, attributes and frame meta).
* :data:`DUMP_BYTES_PER_PARTICLE` = 196, ``DUMP_BYTES_PER_CONTACT`` = 145,
  ``DUMP_SECONDS_PER_BYTE`` = 60 ns: ``bench_storage.py --lammps-dumps 16384``.
* ``ANALYSIS_SECONDS_PER_PARTICLE`` = 2e-5: an older ``benchmarks/bench_rigidity.py``'s
  whole per-frame analysis at N = 16384 with a spanning cluster, 0.22-0.31 s. Kept as an upper
  bound: ``benchmarks/bench_frame.py``'s analyze_frame takes 0.5-0.65 s at 10^6 (real jammed
  frames tiled, ids in order or shuffled), about 6e-7 s per particle.
* ``PSEUDO_SECONDS_PER_PARTICLE`` = 1e-2: a pseudo-frictional analysis (linear programs)
  took 6-54 s a frame at N = 2304 (``benchmarks/bench_pseudofrictional.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from jamflow.campaign.config import Campaign, Entry
from jamflow.io.runfile import lean_bytes_per_row
from jamflow.params import TABLE_I_DT, ParameterSet, converged_dt
from jamflow.simulate.plan import make_plan
from jamflow.simulate.plugin import expected

#: the pair style's own speed (contacts, per core) in a finite-rate shear loop of set I at
#: N = 4096: the mean of the three runs' pair timings of ``bench_simulate.py --compare``
PAIR_ATOM_STEPS_PER_SECOND = 4.3e6
#: the whole shear loop's speed over the pair style's, measured in the same runs (N = 4096;
#: 0.83-0.86 for the plugin and native fixes, 0.53-0.57 for variables at N = 1024-16384)
LOOP_FRACTIONS = {"plugin": 0.86, "variables": 0.57, "native": 0.86}
#: atom-steps/s per core and what was measured, by damping implementation (see above)
DAMPING_SPEEDS = {
    "plugin": (PAIR_ATOM_STEPS_PER_SECOND * LOOP_FRACTIONS["plugin"],
               "affine translation and spin, compiled fix damp/affine"),
    "variables": (PAIR_ATOM_STEPS_PER_SECOND * LOOP_FRACTIONS["variables"],
                  "affine translation and spin, atom-style variables"),
    "native": (PAIR_ATOM_STEPS_PER_SECOND * LOOP_FRACTIONS["native"],
               "native fixes only (fix viscous, viscous/sphere, or none)"),
}
#: the speed of the default damping, as the workflow's time requests assume it
ATOM_STEPS_PER_SECOND = DAMPING_SPEEDS["plugin"][0]
RELAX_STEPS_PER_FRAME = 2e4
CONTACTS_PER_PARTICLE = 2.0
#: per kept frame beyond its arrays: group, datasets' headers, box/step/strain/meta attributes
#: and the frame's link in /frames (measured over 2000 frames: 1550 lean, 1835 with the forces
#: dataset, 3065 in the old layout)
FRAME_OVERHEAD_BYTES = 1600
FORCES_DATASET_BYTES = 300
FRAME_OVERHEAD_BYTES_V1 = 3100
#: a thinned frame without rows (measured 890-980), and each analysis row it records as JSON
#: (measured 1420-1730 with every column a full-precision float: an upper bound)
THINNED_FRAME_BYTES = 1000
ROW_BYTES = 1800
#: LAMMPS's text dumps of a frame (%.17g) and the time to read them into a frame
DUMP_BYTES_PER_PARTICLE = 196
DUMP_BYTES_PER_CONTACT = 145
DUMP_SECONDS_PER_BYTE = 60e-9
ANALYSIS_SECONDS_PER_PARTICLE = 2e-5
PSEUDO_SECONDS_PER_PARTICLE = 1e-2
#: once per run: attributes (parameters, LAMMPS input text, versions) and the file itself
RUN_FILE_BYTES = 40_000


def frame_bytes(n: int, contacts_per_particle: float = CONTACTS_PER_PARTICLE,
                store_forces: bool = False, overhead: bool = True) -> float:
    """Bytes of one kept frame of ``n`` particles and ``contacts_per_particle * n`` contacts
    (``overhead=False``: its arrays only).

    Parameters
    ----------
    n : int
        Particles.
    contacts_per_particle : float
        Contacts per particle of a frame.
    store_forces : bool
        The frame stores per-atom forces and torques.
    overhead : bool
        Add HDF5's per-frame overhead.

    Returns
    -------
    float
        Bytes.
    """
    per_particle = lean_bytes_per_row("particles", n)
    extra = FRAME_OVERHEAD_BYTES if overhead else 0
    if store_forces:
        per_particle += lean_bytes_per_row("forces", n)
        extra += FORCES_DATASET_BYTES if overhead else 0
    per_contact = lean_bytes_per_row("contacts", n)
    return extra + n * per_particle + contacts_per_particle * n * per_contact


def frame_bytes_v1(n: int, contacts_per_particle: float = CONTACTS_PER_PARTICLE,
                   overhead: bool = True) -> float:
    """The same frame in the old layout (format_version 1): 14 and 9 eight-byte columns.

    Parameters
    ----------
    n : int
        Particles.
    contacts_per_particle : float
        Contacts per particle of a frame.
    overhead : bool
        Add HDF5's per-frame overhead.

    Returns
    -------
    float
        Bytes.
    """
    extra = FRAME_OVERHEAD_BYTES_V1 if overhead else 0
    return extra + n * 14 * 8 + contacts_per_particle * n * 9 * 8


@dataclass(frozen=True)
class EntryCost:
    """Cost of one campaign entry (all its rates and seeds).

    Attributes
    ----------
    name : str
        Entry name.
    protocol : str
        ``quasistatic`` or ``finite_rate``.
    n_particles : int
        N of the entry.
    runs : int
        Runs (rates x seeds).
    frames_per_run : int
        Frames of each run.
    kept_per_run : int
        Frames of each run whose arrays are stored.
    cpu_hours : float
        LAMMPS core-hours: simulations and packings.
    frame_hours : float
        jamflow core-hours: dump conversion and the analysis of every frame.
    wall_hours_per_run : float
        The longest simulate job of the entry (hours).
    disk_bytes : float
        Run files and packings.
    frames : int
        ``runs * frames_per_run``.
    """

    name: str
    protocol: str
    n_particles: int
    runs: int
    frames_per_run: int
    kept_per_run: int
    cpu_hours: float          # LAMMPS: simulations and packings, core-hours
    frame_hours: float        # jamflow: dump conversion and the analysis of every frame
    wall_hours_per_run: float  # the longest simulate job of the entry
    disk_bytes: float         # run files and packings

    @property
    def frames(self) -> int:
        return self.runs * self.frames_per_run


def _kept_frames(n_frames: int, store_every: int) -> int:
    """Frames that keep their arrays: every store_every-th from 0, and the last one."""
    kept = (n_frames - 1) // store_every + 1
    return kept + (1 if (n_frames - 1) % store_every else 0)


@dataclass(frozen=True)
class RunCost:
    """One run (one rate and seed) of an entry.

    Attributes
    ----------
    n_frames : int
        Frames of the run.
    kept_frames : int
        Frames whose arrays are stored.
    lammps_seconds : float
        LAMMPS core-seconds (on one core; divide by ranks for wall time).
    in_job_seconds : float
        jamflow inside the simulate job: dump conversion, thinned rows.
    analyse_seconds : float
        jamflow's analysis of one frame, every variant of the entry.
    disk_bytes : float
        The run file.
    """

    n_frames: int
    kept_frames: int
    lammps_seconds: float   # LAMMPS core-seconds (on one core; divide by ranks for wall)
    in_job_seconds: float   # jamflow inside the simulate job: dump conversion, thinned rows
    analyse_seconds: float  # jamflow's analysis of one frame, every variant of the entry
    disk_bytes: float


def damping_implementation(entry: Entry, plugin: bool | None = None) -> str:
    """The key of :data:`DAMPING_SPEEDS` that prices ``entry``'s runs: quasi-static runs and
    absolute damping use native fixes; an affine part uses the plugin when ``plugin`` (None:
    when ``jamflow.simulate.plugin.expected`` says it will be built), else variables.

    Parameters
    ----------
    entry : Entry
        The campaign entry.
    plugin : bool, optional
        The damping plugin is used; None: as the plugin module expects.

    Returns
    -------
    str
        ``"native"``, ``"plugin"`` or ``"variables"``.
    """
    p = entry.parameters
    if entry.protocol != "finite_rate" or p["eta"] == 0 \
            or "affine" not in (p["damping"], p["rot_damping"]):
        return "native"
    if plugin is None:
        plugin = expected()
    return "plugin" if plugin else "variables"


def speed_of(entry: Entry, atom_steps_per_second: float | None) -> float:
    """``atom_steps_per_second`` when given, else the entry's damping implementation's.

    Parameters
    ----------
    entry : Entry
        The campaign entry.
    atom_steps_per_second : float or None
        A measured speed (atom-steps/s per core).

    Returns
    -------
    float
        The speed to price with.
    """
    if atom_steps_per_second is not None:
        return atom_steps_per_second
    return DAMPING_SPEEDS[damping_implementation(entry)][0]


def run_cost(entry: Entry, rate: float, atom_steps_per_second: float | None = None,
             relax_steps: float = RELAX_STEPS_PER_FRAME,
             contacts_per_particle: float = CONTACTS_PER_PARTICLE) -> RunCost:
    """The cost model of the module docstring for one run of ``entry`` at ``rate``; LAMMPS at
    ``atom_steps_per_second`` per core (None: :func:`speed_of` the entry's damping).

    Parameters
    ----------
    entry : Entry
        The campaign entry.
    rate : float
        Shear rate of the run (1/τ; 0 quasi-static).
    atom_steps_per_second : float, optional
        LAMMPS speed per core (atom-steps/s); None: :func:`speed_of` the entry's damping.
    relax_steps : float
        MD steps of relaxation per quasi-static frame.
    contacts_per_particle : float
        Contacts per particle of a frame.

    Returns
    -------
    RunCost
        The run's cost.
    """

    atom_steps_per_second = speed_of(entry, atom_steps_per_second)
    p = entry.parameters
    ps = ParameterSet(name=entry.set, **p)
    n = int(p["N"])
    n_contacts = contacts_per_particle * n
    convert = (DUMP_BYTES_PER_PARTICLE * n + DUMP_BYTES_PER_CONTACT * n_contacts) \
        * DUMP_SECONDS_PER_BYTE
    analyse = n * sum(ANALYSIS_SECONDS_PER_PARTICLE if a.pseudo_mu is None
                      else PSEUDO_SECONDS_PER_PARTICLE for a in entry.analyses)
    plan = make_plan(ps, entry.protocol, entry.strain_max,
                     rate if entry.protocol == "finite_rate" else None, entry.frame_interval)
    if entry.protocol == "finite_rate":
        steps = (plan.n_frames - 1) * plan.frame_steps
    else:
        per_frame = min(relax_steps, ps.qs_max_steps) + ps.qs_ramp_steps + 1
        steps = (plan.n_frames - 1) * per_frame
    kept = _kept_frames(plan.n_frames, entry.store_every)
    thinned = plan.n_frames - kept
    rows = len(entry.analyses) if entry.store_every > 1 else 0
    return RunCost(
        n_frames=plan.n_frames, kept_frames=kept,
        lammps_seconds=n * steps / atom_steps_per_second,
        # in the simulate job: every frame is converted from its dumps (frame 0 too, which the
        # run writes from the packing), thinned frames are analysed
        in_job_seconds=plan.n_frames * convert + thinned * analyse,
        analyse_seconds=analyse,
        disk_bytes=(RUN_FILE_BYTES + kept * frame_bytes(n, contacts_per_particle)
                    + thinned * (THINNED_FRAME_BYTES + rows * ROW_BYTES)),
    )


def entry_cost(entry: Entry, atom_steps_per_second: float | None = None,
               relax_steps: float = RELAX_STEPS_PER_FRAME,
               contacts_per_particle: float = CONTACTS_PER_PARTICLE) -> EntryCost:
    """The cost of all runs of ``entry`` (every rate and seed) and its packings.

    Parameters
    ----------
    entry : Entry
        The campaign entry.
    atom_steps_per_second : float, optional
        LAMMPS speed per core (atom-steps/s); None: :func:`speed_of` the entry's damping.
    relax_steps : float
        MD steps of relaxation per quasi-static frame.
    contacts_per_particle : float
        Contacts per particle of a frame.

    Returns
    -------
    EntryCost
        The entry's cost.
    """
    atom_steps_per_second = speed_of(entry, atom_steps_per_second)
    p = entry.parameters
    ps = ParameterSet(name=entry.set, **p)
    n = int(p["N"])
    seeds = len(entry.seeds)
    core_seconds = frame_seconds = longest = disk = 0.0
    frames_per_run = kept = 0
    for rate in entry.rates:
        run = run_cost(entry, rate, atom_steps_per_second, relax_steps, contacts_per_particle)
        core_seconds += run.lammps_seconds * seeds
        frames_per_run, kept = run.n_frames, run.kept_frames
        frame_seconds += (run.in_job_seconds + kept * run.analyse_seconds) * seeds
        longest = max(longest, run.lammps_seconds / entry.ranks, run.in_job_seconds)
        disk += run.disk_bytes * seeds
    # one prepared packing per seed, shared by the entry's rates: a run file of one frame
    prep_steps = ps.prep_max_iter + ps.prep_anneal_steps
    core_seconds += seeds * n * prep_steps / atom_steps_per_second
    disk += seeds * (RUN_FILE_BYTES + frame_bytes(n, contacts_per_particle))
    return EntryCost(entry.name, entry.protocol, n, len(entry.rates) * seeds,
                     frames_per_run, kept, core_seconds / 3600, frame_seconds / 3600,
                     longest / 3600, disk)


def alternative_dt(entry: Entry) -> tuple[str, float] | None:
    """The other time step of a finite-rate entry, as (``dt`` option, value): the timestep
    study's converged dt for an entry at the set's own dt (when a study covers the set), Table
    I's dt for an entry at another; None for quasi-static entries or when there is none.

    Parameters
    ----------
    entry : Entry
        The campaign entry.

    Returns
    -------
    tuple of (str, float) or None
        The ``dt`` option and its value.
    """
    if entry.protocol != "finite_rate":
        return None
    if entry.dt_option != "table":
        return ("table", TABLE_I_DT) if entry.parameters["dt"] != TABLE_I_DT else None
    try:
        dt = converged_dt(ParameterSet(name=entry.set, **entry.parameters))
    except ValueError:
        return None
    return ("converged", dt) if dt != entry.parameters["dt"] else None


def at_dt(entry: Entry, dt: float) -> Entry:
    """``entry`` with its runs at time step ``dt``.

    Parameters
    ----------
    entry : Entry
        The campaign entry.
    dt : float
        Time step (τ).

    Returns
    -------
    Entry
        A copy with ``parameters["dt"] = dt``.
    """
    import dataclasses

    return dataclasses.replace(entry, parameters={**entry.parameters, "dt": dt},
                               dt_option="value")


def entry_notes(entry: Entry, cost: EntryCost, atom_steps_per_second: float | None = None,
                **kw) -> str:
    """One line per entry under the table: its dt, the cost at the other dt, and the damping
    (and speed) it was priced with.

    Parameters
    ----------
    entry : Entry
        The campaign entry.
    cost : EntryCost
        Its cost (:func:`entry_cost`).
    atom_steps_per_second : float, optional
        LAMMPS speed per core (atom-steps/s); None: :func:`speed_of` the entry's damping.
    **kw
        Further keywords of :func:`entry_cost`.

    Returns
    -------
    str
        The note.
    """
    key = damping_implementation(entry)
    speed = speed_of(entry, atom_steps_per_second)
    what = (f"{speed:.3g} atom-steps/s per core" if atom_steps_per_second is not None
            else f"{DAMPING_SPEEDS[key][1]}, {speed:.3g} atom-steps/s per core")
    line = f"{entry.name}: dt {entry.parameters['dt']:g} ({entry.dt_option})"
    alt = alternative_dt(entry)
    if alt is not None:
        other = entry_cost(at_dt(entry, alt[1]), atom_steps_per_second, **kw)
        line += (f", {_hours(cost.cpu_hours)} CPU h; at dt: {alt[0]} ({alt[1]:g}) "
                 f"{_hours(other.cpu_hours)} CPU h")
    return f"{line}; priced with {what}"


def campaign_costs(campaign: Campaign, **kw) -> list[EntryCost]:
    """:func:`entry_cost` of every entry of a campaign.

    Parameters
    ----------
    campaign : Campaign
        The campaign.
    **kw
        Keywords of :func:`entry_cost`.

    Returns
    -------
    list of EntryCost
        One per entry, in config order.
    """
    return [entry_cost(e, **kw) for e in campaign.entries.values()]


def human_bytes(b: float) -> str:
    """``1.2 GB`` style (powers of 1000).

    Parameters
    ----------
    b : float
        Bytes.

    Returns
    -------
    str
        The size with its unit.
    """
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if abs(b) < 1000 or unit == "PB":
            return f"{b:.3g} {unit}" if unit != "B" else f"{b:.0f} B"
        b /= 1000
    return f"{b:.3g} PB"  # pragma: no cover


def format_table(costs: list[EntryCost]) -> str:
    """The per-entry table and the total, as text.

    Parameters
    ----------
    costs : list of EntryCost
        The entries' costs.

    Returns
    -------
    str
        The table.
    """
    head = (f"{'entry':<8} {'protocol':<12} {'N':>6} {'runs':>5} {'frames/run':>10} "
            f"{'kept/run':>8} {'frames':>9} {'CPU h':>10} {'frames h':>9} {'wall h/run':>10} "
            f"{'disk':>10}")
    lines = [head, "-" * len(head)]
    for c in costs:
        lines.append(f"{c.name:<8} {c.protocol:<12} {c.n_particles:>6} {c.runs:>5} "
                     f"{c.frames_per_run:>10} {c.kept_per_run:>8} {c.frames:>9} "
                     f"{_hours(c.cpu_hours):>10} {_hours(c.frame_hours):>9} "
                     f"{_hours(c.wall_hours_per_run):>10} {human_bytes(c.disk_bytes):>10}")
    lines.append("-" * len(head))
    lines.append(f"{'total':<8} {'':<12} {'':>6} {sum(c.runs for c in costs):>5} {'':>10} "
                 f"{'':>8} {sum(c.frames for c in costs):>9} "
                 f"{_hours(sum(c.cpu_hours for c in costs)):>10} "
                 f"{_hours(sum(c.frame_hours for c in costs)):>9} {'':>10} "
                 f"{human_bytes(sum(c.disk_bytes for c in costs)):>10}")
    return "\n".join(lines)


def _hours(h: float) -> str:
    if h >= 100:
        return f"{h:,.0f}"
    return f"{h:.3g}" if h >= 0.01 else f"{h:.1e}" if h > 0 else "0"


def check_positive(name: str, value: float) -> float:
    """Validate a positive number (a command-line option).

    Parameters
    ----------
    name : str
        The option's name, for the message.
    value : float
        Its value.

    Returns
    -------
    float
        ``value``.

    Raises
    ------
    ValueError
        If ``value`` is not positive.
    """
    if not (value > 0 and math.isfinite(value)):
        raise ValueError(f"{name} must be a positive number, got {value!r}")
    return value
