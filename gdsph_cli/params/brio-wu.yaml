# Brio-Wu MHD shock tube (paper Sect. 3.3; Brio & Wu 1988), thin periodic box x in [0,4), t_end 0.2
# Left (rho, P, vx, vy, vz, Bx, By, Bz) = (1, 1, 0, 0, 0, 0.75, 1, 0) for x < 2, right (0.125, 0.1,
# 0, 0, 0, 0.75, -1, 0); gamma = 2; second (mirrored) interface at x = 0 == 4. Reference solution:
# gdsph_cli/data/refs/brio_wu_t0.2_n2048.csv (interface at x = 0 there: shift by 2).
# The paper used nx = 1024, 24 x 24 (--set ic.nx=1024 --set ic.ny_left=24 --set ic.nz_left=24);
# nx = 256, 12 x 12: 256 x 12 x 12 + 128 x 6 x 6 = 41472 particles.
ic:
  generator: brio-wu
  nx: 256           # particles along x in the left half (length 2); paper 1024
  ny_left: 12       # rows across y on the left lattice (hcp: a multiple of 4); paper 24
  nz_left: 12       # layers across z on the left lattice (hcp: a multiple of 4); paper 24
  lattice: hcp
  rho_left: 1.0     # rho_right = rho_left / 8 (right lattice spacing is twice the left)
  P_left: 1.0
  P_right: 0.1
  Bx: 0.75
  By_left: 1.0
  By_right: -1.0
sph:
  formulation: gdsph
  kernel: wendland_c4
  neighbours: 200
  fa_correction: true
  h_tolerance: 1.0e-4
  h_max_iterations: 30
  leaf_size: 8
  group_size: 32
eos:
  type: adiabatic
  gamma: 2.0
  cs0: null
  rho0: null
viscosity:
  enabled: true
  switch: cullen_dehnen
  alpha: 1.0
  beta: 2.0
  alpha_max: 4.0
  alpha_min: 0.0
  decay_l: 0.1
diffusion:
  thermal: true
  C: 0.03
  shock: false      # paper eqs. 31-33; true: L1 of v_x, v_y, P 16-28 % lower at 3.5-4x the CPU
                    # (docs/validation/brio_wu/README.md; constant AV gains as much for free)
mhd:
  enabled: true
  tensile_correction: true
  resistivity: true
  alpha_B: 0.5      # paper Sect. 3 default
  induction: antisymmetric   # the paper's dB/dt weights; energy_conserving: mhd/induction.py
  cleaning: true
  clean_factor: 1.0
  sigma_c: 1.0
  divB_error_limit: 0.1   # stop (last good state written) if sum h|div B| / sum |B| exceeds this
time:
  t_end: 0.2
  max_steps: null
  courant: 0.4
  eta_acc: 0.175
  eta_diff: 0.1
  dt_max: null
output:
  dir: out/brio-wu
  snapshot_dt: 0.05
  checkpoint_dt: null
  checkpoint_wall_minutes: 30.0
units:
  length_cm: 1.0
  mass_g: 1.0
  time_s: 1.0
