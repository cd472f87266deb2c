"""Density pass (h-rho iteration) and gradient pass (f_a, grad v, switches).

Density: rho_a = sum_b m_b W(r_ab, h_a) (physics.md 3.1) with h_a = eta (m_a/rho_a)^(1/3),
solved together by Newton-Raphson on f(h) = rho_sum(h) - m (eta/h)^3 (physics.md 3.2),
safeguarded by a bracket and bisection. f is monotonic in h, so the root is unique.

Gradient pass (gather, h_a), after every rho is known:
  f_a  (Wadsley et al. 2017 eq. 8, physics.md 3.3), GDSPH only;
  d v^i/d x^j normalised by sum m r^2 g (physics.md 8.2), its trace divv, the traceless
  shear for turbulent diffusion (8.4);
  the GASOLINE2 viscosity switch (8.2), with neighbours' dv/ds/|S| of the previous step.
"""
from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange

from ..kernels import W, W_dWdh, dW_dh, g_r
from .diffusion import turbulent_D
from .pairs import any_active, load_leaf, neighbour, select_gather
from .viscosity import cd_alpha, limiter_xi, shock_indicator


@njit(parallel=True, cache=True, error_model="numpy")
def density_pass(core, step, hrho, nb):
    """Solve h and rho for the active local particles. Sets flag[a] = 1 where 2h would leave
    the leaf's candidate radius (the caller rebuilds the lists and repeats), 2 where
    h_max_iterations passed without meeting h_tolerance (the caller goes on from the last h
    and stops the run if 12 sweeps do not converge: rho is never used unconverged)."""
    kid = core.kid
    sigma = core.sigma
    pos = core.pos
    mass = core.mass
    h = core.h
    rho = core.rho
    nngb = core.nngb
    active = step.active
    self_fac = hrho.self_fac
    eta = hrho.eta
    tol = hrho.tol
    maxit = hrho.maxit
    flag = hrho.flag
    pstart = nb.pstart
    parts = nb.parts
    cstart = nb.cstart
    cand = nb.cand
    rcand = nb.rcand
    scratch_f = nb.scratch_f
    scratch_i = nb.scratch_i
    nleaf = pstart.shape[0] - 1
    eta3 = eta * eta * eta
    W0 = W(kid, sigma, 0.0, 1.0)
    dW0 = dW_dh(kid, sigma, 0.0, 1.0)
    for il in prange(nleaf):
        tid = numba.get_thread_id()
        buf = scratch_f[tid]
        sel = scratch_i[tid]
        c0, c1 = cstart[il], cstart[il + 1]
        nc = c1 - c0
        if not any_active(parts, pstart[il], pstart[il + 1], active):
            continue
        load_leaf(cand, c0, c1, pos, h, buf)
        hcap = 0.5 * rcand[il]
        for k in range(pstart[il], pstart[il + 1]):
            a = parts[k]
            if not active[a]:
                continue
            flag[a] = 0
            ma = mass[a]
            hh = h[a]
            if hh > hcap:
                hh = hcap
            m = select_gather(pos[a, 0], pos[a, 1], pos[a, 2], 4.0 * hcap * hcap, buf, nc, sel)
            hlo, hhi = 0.0, np.inf
            rho_a = 0.0
            cnt = 0.0
            ended = False           # by a break: converged, or flagged for a rebuild
            for it in range(maxit):
                H2 = 4.0 * hh * hh
                s = 0.0
                ds = 0.0
                n = 0.0
                for jj in range(m):
                    j = sel[jj]
                    r2 = buf[4, j]
                    # no branch on r < 2h: the kernel is zero beyond its support
                    r = math.sqrt(r2)
                    mb = mass[cand[c0 + j]]
                    w_, dw_ = W_dWdh(kid, sigma, r, hh)
                    s += mb * w_
                    ds += mb * dw_
                    n += r2 < H2
                ih = 1.0 / hh
                ih3 = ih * ih * ih
                s += self_fac * ma * W0 * ih3
                ds += self_fac * ma * dW0 * ih3 * ih
                rho_a = s
                cnt = n + 1.0
                rho_h = ma * eta3 * ih3
                f = s - rho_h
                fp = ds + 3.0 * rho_h * ih
                if f < 0.0:
                    hlo = hh
                else:
                    hhi = hh
                hn = hh - f / fp if fp > 0.0 else -1.0
                if not (hn > hlo and hn < hhi):
                    if hhi < np.inf and hlo > 0.0:
                        hn = 0.5 * (hlo + hhi)
                    elif f < 0.0:
                        hn = 1.5 * hh
                    else:
                        hn = 0.7 * hh
                if hn > 2.0 * hh:
                    hn = 2.0 * hh
                if abs(hn - hh) < tol * hh:
                    ended = True
                    break
                if hn > hcap:
                    # the candidate list does not reach this far: ask for a rebuild
                    flag[a] = 1
                    hh = hn
                    ended = True
                    break
                hh = hn
            if not ended:
                flag[a] = 2             # h-rho not solved to h_tolerance (physics.md 3.2)
            h[a] = hh
            rho[a] = rho_a
            nngb[a] = cnt


