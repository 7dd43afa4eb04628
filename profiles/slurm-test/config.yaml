# Snakemake profile for the one-node test cluster of .ci/slurm/up.sh (2 CPUs, no accounting).
# Used by tests/test_slurm.py:  snakemake --profile profiles/slurm-test --configfile config/test.yaml
# It is profiles/slurm with the values a tiny, accounting-free cluster needs; see that file for
# what each entry does on a real cluster.

# Submit every job with sbatch through snakemake-executor-plugin-slurm (pip extra `slurm`).
executor: slurm
# No account exists without accounting storage; guessing one (the plugin's default) fails.
slurm-no-account: true
# sacct answers nothing without slurmdbd, and the plugin then waits forever for jobs it cannot
# see; squeue asks slurmctld, which keeps finished jobs for MinJobAge (600 s in up.sh).
slurm-status-command: squeue
# The plugin's status interval starts here (default 40 s), grows by 10 s with every check that
# finds no finished job (up to 180 s) and drops back here when one has finished. The test jobs
# take seconds, so start low.
slurm-init-seconds-before-status-checks: 2
# Snakemake's own interval, used by the plugin only before its first check.
seconds-between-status-checks: 2
# Keep sbatch logs of successful jobs too, so that a failing test can show them.
slurm-keep-successful-logs: true
# At most 4 jobs in the queue at once: the node has 2 CPUs, more would only wait.
jobs: 4
# A group job asks for the summed CPUs of its members; capped here, or it stays pending forever
# on a 2-CPU node. Also the most CPUs any one submission may ask for.
cores: 2
# A failed job is resubmitted once, with its rule's attempt-dependent runtime.
retries: 1
# Outputs written on the node appear at once here (same file system).
latency-wait: 5
# Show the shell commands, and the reason of a failure, in the log the test reads.
printshellcmds: true
show-failed-logs: true
# analyze (and diagnostics) jobs go in group "analysis", 8 of its connected pieces per sbatch
# job: the tiny campaign's 12 analyze jobs become 2 submissions.
groups:
  - analyze=analysis
group-components:
  - analysis=8
# Every job asks for this unless its rule says otherwise (runtime in minutes).
default-resources:
  mem_mb: 500
  runtime: 10
# simulate runs LAMMPS under `{resources.mpi} -np {resources.tasks} lmp`. The rule sets
# threads = ranks, and Slurm gets --ntasks=<ranks> with one CPU per rank (cpus_per_task=1);
# without it sbatch would ask for ranks x threads CPUs. The plugin refuses mpi with tasks=1, so
# one-rank runs get mpi "" (lmp started directly) -- hence the expression on `threads`.
set-resources:
  simulate:
    cpus_per_task: 1
    mpi: "'mpirun' if threads > 1 else ''"
