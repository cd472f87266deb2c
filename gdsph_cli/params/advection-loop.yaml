# Field-loop advection, uniform density (paper Sect. 3.2; Gardiner & Stone 2005), 20 crossings
# Box [0,2) x [0,1) x 12 layers; A_z = 1e-3 (0.3 - r) about the centre, B = curl A (|B| = 1e-3,
# beta = 2e6); rho = 1, P = 1, v = (2, 1, 0): one crossing per unit time. The paper used nx = 128
# ([128, 74, 12]); nx = 48: 48 x 28 x 12 = 16128 particles.
ic:
  generator: advection-loop
  nx: 48            # particles along x of the outer lattice (paper: 128 uniform, 256 dense)
  nz_layers: 12     # box thickness in outer-lattice layers (paper: 12)
  lattice: hcp
  density_ratio: 1.0
  rho: 1.0          # outside the loop
  P: 1.0
  A0: 1.0e-3
  R0: 0.3
  velocity: [2.0, 1.0, 0.0]   # Gardiner & Stone 2005; PHANTOM adds v_z = 0.2236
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
  t_end: 20.0
  max_steps: null
  courant: 0.4
  eta_acc: 0.175
  eta_diff: 0.1
  dt_max: null
output:
  dir: out/advection-loop
  snapshot_dt: 1.0
  checkpoint_dt: null
  checkpoint_wall_minutes: 30.0
units:
  length_cm: 1.0
  mass_g: 1.0
  time_s: 1.0
