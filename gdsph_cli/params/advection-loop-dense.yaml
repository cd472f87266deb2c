# Field-loop advection with a dense loop, rho_in = 2 rho_out (paper Sect. 3.2, Delta = 2), 20 crossings
# As advection-loop but rho = 2 for r < 0.3 (a second, finer lattice of equal-mass particles cut at
# r = 0.3), uniform P = 1. nx = 64: about 31k particles.
# (12 layers need 16 inner layers, 6 % z strain; nz_layers: 16 fits better, 0.8 %.)
# Only what this scene changes from the defaults is here (docs/parameters.md has them all;
# OUTDIR/used_params.yaml of a run holds the full resolved set).
ic:
  generator: advection-loop
  nx: 64              # the paper used 256 ([256, 148, 12]) for the dense loop
  density_ratio: 2.0  # the paper's second case, Delta = 2
mhd:
  enabled: true       # the loop is a passive field: cleaning, resistivity, tensile correction at their defaults (paper Sect. 3)
time:
  block_steps: false  # one global step, as this scene's validation was measured (docs/validation)
  t_end: 20.0         # 20 crossings of the box, as the paper
output:
  dir: out/advection-loop-dense
  snapshot_dt: 1.0    # one snapshot per crossing
