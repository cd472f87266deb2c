# Field-loop advection, uniform density (paper Sect. 3.2; Gardiner & Stone 2005), 20 crossings
# Box [0,2) x [0,1) x 12 layers; A_z = 1e-3 (0.3 - r) about the centre, B = curl A (|B| = 1e-3,
# beta = 2e6); rho = 1, P = 1, v = (2, 1, 0): one crossing per unit time (the generator's
# defaults; PHANTOM adds v_z = 0.2236: --set "ic.velocity=[2, 1, 0.2236]").
# nx = 48: 48 x 28 x 12 = 16128 particles.
# Only what this scene changes from the defaults is here (docs/parameters.md has them all;
# OUTDIR/used_params.yaml of a run holds the full resolved set).
ic:
  generator: advection-loop
  nx: 48              # the paper used 128 ([128, 74, 12], the default); 48 runs the 20 crossings in minutes
mhd:
  enabled: true       # the loop is a passive field: cleaning, resistivity, tensile correction at their defaults (paper Sect. 3)
time:
  block_steps: false  # one global step, as this scene's validation was measured (docs/validation)
  t_end: 20.0         # 20 crossings of the box, as the paper (ics/advection_loop.py)
output:
  dir: out/advection-loop
  snapshot_dt: 1.0    # one snapshot per crossing: the loop's magnetic energy and shape over time
