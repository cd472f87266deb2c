# Kelvin-Helmholtz instability with smoothed interfaces (McNally et al. 2012 eq. 1; paper Sect. 3.7, B = 0)
# Box [0,1) x [0,1) x thin z; inner stream 0.25 <= y < 0.75 with rho = 2, v_x = +0.5; outer
# rho = 1, v_x = -0.5; P = 2.5; seed v_y = 0.01 sin(4 pi x). Profiles of width delta = 0.025
# (default) from one mapped lattice; nx = 64 (default), 8 layers: 40k particles. The paper used
# nx = 256 with 12 layers (try --set ic.nx=256 --set ic.nz_layers=16, about 1.8M particles).
# Only what this scene changes from the defaults is here (docs/parameters.md has them all;
# OUTDIR/used_params.yaml of a run holds the full resolved set).
ic:
  generator: kh
  nz_layers: 8        # half the default 16, for speed; hcp: multiples of 8 fit the inner lattice best (ics/kh.py)
  interface: smooth   # McNally et al. (2012) eq. (1) profiles: a converging reference, unlike the sharp contact
time:
  block_steps: false  # one global step, as this scene's validation was measured (docs/validation)
  t_end: 2.0          # growth rate 4 pi sqrt(2) / 3 = 5.9 (Chandrasekhar 1961): the linear phase and saturation
output:
  dir: out/kh-smooth
  snapshot_dt: 0.1    # the mode amplitude (analysis.kh) is read from the snapshots
