"""The GASOLINE2 / Cullen-Dehnen viscosity switch (physics.md 8.2) against a case worked by hand.

A cubic lattice carries the linear velocity field v = (-k x, s x, 0) (compression along x plus a
shear) and u = u0 (1 + g x), so the shock normal sum m_b u_b grad W is along x. On a cubic lattice
the normalised gradient estimate of a linear field is exact (sum m x_i x_j g = delta_ij norm / 3 by
symmetry), so for the particle at the centre, far from the periodic seam of the linear field:
    div v = -k,  D = n.(grad v).n = -k,  dv/ds = 1.5 (D - div v / 3) = -k,
    |S| = sqrt(k^2 + s^2/2),  R = 0 when the neighbours' old dv/ds/|S| are 0, so xi = 1/16,
    v_sig = max_b [(c_a + c_b)/2 - min(0, v_ab . r_hat_ab)], the self pair giving c_a,
which is evaluated here by brute force over the particles within 2h.
"""
import math

import numpy as np
import pytest

from gdsph_cli import config as C
from gdsph_cli import kernels as K
from gdsph_cli.particles import Particles
from gdsph_cli.solver import Solver

NX = 16
K_COMP = 0.3      # compression rate: v_x = -k x
SHEAR = 0.2       # v_y = s x
U0, G_U = 1.5, 0.2
ALPHA_MAX, DECAY_L = 4.0, 0.1


def _setup(kernel, ngb):
    cfg = C.config_from_dict({"ic": {"file": "x.h5"},
                              "sph": {"kernel": kernel, "neighbours": ngb},
                              "viscosity": {"alpha_max": ALPHA_MAX, "decay_l": DECAY_L}},
                             "<switch>", check_files=False)
    g = (np.arange(NX) + 0.5) / NX
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    pos = np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1)
    p = Particles(len(pos), C.features(cfg))
    p.pos[:] = pos
    p.mass[:] = 1.0 / NX**3
    p.ids[:] = np.arange(len(pos))
    p.h[:] = K.eta_for_neighbours(ngb) / NX
    x = pos[:, 0] - 0.5           # the field is linear about the centre
    p.vel[:, 0] = -K_COMP * x
    p.vel[:, 1] = SHEAR * x
    p.u[:] = U0 * (1.0 + G_U * x)
    p.vpred[:] = p.vel
    p.upred[:] = p.u
    return cfg, p


def _centre_id():
    i = j = k = NX // 2 - 1      # a lattice site next to the centre, x = 0.5 - 1/(2 NX)
    return (i * NX + j) * NX + k


def _by_hand(p, a):
    """div v, dv/ds, |S| and v_sig of particle a from the definitions of physics.md 8.2."""
    n = p.n_local
    dx = p.pos[a] - p.pos[:n]
    r = np.sqrt((dx * dx).sum(1))
    ngb = (r < 2.0 * p.h[a]) & (r > 0)
    cs = p.cs[:n]
    w = ((p.vel[a] - p.vel[:n])[ngb] * dx[ngb]).sum(1) / r[ngb]
    vsig = max(cs[a], float(np.max(0.5 * (cs[a] + cs[ngb]) - np.minimum(w, 0.0))))
    divv = -K_COMP
    dvds = 1.5 * (-K_COMP - divv / 3.0)
    S = math.sqrt(K_COMP**2 + 0.5 * SHEAR**2)
    return divv, dvds, S, vsig


@pytest.mark.parametrize("kernel,ngb", [("cubic", 58), ("wendland_c4", 200)])
def test_switch_alpha_against_hand_worked_compression(kernel, ngb):
    cfg, p = _setup(kernel, ngb)
    s = Solver(cfg, p, [1.0, 1.0, 1.0], [True] * 3)
    dt_since = 0.01
    t_old, t = 0.5, 0.5 + dt_since
    dvds_old = -0.1              # so dS/dt = (-k - dvds_old) / dt < 0: a shock builds up
    p.alpha[:] = 0.0
    p.dvds[:] = dvds_old
    p.dvds_S[:] = 0.0            # R = 0 -> xi = 1/16
    p.t_dvds[:] = t_old
    s.compute_rates(t)
    p = s.parts                  # re-sorted
    a = int(np.flatnonzero(p.ids[:p.n_local] == _centre_id())[0])
    divv, dvds, S, vsig = _by_hand(p, a)
    h = p.h[a]
    assert p.divv[a] == pytest.approx(divv, rel=1e-9)
    assert p.dvds[a] == pytest.approx(dvds, rel=1e-9)
    assert p.dvds_S[a] == pytest.approx(dvds / S, rel=1e-9)
    assert p.vsig[a] == pytest.approx(vsig, rel=1e-12)
    # the self pair: v_sig is c_a plus the approach speed, not the Courant c_a + c_b
    assert p.vsig[a] < 1.5 * p.cs[a]
    sdot = (dvds - dvds_old) / dt_since
    A = 2.0 * (1.0 / 16.0) * (2.0 * h) ** 2 * abs(sdot)
    alpha_loc = ALPHA_MAX * A / (vsig**2 + A)
    assert p.alpha[a] == pytest.approx(alpha_loc, rel=1e-9)
    assert 0.05 < alpha_loc < ALPHA_MAX       # the case is neither trivial nor saturated

    # decay: alpha above alpha_loc relaxes towards it on tau = h / (l v_sig)  (8.2 step 7)
    cfg, p = _setup(kernel, ngb)
    s = Solver(cfg, p, [1.0, 1.0, 1.0], [True] * 3)
    p.alpha[:] = 3.0
    p.dvds[:] = dvds_old
    p.dvds_S[:] = 0.0
    p.t_dvds[:] = t_old
    s.compute_rates(t)
    p = s.parts
    a = int(np.flatnonzero(p.ids[:p.n_local] == _centre_id())[0])
    tau = p.h[a] / (DECAY_L * vsig)
    want = alpha_loc + (3.0 - alpha_loc) * math.exp(-dt_since / tau)
    assert p.alpha[a] == pytest.approx(want, rel=1e-9)

    # start-up (no history): alpha = -alpha_max div v tau / (1 - div v tau)  (8.2 step 8)
    cfg, p = _setup(kernel, ngb)
    s = Solver(cfg, p, [1.0, 1.0, 1.0], [True] * 3)
    p.t_dvds[:] = -1.0
    s.compute_rates(t)
    p = s.parts
    a = int(np.flatnonzero(p.ids[:p.n_local] == _centre_id())[0])
    want = -ALPHA_MAX * divv * tau / (1.0 - divv * tau)
    assert p.alpha[a] == pytest.approx(want, rel=1e-9)
