# MHD Kelvin-Helmholtz instability, smoothed interfaces (paper Sect. 3.7, Fig. 9 right; McNally eq. 1), t_end 3.2
# As mhd-kh but with McNally et al. (2012) eq. (1) profiles of width 0.025 for rho and v_x, from one
# mapped lattice; B = (0.1, 0, 0). The paper used nx = 256 ([256, 296, 12]); nx = 64, 8 layers: 40k.
ic:
  generator: mhd-kh
  nx: 64            # particles along x on the outer (rho = 1) lattice (paper: 256)
  nz_layers: 8      # box thickness in outer layers (hcp: multiples of 8 fit the inner lattice best)
  interface: smooth
  lattice: hcp
  rho_outer: 1.0
  rho_inner: 2.0
  v_outer: -0.5
  v_inner: 0.5
  P: 2.5
  amplitude: 0.01
  delta: 0.025      # McNally eq. (1) smoothing width (smooth interface only)
  B: [0.1, 0.0, 0.0]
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
  t_end: 3.2
  max_steps: null
  courant: 0.4
  eta_acc: 0.175
  eta_diff: 0.1
  dt_max: null
output:
  dir: out/mhd-kh-smooth
  snapshot_dt: 0.1
  checkpoint_dt: null
  checkpoint_wall_minutes: 30.0
units:
  length_cm: 1.0
  mass_g: 1.0
  time_s: 1.0
