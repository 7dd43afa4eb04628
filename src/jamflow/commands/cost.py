"""``jamflow plan``: runs, frames, CPU hours and disk of a campaign config, before it starts.

The module is named for what it prints, the campaign's cost; a single run's plan is
:mod:`jamflow.simulate.plan`.

The config is checked as the workflow checks it (the JSON schema of
``workflow/schemas/config.schema.yaml`` when it is found, then :mod:`jamflow.campaign.config`), so a
bad config gets the same error here. The cost model and its measured defaults are in
:mod:`jamflow.campaign.costs`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

SCHEMA = Path("workflow") / "schemas" / "config.schema.yaml"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the options of ``jamflow cost`` to its sub-parser.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The sub-command's parser.
    """
    from jamflow.campaign import costs

    p.add_argument("--configfile", type=Path, default=Path("config.yaml"),
                   help="campaign config (default config.yaml)")
    p.add_argument("--atom-steps-per-second", type=float, default=None,
                   help="LAMMPS speed per core for every run (default: each run's damping "
                        "implementation's, measured by benchmarks/bench_simulate.py --compare: "
                        + ", ".join(f"{k} {v[0]:g}" for k, v in costs.DAMPING_SPEEDS.items())
                        + ")")
    p.add_argument("--relax-steps", type=float, default=costs.RELAX_STEPS_PER_FRAME,
                   help="relaxation steps per quasi-static frame, capped by each set's "
                        "qs_max_steps (default %(default)g, above the medians of the quench "
                        "measured by benchmarks/bench_relax.py and qs_jump.py)")
    p.add_argument("--contacts-per-particle", type=float, default=costs.CONTACTS_PER_PARTICLE,
                   help="stored contacts per particle, Z/2 (default %(default)g)")


def find_schema(configfile: Path) -> Path | None:
    """The workflow's schema: next to the config's repository, or under the current directory.

    Parameters
    ----------
    configfile : Path
        The config file.

    Returns
    -------
    Path or None
        The schema file, if found.
    """
    for root in [Path.cwd(), *configfile.resolve().parents]:
        if (root / SCHEMA).exists():
            return root / SCHEMA
    return None


def load_campaign(configfile: Path):
    """The validated :class:`~jamflow.campaign.config.Campaign` of a config file.

    Parameters
    ----------
    configfile : Path
        The config file (YAML).

    Returns
    -------
    Campaign
        The campaign.

    Raises
    ------
    FileNotFoundError
        If the config file does not exist.
    ValueError
        If it is not a mapping, or fails the schema or the campaign's validation.
    """
    from jamflow.campaign.config import Campaign
    from jamflow.campaign.schema import load_yaml, validate_config

    if not configfile.exists():
        raise FileNotFoundError(f"config file {configfile} does not exist")
    config = load_yaml(configfile) or {}
    if not isinstance(config, dict):
        raise ValueError(f"{configfile}: a config is a mapping of keys, "
                         f"got {type(config).__name__}")
    schema = find_schema(configfile)
    if schema is not None:
        validate_config(config, schema, source=f"{configfile} (schema {schema})")
    return Campaign.from_config(config)


def run(args: argparse.Namespace) -> int:
    """``jamflow cost``: the CPU time, wall time and disk a campaign needs.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of :func:`add_arguments`.

    Returns
    -------
    int
        Exit status: 0.
    """
    from jamflow.campaign import costs

    for name in ("atom_steps_per_second", "relax_steps", "contacts_per_particle"):
        if getattr(args, name) is not None:
            costs.check_positive("--" + name.replace("_", "-"), getattr(args, name))
    campaign = load_campaign(args.configfile)
    kw = dict(relax_steps=args.relax_steps, contacts_per_particle=args.contacts_per_particle)
    table = costs.campaign_costs(campaign, atom_steps_per_second=args.atom_steps_per_second,
                                 **kw)
    speed = ("each run at its damping's measured speed" if args.atom_steps_per_second is None
             else f"{args.atom_steps_per_second:g} atom-steps/s per core")
    print(f"campaign of {args.configfile}: {speed}, {args.relax_steps:g} relaxation steps per "
          f"quasi-static frame, {args.contacts_per_particle:g} contacts per particle")
    print(costs.format_table(table))
    print("CPU h: LAMMPS core-hours of the simulations and packings (ranks scale perfectly); "
          "frames h: jamflow's core-hours converting and analysing every frame; wall h/run: "
          "the longest simulate job (LAMMPS on its ranks, or the frame conversion beside it); "
          "disk: run files and packings (kept/run frames keep their arrays, the others only "
          "their analysis rows)")
    for entry, cost in zip(campaign.entries.values(), table, strict=True):
        print(costs.entry_notes(entry, cost, args.atom_steps_per_second, **kw))
    return 0
