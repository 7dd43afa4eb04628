# Snakemake profile for a laptop or workstation: every job runs here, no scheduler.
#
#   snakemake --profile profiles/local                       # config.yaml, the default campaign
#   snakemake --profile profiles/local --configfile config/test.yaml
#
# simulate still runs `{resources.mpi} -np {resources.tasks} lmp` when a parameter set asks for
# more than one rank: `mpirun` from the pip `mpich` (in the venv's bin/) starts the ranks here.

# Run jobs as local processes.
executor: local

# CPUs to use; Snakemake never runs jobs whose threads add up to more (an MPI simulate job
# counts its ranks as threads). Raise it to your machine's core count.
cores: 2

# The greedy scheduler picks the next jobs at once; the ILP one only pays off for big DAGs with
# scarce resources.
scheduler: greedy

# A killed or failed simulation is retried once; it resumes from its last restart file.
retries: 1

# Rerun jobs that were running when Snakemake last stopped.
rerun-incomplete: true

# Carry on with independent jobs when one fails.
keep-going: true

# Log each job's shell command, and the log of a failed job.
printshellcmds: true
show-failed-logs: true

# One-rank runs start lmp directly; more ranks go through the pip mpich's mpirun.
set-resources:
  simulate:
    mpi: "'mpirun' if threads > 1 else ''"
