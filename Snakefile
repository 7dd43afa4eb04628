# jamflow campaign: Table I parameter sets x seeds x shear rates -> LAMMPS -> rigidity -> figures.
#
#   snakemake --cores 2                         # the default campaign of config.yaml
#   snakemake --cores 2 --configfile config/test.yaml    # the tiny one CI runs
#   snakemake --profile profiles/slurm --configfile config/paper.yaml   # the SI at full size
#
# The data path: config.yaml -> workflow/rules/common.smk (validates, builds
# jamflow.campaign.config.Campaign) -> prepare.smk (parameters.json, packings) -> simulate.smk
# (run.h5 per run) -> analyze.smk (frames.csv per run and analysis variant) -> aggregate.smk
# (binned.csv) -> figures.smk.

from snakemake.utils import min_version

min_version("9.0")


# config.yaml is the default campaign; a --configfile replaces it instead of being merged
# into it, so a new sweep never inherits the default's entries.
if not workflow.overwrite_configfiles:

    configfile: "config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/prepare.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analyze.smk"
include: "workflow/rules/aggregate.smk"
include: "workflow/rules/figures.smk"


rule all:
    input:
        CAMPAIGN.run_files(),
        CAMPAIGN.frame_tables(),
        "results/aggregate/binned.csv",
        figure_files(),
        CAMPAIGN.diagnostics(),
    default_target: True
