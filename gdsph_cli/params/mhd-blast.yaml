# Magnetised blast wave (paper Sect. 3.6; Stone et al. 2008; Price et al. 2018), t_end 0.02
# Uniform rho = 1 in [0,1)^3, P = 100 for r < 0.125 about the centre, 1 outside; gamma = 5/3;
# B = (10/sqrt 2, 0, 10/sqrt 2): beta_out = 0.02, beta_in = 2 (--set ic.beta_out=2e-3: strong field).
# The paper used N = 256^3; nx = 32: 32 x 36 x 40 = 46080 particles.
ic:
  generator: mhd-blast
  nx: 32            # particles along x (paper: 256)
  lattice: hcp
  rho: 1.0
  P_in: 100.0
  P_out: 1.0
  radius: 0.125
  beta_out: 0.02    # 2 P_out / B^2, sets |B| = 10
  direction: [1.0, 0.0, 1.0]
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
  t_end: 0.02
  max_steps: null
  courant: 0.4
  eta_acc: 0.175
  eta_diff: 0.1
  dt_max: null
output:
  dir: out/mhd-blast
  snapshot_dt: 0.005
  checkpoint_dt: null
  checkpoint_wall_minutes: 30.0
units:
  length_cm: 1.0
  mass_g: 1.0
  time_s: 1.0
