"""What a finished campaign's jobs cost, from Snakemake's benchmark files.

    python benchmarks/campaign_cost.py [results/benchmarks] [--configfile config.yaml]

Every ``prepare``, ``simulate`` and ``analyze`` job of the workflow writes a benchmark file
(``results/benchmarks/<entry>/...tsv``: wall seconds ``s`` and ``cpu_time``). This sums them per
entry and job kind (prepare, simulate, analyze, analyze pseudo-frictional) and in total. Wall
times grow with the load of a shared machine; the CPU times much less, so ``cpu / 2`` is the
estimate of the campaign alone on 2 cores (jobs that are not benchmarked -- aggregation,
figures, diagnostics -- take well under a minute together). With ``--configfile`` only the jobs
of that config's campaign are counted (a results directory may hold tables of variants an
earlier config had).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd


def job_paths(configfile: str | None) -> set[str] | None:
    """The benchmark files the config's campaign writes, or None (no config: all)."""
    if configfile is None:
        return None
    import yaml

    from jamflow.campaign.config import Campaign

    camp = Campaign.from_config(yaml.safe_load(Path(configfile).read_text()))
    paths = set()
    for run in camp.runs():
        bench = run.dir.replace("results/", "results/benchmarks/", 1)
        paths.add(f"{bench}/simulate.tsv")
        paths.add(f"results/benchmarks/{run.entry}/prepare/seed~{run.seed}.tsv")
        for a in camp.entry(run.entry).analyses:
            paths.add(f"{bench}/{a.key}/analyze.tsv")
    return paths


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root", nargs="?", default="results/benchmarks")
    ap.add_argument("--configfile", default=None, help="count only this campaign's jobs")
    args = ap.parse_args(argv)
    wanted = job_paths(args.configfile)
    rows = []
    for path in sorted(Path(args.root).rglob("*.tsv")):
        rel = "results/benchmarks/" + str(path.relative_to(args.root))
        if wanted is not None and rel not in wanted:
            continue
        t = pd.read_csv(path, sep="\t")
        kind = path.stem if path.stem in ("simulate", "analyze") else "prepare"
        if kind == "analyze" and "_pseudo~" in str(path):
            kind = "analyze (pseudo)"
        rows.append(dict(entry=path.relative_to(args.root).parts[0], kind=kind,
                         wall_s=float(t["s"].iloc[0]), cpu_s=float(t["cpu_time"].iloc[0])))
    if not rows:
        print(f"no benchmark files under {args.root}", file=sys.stderr)
        return 1
    df = pd.DataFrame(rows)
    table = df.groupby(["entry", "kind"]).agg(jobs=("wall_s", "size"), wall_s=("wall_s", "sum"),
                                              cpu_s=("cpu_s", "sum"))
    print(table.round(1).to_string())
    print(f"\n{len(df)} jobs: wall {df.wall_s.sum():.0f} s, cpu {df.cpu_s.sum():.0f} s "
          f"(alone on 2 cores about {df.cpu_s.sum() / 2 / 60:.1f} min)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
