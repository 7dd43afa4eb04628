# How docs/figures/ is drawn from frames.csv.gz (the default campaign's per-frame table):
#   jamflow figures redraw docs/figures        (make docs-figures)
# The options are those config.yaml gives the campaign's figure rules (workflow/rules/figures.smk).
# fig1b.png and packing.png need a frame's contacts: they come from make campaign (make docs-tables).
bin_widths: {Z_mu: 0.1, Z_NR: 0.1, Z: 0.1, strain: 0.02}
figures:
  fig2: {mu: 1.0}
  fig3: {mu: 0.1}
  fig4: {mu: 0.1}
  fig5: {mu_a: 0.1, mu_c: 1.0}
  fig6: {mu_a: 0.0, mu_b: 1.0, contact_gap: 1.0e-4, rule: least_friction}
  fig6_strain: {contact_gap: 1.0e-4, rule: least_friction}
  relaxation: {}
