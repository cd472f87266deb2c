"""The semi-discrete energy residual of the ideal-MHD terms (docs/physics.md 10; mhd/induction.py).

E_mag = sum m B^2 / (2 rho) depends on the summation density, whose rate drho_a/dt (kernel at
h_a, with the h-rho coupling) is not the rate the pair operators imply, sum_b m_b v_ab . grad
Wbar0_ab (the averaged kernel). So even without dissipation the discrete equations change
E_tot at the rate R = R_W (+ R_G for the paper's GDSPH compression weight):
    R_W = sum_a m_a B_a^2/(2 rho_a^2) [sum_b m_b v_ab . grad Wbar0_ab - drho_a/dt]
    R_G = sum_a (m_a/rho_a) B_a^2/2 sum_b m_b [v_ab . grad Wbar_ab / rho_b - v_ab . grad Wbar0_ab / rho_a]
(tests/mhd/test_induction_energy.py proves the identity to round-off). Here R is evaluated on a
full-state snapshot (output.fields: all), by a brute-force pair sum from the kernel's definition
and drho/dt by central differences of a tight density solve, independent of the pair loop; its
time integral is what the budget E_tot + E_psi + E_clean - W_tensile (+ Q_lost) cannot close.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .. import kernels as K


@njit(cache=True)
def pair_sums(kid, sigma, pos, vel, mass, h, rho, fa, box, periodic):
    """Per particle: s0 = sum_b m_b v_ab.grad Wbar0 (averaged kernel, no f_a) and
    s1 = sum_b m_b v_ab.grad Wbar / rho_b (f_a-weighted average). Brute force over all pairs."""
    n = pos.shape[0]
    s0 = np.zeros(n)
    s1 = np.zeros(n)
    hmax = h.max()
    cut = 2.0 * hmax
    for a in range(n):
        for b in range(n):
            if a == b:
                continue
            d0 = pos[a, 0] - pos[b, 0]
            d1 = pos[a, 1] - pos[b, 1]
            d2 = pos[a, 2] - pos[b, 2]
            if periodic[0]:
                d0 -= box[0] * np.rint(d0 / box[0])
            if periodic[1]:
                d1 -= box[1] * np.rint(d1 / box[1])
            if periodic[2]:
                d2 -= box[2] * np.rint(d2 / box[2])
            if abs(d0) > cut or abs(d1) > cut or abs(d2) > cut:
                continue
            r = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            iha, ihb = 0.5 / h[a], 0.5 / h[b]
            ga = sigma * iha ** 5 * K.dfu_over_u(kid, r * iha)
            gb = sigma * ihb ** 5 * K.dfu_over_u(kid, r * ihb)
            vr = ((vel[a, 0] - vel[b, 0]) * d0 + (vel[a, 1] - vel[b, 1]) * d1
                  + (vel[a, 2] - vel[b, 2]) * d2)
            s0[a] += mass[b] * vr * 0.5 * (ga + gb)
            s1[a] += mass[b] * vr * 0.5 * (fa[a] * ga + fa[b] * gb) / rho[b]
    return s0, s1


def _density(cfg, arrays, box, periodic, shift):
    """rho (in ID order) with positions moved by shift * v, solved tightly."""
    from ..driver import init_particles
    from ..solver import Solver
    a = dict(arrays)
    a["pos"] = (arrays["pos"] + shift * arrays["vel"]) % np.asarray(box)
    p = init_particles(cfg, a)
    s = Solver(cfg, p, box, periodic)
    s.prepare_neighbours(True)
    s.density(np.ones(p.n_local, dtype=np.bool_))
    n = p.n_local
    o = np.argsort(p.ids[:n])
    return p.rho[:n][o].copy(), p.h[:n][o].copy()


def residual_rate(cfg, arrays, box, periodic, delta=1e-5) -> dict:
    """R_W, R_G and the rate R the run's induction leaves, for a full state (Particles names)."""
    import copy
    c = copy.deepcopy(cfg)
    c.sph.h_tolerance = 1e-12            # drho/dt as the summation density's own rate
    c.sph.h_max_iterations = 100
    o = np.argsort(arrays["ids"])
    st = {k: np.ascontiguousarray(v[o]) for k, v in arrays.items()
          if hasattr(v, "shape") and v.shape[:1] == arrays["ids"].shape}
    rho, h = _density(c, st, box, periodic, 0.0)
    rdot = (_density(c, st, box, periodic, delta)[0] - _density(c, st, box, periodic, -delta)[0]) \
        / (2.0 * delta)
    kid = K.kernel_id(cfg.sph.kernel)
    fa = st["fa"] if "fa" in st else np.ones_like(rho)
    m, B = st["mass"], st["B"]
    s0, s1 = pair_sums(kid, K.kernel_sigma(kid), st["pos"], st["vel"], m, h, rho, fa,
                       np.asarray(box, dtype=np.float64), np.asarray(periodic, dtype=np.bool_))
    B2 = np.einsum("ij,ij->i", B, B)
    R_W = float(np.sum(m * B2 / (2 * rho ** 2) * (s0 - rdot)))
    R_G = float(np.sum(m / rho * B2 / 2 * (s1 - s0 / rho)))
    paper_gdsph = cfg.sph.formulation == "gdsph" and cfg.mhd.induction == "antisymmetric"
    return {"R_W": R_W, "R_G": R_G, "R": R_W + (R_G if paper_gdsph else 0.0)}


def conserved_sum(log: dict) -> np.ndarray:
    """S = E_tot + E_psi + E_clean - W_tensile + Q_lost per log.csv row (docs/physics.md 10):
    constant up to the time-integration error and the residual R of ``residual_rate`` (Q_lost
    is 0 for an adiabatic gas; a log.csv without the column counts it as 0)."""
    lost = log["Q_lost"] if "Q_lost" in log else 0.0
    return log["E_tot"] + log["E_psi"] + log["E_clean"] - log["W_tensile"] + lost


def explained_residual(cfg, snapshots, log: dict):
    """(t, measured, explained) at the snapshot times of a run with full-state snapshots:
    measured = S(t) - S(0) from log.csv (``conserved_sum``, interpolated to t), explained = the
    time integral of the residual rate R (``residual_rate``) by the trapezoid over the snapshots.
    ``snapshots``: Snapshot objects or file names, in time order."""
    from ..io.snapshot import read_snapshot
    ts, R = [], []
    for snap in snapshots:
        snap = read_snapshot(str(snap)) if not hasattr(snap, "arrays") else snap
        ts.append(snap.time)
        R.append(residual_rate(cfg, snap.arrays, snap.box, snap.periodic)["R"])
    ts, R = np.array(ts), np.array(R)
    explained = np.concatenate([[0.0], np.cumsum(0.5 * (R[1:] + R[:-1]) * np.diff(ts))])
    S = conserved_sum(log)
    return ts, np.interp(ts, log["time"], S - S[0]), explained
