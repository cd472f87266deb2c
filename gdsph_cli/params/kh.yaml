# Kelvin-Helmholtz instability with sharp interfaces (paper Sect. 3.7, B = 0; McNally et al. 2012)
# Box [0,1) x [0,1) x thin z; inner stream 0.25 <= y < 0.75 with rho = 2, v_x = +0.5; outer
# rho = 1, v_x = -0.5; P = 2.5; seed v_y = 0.01 sin(4 pi x) (the generator's defaults, McNally
# et al. 2012). Two lattices with spacing ratio 2^(1/3); nx = 64 (default), 8 layers: 57k
# particles (slow-ish on 1 core). The paper used nx = 256 with 12 layers (try --set ic.nx=256
# --set ic.nz_layers=16, about 1.8M particles).
# Only what this scene changes from the defaults is here (docs/parameters.md has them all;
# OUTDIR/used_params.yaml of a run holds the full resolved set).
ic:
  generator: kh
  nz_layers: 8        # half the default 16, for speed; hcp: multiples of 8 fit the inner lattice best (ics/kh.py)
time:
  block_steps: false  # one global step, as this scene's validation was measured (docs/validation)
  t_end: 2.0          # growth rate 4 pi sqrt(2) / 3 = 5.9 (Chandrasekhar 1961): the linear phase and saturation
output:
  dir: out/kh
  snapshot_dt: 0.1    # the mode amplitude (analysis.kh) is read from the snapshots
