# How docs/pseudo_large/ is drawn from frames.csv.gz (config/pseudo_large.yaml's per-frame table:
# F0 at phi = 0.82 and 0.80, N = 1024, 4 seeds each, to gamma = 0.5):
#   jamflow figures redraw docs/pseudo_large        (make docs-figures)
# The options are those the campaign's figure rules take from config/pseudo_large.yaml.
bin_widths: {Z_mu: 0.05, Z_NR: 0.05, Z: 0.05, strain: 0.02}
figures:
  fig6: {mu_a: 0.0, mu_b: 1.0, contact_gap: 1.0e-4, rule: least_friction}
  fig6_strain: {contact_gap: 1.0e-4, rule: least_friction}
