"""The Snakemake workflow: dry runs, lint, config validation, edit-and-rerun, one real run.

The real run executes every rule of config/test.yaml (N = 32, a few frames) in a temporary
copy of the workflow; the edit tests then change that copy's config and check with dry runs
which jobs Snakemake plans.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def snakemake(*args, cwd=ROOT, check=True, timeout=900):
    env = dict(os.environ)
    env["PATH"] = f"{BIN}{os.pathsep}{env.get('PATH', '')}"
    proc = subprocess.run(
        [str(BIN / "snakemake"), *args], cwd=cwd, env=env, capture_output=True, text=True,
        timeout=timeout,
    )
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{proc.stdout}\n{proc.stderr}")
    return proc


def planned_jobs(output: str) -> dict[str, int]:
    """Job counts from the 'Job stats' table of a dry run."""
    stats = output.split("Job stats:")[-1]
    counts = {}
    for line in stats.splitlines():
        m = re.match(r"^(\w+)\s+(\d+)$", line.strip())
        if m and m.group(1) != "total":
            counts[m.group(1)] = int(m.group(2))
    return counts


def copy_workflow(dest: Path) -> Path:
    for name in ("Snakefile", "config.yaml"):
        shutil.copy(ROOT / name, dest / name)
    for name in ("workflow", "config", "envs"):
        shutil.copytree(ROOT / name, dest / name)
    return dest


def expected_counts(config: dict) -> dict[str, int]:
    """Jobs per rule of a fresh campaign, counted from the config by hand."""
    seeds_default = config.get("seeds", [1, 2])
    n_prepare = n_sim = n_ana = 0
    for spec in config["campaign"].values():
        seeds = spec.get("seeds", seeds_default)
        rates = spec.get("rates", []) if spec["protocol"] == "finite_rate" else [0]
        n_prepare += len(seeds)
        n_sim += len(seeds) * len(rates)
        scan = spec.get("epsilon_scan")
        if scan is None:
            scan = (config.get("analysis", {}).get("epsilon_scan", [1e-3, 1e-6, 1e-8])
                    if spec["protocol"] == "quasistatic" else [])
        # the default epsilon (SI: 1e-12 for mu = 1, 1e-8 for mu = 0.1) may already be scanned
        mu = {"I": 1.0, "II": 1.0, "III": 0.1, "IV": 0.1, "F0": 0.0}[spec["set"]]
        default = spec.get("analysis", {}).get("epsilon") or (1e-12 if mu >= 1 else 1e-8)
        n_ana += len(seeds) * len(rates) * (len({default, *scan}) + n_pseudo(config, spec, mu))
    return {"parameters": len(config["campaign"]), "prepare": n_prepare,
            "simulate": n_sim, "analyze": n_ana, "diagnostics": n_sim}


def n_pseudo(config, spec, mu) -> int:
    """Pseudo-frictional analyses (SI Fig. 6c-d) of a quasi-static frictionless entry: by
    default mu = inf and mu = 1, each at the contact gap and every other gap of the scan."""
    if spec["protocol"] != "quasistatic" or mu != 0:
        return 0
    analysis = {**config.get("analysis", {}), **spec.get("analysis", {})}
    gaps = {analysis.get("contact_gap", 1e-4), *analysis.get("contact_gap_scan", [])}
    return len(analysis.get("pseudo_frictional", ["inf", 1.0])) * len(gaps)


@pytest.mark.parametrize("configfile", ["config.yaml", "config/test.yaml", "config/paper.yaml"])
def test_dry_run_plans_the_campaign(tmp_path, configfile):
    # in a fresh copy: the checkout itself may hold results of an earlier campaign
    work = copy_workflow(tmp_path)
    proc = snakemake("-n", "--cores", "2", "--configfile", configfile, cwd=work)
    counts = planned_jobs(proc.stdout)
    config = yaml.safe_load((ROOT / configfile).read_text())
    for rule, n in expected_counts(config).items():
        assert counts.get(rule) == n, (rule, counts)
    assert counts["aggregate"] == 1 and counts["all"] == 1


def test_lint_is_clean():
    proc = snakemake("--lint")
    assert "Congratulations" in proc.stdout + proc.stderr


BAD_CONFIGS = [
    # (change to the test config, text the error must contain)
    (lambda c: c["campaign"]["I"].update(set="V"), ["campaign.I.set", "unknown parameter set",
                                                     "'V'", "III"]),
    (lambda c: c["campaign"]["I"].update(rates=[-1e-3]), ["rates", "-0.001"]),
    (lambda c: c["campaign"]["II"].update(strain_max=0.01, frame_interval=0.02),
     ["campaign.II.strain_max", "below the frame interval"]),
    (lambda c: c["campaign"]["I"].update(rats=[1e-3]), ["rats"]),
    (lambda c: c.update(seeds="one"), ["seeds", "'one'"]),
    (lambda c: c["analysis"].update(contacts="all"), ["contacts", "geometric", "force"]),
    (lambda c: c["campaign"]["I"].update(protocol="slow"), ["protocol", "finite_rate"]),
    (lambda c: c["analysis"].update(rattler_rule="both"), ["rattler_rule", "one_contact"]),
    # no machine holds it: refused by the rules' own mem_mb before any job
    (lambda c: c["campaign"]["I"].update(N=1000000000), ["campaign.I.N", "100000500 MB"]),
    (lambda c: c.update(limits={"runtime": 5}), ["a prepare job needs 10 min",
                                                 "limits.runtime"]),
    (lambda c: c["analysis"].update(pseudo_frictional=[-1.0]), ["pseudo_frictional"]),
]


@pytest.mark.parametrize("mutate,needles", BAD_CONFIGS)
def test_bad_config_fails_before_any_job_naming_the_key(tmp_path, mutate, needles):
    config = yaml.safe_load((ROOT / "config/test.yaml").read_text())
    mutate(config)
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(config))
    proc = snakemake("-n", "--cores", "1", "--configfile", str(bad), check=False)
    assert proc.returncode != 0
    text = proc.stdout + proc.stderr
    for needle in needles:
        assert needle in text, (needle, text[-2000:])
    assert "Job stats" not in text


@pytest.fixture(scope="module")
def finished_campaign(tmp_path_factory):
    """The tiny test campaign, run for real through every rule."""
    work = copy_workflow(tmp_path_factory.mktemp("campaign"))
    snakemake("--cores", "2", "--configfile", "config/test.yaml", cwd=work, timeout=1800)
    return work


@pytest.mark.slow
def test_real_run_produces_tables_and_figures(finished_campaign):
    work = finished_campaign
    config = yaml.safe_load((work / "config/test.yaml").read_text())
    frames = pd.read_csv(work / "results/aggregate/frames.csv")
    binned = pd.read_csv(work / "results/aggregate/binned.csv")
    # every run contributes 1 + strain_max / frame_interval frames per analysis variant
    n_expected = 0
    for spec in config["campaign"].values():
        seeds = spec.get("seeds", config["seeds"])
        rates = spec.get("rates", [0]) if spec["protocol"] == "finite_rate" else [0]
        scan = spec.get("epsilon_scan", config["analysis"]["epsilon_scan"]
                        if spec["protocol"] == "quasistatic" else [])
        n_frames = round(spec["strain_max"] / spec["frame_interval"]) + 1  # and frame 0
        mu = {"I": 1.0, "II": 1.0, "III": 0.1, "IV": 0.1, "F0": 0.0}[spec["set"]]
        n_variants = len({1e-12 if mu >= 1 else 1e-8, *scan}) + n_pseudo(config, spec, mu)
        n_expected += len(seeds) * len(rates) * n_variants * n_frames
    assert len(frames) == n_expected
    # every row carries the stress; the pseudo-frictional rows of frames with finite forces
    # (not inputs of that procedure) have no graph
    for col in ("pressure", "sxy", "shear_stress"):
        assert np.isfinite(frames[col]).all(), col
    skipped = frames["pseudo_force_free"].astype(str).str.lower() == "false"
    assert (frames.loc[skipped, "pressure"] >= 1e-7).all()
    assert (frames.loc[skipped, "analysis_mode"] == "pseudo_frictional").all()
    analysed = frames[~skipped]
    for col in ("Z", "P_inf"):
        assert np.isfinite(analysed[col]).all() and frames.loc[skipped, col].isna().all(), col
    # per-non-rattler numbers are NaN exactly in frames without a non-rattler
    empty = analysed["n_nonrattlers"] == 0
    for col in ("Z_NR", "n_m", "Z_mu"):
        assert (np.isfinite(analysed[col]) == ~empty).all(), col
    # a positive shear rate is resisted: positive shear stress once the run is under way
    sheared = frames[(frames.protocol == "finite_rate") & (frames.strain > 0)]
    assert (sheared["shear_stress"] > 0).mean() > 0.9
    assert set(binned["by"]) == set(config["aggregate"]["bin_widths"])
    assert np.isfinite(binned["mean"]).all()
    assert (binned["count"] >= 1).all()
    # strain bins hold one frame per seed and run at each strain
    strain_rows = binned[(binned.by == "strain") & (binned.quantity == "Z")]
    assert strain_rows["count"].sum() == len(analysed)
    for fig in ("fig1b", "fig2", "fig3", "fig4", "fig5", "fig6", "fig6_strain", "packing"):
        png = work / f"results/figures/{fig}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", fig
        assert png.stat().st_size > 5000
        assert (work / f"results/figures/{fig}.pdf").read_bytes()[:4] == b"%PDF"


@pytest.mark.slow
def test_every_quasistatic_frame_is_force_balanced(finished_campaign):
    # the residuals in the table come from each frame's stored contacts (jamflow.io.forcebalance),
    # not from LAMMPS's counters; recompute them from the run files as well
    from jamflow.io.forcebalance import frame_balance
    from jamflow.io.runfile import open_run

    work = finished_campaign
    frames = pd.read_csv(work / "results/aggregate/frames.csv")
    qs = frames[frames.protocol == "quasistatic"]
    assert len(qs) > 0
    for col in ("force_balanced", "fmax_contacts", "tmax_contacts", "relax_steps", "relax_time"):
        assert col in frames.columns, col
    bad = qs[~qs.force_balanced.astype(bool)]
    assert bad.empty, bad[["set", "seed", "frame", "fmax_contacts", "tmax_contacts"]]
    assert (qs.fmax_contacts < 1e-9).all() and (qs.tmax_contacts < 1e-9).all()
    assert (qs[qs.strain > 0].relax_steps > 0).all() and (qs.relax_time >= 0).all()
    runs = sorted(work.glob("results/*/quasistatic/*/*/run.h5"))
    assert runs
    for path in runs:
        with open_run(path) as run:
            tol = run.attrs["params"]["qs_tol"]
            for fr in run:
                assert frame_balance(fr.arrays).balanced(tol), (path, fr.index)


@pytest.mark.slow
def test_nothing_left_to_do_after_the_run(finished_campaign):
    proc = snakemake("-n", "--cores", "2", "--configfile", "config/test.yaml",
                     cwd=finished_campaign)
    assert "Nothing to be done" in proc.stdout + proc.stderr


@pytest.mark.slow
def test_report_bundles_every_figure(finished_campaign, tmp_path):
    report = tmp_path / "report.zip"
    snakemake("--report", str(report), "--configfile", "config/test.yaml",
              cwd=finished_campaign)
    names = zipfile.ZipFile(report).namelist()
    for fig in ("fig1b", "fig2", "fig3", "fig4", "fig5", "fig6", "fig6_strain", "packing",
                "diagnostics"):
        assert any(name.endswith(f"{fig}.png") for name in names), fig


def edited_plan(work: Path, mutate) -> dict[str, int]:
    config = yaml.safe_load((work / "config/test.yaml").read_text())
    mutate(config)
    edited = work / "config/edited.yaml"
    edited.write_text(yaml.safe_dump(config))
    return planned_jobs(snakemake("-n", "--cores", "2", "--configfile", str(edited),
                                  cwd=work).stdout)


@pytest.mark.slow
def test_adding_a_seed_schedules_only_its_simulations(finished_campaign):
    plan = edited_plan(finished_campaign, lambda c: c.update(seeds=[1, 2, 3]))
    # entries I (2 rates) and III (1 rate) use the global seeds; II, IV, F0 list their own
    assert plan["prepare"] == 2 and plan["simulate"] == 3
    assert "parameters" not in plan


@pytest.mark.slow
def test_adding_a_rate_schedules_only_that_rate(finished_campaign):
    plan = edited_plan(finished_campaign,
                       lambda c: c["campaign"]["III"]["rates"].append(1.0e-3))
    assert plan["simulate"] == 2 and "prepare" not in plan


@pytest.mark.slow
@pytest.mark.parametrize("mutate", [
    lambda c: c["analysis"].update(epsilon=1e-6),
    lambda c: c["analysis"].update(weak_as_sliding=True),
    lambda c: c["analysis"].update(k=3, l=3),
    lambda c: c["analysis"].update(rattler_rule="angle"),
    lambda c: c["aggregate"]["bin_widths"].update(Z_mu=0.5),
])
def test_analysis_edits_never_rerun_a_simulation(finished_campaign, mutate):
    plan = edited_plan(finished_campaign, mutate)
    assert "simulate" not in plan and "prepare" not in plan and "parameters" not in plan
    assert plan.get("aggregate") == 1