@njit(parallel=True, cache=True, error_model="numpy")
def gradient_pass(core, fac, step, nb, visc, diff, mhd):
    """Per-particle gradients and switches. Outputs for the switch go to *_new arrays so that
    neighbours still read last step's dvds_S (the caller commits them after the pass)."""
    kid = core.kid
    sigma = core.sigma
    pos = core.pos
    vel = core.vel
    mass = core.mass
    h = core.h
    rho = core.rho
    u = core.u
    do_fa = core.do_fa
    fa = core.fa
    divv = core.divv
    vsig = core.vsig
    irho = fac.IR
    vf = fac.vf
    active = step.active
    pstart = nb.pstart
    parts = nb.parts
    cstart = nb.cstart
    cand = nb.cand
    scratch_f = nb.scratch_f
    scratch_i = nb.scratch_i
    scratch_m = nb.scratch_m
    do_switch = visc.switch
    alpha_max = visc.alpha_max
    alpha_min = visc.alpha_min
    decay_l = visc.decay_l
    time = visc.time
    alpha = visc.alpha
    dvds = visc.dvds
    dvds_S = visc.dvds_S
    t_dvds = visc.t_dvds
    alpha_new = visc.alpha_new
    dvds_new = visc.dvds_new
    dvds_S_new = visc.dvds_S_new
    do_diff = diff.turb
    Dturb = diff.D
    use_a0 = mhd.on
    a0 = mhd.a0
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
        dvdx = scratch_m[tid]            # per-thread buffer: no allocation in the loop
        for k in range(pstart[il], pstart[il + 1]):
            a = parts[k]
            if not active[a]:
                continue
            xa, ya, za = pos[a, 0], pos[a, 1], pos[a, 2]
            va0, va1, va2 = vel[a, 0], vel[a, 1], vel[a, 2]
            ha = h[a]
            H2 = 4.0 * ha * ha
            inv2h4 = 1.0 / (H2 * H2)
            # nine scalar accumulators (kept in registers), stored once per particle
            a00 = a01 = a02 = a10 = a11 = a12 = a20 = a21 = a22 = 0.0
            norm = 0.0       # sum m_b r^2 g (negative)
            fden = 0.0       # sum m_b / rho_b r^2 g
            gx = gy = gz = 0.0
            Rn = mass[a] * dvds_S[a] if do_switch else 0.0
            Rd = mass[a]
            # v_sig,a = max_b [(c_a + c_b)/2 - min(0, w_ab)] over b including a itself, whose
            # self pair gives c_a (physics.md 8.2 step 5; ChaNGa's maxVSignal): not the Courant
            # form c_a + c_b, which would halve the decay time and cut alpha_loc up to 4x
            vs = vf[a]
            m = select_gather(xa, ya, za, H2, buf, nc, sel)
            for jj in range(m):
                b, r2, dx, dy, dz = neighbour(jj, sel, cand, c0, buf, xa, ya, za)
                r = math.sqrt(r2)
                g = g_r(kid, sigma, r, ha)
                mb = mass[b]
                mg = mb * g
                norm += mg * r2
                fden += mg * r2 * irho[b]
                d0 = vel[b, 0] - va0
                d1 = vel[b, 1] - va1
                d2 = vel[b, 2] - va2
                a00 += mg * d0 * dx
                a01 += mg * d0 * dy
                a02 += mg * d0 * dz
                a10 += mg * d1 * dx
                a11 += mg * d1 * dy
                a12 += mg * d1 * dz
                a20 += mg * d2 * dx
                a21 += mg * d2 * dy
                a22 += mg * d2 * dz
                if do_switch:
                    # shock-normal estimate sum m_b u_b grad_a W (GASOLINE2, physics.md 8.2.1)
                    mug = mg * u[b]
                    gx += mug * dx
                    gy += mug * dy
                    gz += mug * dz
                    wq = r2 * r2 * inv2h4
                    wgt = mb * (1.0 - wq)
                    Rn += wgt * dvds_S[b]
                    Rd += wgt
                    # signal speed max_b [ (c_a + c_b)/2 - min(0, w_ab) ]  (8.2.5)
                    w = -(d0 * dx + d1 * dy + d2 * dz) / r   # v_ab . r_hat
                    vs = max(vs, 0.5 * (vf[a] + vf[b]) - min(w, 0.0))
            scale = 3.0 / abs(norm) if norm != 0.0 else 0.0
            dvdx[0, 0], dvdx[0, 1], dvdx[0, 2] = a00 * scale, a01 * scale, a02 * scale
            dvdx[1, 0], dvdx[1, 1], dvdx[1, 2] = a10 * scale, a11 * scale, a12 * scale
            dvdx[2, 0], dvdx[2, 1], dvdx[2, 2] = a20 * scale, a21 * scale, a22 * scale
            dv = dvdx[0, 0] + dvdx[1, 1] + dvdx[2, 2]
            divv[a] = dv
            vsig[a] = vs
            if do_fa:
                fa[a] = (norm / rho[a]) / fden if fden != 0.0 else 1.0
            if do_diff:
                Dturb[a] = turbulent_D(ha, dvdx)
            if do_switch:
                if use_a0:
                    # MHD: the shock normal is the direction of the ideal-MHD acceleration
                    # (pressure + Lorentz force) of the last force pass (paper eq. 30)
                    gx, gy, gz = a0[a, 0], a0[a, 1], a0[a, 2]
                gn = math.sqrt(gx * gx + gy * gy + gz * gz)
                if gn > 0.0:
                    nx, ny, nz = gx / gn, gy / gn, gz / gn
                    D = (nx * (dvdx[0, 0] * nx + dvdx[0, 1] * ny + dvdx[0, 2] * nz)
                         + ny * (dvdx[1, 0] * nx + dvdx[1, 1] * ny + dvdx[1, 2] * nz)
                         + nz * (dvdx[2, 0] * nx + dvdx[2, 1] * ny + dvdx[2, 2] * nz))
                else:
                    D = dv / 3.0
                dvds_a = shock_indicator(D, dv)
                Smag = 0.0
                for i in range(3):
                    for j in range(3):
                        sij = 0.5 * (dvdx[i, j] + dvdx[j, i])
                        Smag += sij * sij
                Smag = math.sqrt(Smag)
                R = Rn / Rd
                xi = limiter_xi(R)
                startup = t_dvds[a] < 0.0
                alpha_new[a] = cd_alpha(alpha[a], dvds_a, dvds[a], time - t_dvds[a], xi, ha,
                                        vs, alpha_max, alpha_min, decay_l, startup, dv)
                dvds_new[a] = dvds_a
                # dv/ds / |S| is a ratio of round-off where the flow has no gradient: count a
                # gradient only above 1e-5 of the signal crossing rate v_sig / h
                dvds_S_new[a] = dvds_a / Smag if Smag * ha > 1e-5 * vs else 0.0
