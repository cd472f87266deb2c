# MHD Kelvin-Helmholtz instability, smoothed interfaces (paper Sect. 3.7, Fig. 9 right; McNally eq. 1), t_end 3.2
# As mhd-kh but with McNally et al. (2012) eq. (1) profiles of width 0.025 for rho and v_x, from one
# mapped lattice; B = (0.1, 0, 0). nx = 64, 8 layers: 40k particles.
# Only what this scene changes from the defaults is here (docs/parameters.md has them all;
# OUTDIR/used_params.yaml of a run holds the full resolved set).
ic:
  generator: mhd-kh
  nx: 64              # the paper (and the default) used 256 with 12 layers ([256, 296, 12])
  nz_layers: 8        # half the default 16, for speed; hcp: multiples of 8 fit the inner lattice best (ics/kh.py)
  interface: smooth   # the paper's Fig. 9 right-hand column
mhd:
  enabled: true       # cleaning, resistivity, tensile correction at their defaults (paper Sect. 3)
time:
  block_steps: false  # one global step, as this scene's validation was measured (docs/validation)
  t_end: 3.2          # the last time of the paper's Figs. 9-10
output:
  dir: out/mhd-kh-smooth
  snapshot_dt: 0.1    # the mode amplitude (analysis.kh) is read from the snapshots
