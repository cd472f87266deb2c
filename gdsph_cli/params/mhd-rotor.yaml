# MHD rotor (paper Sect. 3.5; Toth 2000 first rotor; Balsara & Spicer 1999), t_end 0.15
# rho = 10 for r < 0.1 about the centre (unsmoothed: a second lattice cut at r = 0.1), 1 outside;
# rigid rotation v0 = 2 at r = 0.1, Toth's linear velocity taper to 0 at r = 0.115; P = 1,
# gamma = 1.4, B = (5/sqrt(4 pi), 0, 0). The paper used nx = 128 and 256 ([128, 148, 12]);
# nx = 48: 48 x 56 x 12 outer + about 10k inner = 42k particles.
ic:
  generator: mhd-rotor
  nx: 48            # particles along x of the outer lattice (paper: 128, 256)
  nz_layers: 12     # box thickness in outer-lattice layers (paper: 12)
  lattice: hcp
  rho_in: 10.0
  rho_out: 1.0
  r0: 0.1
  r1: 0.115         # velocity taper (Toth 2000); r1 = r0: none
  v0: 2.0
  P: 1.0
  Bx: 1.4104739588693906   # 5 / sqrt(4 pi)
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
  gamma: 1.4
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
  t_end: 0.15
  max_steps: null
  courant: 0.4
  eta_acc: 0.175
  eta_diff: 0.1
  dt_max: null
output:
  dir: out/mhd-rotor
  snapshot_dt: 0.025
  checkpoint_dt: null
  checkpoint_wall_minutes: 30.0
units:
  length_cm: 1.0
  mass_g: 1.0
  time_s: 1.0
