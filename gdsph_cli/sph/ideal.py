"""The ideal, velocity-linear rates alone: p dV work du/dt, the induction dB/dt, div v.

Why a pass of its own (integrate.py): in the KDK step, u and B are "position-like"; their
ideal rates are linear in v, like dx/dt. Kicked with rates taken at the predicted velocity,
as GASOLINE does, they behave as a predictor-corrector (Heun) scheme, which amplifies every
oscillation by about (omega dt)^4 / 10 per step: a relaxed lattice with no dissipation
grows noise exponentially (docs/validation/advection_loop/README.md). Moved with the drift
velocity v^{n+1/2} instead, by the trapezoid over the drift,
    u^{n+1} = u^n + dt/2 [du_id(x^n, v^{n+1/2}) + du_id(x^{n+1}, v^{n+1/2})] + dissipation,
they are neutral for oscillations and their work pairs with the kick's work on v.
The second value comes from the force pass; this pass gives the first, at the old
positions, with the neighbour lists, densities and pressures of the last force pass.

h is position-like too, between solves: where rho changes by less than the h tolerance in
a step, the h-rho iteration keeps the drifted guess h^n exp(dt div v / 3). So the guess uses
div v^{n+1/2} at r^n from this pass, divv_dr = -sum m_b/rho_b v_ab . grad Wbar (this one
operator in both formulations: it gives only the guess, which the h-rho solve keeps only
within h_tolerance); with the gradient pass's div v at the predicted velocity, the free h
pumped lattice noise as u did.

Same pair terms as sph/forces.py: du_a = sum m_b P_a f_a v_ab . grad Wbar (physics.md 4),
dB_a = induction_pair (physics.md 5.5).
"""
from __future__ import annotations

import math

import numba
from numba import njit, prange

from ..mhd.induction import induction_pair
from .pairs import any_active, antisym_weight, grad_wbar_and_plain, load_leaf, neighbour, select_pairs


@njit(inline="always", cache=True, error_model="numpy")
def pdv_pair(Xa, Gb, wdotr):
    """P_a f_a v_ab . r_ab: a's p dV work per unit m_b Gk (physics.md 4; f_a = F_a G_b, X = P F)."""
    return Xa * Gb * wdotr


@njit(parallel=True, cache=True, error_model="numpy")
def ideal_rates_pass(core, fac, step, nb, mhd):
    """udot_id, dBdt_id (MHD) and divv_dr of the active local particles, with
    the drift velocity core.vdr (bundles: core, pair factors, step, neighbour lists, MHD)."""
    kid = core.kid
    tsph = core.tsph
    do_fa = core.do_fa
    pos = core.pos
    vdr = core.vdr
    mass = core.mass
    h = core.h
    fa = core.fa
    udot_id = core.udot_id
    divv_dr = core.divv_dr
    G = fac.G
    IR = fac.IR
    X = fac.X
    iH = fac.iH
    gn = fac.gn
    active = step.active
    pstart = nb.pstart
    parts = nb.parts
    cstart = nb.cstart
    cand = nb.cand
    scratch_f = nb.scratch_f
    scratch_i = nb.scratch_i
    do_mhd = mhd.on
    B = mhd.B
    ec_ind = mhd.ec_ind
    dBdt_id = mhd.dBdt_id
    nleaf = pstart.shape[0] - 1
    for il in prange(nleaf):
        tid = numba.get_thread_id()
        buf = scratch_f[tid]
        sel = scratch_i[tid]
        c0, c1 = cstart[il], cstart[il + 1]
        nc = c1 - c0
        if not any_active(parts, pstart[il], pstart[il + 1], active):
            continue
        load_leaf(cand, c0, c1, pos, h, buf)
        for k in range(pstart[il], pstart[il + 1]):
            a = parts[k]
            if not active[a]:
                continue
            xa, ya, za = pos[a, 0], pos[a, 1], pos[a, 2]
            wa0, wa1, wa2 = vdr[a, 0], vdr[a, 1], vdr[a, 2]
            ha = h[a]
            iHa, gna, Xa, IRa = iH[a], gn[a], X[a], IR[a]
            faa = fa[a] if do_fa else 1.0
            Bax = Bay = Baz = 0.0
            if do_mhd:
                Bax, Bay, Baz = B[a, 0], B[a, 1], B[a, 2]
            du = 0.0
            dv = 0.0
            bx = by = bz = 0.0
            m = select_pairs(xa, ya, za, 4.0 * ha * ha, buf, nc, sel)
            for jj in range(m):
                b, r2, dx, dy, dz = neighbour(jj, sel, cand, c0, buf, xa, ya, za)
                r = math.sqrt(r2)
                Gk, Gk0 = grad_wbar_and_plain(kid, r, iHa, iH[b], gna, gn[b], do_fa, faa,
                                              fa[b] if do_fa else 1.0)
                mb = mass[b]
                e0 = wa0 - vdr[b, 0]
                e1 = wa1 - vdr[b, 1]
                e2 = wa2 - vdr[b, 2]
                wdotr = e0 * dx + e1 * dy + e2 * dz
                dv -= mb * IR[b] * Gk * wdotr
                du += mb * Gk * pdv_pair(Xa, G[b], wdotr)
                if do_mhd:
                    BagW = (Bax * dx + Bay * dy + Baz * dz) * Gk
                    wm = antisym_weight(tsph, mb, IRa, IR[b])
                    ix, iy, iz = induction_pair(ec_ind, wm, mb, IRa, e0, e1, e2, Bax, Bay, Baz,
                                                BagW, wdotr * Gk, wdotr * Gk0)
                    bx += ix
                    by += iy
                    bz += iz
            divv_dr[a] = dv
            udot_id[a] = du
            if do_mhd:
                dBdt_id[a, 0] = bx
                dBdt_id[a, 1] = by
                dBdt_id[a, 2] = bz
