# A tiny figure folder for tests/test_redraw.py: config/test.yaml's campaign (N = 32).
bin_widths: {Z_mu: 0.25, Z_NR: 0.25, Z: 0.25, strain: 0.02}
figures:
  fig2: {mu: 1.0}
  fig3: {mu: 0.1}
  fig5: {}
