"""Kick-drift-kick leapfrog with predicted quantities (physics.md 9.1), over an active set.

At the start of a step every particle is synchronised: vel = v^n, u = u^n, acc = a^n,
udot = udot^n, and dt holds each particle's time-step limit from the last force pass.
    opening kick   v^{n+1/2} = v^n + dt/2 a^n
    drifted fields X = u, B: ideal rate I_0 = I(r^n, v^{n+1/2}) (sph/ideal.py), rest D^n
                   X^{n+1/2} = X^n + dt/2 (I_0 + D^n),  X_pred = X^n + dt (I_0 + D^n)
    other fields   X^{n+1/2} = X^n + dt/2 Xdot^n,  X_pred = X^n + dt Xdot^n  (X = psi/c_h)
    drift          r^{n+1}   = r^n + dt v^{n+1/2},  h^{n+1} = h^n exp(dt div v^{n+1/2} / 3)
    rates          a^{n+1}, D^{n+1} from r^{n+1}, v_pred, X_pred; I_1 = I(r^{n+1}, v^{n+1/2})
    closing kick   X^{n+1}   = X^{n+1/2} + dt/2 Xdot^{n+1};   X_pred = X^{n+1}
Why u and B are not simply kicked with rates at the predicted velocity (GASOLINE's way):
that is a predictor-corrector for the v-u and v-B couplings, and it amplifies oscillations
by about (omega dt)^4/10 per step. An undamped lattice then grows noise exponentially; it
destroyed the nx = 128 advection loop by t = 9 (docs/validation/advection_loop/README.md).
With the trapezoid over the drift, both ends at v^{n+1/2}, u and B move like r: neutral.
The same holds for h's drifted guess (kept wherever rho changes by less than the h
tolerance): it takes div v^{n+1/2} at r^n (sph/ideal.py), not the predicted velocity's.
This module is the global step (time.block_steps: false): every particle is active every
step, with one dt, the minimum over particles. The block time-steps of physics.md 9.3
(integrate_block.py) use the same kicks and trapezoids per particle on its own rung.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange


@njit(parallel=True, cache=True, error_model="numpy")
def kick(vel, u, acc, udot, dt_half, idx, with_u):
    """v += dt/2 a; with_u: u += dt/2 du/dt too (the closing kick; the opening one moves u
    by the trapezoid over the drift, kdk_step)."""
    for k in prange(idx.shape[0]):
        i = idx[k]
        vel[i, 0] += dt_half * acc[i, 0]
        vel[i, 1] += dt_half * acc[i, 1]
        vel[i, 2] += dt_half * acc[i, 2]
        if with_u:
            u[i] += dt_half * udot[i]


@njit(parallel=True, cache=True, error_model="numpy")
def predict(vel, vpred, acc, dt_half, idx):
    """v_pred = v^{n+1/2} + dt/2 a^n = v^n + dt a^n (u, B, psi/c_h: the trapezoid, kdk_step)."""
    for k in prange(idx.shape[0]):
        i = idx[k]
        vpred[i, 0] = vel[i, 0] + dt_half * acc[i, 0]
        vpred[i, 1] = vel[i, 1] + dt_half * acc[i, 1]
        vpred[i, 2] = vel[i, 2] + dt_half * acc[i, 2]


@njit(parallel=True, cache=True, error_model="numpy")
def drift(pos, vel, h, divv, dt, n):
    """r += dt v; and h predicted from dh/dt = h div v / 3 (h ~ rho^-1/3), the starting
    guess of the next h-rho iteration, which then usually converges in one sweep."""
    for i in prange(n):
        pos[i, 0] += dt * vel[i, 0]
        pos[i, 1] += dt * vel[i, 1]
        pos[i, 2] += dt * vel[i, 2]
        x = dt * divv[i] / 3.0
        if x > 0.5:
            x = 0.5
        elif x < -0.5:
            x = -0.5
        h[i] *= math.exp(x)


@njit(parallel=True, cache=True, error_model="numpy")
def kick_field(X, Xdot, dt_half, idx):
    """X += dt/2 Xdot for a scalar or vector field (B, psi/c_h: integrated like u, 9.1)."""
    for k in prange(idx.shape[0]):
        i = idx[k]
        if X.ndim == 1:
            X[i] += dt_half * Xdot[i]
        else:
            for c in range(X.shape[1]):
                X[i, c] += dt_half * Xdot[i, c]


def _mhd_fields(sch):
    """(value, predicted, rate) triples of the MHD fields of the scheme."""
    out = []
    if sch.mhd:
        out.append(("B", "Bpred", "dBdt"))
    if sch.cleaning:
        out.append(("psi_ch", "psi_ch_pred", "dpsi_ch"))
    return out


# The energy budget of a step (physics.md 10): E_tot + E_psi + E_clean - W_tensile + Q_lost is
# constant up to the time-integration error. E_clean is what the psi damping removed, by the
# trapezoid of its rate over the step; Q_lost the dissipative heat an EOS without u drops, by
# the same trapezoid; W_tensile the work of the (non-conservative) tensile correction,
# booked with the velocity the kicks use, v^{n+1/2}: the kinetic energy changes over a KDK
# step by dt/2 sum m v^{n+1/2} . (a^n + a^{n+1}) exactly (up to the dt^2 (a^{n+1}^2 - a^n^2)
# term), so that is the work of each part of a.
def _clean_rate(sch, p, n) -> float:
    return float(p.dEclean[:n].sum()) if sch.cleaning else 0.0


def _lost_heat_rate(sch, p, n) -> float:
    return float(p.dQlost[:n].sum()) if sch.drops_heat else 0.0


def _tensile_power(sch, p, n) -> float:
    """sum m v . a_tensile with the current velocity (v^{n+1/2} inside a step)."""
    if not sch.tensile:
        return 0.0
    return float(np.einsum("i,ij,ij->", p.mass[:n], p.vel[:n], p.acc_tens[:n]))


def global_dt(parts, dt_max=None) -> float:
    dt = float(parts.local("dt").min())
    if dt_max is not None:
        dt = min(dt, float(dt_max))
    return dt


@dataclass(frozen=True)
class StepReport:
    """What a step returns: the new time and this rank's energy terms of the step's budget
    (physics.md 10; the driver sums them over the ranks into E_clean, W_tensile and Q_lost)."""
    time: float
    clean_removed: float = 0.0      # energy the psi damping removed over the step
    tensile_work: float = 0.0       # work of the tensile correction over the step
    heat_lost: float = 0.0          # dissipative heat an EOS without u dropped over the step


def kdk_step(solver, time: float, dt: float, sort: bool = True) -> StepReport:
    """Advance every particle by dt. Returns the new time and the step's energy terms
    (StepReport). `sort`: re-sort the particles spatially in this step
    (Solver.prepare_neighbours).

    v is kicked (KDK leapfrog, physics.md 9.1). u and B, whose ideal rates are linear in v
    like dx/dt, move with the drift: their ideal rate is the trapezoid over the drift, both
    ends with v^{n+1/2} (sph/ideal.py); only the dissipative rest (viscous and resistive
    heating, diffusion, resistivity, cleaning) is kicked. The predicted u, B for the force
    pass at t + dt use the old end of the trapezoid (position-like, no velocity predictor).
    """
    solver.ensure_neighbours()      # after a restart: lists and ghosts for sph/ideal.py
    p = solver.parts
    n = p.n_local
    sch = solver.scheme
    idx = np.arange(n, dtype=np.int64)
    half = 0.5 * dt
    clean0 = _clean_rate(sch, p, n)
    lost0 = _lost_heat_rate(sch, p, n)
    # kicked part of every rate (total minus the ideal part at v^{n-1/2}), before the old
    # end of the trapezoid is recomputed
    fields = _drifted_fields(sch)
    kicked = {x: p.arrays[xd][:n] - p.arrays[xi][:n] for x, _, xd, xi in fields}
    kick(p.vel, p.u, p.acc, p.udot, half, idx, False)
    tens0 = _tensile_power(sch, p, n)          # v^{n+1/2} . a_T^n
    predict(p.vel, p.vpred, p.acc, half, idx)
    solver.ideal_rates(idx)
    for x, xp, xd, xi in fields:
        rate = kicked[x] + p.arrays[xi][:n]
        kick_field(p.arrays[x], rate, half, idx)
        p.arrays[xp][:n] = p.arrays[x][:n]
        kick_field(p.arrays[xp], rate, half, idx)
    for x, xp, xd in _mhd_fields(sch):
        if x != "B":
            kick_field(p.arrays[x], p.arrays[xd], half, idx)
            p.arrays[xp][:n] = p.arrays[x][:n]
            kick_field(p.arrays[xp], p.arrays[xd], half, idx)
    drift(p.pos, p.vel, p.h, p.divv_dr, dt, n)
    t_new = time + dt
    solver.compute_rates(t_new, sort=sort)
    p = solver.parts            # arrays may have been re-ordered / re-allocated
    idx = np.arange(p.n_local, dtype=np.int64)
    n = p.n_local
    tens1 = _tensile_power(sch, p, n)          # v^{n+1/2} . a_T^{n+1}, before the closing kick
    kick(p.vel, p.u, p.acc, p.udot, half, idx, True)
    p.vpred[:n] = p.vel[:n]
    p.upred[:n] = p.u[:n]
    for x, xp, xd in _mhd_fields(sch):
        kick_field(p.arrays[x], p.arrays[xd], half, idx)
        p.arrays[xp][:n] = p.arrays[x][:n]
    return StepReport(t_new, clean_removed=half * (clean0 + _clean_rate(sch, p, n)),
                      tensile_work=half * (tens0 + tens1),
                      heat_lost=half * (lost0 + _lost_heat_rate(sch, p, n)))


def _drifted_fields(sch):
    """(value, predicted, total rate, ideal rate) of the fields that move with the drift."""
    out = [("u", "upred", "udot", "udot_id")]
    if sch.mhd:
        out.append(("B", "Bpred", "dBdt", "dBdt_id"))
    return out
