"""Constrained hyperbolic divergence cleaning (physics.md 7; Tricco & Price 2012) against its
continuum properties:

* pure damping: with a uniform field (div B = 0) and a uniform psi/c_h (grad psi = 0), the
  cleaning equation reduces to d(psi/c_h)/dt = -sigma_c c_h (psi/c_h) / h, so psi decays as
  exp(-sigma_c c_h t / h) exactly;
* a divergence blob in a static, high-beta gas (the Tricco & Price 2012 test, here a 1D profile
  B_x(x) in a periodic slab): the damped wave equation for div B removes it, the mean
  h |div B| falling by orders of magnitude within ~50 h / c_h, while without cleaning it stays;
  and the cleaning only removes magnetic energy (E_mag at the end below its initial value).

History: a Numba miscompilation (a per-particle c_h assigned under `if do_mhd:` and read back
as 0 after the pair loop) had switched the damping term off; the first test fails on it.
"""
import numpy as np
import pytest

from gdsph_cli.diagnostics import conserved
from gdsph_cli.integrate import global_dt, kdk_step
from gdsph_cli.solver import Solver

from test_mhd_core import _cfg, _lattice, _sync

NX = 24


def _gas(cfg, P):
    p, box = _lattice(cfg, NX, 8)
    p.u[:] = P / (2.0 / 3.0)          # rho = 1, gamma = 5/3
    return p, box


@pytest.mark.parametrize("formulation", ["gdsph", "tsph"])
def test_psi_decays_at_the_damping_rate(formulation):
    cfg = _cfg(formulation, dissipation=False, cleaning=True)
    cfg.time.courant = 0.1
    p, box = _gas(cfg, P=1.0)
    p.B[:, 2] = 0.1
    p.psi_ch[:] = 0.01
    _sync(p)
    p.psi_ch_pred[:] = p.psi_ch
    s = Solver(cfg, p, box, [True] * 3)
    s.compute_rates(0.0)
    p = s.parts
    rate = cfg.mhd.sigma_c * s.ch[: p.n_local] / p.h[: p.n_local]     # sigma_c c_h / h
    assert np.ptp(rate) < 1e-8 * rate.mean()
    t = 0.0
    for _ in range(40):
        t = kdk_step(s, t, global_dt(p)).time
        p = s.parts
    expected = 0.01 * np.exp(-rate.mean() * t)
    assert rate.mean() * t > 2.0                       # at least two e-folds
    np.testing.assert_allclose(p.psi_ch[: p.n_local], expected, rtol=1e-2)


def _blob_run(cleaning, formulation="gdsph", t_end=0.2):
    cfg = _cfg(formulation, dissipation=False, cleaning=cleaning)
    p, box = _gas(cfg, P=100.0)                     # beta ~ 5000: the gas hardly moves
    q = np.abs(p.pos[:, 0] - 0.5) / 0.2
    p.B[:, 0] = np.where(q < 1.0, q**8 - 2 * q**4 + 1, 0.0) / np.sqrt(4 * np.pi)
    p.B[:, 2] = 1.0 / np.sqrt(4 * np.pi)
    _sync(p)
    s = Solver(cfg, p, box, [True] * 3)
    s.compute_rates(0.0)
    p = s.parts

    def err(p):
        n = p.n_local
        return float(np.mean(p.h[:n] * np.abs(p.divB[:n])))

    e0, E0 = err(p), conserved(p)["E_mag"]
    t = 0.0
    while t < t_end:
        t = kdk_step(s, t, global_dt(p)).time
        p = s.parts
    tau = float(np.mean(p.h[: p.n_local] / s.ch[: p.n_local])) if cleaning else None
    return e0, err(p), E0, conserved(p)["E_mag"], t, tau


@pytest.mark.parametrize("formulation", ["gdsph", "tsph"])
def test_divergence_blob_is_cleaned(formulation):
    e0, e1, E0, E1, t, tau = _blob_run(True, formulation)
    print(f"{formulation}: <h|div B|> {e0:.3e} -> {e1:.3e} after t = {t:.3f} = {t / tau:.0f} h/c_h")
    assert e1 < 1e-2 * e0
    assert E1 < E0


def test_divergence_blob_stays_without_cleaning():
    e0, e1, *_ = _blob_run(False, t_end=0.05)
    assert abs(e1 / e0 - 1.0) < 0.1
