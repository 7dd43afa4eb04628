# Helpers shared by all rules: config validation and the campaign object that answers every
# question about runs and paths (the logic lives in src/jamflow/campaign/config.py, where it is
# tested).

import json
import os
import sys

from snakemake.exceptions import WorkflowError

from jamflow.campaign import resources as jr
from jamflow.campaign.config import Campaign, ConfigError
from jamflow.campaign.schema import ConfigSchemaError, load_yaml, validate_config

# jamflow's validation, as `jamflow plan` does it: schema defaults fill only what the user left
# out (never inside 'sets:' or 'overrides'), every parameter field is checked wherever it
# appears, and a key given twice in a config file is an error (jamflow.campaign.schema)
try:
    for _configfile in getattr(workflow, "configfiles", None) or []:
        load_yaml(_configfile)
    validate_config(config, workflow.source_path("../schemas/config.schema.yaml"))
    CAMPAIGN = Campaign.from_config(config)
except (ConfigError, ConfigSchemaError) as exc:
    raise WorkflowError(f"invalid config: {exc}") from None


def resource_limits():
    """(mem_mb, source, runtime, source): config limits, else --resources, else (local runs)
    this machine's memory; None where nothing is declared."""
    limits = config.get("limits") or {}
    declared = {k: workflow.global_resources[k] for k in ("mem_mb", "runtime")
                if k in workflow.global_resources}
    declared = {k: getattr(v, "value", v) for k, v in declared.items()}
    mem, mem_src = limits.get("mem_mb"), "limits.mem_mb"
    if mem is None and declared.get("mem_mb") is not None:
        mem, mem_src = declared["mem_mb"], "--resources mem_mb"
    if mem is None and workflow.local_exec:
        mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**20
        mem_src = "this machine (declare limits.mem_mb or --resources mem_mb for another)"
    runtime, rt_src = limits.get("runtime"), "limits.runtime"
    if runtime is None and declared.get("runtime") is not None:
        runtime, rt_src = declared["runtime"], "--resources runtime"
    return mem, mem_src, runtime, rt_src


_mem, _mem_src, _rt, _rt_src = resource_limits()
try:
    _needs = jr.check_resources(CAMPAIGN, _mem, _rt, _mem_src, _rt_src)
except ConfigError as exc:
    raise WorkflowError(f"invalid config: {exc}") from None
if workflow.is_main_process:
    for _entry in CAMPAIGN.entries:
        _jobs = ", ".join(f"{r['rule']} {r['mem_mb']} MB {r['runtime']} min"
                          for r in _needs if r["entry"] == _entry)
        print(f"jamflow: {_entry} per job (first attempt): {_jobs}", file=sys.stderr)


wildcard_constraints:
    entry="[^/]+",
    protocol="finite_rate|quasistatic",
    rate="[0-9.e+-]+",
    seed="[0-9]+",
    akey="eps~[^/]+",


def entry_of(wildcards):
    return CAMPAIGN.entry(wildcards.entry)


def rate_args(wildcards):
    if wildcards.protocol == "quasistatic":
        return ""
    return f"--rate {CAMPAIGN.rate_value(wildcards.entry, wildcards.rate)!r}"


def frame_interval_args(wildcards):
    step = entry_of(wildcards).frame_interval
    return "" if step is None else f"--frame-interval {step!r}"


def simulate_runtime(wildcards, attempt):
    """Minutes for one simulation (jamflow.campaign.resources.simulate_runtime)."""
    rate = (CAMPAIGN.rate_value(wildcards.entry, wildcards.rate)
            if wildcards.protocol == "finite_rate" else 0.0)
    return jr.simulate_runtime(entry_of(wildcards), rate, attempt)


def simulate_mem_mb(wildcards):
    return jr.simulate_mem_mb(entry_of(wildcards))


def prepare_mem_mb(wildcards):
    return max(1000, jr.simulate_mem_mb(entry_of(wildcards)))


def analyze_mem_mb(wildcards):
    return jr.analyze_mem_mb(entry_of(wildcards))


def analyze_runtime(wildcards, attempt):
    return jr.analyze_runtime(CAMPAIGN.analysis(wildcards.entry, wildcards.akey), attempt)


def figure_files():
    return expand("results/figures/{fig}.{ext}", fig=FIGURES, ext=("png", "pdf"))


FIGURES = ("fig1b", "fig2", "fig3", "fig4", "fig5", "fig6", "fig6_strain", "packing",
           "relaxation")


def sample_run():
    """The run whose frame Fig. 1b and the packing picture draw."""
    name = config["figures"].get("sample_entry")
    runs = CAMPAIGN.runs(name) if name else (
        [r for r in CAMPAIGN.runs() if r.protocol == "quasistatic"] or CAMPAIGN.runs())
    if not runs:
        raise WorkflowError(f"figures.sample_entry: no runs in entry {name!r}")
    return runs[0]


def figure_args(wildcards, fig=None):
    f = config["figures"]
    return {
        "fig2": f"--mu {f['fig2_mu']}",
        "fig3": f"--mu {f['fig3_mu']}",
        "fig4": f"--mu {f['fig4_mu']}",
        "fig6": f"--mu-a {f['fig6_mu_a']} --mu-b {f['fig6_mu_b']}",
    }[fig or wildcards.fig]


def pseudo_variant_args(wildcards):
    """The pseudo-frictional variant Fig. 6 (c, d) draws: the config's contact gap and rule."""
    a = config["analysis"]
    gap = a.get("contact_gap")
    return (f"--pseudo-rule {a.get('pseudo_rule', 'least_friction')}"
            + ("" if gap is None else f" --contact-gap {gap!r}"))


def write_parameters(path, log_path, entry):
    """The resolved parameter set of an entry, readable by `jamflow simulate --sets-file`."""
    with open(path, "w") as fh:
        fh.write(CAMPAIGN.parameters_json(entry))
    with open(log_path, "w") as fh:
        print(f"parameters of {entry} -> {path}", file=fh)
