# Circularly polarised Alfven wave (paper Sect. 3.1; Toth 2000; Gardiner & Stone 2008), t_end = 5 periods
# rho = 1, P = 0.1, B_par = 1, v_perp = B_perp = 0.1 (sin, cos) of 2 pi x_par, travelling at v_A = 1
# along theta = 30 deg in the x-y plane (the generator's defaults). lambda = 1 is not periodic in the
# paper's 3 x 1.5 x 1.5 box at 30 deg, so the box is fitted to 3 x 1 wavelengths: 3.4641 x 2 x 1.5
# (see ics/alfven.py). nx = 32: 32 x 22 x 16 = 11264 particles.
# Only what this scene changes from the defaults is here (docs/parameters.md has them all;
# OUTDIR/used_params.yaml of a run holds the full resolved set).
ic:
  generator: alfven-wave
  nx: 32              # the paper's coarsest (32 ... 128; the default is its finest): try --set ic.nx=64
mhd:
  enabled: true       # the wave is magnetic; cleaning, resistivity and the tensile correction at their defaults (paper Sect. 3)
time:
  block_steps: false  # one global step, as this scene's validation was measured (docs/validation)
  t_end: 5.0          # five wave periods (period = lambda / v_A = 1)
output:
  dir: out/alfven-wave
  snapshot_dt: 0.5    # twice per period: the phase and amplitude fit (analysis.alfven)
