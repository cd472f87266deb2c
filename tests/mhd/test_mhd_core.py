"""Ideal SPMHD terms against exact properties: a uniform field exerts no force and does not
change; a circularly polarised Alfven wave (an exact nonlinear solution, Toth 2000) returns
after one period with second-order errors; without dissipation total energy (kinetic +
thermal + magnetic) is conserved, and the artificial resistivity conserves it too (its
heating balances the magnetic energy it removes); with the tensile correction off, momentum
is conserved to round-off."""
import numpy as np
import pytest

from gdsph_cli import config as C
from gdsph_cli import kernels as K
from gdsph_cli.diagnostics import conserved
from gdsph_cli.integrate import global_dt, kdk_step
from gdsph_cli.particles import Particles
from gdsph_cli.solver import Solver


def _cfg(formulation="gdsph", kernel="wendland_c4", ngb=200, dissipation=True, **mhd):
    m = {"enabled": True, "resistivity": dissipation, "cleaning": dissipation}
    m.update(mhd)
    return C.config_from_dict({"ic": {"file": "x.h5"},
                               "sph": {"kernel": kernel, "neighbours": ngb,
                                       "formulation": formulation},
                               "viscosity": {"enabled": dissipation},
                               "diffusion": {"thermal": dissipation}, "mhd": m},
                              "<mhd>", check_files=False)


def _lattice(cfg, nx, nyz):
    g = (np.arange(nx) + 0.5) / nx
    X, Y, Z = np.meshgrid(g, g[:nyz], g[:nyz], indexing="ij")
    pos = np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1)
    p = Particles(len(pos), C.features(cfg))
    p.pos[:] = pos
    p.mass[:] = 1.0 / nx**3
    p.ids[:] = np.arange(len(pos))
    p.h[:] = K.eta_for_neighbours(cfg.sph.neighbours) / nx
    if p.has("t_dvds"):
        p.t_dvds[:] = -1
    return p, np.array([1.0, nyz / nx, nyz / nx])


def _sync(p):
    p.vpred[:] = p.vel
    p.upred[:] = p.u
    p.Bpred[:] = p.B


def _alfven(cfg, nx, nyz=8, A=0.1):
    """Circularly polarised Alfven wave along x: B0 = 1, rho = 1, P = 0.1, v_A = 1."""
    p, box = _lattice(cfg, nx, nyz)
    x = p.pos[:, 0]
    k = 2 * np.pi
    p.vel[:, 1] = A * np.sin(k * x)
    p.vel[:, 2] = A * np.cos(k * x)
    p.B[:, 0] = 1.0
    p.B[:, 1] = -A * np.sin(k * x)
    p.B[:, 2] = -A * np.cos(k * x)
    p.u[:] = 0.1 / (2.0 / 3.0)
    _sync(p)
    return p, box


def _run(cfg, p, box, t_end):
    s = Solver(cfg, p, box, [True] * 3)
    s.compute_rates(0.0)
    E0 = conserved(p)
    t = 0.0
    while t < t_end - 1e-12:
        t = kdk_step(s, t, min(global_dt(p), t_end - t)).time
    return s, E0, conserved(p)


def test_mhd_off_allocates_no_magnetic_array():
    cfg = C.config_from_dict({"ic": {"file": "x.h5"}}, "<hydro>", check_files=False)
    p = Particles(10, C.features(cfg))
    assert not any(p.has(k) for k in ("B", "Bpred", "dBdt", "psi_ch", "divB", "a0"))
    s = Solver(cfg, p, [1, 1, 1], [True] * 3)
    assert not s.scheme.mhd and not s.scheme.cleaning


@pytest.mark.parametrize("formulation", ["gdsph", "tsph"])
def test_uniform_field_lattice_is_static(formulation):
    cfg = _cfg(formulation)
    p, box = _lattice(cfg, 12, 12)
    p.B[:] = [0.3, -0.2, 0.5]          # beta << 1 and oblique: every MHD term is active
    p.u[:] = 1e-3
    _sync(p)
    s = Solver(cfg, p, box, [True] * 3)
    s.compute_rates(0.0)
    n = p.n_local
    for name in ("acc", "dBdt"):
        assert np.abs(p.arrays[name][:n]).max() < 1e-10, name
    assert np.abs(p.divB[:n]).max() < 1e-10 and np.abs(p.J[:n]).max() < 1e-10
    assert np.abs(p.dpsi_ch[:n]).max() < 1e-10


def test_alfven_wave_converges_second_order():
    """L1 error of B_y after one period at nx = 16, 32, 64 (Wendland C4, 200 neighbours), a
    wave along x on a cubic lattice. Measured: 1.69e-2, 4.47e-3, 1.37e-3 (orders 1.9, 1.7):
    the large C4/200 kernel (2h = 0.23 lambda at nx = 16) costs accuracy at low resolution,
    as in the paper's Fig. 1; the error is spatial (halving the time-step does not lower it)."""
    cfg = _cfg()
    errs = []
    for nx in (16, 32, 64):
        p, box = _alfven(cfg, nx)
        _run(cfg, p, box, 1.0)
        n = p.n_local
        exact = -0.1 * np.sin(2 * np.pi * (p.pos[:n, 0] - 1.0))
        errs.append(np.mean(np.abs(p.B[:n, 1] - exact)))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    print("Alfven L1", errs, "orders", orders)
    assert errs[-1] < 2e-3
    assert orders.min() >= 1.6


@pytest.mark.parametrize("formulation", ["gdsph", "tsph"])
def test_energy_conserved_ideal_and_with_resistivity(formulation):
    # ideal MHD, no dissipation at all
    cfg = _cfg(formulation, dissipation=False)
    p, box = _alfven(cfg, 24, A=0.3)
    _, E0, E1 = _run(cfg, p, box, 0.5)
    assert abs(E1["E_tot"] - E0["E_tot"]) / E0["E_tot"] < 1e-3     # KDK time error (measured 2e-4)
    # resistivity on (cleaning off: it removes energy by design): the magnetic energy it
    # dissipates reappears as heat. The KDK time error of the same flow without resistivity
    # is subtracted, so what is compared is the resistivity's own energy balance.
    drift = {}
    for ar in (False, True):
        cfg = _cfg(formulation, dissipation=False, resistivity=ar, alpha_B=1.0)
        p, box = _alfven(cfg, 24, A=0.3)
        p.vel[:, 1:] *= -1.0            # a standing wave: v_ab x r_hat keeps the switch busy
        _sync(p)
        _, E0, E1 = _run(cfg, p, box, 0.5)
        drift[ar] = (E1["E_tot"] - E0["E_tot"], E0["E_mag"] - E1["E_mag"])
    lost = drift[True][1] - drift[False][1]
    assert lost > 0
    assert abs(drift[True][0] - drift[False][0]) < 0.05 * lost


def test_momentum_conserved_without_tensile_correction():
    cfg = _cfg(dissipation=True, tensile_correction=False)
    p, box = _alfven(cfg, 16, A=0.3)
    s, E0, E1 = _run(cfg, p, box, 0.3)
    scale = np.sum(p.mass[: p.n_local] * np.linalg.norm(p.vel[: p.n_local], axis=1))
    dp = np.linalg.norm([E1[k] - E0[k] for k in ("px", "py", "pz")])
    assert dp / scale < 1e-12
