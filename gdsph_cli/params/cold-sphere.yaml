# Pressureless collapse of a uniform sphere, G = M = R = 1 (issue 15, docs/gravity.md).
# Every shell reaches the centre at t_ff = pi/2 sqrt(R^3/(2GM)) = 1.1107 (the cycloid,
# analysis/spherical_collapse.py); the half-mass radius follows it until the softening length.
ic:
  generator: cold-sphere
  nx: 24            # particles across the diameter: 7208 in the sphere
sph:
  kernel: cubic     # a cheap kernel: a cold collapse needs no high-order kernel
  neighbours: 58    # with the cubic spline (Price & Monaghan 2007's closed forms)
gravity:
  enabled: true     # the scene is self-gravity
  G: 1.0            # dimensionless scene
diffusion:
  thermal: false    # no shear, no mixing: nothing for it to do
time:
  block_steps: false  # one global step, as this scene's validation was measured (docs/validation)
  t_end: 1.05       # 0.945 t_ff: r_half has fallen to ~1/4 of its start
output:
  dir: out/cold-sphere
  snapshot_dt: 0.05 # r_half(t) against the cycloid
