# Sod shock tube, 3D thin periodic box x in [0,4) (paper Sect. 3.3 geometry, B = 0), t_end 0.2
# Left state (rho, P) = (1, 1) for x < 2, right (0.125, 0.1), v = 0; a second interface at
# x = 0 == 4. The generator's defaults (nx = 64, 12 x 12 on the left lattice, hcp) give
# 64 x 12 x 12 + 32 x 6 x 6 = 10368 particles (a minute or two on 1 core).
# Only what this scene changes from the defaults is here (docs/parameters.md has them all;
# OUTDIR/used_params.yaml of a run holds the full resolved set).
ic:
  generator: sod
time:
  block_steps: false  # one global step, as this scene's validation was measured (docs/validation)
  t_end: 0.2          # the usual Sod time (Sod 1978); scripts/validate/sod.py compares it with the exact solution
output:
  dir: out/sod
  snapshot_dt: 0.05   # four profiles on the way to t_end
