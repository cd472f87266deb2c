# Evrard (1988) adiabatic collapse of a gas sphere, G = M = R = 1 (issue 15, docs/gravity.md).
# rho = 1/(2 pi r), u = 0.05, gamma = 5/3, at rest: it falls in, bounces at t ~ 1 and a shock
# runs out; E_pot(0) = -2/3. Isolated gravity with eps = h in a non-periodic box of 10 R;
# the 1D reference is analysis/spherical_collapse.py (docs/validation/evrard).
ic:
  generator: evrard
  nx: 28            # particles across the diameter: 11,536 in the sphere (58 gives ~1e5)
gravity:
  enabled: true     # the scene is self-gravity
  G: 1.0            # dimensionless scene (G = M = R = 1)
time:
  t_end: 3.0        # Evrard's energy curves run to t = 3
  # block time-steps (the default): the bounce needs 2^5 shorter steps in the core than at the edge
output:
  dir: out/evrard
  snapshot_dt: 0.1  # profiles at t = 0.8 and the energy curves
