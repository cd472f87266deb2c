# Orszag-Tang vortex (paper Sect. 3.4; Price et al. 2018), thin periodic box [0,1)^2 x 12 layers, to t = 1
# v = (-sin 2 pi y', sin 2 pi x', 0), B = B0 (-sin 2 pi y', sin 4 pi x', 0), x' = x - 1/2, y' = y - 1/2,
# B0 = 1/sqrt(4 pi); beta0 = 10/3, Mach 1, gamma 5/3 => P0 = 5/(12 pi), rho0 = 25/(36 pi) = 0.221
# (the generator's defaults). nx = 64: 64 x 74 x 12 = 56832 particles. time.t_end is the default 1,
# the end of the paper's Figs. 5-6.
# Only what this scene changes from the defaults is here (docs/parameters.md has them all;
# OUTDIR/used_params.yaml of a run holds the full resolved set).
ic:
  generator: orszag-tang
  nx: 64              # the paper used 128, 256, 512 ([128, 148, 12] ...; the default is 256)
mhd:
  enabled: true       # cleaning, resistivity, tensile correction at their defaults (paper Sect. 3)
time:
  block_steps: false  # one global step, as this scene's validation was measured (docs/validation)
output:
  dir: out/orszag-tang
  snapshot_dt: 0.1    # ten snapshots to t = 1 (docs/validation/orszag_tang reads t = 0.25, 0.5, 0.75, 1)
