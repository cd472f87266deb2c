# Brio-Wu MHD shock tube (paper Sect. 3.3; Brio & Wu 1988), thin periodic box x in [0,4), t_end 0.2
# Left (rho, P, vx, vy, vz, Bx, By, Bz) = (1, 1, 0, 0, 0, 0.75, 1, 0) for x < 2, right (0.125, 0.1,
# 0, 0, 0, 0.75, -1, 0) (the generator's defaults); second (mirrored) interface at x = 0 == 4.
# Reference solution: gdsph_cli/data/refs/brio_wu_t0.2_n2048.csv (interface at x = 0 there: shift by 2).
# nx = 256, 12 x 12: 256 x 12 x 12 + 128 x 6 x 6 = 41472 particles. diffusion.shock stays off (the
# default): on, the L1 of v_x, v_y, P is 16-28 % lower at 3.5-4x the CPU
# (docs/validation/brio_wu/README.md; constant AV gains as much for free).
# Only what this scene changes from the defaults is here (docs/parameters.md has them all;
# OUTDIR/used_params.yaml of a run holds the full resolved set).
ic:
  generator: brio-wu
  nx: 256             # the paper (and the default): 1024 x 24 x 24; --set ic.nx=1024 --set ic.ny_left=24 --set ic.nz_left=24
  ny_left: 12         # rows across y on the left lattice (hcp: a multiple of 4); paper 24
  nz_left: 12         # layers across z on the left lattice (hcp: a multiple of 4); paper 24
eos:
  gamma: 2.0          # Brio & Wu (1988); the IC's gamma follows it
mhd:
  enabled: true       # cleaning, resistivity, tensile correction at their defaults (paper Sect. 3)
time:
  block_steps: false  # one global step, as this scene's validation was measured (docs/validation)
  t_end: 0.2          # Brio & Wu's time, that of the reference solution
output:
  dir: out/brio-wu
  snapshot_dt: 0.05   # four profiles on the way to t_end
