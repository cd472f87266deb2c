# Orszag-Tang vortex (paper Sect. 3.4; Price et al. 2018), thin periodic box [0,1)^2 x 12 layers
# v = (-sin 2 pi y', sin 2 pi x', 0), B = B0 (-sin 2 pi y', sin 4 pi x', 0), x' = x - 1/2, y' = y - 1/2,
# B0 = 1/sqrt(4 pi); beta0 = 10/3, Mach 1, gamma 5/3 => P0 = 5/(12 pi), rho0 = 25/(36 pi) = 0.221.
# The paper used nx = 128, 256, 512 ([128, 148, 12] ...); nx = 64: 64 x 74 x 12 = 56832 particles.
ic:
  generator: orszag-tang
  nx: 64            # particles along x (paper: 128, 256, 512)
  nz_layers: 12     # box thickness in layers (paper: 12)
  lattice: hcp
  v0: 1.0
  B0: 0.28209479177387814   # 1 / sqrt(4 pi)
  beta0: 3.3333333333333335
  mach: 1.0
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
  gamma: 1.6666666666666667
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
  shock: false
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
  t_end: 1.0
  max_steps: null
  courant: 0.4
  eta_acc: 0.175
  eta_diff: 0.1
  dt_max: null
output:
  dir: out/orszag-tang
  snapshot_dt: 0.1
  checkpoint_dt: null
  checkpoint_wall_minutes: 30.0
units:
  length_cm: 1.0
  mass_g: 1.0
  time_s: 1.0
