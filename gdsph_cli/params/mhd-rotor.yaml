# MHD rotor (paper Sect. 3.5; Toth 2000 first rotor; Balsara & Spicer 1999), t_end 0.15
# rho = 10 for r < 0.1 about the centre (unsmoothed: a second lattice cut at r = 0.1), 1 outside;
# rigid rotation v0 = 2 at r = 0.1, Toth's linear velocity taper to 0 at r = 0.115; P = 1,
# B = (5/sqrt(4 pi), 0, 0) (the generator's defaults). nx = 48: 48 x 56 x 12 outer + about 10k
# inner = 42k particles.
# Only what this scene changes from the defaults is here (docs/parameters.md has them all;
# OUTDIR/used_params.yaml of a run holds the full resolved set).
ic:
  generator: mhd-rotor
  nx: 48              # the paper used 128 and 256 ([128, 148, 12]; the default is 256)
  Bx: 1.4104739588693906   # 5 / sqrt(4 pi) as this scene has always spelt it (1 ulp below the default's 5.0 / math.sqrt(4.0 * math.pi))
eos:
  gamma: 1.4          # Toth (2000) and the paper; the IC's gamma follows it
mhd:
  enabled: true       # cleaning, resistivity, tensile correction at their defaults (paper Sect. 3)
time:
  block_steps: false  # one global step, as this scene's validation was measured (docs/validation)
  t_end: 0.15         # Toth (2000) and the paper's Fig. 7
output:
  dir: out/mhd-rotor
  snapshot_dt: 0.025  # six slices on the way to t_end
