# The default jamflow campaign: every SI figure from small systems, on a 2-core laptop.
#   snakemake --cores 2
# Table I's sets at N = 256: finite-rate shear at three rates (two seeds each, at the time step
# the convergence study found converged: dt: converged, docs/guide/timestep.md) and quasi-static
# shear (four seeds of II to 0.2 and IV to 0.06) in steps of 0.005 (IV: 0.0025), and frictionless
# (F0 at phi = 0.84 to 0.2, and at 0.82 and 0.80 to 0.5, four seeds each, steps of 0.01), each step
# relaxed by the set's relaxer (IV: the SI's damped dynamics at their stability bound; the others:
# the quench) until balanced: max|F|, max|T| < 1e-9 and < 0.01 x the mean contact force, or every
# contact force < 1e-9 (checked again from the stored contacts: force_balanced in the tables). The full SI campaign, at Table I's dt, is config/paper.yaml.
# Every key is described in workflow/schemas/config.schema.yaml.

seeds: [1, 2]

campaign:
  I:                      # mu = 1, finite rate (SI Fig. 2)
    set: I
    protocol: finite_rate
    rates: [2.0e-3, 1.0e-3, 5.0e-4]
    N: 256
    strain_max: 0.5
    frame_interval: 0.01
    dt: converged         # I 0.02, III 0.005 (Table I: 0.002)
  III:                    # mu = 0.1, finite rate (SI Fig. 3)
    set: III
    protocol: finite_rate
    rates: [2.0e-3, 1.0e-3, 5.0e-4]
    N: 256
    strain_max: 0.5
    frame_interval: 0.01
    dt: converged         # I 0.02, III 0.005 (Table I: 0.002)
  II:                     # mu = 1, quasi-static (SI Figs. 5c, 6b): gamma_c 0.025-0.145 here
    set: II
    protocol: quasistatic
    N: 256
    seeds: [1, 2, 3, 4]
    strain_max: 0.2
    frame_interval: 0.005
  IV:                     # mu = 0.1, quasi-static (SI Figs. 1b, 4, 5a-b): jams within 0.01
    set: IV               # relaxed by damped dynamics, ~10x the quench's steps: to 0.06, not 0.15
    protocol: quasistatic
    N: 256
    seeds: [1, 2, 3, 4]
    strain_max: 0.06
    frame_interval: 0.0025
    analysis:
      weak_as_sliding: true   # SI section V.B
  F0:                     # frictionless reference at phi = 0.84 ~ phi_J (SI Fig. 6a)
    set: F0
    protocol: quasistatic
    N: 256
    seeds: [1, 2, 3, 4]
    strain_max: 0.2
    frame_interval: 0.01
    epsilon_scan: []
  F0_82:                  # frictionless below phi_J: the states ref. [9] analysed (Fig. 6c-d)
    set: F0
    protocol: quasistatic
    N: 256
    seeds: [1, 2, 3, 4]
    strain_max: 0.5
    frame_interval: 0.01
    epsilon_scan: []
    overrides: {phi: 0.82}
  F0_80:
    set: F0
    protocol: quasistatic
    N: 256
    seeds: [1, 2, 3, 4]
    strain_max: 0.5
    frame_interval: 0.01
    epsilon_scan: []
    overrides: {phi: 0.80}

analysis:
  epsilon: null           # the SI's 1e-12 for mu = 1, 1e-8 for mu = 0.1
  weak_as_sliding: false
  contacts: geometric
  epsilon_scan: [1.0e-3, 1.0e-6, 1.0e-8]
  # pseudo-frictional analysis of the mu = 0 entries (SI Fig. 6c-d): force-free frames,
  # contacts by gap < 1e-4 small diameters, mobilization by the least-friction LP vertex;
  # more gaps with contact_gap_scan (benchmarks/pseudo_gap_scan.py scans them outside the
  # campaign's budget)
  contact_gap: 1.0e-4
  pseudo_rule: least_friction

aggregate:
  bin_widths: {Z_mu: 0.1, Z_NR: 0.1, Z: 0.1, strain: 0.02}

figures:
  sample_entry: IV
  sample_frame: 20        # gamma = 0.05: the sample (seed 1), jammed
