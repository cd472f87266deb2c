# Magnetised blast wave (paper Sect. 3.6; Stone et al. 2008; Price et al. 2018), t_end 0.02
# Uniform rho = 1 in [0,1)^3, P = 100 for r < 0.125 about the centre, 1 outside; gamma = 5/3;
# B = (10/sqrt 2, 0, 10/sqrt 2): beta_out = 0.02, beta_in = 2 (the generator's defaults;
# --set ic.beta_out=2e-3: strong field). nx = 32: 32 x 36 x 40 = 46080 particles.
# Only what this scene changes from the defaults is here (docs/parameters.md has them all;
# OUTDIR/used_params.yaml of a run holds the full resolved set).
ic:
  generator: mhd-blast
  nx: 32              # the paper (and the default) used 256^3
mhd:
  enabled: true       # cleaning, resistivity, tensile correction at their defaults (paper Sect. 3)
time:
  block_steps: false  # one global step, as this scene's validation was measured (docs/validation)
  t_end: 0.02         # the time of the paper's Fig. 8 slices (docs/validation/blast)
output:
  dir: out/mhd-blast
  snapshot_dt: 0.005  # four slices on the way to t_end
