# Sedov-Taylor blast wave in a uniform periodic box [0,1)^3, shock radius about 0.3 at t_end
# E = 1 shared by the 32 central particles, rho = 1, ambient pressure 1e-6 of the hot one (the
# generator's defaults; hcp, nx = 32: 32 x 36 x 40 = 46080 particles).
# Only what this scene changes from the defaults is here (docs/parameters.md has them all;
# OUTDIR/used_params.yaml of a run holds the full resolved set).
ic:
  generator: sedov
time:
  block_steps: false  # one global step, as this scene's validation was measured (docs/validation)
  t_end: 0.035        # R = 1.1517 (E t^2 / rho)^(1/5) (Sedov 1959, gamma = 5/3) reaches 0.3 at t = 0.0346
output:
  dir: out/sedov
  snapshot_dt: 0.005  # seven shock radii to compare with R(t)
