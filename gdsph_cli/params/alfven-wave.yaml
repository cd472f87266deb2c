# Circularly polarised Alfven wave (paper Sect. 3.1; Toth 2000; Gardiner & Stone 2008), t_end = 5 periods
# rho = 1, P = 0.1, B_par = 1, v_perp = B_perp = 0.1 (sin, cos) of 2 pi x_par, travelling at v_A = 1
# along theta = 30 deg in the x-y plane. lambda = 1 is not periodic in the paper's 3 x 1.5 x 1.5
# box at 30 deg, so the box is fitted to 3 x 1 wavelengths: 3.4641 x 2 x 1.5 (see ics/alfven.py).
# The paper used nx = 32 ... 128 (try --set ic.nx=64); nx = 32: 32 x 22 x 16 = 11264 particles.
ic:
  generator: alfven-wave
  nx: 32            # particles along x (paper: 32, 48, 64, 96, 128)
  lattice: hcp
  theta_deg: 30.0
  wavelength: 1.0
  box_nominal: [3.0, 1.5, 1.5]
  rho: 1.0
  P: 0.1
  B_parallel: 1.0
  amplitude: 0.1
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
  t_end: 5.0
  max_steps: null
  courant: 0.4
  eta_acc: 0.175
  eta_diff: 0.1
  dt_max: null
output:
  dir: out/alfven-wave
  snapshot_dt: 0.5
  checkpoint_dt: null
  checkpoint_wall_minutes: 30.0
units:
  length_cm: 1.0
  mass_g: 1.0
  time_s: 1.0
