# The slow-rate campaign of issue 27: the SI's finite-rate claims decided with data.
#
#   jamflow plan --configfile config/slow_rates.yaml              # the cost
#   nice -n 19 snakemake --cores 2 --configfile config/slow_rates.yaml --rerun-incomplete
#   jamflow figures redraw docs/showcase --from results/aggregate/frames.csv   # table + figures
#   python benchmarks/rate_dependence.py docs/showcase/frames.csv.gz --compare 1.6e-3 5e-5
#
# It runs for hours on 2 cores: start it in a clone of its own (the results directory is the
# default campaign's), niced, and start the same command again after any stop: each run writes
# run.partial.h5 with restart files and resumes from its last complete frame.
#
# III (SI Fig. 3, mu = 0.1): N = 1024 at the SI's 5e-4 and 5e-6 and the decade between, 4 seeds to strain
#   0.5 at dt 0.01 (about 45 min of one core a seed at 5e-6): whether the mu = 0.1 transition
#   comes before Z_mu = 3. dt 0.01 is checked at 5e-5 by benchmarks/dt_convergence.py
#   (docs/guide/timestep.md).
# I (SI Fig. 2, mu = 1): N = 4096, 12 seeds at 5e-3, 1.6e-3, 5e-4 and 5e-5 (the showcase's
#   two decades less 1.6e-4), so that the width of P_inf's rise in Z_mu at 1.6e-3 and 5e-5 is
#   compared at three standard errors.

seeds: [1, 2, 3, 4]

campaign:
  III:                    # mu = 0.1 (SI Fig. 3): the SI's 5e-4 and 5e-6 and the decade between
    set: III
    protocol: finite_rate
    rates: [5.0e-4, 5.0e-5, 5.0e-6]
    N: 1024
    strain_max: 0.5
    frame_interval: 0.005
    dt: 0.01
  I:                      # mu = 1 (SI Fig. 2): 12 seeds, two decades of rate, same packings
    set: I
    protocol: finite_rate
    rates: [5.0e-3, 1.6e-3, 5.0e-4, 5.0e-5]
    N: 4096
    seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]
    strain_max: 0.5
    frame_interval: 0.01
    dt: converged

analysis:
  epsilon: null           # the SI's 1e-12 for mu = 1, 1e-8 for mu = 0.1
  weak_as_sliding: false
  contacts: geometric

aggregate:
  bin_widths: {Z_mu: 0.05, Z_NR: 0.05, Z: 0.05, strain: 0.02}

figures:
  sample_entry: I
