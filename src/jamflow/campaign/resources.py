"""What each workflow job asks its executor for: memory and run time per rule.

The rules' resource requests (``workflow/rules/*.smk`` call these through ``common.smk``) come
from the campaign's entries and, for the simulations' run time, from the cost model of
:mod:`jamflow.campaign.costs`; :func:`check_resources` is the check the dry run makes with them
before any job starts, so a campaign that no declared limit could hold fails naming its entry.
"""

from __future__ import annotations

from jamflow.campaign.config import AnalysisSettings, Campaign, ConfigError, Entry
from jamflow.campaign.costs import run_cost

#: quasi-static relaxation steps per frame assumed for a simulate job's time request: ten
#: times jamflow.campaign.costs' typical figure, since a frame may take its whole qs_max_steps
RUNTIME_RELAX_STEPS = 2e5


def simulate_mem_mb(entry: Entry) -> int:
    """Memory (MB) of one LAMMPS job of an entry (simulate, and prepare: the same atoms).

    Parameters
    ----------
    entry : Entry
        The campaign entry.

    Returns
    -------
    int
        Megabytes.
    """
    return 500 + int(entry.parameters["N"]) // 10


def analyze_mem_mb(entry: Entry) -> int:
    """Memory (MB) of one analysis job (the frames of one run, one at a time).

    Parameters
    ----------
    entry : Entry
        The campaign entry.

    Returns
    -------
    int
        Megabytes.
    """
    return 500 + int(entry.parameters["N"]) // 5


def simulate_runtime(entry: Entry, rate: float, attempt: int = 1) -> int:
    """Minutes for one simulation: 3x the cost model of :mod:`jamflow.campaign.costs` (LAMMPS on its
    ranks plus jamflow's conversion of every frame and the analysis of thinned frames in the
    job, quasi-static frames at RUNTIME_RELAX_STEPS), at least 10, times the attempt number.

    Parameters
    ----------
    entry : Entry
        The campaign entry.
    rate : float
        Shear rate of the run (1/τ; 0 quasi-static).
    attempt : int
        Snakemake's attempt number (a retry gets more time).

    Returns
    -------
    int
        Minutes.
    """
    run = run_cost(entry, rate, relax_steps=RUNTIME_RELAX_STEPS)
    minutes = (run.lammps_seconds / entry.ranks + run.in_job_seconds) / 60
    return int(max(10, 3 * minutes) * attempt)


def analyze_runtime(settings: AnalysisSettings, attempt: int = 1) -> int:
    """Minutes for one analysis job; a pseudo-frictional one solves LPs, 6-54 s a frame at
    N = 2304 (benchmarks/bench_pseudofrictional.py): the paper's F0, 501 frames, needs hours.

    Parameters
    ----------
    settings : AnalysisSettings
        The analysis variant.
    attempt : int
        Snakemake's attempt number.

    Returns
    -------
    int
        Minutes.
    """
    return (480 if settings.pseudo_mu is not None else 30) * attempt


def resource_needs(campaign: Campaign) -> list[dict]:
    """Per entry, the largest first-attempt request of each rule: rows of
    ``entry rule mem_mb runtime`` (runtime in minutes).

    Parameters
    ----------
    campaign : Campaign
        The campaign.

    Returns
    -------
    list of dict
        One row per entry and rule.
    """
    rows = []
    for e in campaign.entries.values():
        rows.append(dict(entry=e.name, rule="prepare", mem_mb=max(1000, simulate_mem_mb(e)),
                         runtime=10))
        rows.append(dict(entry=e.name, rule="simulate", mem_mb=simulate_mem_mb(e),
                         runtime=max(simulate_runtime(e, r) for r in e.rates)))
        rows.append(dict(entry=e.name, rule="analyze", mem_mb=analyze_mem_mb(e),
                         runtime=max(analyze_runtime(a) for a in e.analyses)))
    return rows


def check_resources(campaign: Campaign, mem_mb: float | None, runtime: float | None,
                    mem_source: str = "limits.mem_mb", runtime_source: str = "limits.runtime"
                    ) -> list[dict]:
    """Refuse a campaign with a job that no declared resource could hold; return the needs.

    ``mem_mb`` / ``runtime`` (minutes) are the largest a job may ask for (None: no limit);
    ``*_source`` say where the limit comes from, for the message. Memory follows N, so an
    oversized entry is named by its ``N``; run time follows N, strain and rate.

    Parameters
    ----------
    campaign : Campaign
        The campaign.
    mem_mb : float or None
        Largest memory a job may ask for (MB).
    runtime : float or None
        Largest run time a job may ask for (minutes).
    mem_source : str
        Where ``mem_mb`` comes from.
    runtime_source : str
        Where ``runtime`` comes from.

    Returns
    -------
    list of dict
        :func:`resource_needs`.

    Raises
    ------
    ConfigError
        If a job needs more memory or time than allowed.
    """
    needs = resource_needs(campaign)
    for row in needs:
        where = f"campaign.{row['entry']}"
        e = campaign.entries[row["entry"]]
        if mem_mb is not None and row["mem_mb"] > mem_mb:
            raise ConfigError(
                f"{where}.N: {e.parameters['N']} disks need {row['mem_mb']} MB per "
                f"{row['rule']} job (the rule's mem_mb), more than the {int(mem_mb)} MB of "
                f"{mem_source}")
        if runtime is not None and row["runtime"] > runtime:
            raise ConfigError(
                f"{where}: a {row['rule']} job needs {row['runtime']} min (the rule's runtime "
                f"for N = {e.parameters['N']}, strain_max {e.strain_max}, rates {e.rates}), "
                f"more than the {runtime:g} min of {runtime_source}")
    return needs
