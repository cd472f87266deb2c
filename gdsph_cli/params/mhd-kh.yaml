# MHD Kelvin-Helmholtz instability, sharp interfaces (paper Sect. 3.7; McNally et al. 2012 + B), t_end 3.2
# The kh scene (inner 0.25 <= y < 0.75: rho = 2, v_x = +0.5; outer rho = 1, v_x = -0.5; P = 2.5;
# seed v_y = 0.01 sin(4 pi x)) plus B = (0.1, 0, 0) along the flow (beta = 500), the generator's
# defaults. nx = 64, 8 layers: 57k particles.
# Only what this scene changes from the defaults is here (docs/parameters.md has them all;
# OUTDIR/used_params.yaml of a run holds the full resolved set).
ic:
  generator: mhd-kh
  nx: 64              # the paper (and the default) used 256 with 12 layers ([256, 296, 12])
  nz_layers: 8        # half the default 16, for speed; hcp: multiples of 8 fit the inner lattice best (ics/kh.py)
mhd:
  enabled: true       # cleaning, resistivity, tensile correction at their defaults (paper Sect. 3)
time:
  block_steps: false  # one global step, as this scene's validation was measured (docs/validation)
  t_end: 3.2          # the last time of the paper's Figs. 9-10
output:
  dir: out/mhd-kh
  snapshot_dt: 0.1    # the mode amplitude (analysis.kh) is read from the snapshots
