$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  jamflow campaign config. Every key has a description and a default; snakemake validates the
  config against this schema (filling in defaults) before any job runs, and
  jamflow.campaign.config.Campaign then checks what a schema cannot (known parameter sets, strain_max
  above the frame interval, ...).
type: object
additionalProperties: false
properties:
  seeds:
    description: "Seeds of the initial packings; every campaign entry runs each seed unless it lists its own."
    type: array
    items: {type: integer, minimum: 0}
    default: [1, 2]
  sets:
    description: >
      Extra parameter sets, or replacements of Table I's I-IV and the frictionless F0.
      Each maps a new name to fields of jamflow.params.ParameterSet; 'base: II' inherits the
      rest from a known set. Every field is checked as under an entry's 'overrides' (the
      same types, ranges and choices), and no default is filled in: what a set leaves out
      comes from its base.
    type: object
    default: {}
    additionalProperties:
      type: object
      x-field-group: parameters
      x-fill-defaults: false
      properties:
        base:
          description: "The set (built-in, or earlier under 'sets') whose other fields this one inherits."
          type: string
          x-local: true
  campaign:
    description: "The campaign entries. The entry name is the directory under results/."
    type: object
    default: {}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [protocol]
      properties:
        set:
          description: "Parameter set (I, II, III, IV, F0 or one from 'sets'); defaults to the entry name."
          type: string
        protocol:
          description: "finite_rate (Lees-Edwards at constant shear rate) or quasistatic (strain step, relax, frame)."
          type: string
          enum: [finite_rate, quasistatic]
          default: quasistatic
        rates:
          description: "Shear rates (1/time unit) of a finite_rate entry, each a separate run per seed."
          type: array
          items: {type: number, exclusiveMinimum: 0}
          default: []
        N:
          description: "Number of disks, overriding the set's N (Table I sizes are large; a laptop wants ~256)."
          type: integer
          minimum: 2
        strain_max:
          description: "Final shear strain of each run."
          type: number
          exclusiveMinimum: 0
          default: 0.3
        dt:
          description: >
            MD time step: 'table' (the set's, Table I's 0.002), 'converged' (the largest
            finite-rate dt of benchmarks/dt_convergence.py that agrees with Table I's within
            the seed-to-seed scatter; sets I and III), or a number (checked against the
            stability bound). jamflow plan prints the cost both ways.
          oneOf:
            - {type: string, enum: [table, converged]}
            - {type: number, exclusiveMinimum: 0}
          default: table
        frame_interval:
          description: "Strain between frames (quasi-static strain step); defaults to the set's delta_gamma. A finite-rate interval is rounded to a whole number of MD steps (the strain reached is recorded)."
          type: number
          exclusiveMinimum: 0
        overrides:
          description: >
            Any other field of the parameter set, e.g. {phi: 0.82, eta: 0.5}. The defaults
            below are the parameter set's own, shown for reference: they are never filled in
            (a field left out keeps the value of the entry's set). A field also given at the
            entry level (N) must agree with it.
          type: object
          default: {}
          x-field-group: parameters
          x-fill-defaults: false
          properties:
            relax:
              description: >
                Relaxer of a quasi-static strain step, a module of jamflow.relaxers (the enum is
                checked against that registry by tests/test_relaxers.py): quench (springs and
                Coulomb cap of the contact model alone, no contact or global damping; v and
                omega zeroed whenever F.v + T.omega < 0), damped (the SI's damped dynamics,
                eqs. 7-8, then a tail without contact damping, always run; the default of sets
                III and IV) or quench_damped (the quench down to relax_handoff, then damped
                dynamics with their tail). Default: the set's own (quench for I, II and F0).
              type: string
              enum: [damped, quench, quench_damped]
            relax_handoff:
              description: >
                For relax: quench_damped, the quench hands over to damped dynamics once
                max|F| and max|T| of the contact forces and torques are below relax_handoff x
                the pressure before the relaxation (a force, with sigma = 1).
              type: number
              exclusiveMinimum: 0
              default: 0.1
            relax_damped_steps:
              description: >
                For relax: quench_damped, the most steps of damped dynamics after the handoff;
                where they do not converge the quench finishes the relaxation from there.
              type: integer
              minimum: 1
              default: 100000
            relax_dt:
              description: >
                MD time step of the relaxation (the strain ramp stays at the set's dt), used by
                every phase; 0 means 0.9 of each phase's stability bound (quench: 0.094 for II,
                0.133 for IV, 0.163 for F0; damped dynamics: 0.0126, 0.133, 0.0155).
              type: number
              minimum: 0
              default: 0
            qs_tol:
              description: >
                A quasi-static frame is relaxed when max|F| and max|T| of the contact forces and
                torques are below qs_tol and below qs_tol_rel x its mean normal contact force,
                or when every contact force is below qs_tol; checked by LAMMPS (at half of
                each) and again in Python from the stored contacts (frame column
                force_balanced). A frame that reaches qs_max_steps is flagged not balanced.
              type: number
              exclusiveMinimum: 0
              default: 1.0e-9
            qs_tol_rel:
              description: >
                The relative part of the balance test (see qs_tol): max|F| below qs_tol_rel x
                the mean normal contact force, max|T| below qs_tol_rel x that force x the small
                radius.
              type: number
              exclusiveMinimum: 0
              exclusiveMaximum: 1
              default: 0.01
        seeds:
          description: "Seeds for this entry only (default the global 'seeds')."
          type: array
          items: {type: integer, minimum: 0}
        ranks:
          description: "MPI ranks of each LAMMPS run of this entry (the launcher comes from the profile)."
          type: integer
          minimum: 1
          default: 1
        store_every:
          description: >
            Keep a frame's particles and contacts only every k-th frame (and the last); the
            frames in between keep strain, box and LAMMPS's numbers plus the per-frame analysis
            rows that the simulate job computes for this entry's analysis variants, so the
            tables still cover every frame (changing the analysis then reruns the simulation).
          type: integer
          minimum: 1
          default: 1
        analysis:
          description: "Overrides of the global 'analysis' settings for this entry, checked as those are; a setting left out keeps the global one."
          type: object
          default: {}
          x-field-group: analysis
          x-fill-defaults: false
        epsilon_scan:
          description: "Extra mobilization thresholds to analyse (default the global epsilon_scan for quasistatic entries, none otherwise)."
          type: array
          items: {type: number, minimum: 0}
  analysis:
    description: "Per-frame rigidity analysis settings; their values name the analysis directory, so changing them never reruns a simulation."
    type: object
    additionalProperties: false
    default: {}
    x-field-group: analysis
    # The settings themselves (epsilon, weak_as_sliding, contacts, k, l, rattler_rule,
    # contact_gap, pseudo_rule, frame_analysis) are declared once, in
    # src/jamflow/analysis/options.py (OPTIONS): jamflow.campaign.schema adds their specs here.
    # These keys make several variants of them.
    properties:
      epsilon_scan:
        description: "Extra epsilons analysed on every quasistatic entry (SI Fig. 5 uses 1e-3, 1e-6, 1e-8)."
        type: array
        items: {type: number, minimum: 0}
        default: [1.0e-3, 1.0e-6, 1.0e-8]
      pseudo_frictional:
        description: "Friction coefficients of the pseudo-frictional analysis (SI Fig. 6c-d, the procedure of Vinutha & Sastry) run on every quasistatic entry with mu = 0: its force-free frames (P < 1e-7) analysed as frictional, every contact a double edge (inf) or mobilized where the force solution pseudo_rule puts it on the Coulomb limit. 'inf' or a number > 0; [] for none."
        type: array
        items:
          anyOf:
            - {type: number, exclusiveMinimum: 0}
            - {type: string, enum: [inf]}
        default: [inf, 1.0]
      contact_gap_scan:
        description: "Further contact gaps of the pseudo-frictional analysis, each a variant of its own (docs/guide/pseudo-frictional.md scans 1e-6, 1e-3, 1e-2)."
        type: array
        items: {type: number, exclusiveMinimum: 0}
        default: []
  limits:
    description: >
      The largest job this campaign may ask for; the dry run refuses an entry whose simulate,
      prepare or analyze job needs more (by the rules' own mem_mb and runtime), naming it.
      null: --resources mem_mb / runtime if given, else for local runs this machine's memory and
      no run-time limit.
    type: object
    additionalProperties: false
    default: {}
    properties:
      mem_mb:
        description: "Largest memory of one job in MB (e.g. the memory of a cluster node)."
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
      runtime:
        description: "Largest run time of one job in minutes (e.g. a partition's MaxTime)."
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
  aggregate:
    description: "Binning of per-frame numbers across seeds."
    type: object
    additionalProperties: false
    default: {}
    properties:
      bin_widths:
        description: "Bin width per binning variable (Z_mu, Z_NR, Z, strain)."
        type: object
        additionalProperties: {type: number, exclusiveMinimum: 0}
        default: {Z_mu: 0.1, Z_NR: 0.1, Z: 0.1, strain: 0.01}
  figures:
    description: "Which runs the single-sample figures draw."
    type: object
    additionalProperties: false
    default: {}
    properties:
      fig2_mu: {description: Friction of the finite-rate runs in Fig. 2., type: number, default: 1.0}
      fig3_mu: {description: Friction of the finite-rate runs in Fig. 3., type: number, default: 0.1}
      fig4_mu: {description: Friction of the quasi-static runs in Fig. 4., type: number, default: 0.1}
      fig5_mu_a: {description: Friction of Fig. 5 panels (a) and (b)., type: number, default: 0.1}
      fig5_mu_c: {description: Friction of Fig. 5 panel (c)., type: number, default: 1.0}
      fig6_mu_a: {description: Friction of Fig. 6 panel (a) (frictionless)., type: number, default: 0.0}
      fig6_mu_b: {description: Friction of Fig. 6 panel (b)., type: number, default: 1.0}
      sample_entry:
        description: "Campaign entry whose last frame Fig. 1b and the packing picture draw (default the first quasistatic entry)."
        type: [string, "null"]
        default: null
      sample_frame:
        description: "Frame index for Fig. 1b and the packing picture (negative counts from the end)."
        type: integer
        default: -1
