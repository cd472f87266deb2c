"""The energy budget of the ideal MHD terms, exactly, on a lattice with a density gradient.

Without dissipation, dE_tot/dt = sum m v.a + sum m du/dt + d/dt sum m B^2/(2 rho). The last
term needs the rate of the summation density; it is taken here by finite differences of the
density solve (positions moved by +-delta v), independent of the pair loop's operators.
What the discrete equations leave over is then known in closed form (mhd/induction.py):
  * every formulation: the kernel-average term, the summation density's rate against the
    pair estimate sum_b m_b v_ab . grad Wbar0 (no f_a):
        R_W = sum_a m_a B_a^2/(2 rho_a^2) [sum_b m_b v_ab . grad Wbar0_ab - drho_a/dt];
  * the paper's GDSPH compression weight adds
        R_G = sum_a (m_a/rho_a) B_a^2/2 sum_b m_b [v_ab . grad Wbar_ab / rho_b
                                                   - v_ab . grad Wbar0_ab / rho_a],
    which mhd.induction = energy_conserving removes.
R_W and R_G are evaluated by a brute-force pair sum over all particles, with kernel
gradients from the kernel's definition. drho/dt enters dE/dt and R_W alike, so what must
hold to round-off is the pair loop's exchange between kinetic, thermal and magnetic energy,
    sum m v.a + sum m du/dt + sum (m/rho) B.dB/dt = sum m B^2/(2 rho^2) sum_b m_b v_ab.grad Wbar0 (+ R_G);
the finite difference shows that R_W, the part no choice of weights removes, is real.
"""
import numpy as np
import pytest
from gdsph_cli import kernels as K
from gdsph_cli.analysis.energy_budget import pair_sums
from gdsph_cli.solver import Solver

from test_mhd_core import _cfg, _lattice, _sync


def _stratified(cfg, nx=16, nyz=8, eps=0.3):
    """A lattice compressed as x -> x + eps sin(kx)/k (rho ~ 1/(1 + eps cos kx)), with a
    compressive and shearing velocity and an oblique, non-uniform field."""
    p, box = _lattice(cfg, nx, nyz)
    k = 2 * np.pi
    x = p.pos[:, 0].copy()
    p.pos[:, 0] = x + eps * np.sin(k * x) / k
    p.vel[:, 0] = 0.2 * np.sin(k * x)
    p.vel[:, 1] = 0.2 * np.cos(k * x) + 0.1 * np.sin(k * p.pos[:, 1] / box[1])
    p.B[:, 0] = 0.4
    p.B[:, 1] = 0.6 + 0.2 * np.cos(k * x)
    p.B[:, 2] = 0.3
    p.u[:] = 1.0
    _sync(p)
    return p, box


def _solve(cfg, shift=0.0):
    p, box = _stratified(cfg)
    p.pos[:] = (p.pos + shift * p.vel) % box
    s = Solver(cfg, p, box, [True] * 3)
    s.compute_rates(0.0)
    n = p.n_local
    o = np.argsort(p.ids[:n])
    return {k: p.arrays[k][:n][o].copy() for k in p.arrays if p.arrays[k].shape[0] >= n}, box


@pytest.mark.parametrize("formulation,induction", [("gdsph", "antisymmetric"),
                                                   ("gdsph", "energy_conserving"),
                                                   ("tsph", "antisymmetric")])
def test_ideal_mhd_energy_budget_is_the_known_discretisation_residual(formulation, induction):
    cfg = _cfg(formulation, dissipation=False, tensile_correction=False, induction=induction)
    cfg.sph.h_tolerance = 1e-12        # h(rho) solved tightly, so drho/dt is the summation rate
    cfg.sph.h_max_iterations = 100
    a, box = _solve(cfg)
    delta = 1e-5
    rdot = (_solve(cfg, delta)[0]["rho"] - _solve(cfg, -delta)[0]["rho"]) / (2 * delta)
    m, rho, B = a["mass"], a["rho"], a["B"]
    B2 = np.einsum("ij,ij->i", B, B)
    E_mag = np.sum(m * B2 / (2 * rho))
    dE = (np.sum(m * np.einsum("ij,ij->i", a["vel"], a["acc"])) + np.sum(m * a["udot"])
          + np.sum(m * np.einsum("ij,ij->i", B, a["dBdt"]) / rho)
          - np.sum(m * B2 / (2 * rho ** 2) * rdot))
    kid = K.kernel_id(cfg.sph.kernel)
    fa = a["fa"] if "fa" in a else np.ones_like(rho)
    s0, s1 = pair_sums(kid, K.kernel_sigma(kid), a["pos"], a["vel"], m, a["h"], rho, fa,
                       np.asarray(box, dtype=np.float64), np.ones(3, dtype=np.bool_))
    R_W = np.sum(m * B2 / (2 * rho ** 2) * (s0 - rdot))
    R_G = np.sum(m / rho * B2 / 2 * (s1 - s0 / rho))
    expected = R_W + (R_G if (formulation == "gdsph" and induction == "antisymmetric") else 0.0)
    print(formulation, induction, "dE/dt / E_mag", dE / E_mag, "R_W", R_W / E_mag,
          "R_G", R_G / E_mag)
    # both residuals are O(1e-2) E_mag per unit time here; the identity holds to round-off and
    # the finite-difference error of drho/dt
    assert abs(R_W) > 1e-3 * E_mag and abs(R_G) > 1e-3 * E_mag
    assert abs(dE - expected) < 1e-6 * E_mag
    # the analysis module's own evaluation (density solves of its own) gives the same rate
    from gdsph_cli.analysis.energy_budget import residual_rate
    r = residual_rate(cfg, a, box, [True] * 3)
    assert abs(r["R"] - expected) < 1e-6 * E_mag
