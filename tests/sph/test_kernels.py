"""Kernels: 3D normalisation, derivatives, and the SPH density of a uniform lattice."""
import math

import numpy as np
import pytest

from gdsph_cli import kernels as K
from gdsph_cli.particles import Particles
from gdsph_cli.solver import Solver
from gdsph_cli.config import config_from_dict

ALL = list(K.KERNEL_IDS)
NGB = {"cubic": 58, "quintic": 114, "wendland_c2": 100, "wendland_c4": 200, "wendland_c6": 200}


@pytest.mark.parametrize("name", ALL)
def test_kernel_integrates_to_one(name):
    """int W dV = 1 over the support 2h (physics.md 2), to 1e-6."""
    kid = K.kernel_id(name)
    s = K.kernel_sigma(kid)
    h = 0.37
    # Gauss-Legendre on each smooth piece of the piecewise kernels
    edges = np.unique(np.concatenate([[0.0, 2 * h], 2 * h * np.array([1 / 3, 1 / 2, 2 / 3])]))
    x, w = np.polynomial.legendre.leggauss(40)
    total = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        r = 0.5 * (b - a) * x + 0.5 * (a + b)
        f = np.array([K.W(kid, s, ri, h) for ri in r])
        total += 0.5 * (b - a) * np.sum(w * 4 * math.pi * r**2 * f)
    assert abs(total - 1.0) < 1e-6


@pytest.mark.parametrize("name", ALL)
def test_kernel_derivatives_match_finite_differences(name):
    kid = K.kernel_id(name)
    s = K.kernel_sigma(kid)
    h, e = 0.5, 1e-6
    for q in (0.2, 0.7, 1.1, 1.5, 1.9):
        r = q * h
        dWdr = (K.W(kid, s, r + e, h) - K.W(kid, s, r - e, h)) / (2 * e)
        assert K.g_r(kid, s, r, h) == pytest.approx(dWdr / r, rel=1e-6)
        dWdh = (K.W(kid, s, r, h + e) - K.W(kid, s, r, h - e)) / (2 * e)
        assert K.dW_dh(kid, s, r, h) == pytest.approx(dWdh, rel=1e-6)
    assert K.W(kid, s, 2 * h, h) == 0.0 and K.g_r(kid, s, 2.0001 * h, h) == 0.0
    assert np.isfinite(K.g_r(kid, s, 1e-12, h)) and K.g_r(kid, s, 1e-12, h) < 0


def test_eta_matches_physics_md():
    # physics.md 2.4: eta = 1.814 for 200 neighbours, 1.504 for 114
    assert K.eta_for_neighbours(200) == pytest.approx(1.814, abs=5e-4)
    assert K.eta_for_neighbours(114) == pytest.approx(1.504, abs=5e-4)


def _lattice_solver(name, ngb, n=14, formulation="gdsph", **sph):
    cfg = config_from_dict({"ic": {"file": "unused.h5"}, "sph": {"kernel": name, "neighbours": ngb,
                            "formulation": formulation, "h_tolerance": 1e-6, **sph}},
                           "<test>", check_files=False)
    g = (np.arange(n) + 0.5) / n
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    N = n**3
    from gdsph_cli.config import features
    p = Particles(N, features(cfg))
    p.pos[:] = np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1)
    p.mass[:] = 1.0 / N
    p.ids[:] = np.arange(N)
    p.u[:] = p.upred[:] = 1.0
    p.h[:] = 1.3 * K.eta_for_neighbours(ngb) / n     # deliberately off: the iteration finds h
    if p.has("t_dvds"):
        p.t_dvds[:] = -1
    return Solver(cfg, p, [1.0, 1.0, 1.0], [True] * 3), p


@pytest.mark.parametrize("name", ALL)
def test_uniform_lattice_density_exact(name):
    """A periodic cubic lattice of density 1: SPH rho within 1e-3 for every kernel, and no force."""
    s, p = _lattice_solver(name, NGB[name])
    s.compute_rates(0.0)
    rho = p.local("rho")
    assert np.abs(rho - 1.0).max() < 1e-3
    # h satisfies h = eta (m/rho)^(1/3) (physics.md 2.4)
    eta = K.eta_for_neighbours(NGB[name])
    h_expect = eta * (p.local("mass") / rho) ** (1 / 3)
    assert np.abs(p.local("h") / h_expect - 1).max() < 1e-5
    # by symmetry the pressure gradient vanishes on a lattice
    assert np.abs(p.local("acc")).max() < 1e-10


def test_unconverged_h_is_continued_not_kept():
    """One Newton-bisection step per sweep (sph.h_max_iterations = 1) from h 30 % off: no
    particle meets h_tolerance in the first sweep, and the solver goes on with those until they
    do, so h = eta (m/rho)^(1/3) still holds to 1e-5 (physics.md 2.4, 3.2) instead of one
    step's guess being kept with a rho summed at another h."""
    s, p = _lattice_solver("cubic", NGB["cubic"], h_max_iterations=1)
    s.compute_rates(0.0)
    rho = p.local("rho")
    eta = K.eta_for_neighbours(NGB["cubic"])
    assert np.abs(p.local("h") / (eta * (p.local("mass") / rho) ** (1 / 3)) - 1).max() < 1e-5
    assert np.abs(rho - 1.0).max() < 1e-3


def test_unsolvable_h_stops_with_a_message():
    """h 10^4 times too small with one step per sweep cannot converge in the solver's 12 sweeps
    (h grows at most 2x a step): the run stops with the SimulationError that names a particle,
    not an IndexError (the last sweep's flags used to be cleared before they were read)."""
    from gdsph_cli.errors import SimulationError
    s, p = _lattice_solver("cubic", NGB["cubic"], h_max_iterations=1)
    p.h[:] = 1e-4 * K.eta_for_neighbours(NGB["cubic"]) / 14
    with pytest.raises(SimulationError, match=r"did not converge for \d+ particles \(e\.g\. ParticleID \d+\)"):
        s.compute_rates(0.0)
