# Snakemake profile for running a jamflow campaign on a SLURM cluster:
#
#   pip install -e ".[slurm]"                      # snakemake-executor-plugin-slurm
#   snakemake --profile profiles/slurm --configfile config/paper.yaml
#
# Run it on a login node, inside tmux/screen: Snakemake stays up for the whole campaign and
# submits one sbatch job per job (or per group) as their inputs appear. Stop it with Ctrl-C or
# SIGTERM (it then waits for its running jobs); SIGKILL leaves them queued.
#
# EDIT the two placeholders under default-resources (account, partition) before the first run.
# Everything that belongs to a cluster lives in this file, never in config.yaml, so that the same
# campaign config runs on a laptop (profiles/local) and here.

# Submit every job with sbatch (snakemake-executor-plugin-slurm, the pip extra `slurm`).
executor: slurm

# Jobs in the queue at once; mind your site's per-user limit on queued jobs.
jobs: 200

# Job status comes from squeue (asks slurmctld) rather than sacct (asks the accounting
# database). On a cluster without slurmdbd, sacct answers nothing and the plugin waits forever.
# squeue needs MinJobAge (scontrol show config) >= 3 x the first status interval below; when it
# is shorter the plugin switches to sacct by itself.
slurm-status-command: squeue

# Status checks start at this interval (plugin default 40 s), grow by 10 s with every check that
# finds no finished job (up to 180 s), and drop back to it when one has finished. Simulations
# run for hours, so there is nothing to gain from polling sooner.
slurm-init-seconds-before-status-checks: 40

# How many times a failed job is resubmitted. simulate's runtime grows with `attempt`, and a
# simulation killed at its time limit resumes from its last LAMMPS restart file, so a retry
# continues the run instead of starting over.
retries: 3

# A job that was running when Snakemake stopped is rerun (it resumes from its restart file).
rerun-incomplete: true

# Carry on with independent jobs when one fails; the failure is reported at the end.
keep-going: true

# Seconds to wait for outputs written on a compute node to show up on the login node's view of
# a network file system.
latency-wait: 60

# Log the shell command of each job, and the log of each failed job.
printshellcmds: true
show-failed-logs: true

# Keep each job's sbatch log (.snakemake/slurm_logs/...) even when it succeeded.
slurm-keep-successful-logs: true

# Bundle the short analysis jobs (one `analyze` per run and analysis variant, and the
# `diagnostics` plot of each): they form group "analysis" (the rules declare it; this line
# keeps `analyze` in it whatever the rule says), and up to 100 of the group's connected pieces
# go into one sbatch submission instead of one tiny job each. A bundle starts once all its
# inputs exist.
groups:
  - analyze=analysis
group-components:
  - analysis=100

# CPUs any one submission may ask for. A group job asks for the summed CPUs of the members it
# can run side by side; without this cap it asks for more than a node has and pends forever.
# Set it to the CPUs of one node of your partition.
cores: 32

# Resources of every job whose rule does not set its own. Memory in MB, runtime in minutes.
default-resources:
  # EDIT: your project's account (sbatch -A). Remove the line, or use `slurm-no-account: true`
  # above, where the cluster has no accounts.
  slurm_account: "EDIT_ME_account"
  # EDIT: the partition to use (sbatch -p); `sinfo -s` lists them.
  slurm_partition: "EDIT_ME_partition"
  mem_mb: 2000
  runtime: 60

# Per-rule overrides.
#
# simulate runs `{resources.mpi} -np {resources.tasks} lmp ...`: `tasks` MPI ranks of LAMMPS's
# domain decomposition. Its number of ranks comes from the campaign config (per parameter set,
# threads = ranks); here it becomes --ntasks=<ranks> with one CPU per rank (cpus_per_task=1;
# otherwise Slurm would get ranks x threads CPUs). mpi must be "" for one rank: the plugin
# refuses an MPI job with tasks=1, and "" makes jamflow run lmp directly.
#
# The launcher is a setting, not a constant: inside an sbatch job the pip mpich's `mpirun`
# starts a proper multi-rank LAMMPS; `srun --mpi=pmi2` with that mpich ran 60-170x slower on a
# test cluster, and a plain `srun -n 2` started two separate one-rank runs. With a site MPI
# that LAMMPS is built against, "srun" (or "srun --mpi=pmix") is the usual choice.
set-resources:
  simulate:
    cpus_per_task: 1
    mpi: "'mpirun' if threads > 1 else ''"
    # A run longer than the partition's MaxTime is rejected by sbatch outright. Then ask for
    # MaxTime (minutes) and raise `retries` above, so that attempts chain: each one resumes
    # from the last complete frame of run.partial.h5.
    # runtime: 2880
    # Uncomment to force one rank count for every parameter set, e.g. a whole node:
    # tasks: 32
    # Uncomment if MPI runs must stay on one node (shared-memory transport):
    # nodes: 1
    # Site-specific sbatch flags, e.g. a constraint:
    # constraint: "EDIT_ME_constraint"
