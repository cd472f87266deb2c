"""The force pass: one pair loop for both formulations, hydro and MHD (physics.md 4-9).

For every active local particle a and every neighbour b with r_ab < 2 max(h_a, h_b):
    grad_a Wbar_ab = r_ab Gk,   Gk = (f_a g(r, h_a) + f_b g(r, h_b)) / 2   (physics.md 3.3)
    GDSPH (phi = 1):   dv_a/dt = -sum m_b (P_a + P_b)/(rho_a rho_b) grad Wbar
                       du_a/dt =  sum m_b  P_a/(rho_a rho_b) v_ab . grad Wbar
    TSPH  (phi = rho): dv_a/dt = -sum m_b (P_a/rho_a^2 + P_b/rho_b^2) grad Wbar
                       du_a/dt =  sum m_b  P_a/rho_a^2 v_ab . grad Wbar
The two differ only in the per-particle weights F, G of `pressure_factors` (a's term of a
pair is weighted F_a G_b, b's F_b G_a; antisymmetric operators weight by 1/rho_b or 1/rho_a),
so the formulation is one switch, applied before the loop. Each pair term is written
symmetrically in (a, b), so the pair force is exactly antisymmetric in floating point and
momentum is conserved to round-off (except the tensile correction, which by design is not).

Also per pair: artificial viscosity (8.1), thermal diffusion (8.3, 8.4), the MHD stress,
induction, resistivity, cleaning and div/curl B (5-7, mhd/), and the time-step candidates of
9.2. Each particle computes its own row of pairs, so threads never write to the same particle;
with `do_mhd` false the MHD arrays are empty and no magnetic term is evaluated.
"""
from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange

from .diffusion import kappa_shock, kappa_turb
from ..mhd.cleaning import clean_dB_pair, clean_dpsi_pair, psi_decay
from ..mhd.divergence import curlB_pair, divB_pair, eps_divB
from ..mhd.induction import induction_pair
from ..mhd.resistivity import resistivity_pair, vsig_B
from ..mhd.stress import tension_pair
from ..mhd.tensile import borve_factor, tensile_pair
from .ideal import pdv_pair
from .pairs import any_active, antisym_weight, grad_wbar_and_plain, load_leaf, neighbour, select_pairs
from .viscosity import av_pi


@njit(parallel=True, cache=True, error_model="numpy")
def pressure_factors(core, mhd, fac):
    """Per-particle factors of the pair loop, for every particle (local and ghost), into the
    arrays of `fac` (bundles.Factors; Xm only with MHD, else it is X).

    The symmetric operator weights particle a's term of a pair by f_a = F_a G_b and b's by
    f_b = F_b G_a (physics.md 4, 5.2):
        GDSPH (phi = 1):   F = 1/rho,    G = 1/rho   ->  f_a = f_b = 1/(rho_a rho_b)
        TSPH  (phi = rho): F = 1/rho^2,  G = 1       ->  f_a = 1/rho_a^2, f_b = 1/rho_b^2
    so the formulation is these two arrays and nothing else. X = P F (thermal, for du/dt);
    Xm = (P + B^2/2) F, the isotropic stress of the momentum equation (= X without MHD).
    IR = 1/rho; iH = 1/(2h); gn = sigma iH^5 (kernels.g_r without its divisions).
    """
    tsph = core.tsph
    sigma = core.sigma
    P = core.P
    rho = core.rho
    h = core.h
    do_mhd = mhd.on
    B = mhd.B
    F = fac.F
    G = fac.G
    IR = fac.IR
    X = fac.X
    Xm = fac.Xm
    iH = fac.iH
    gn = fac.gn
    for i in prange(P.shape[0]):
        ir = 1.0 / rho[i]
        IR[i] = ir
        if tsph:
            F[i] = ir * ir
            G[i] = 1.0
        else:
            F[i] = ir
            G[i] = ir
        X[i] = P[i] * F[i]
        if do_mhd:
            B2 = B[i, 0] * B[i, 0] + B[i, 1] * B[i, 1] + B[i, 2] * B[i, 2]
            Xm[i] = (P[i] + 0.5 * B2) * F[i]
        ih = 0.5 / h[i]
        iH[i] = ih
        ih2 = ih * ih
        gn[i] = sigma * ih2 * ih2 * ih


@njit(parallel=True, cache=True, error_model="numpy")
def force_pass(core, fac, step, nb, visc, diff, mhd, clean):
    """Momentum, du/dt, the MHD rates and the time-step limit of every active local particle
    (bundles: core, pair factors, step, neighbour lists, viscosity, diffusion, MHD, cleaning)."""
    kid = core.kid
    tsph = core.tsph
    do_fa = core.do_fa
    pos = core.pos
    vel = core.vel
    vdr = core.vdr
    mass = core.mass
    h = core.h
    rho = core.rho
    P = core.P
    u = core.u
    fa = core.fa
    acc = core.acc
    udot = core.udot
    udot_id = core.udot_id
    F = fac.F
    G = fac.G
    IR = fac.IR
    X = fac.X
    Xm = fac.Xm
    iH = fac.iH
    gn = fac.gn
    vf = fac.vf
    active = step.active
    courant = step.courant
    eta_diff = step.eta_diff
    diff_all = not step.diff_dt_gather
    dt = step.dt
    pstart = nb.pstart
    parts = nb.parts
    cstart = nb.cstart
    cand = nb.cand
    scratch_f = nb.scratch_f
    scratch_i = nb.scratch_i
    do_av = visc.on
    alpha_sw = visc.switch
    alpha = visc.alpha
    alpha0 = visc.alpha0
    beta0 = visc.beta0
    do_turb = diff.turb
    do_shock = diff.shock
    C_turb = diff.C
    Dturb = diff.D
    do_mhd = mhd.on
    ec_ind = mhd.ec_ind
    do_tensile = mhd.tensile
    do_ar = mhd.ar
    alpha_B = mhd.alpha_B
    B = mhd.B
    dBdt = mhd.dBdt
    dBdt_id = mhd.dBdt_id
    divB = mhd.divB
    J = mhd.J
    divB_err = mhd.divB_err
    a0 = mhd.a0
    acc_tens = mhd.acc_tens
    do_clean = clean.on
    sigma_c = clean.sigma_c
    psi = clean.psi
    psi_ch = clean.psi_ch
    ch = clean.ch
    dpsi = clean.dpsi
    dEclean = clean.dEclean
    nleaf = pstart.shape[0] - 1
    fcour = 1.25 * courant   # GASOLINE dtFacCourant = 1.25 eta_C (physics.md 9.2)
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
            va0, va1, va2 = vel[a, 0], vel[a, 1], vel[a, 2]
            wa0, wa1, wa2 = vdr[a, 0], vdr[a, 1], vdr[a, 2]
            ha = h[a]
            rhoa = rho[a]
            Fa, Ga, Xa, Xma, IRa = F[a], G[a], X[a], Xm[a], IR[a]
            iHa, gna = iH[a], gn[a]
            ua = u[a]
            vfa = vf[a]
            faa = fa[a] if do_fa else 1.0
            ala = alpha[a] if alpha_sw else 1.0
            Da = Dturb[a] if do_turb else 0.0
            H2a = 4.0 * ha * ha
            ax = ay = az = 0.0
            du = 0.0
            du_id = 0.0                 # the p dV part of du/dt, with the drift velocity
            # largest Courant signal speed over the pairs (physics.md 9.2), from a's own pair
            # (b = a, receding): dt_a <= 1.25 eta_C h_a / (2 v_f,a) whatever the neighbours
            vsmax = 2.0 * vfa
            kmax = 0.0
            # Every MHD variable is defined on every path, MHD on or off: a variable assigned
            # only under `if do_mhd:` and read after the pair loop was miscompiled by Numba
            # (0.68, prange body): c_h read back as 0 switched off the psi damping.
            Bax = Bay = Baz = 0.0
            bhat = psia = psicha = cha = 0.0
            i0x = i0y = i0z = 0.0      # ideal (pressure + Lorentz) acceleration: a0
            tdiv = 0.0                  # (div B)^sym / rho for the tensile correction
            bx = by = bz = 0.0          # dB/dt
            ibx = iby = ibz = 0.0       # its ideal (induction) part, with the drift velocity
            dps = 0.0                   # d(psi/c_h)/dt
            kbx = kby = kbz = 0.0       # the cleaning part of dB/dt
            dvb = 0.0                   # div B (antisymmetric)
            cx = cy = cz = 0.0          # curl B
            if do_mhd:
                Bax, Bay, Baz = B[a, 0], B[a, 1], B[a, 2]
                if do_tensile:
                    bhat = borve_factor(P[a], Bax * Bax + Bay * Bay + Baz * Baz)
                if do_clean:
                    psia = psi[a]
                    psicha = psi_ch[a]
                    cha = ch[a]
            m = select_pairs(xa, ya, za, H2a, buf, nc, sel)
            for jj in range(m):
                b, r2, dx, dy, dz = neighbour(jj, sel, cand, c0, buf, xa, ya, za)
                r = math.sqrt(r2)
                Gk, Gk0 = grad_wbar_and_plain(kid, r, iHa, iH[b], gna, gn[b], do_fa, faa,
                                              fa[b] if do_fa else 1.0)
                mb = mass[b]
                d0 = va0 - vel[b, 0]
                d1 = va1 - vel[b, 1]
                d2 = va2 - vel[b, 2]
                vdotr = d0 * dx + d1 * dy + d2 * dz
                # the ideal, velocity-linear rates (p dV work, induction) take the drift
                # velocity: u and B then move with x, and the KDK step stays neutral for
                # lattice oscillations (integrate.py)
                e0 = wa0 - vdr[b, 0]
                e1 = wa1 - vdr[b, 1]
                e2 = wa2 - vdr[b, 2]
                wdotr = e0 * dx + e1 * dy + e2 * dz
                Gb = G[b]
                fa_ab = Fa * Gb             # weight of a's term (physics.md 4)
                fb_ab = F[b] * Ga           # weight of b's term
                fpair = Xma * Gb + Xm[b] * Ga
                dui = pdv_pair(Xa, Gb, wdotr)
                dua = dui
                vfb = vf[b]
                vs = 2.0 * max(vfa, vfb)
                inv_rs = 0.0                # defined on every path (see the MHD note above)
                if do_av or do_turb:
                    inv_rs = 1.0 / (rhoa + rho[b])
                fvisc = 0.0
                if do_av:
                    w = vdotr / r
                    alab = 0.5 * (ala + alpha[b]) if alpha_sw else 1.0
                    Pi = av_pi(alab, alpha0, beta0, vfa, vfb, w, inv_rs)
                    fvisc = Pi
                    dua += 0.5 * Pi * vdotr
                    # approaching pairs: the signal speed includes the viscous term (9.2).
                    # Selects written as arithmetic: a mispredicted branch here cost 5 ns/pair
                    wn = min(w, 0.0)
                    vs_app = (0.625 * (vfa + vfb)
                              + 0.375 * (alab * alpha0 * (vfa + vfb) - 1.5 * alab * beta0 * wn))
                    vs += (vs_app - vs) * (w < 0.0)
                vsmax = max(vs, vsmax)
                mG = mb * Gk
                ax -= mG * (fpair + fvisc) * dx
                ay -= mG * (fpair + fvisc) * dy
                az -= mG * (fpair + fvisc) * dz
                du += mG * dua
                du_id += mG * dui
                if do_turb or do_shock:
                    kap = 0.0
                    if do_turb:
                        kap += kappa_turb(C_turb, Da, Dturb[b], inv_rs)
                    if do_shock:
                        kap += kappa_shock(ha, h[b], vdotr, r2, rhoa, rho[b])
                    du += mG * kap * (ua - u[b])
                    # the diffusion time-step's pairs (9.2): all, or gather only (r < 2h_a)
                    kmax = max(kap * (diff_all | (r2 < H2a)), kmax)
                if do_mhd:
                    gx, gy, gz = Gk * dx, Gk * dy, Gk * dz
                    Bbx, Bby, Bbz = B[b, 0], B[b, 1], B[b, 2]
                    BagW = Bax * gx + Bay * gy + Baz * gz
                    BbgW = Bbx * gx + Bby * gy + Bbz * gz
                    vgW = vdotr * Gk
                    wgW = wdotr * Gk
                    wm = antisym_weight(tsph, mb, IRa, IR[b])
                    tx, ty, tz = tension_pair(mb, fa_ab, fb_ab, Bax, Bay, Baz, BagW,
                                              Bbx, Bby, Bbz, BbgW)
                    ax += tx
                    ay += ty
                    az += tz
                    i0x += tx - mG * fpair * dx
                    i0y += ty - mG * fpair * dy
                    i0z += tz - mG * fpair * dz
                    if do_tensile:
                        tdiv += tensile_pair(mb, fa_ab, fb_ab, BagW, BbgW)
                    ix, iy, iz = induction_pair(ec_ind, wm, mb, IRa, e0, e1, e2, Bax, Bay, Baz,
                                                BagW, wgW, wdotr * Gk0)
                    ibx += ix
                    iby += iy
                    ibz += iz
                    dBx, dBy, dBz = Bax - Bbx, Bay - Bby, Baz - Bbz
                    dBgW = dBx * gx + dBy * gy + dBz * gz
                    dvb += divB_pair(wm, dBgW)
                    qx, qy, qz = curlB_pair(wm, dBx, dBy, dBz, gx, gy, gz)
                    cx += qx
                    cy += qy
                    cz += qz
                    if do_ar:
                        ir_ = 1.0 / r
                        vsb = vsig_B(d0, d1, d2, dx * ir_, dy * ir_, dz * ir_)
                        rx, ry, rz, heat = resistivity_pair(rhoa, mb, fa_ab + fb_ab, alpha_B,
                                                            vsb, r * Gk, dBx, dBy, dBz)
                        bx += rx
                        by += ry
                        bz += rz
                        du += heat
                    if do_clean:
                        kx, ky, kz = clean_dB_pair(rhoa, mb, psia, psi[b], fa_ab, fb_ab, gx, gy, gz)
                        kbx += kx
                        kby += ky
                        kbz += kz
                        dps += clean_dpsi_pair(wm, cha, psicha, dBgW, vgW)
            if do_mhd:
                if do_tensile:
                    # -Bhat_a (div B)^sym_a / rho_a, particle a's own field (physics.md 5.3)
                    ax -= bhat * Bax * tdiv
                    ay -= bhat * Bay * tdiv
                    az -= bhat * Baz * tdiv
                    i0x -= bhat * Bax * tdiv
                    i0y -= bhat * Bay * tdiv
                    i0z -= bhat * Baz * tdiv
                    # kept apart: the correction is not conservative (paper sect. 2.3), and
                    # the energy budget books its work with the kick's v^{n+1/2} (integrate.py)
                    acc_tens[a, 0] = -bhat * Bax * tdiv
                    acc_tens[a, 1] = -bhat * Bay * tdiv
                    acc_tens[a, 2] = -bhat * Baz * tdiv
                a0[a, 0] = i0x
                a0[a, 1] = i0y
                a0[a, 2] = i0z
                dBdt[a, 0] = bx + ibx
                dBdt[a, 1] = by + iby
                dBdt[a, 2] = bz + ibz
                dBdt_id[a, 0] = ibx
                dBdt_id[a, 1] = iby
                dBdt_id[a, 2] = ibz
                divB[a] = dvb
                J[a] = math.sqrt(cx * cx + cy * cy + cz * cz)
                divB_err[a] = eps_divB(ha, dvb, Bax * Bax + Bay * Bay + Baz * Baz)
                if do_clean:
                    dBdt[a, 0] += kbx
                    dBdt[a, 1] += kby
                    dBdt[a, 2] += kbz
                    dpsi[a] = dps + psi_decay(sigma_c, cha, psicha, ha)
                    # the hyperbolic terms move energy between E_mag and E_psi = sum m
                    # (psi/c_h)^2 / (2 rho) and conserve their sum; only the damping removes
                    # it, at this rate (not given back as heat, paper sect. 2.4)
                    dEclean[a] = mass[a] * sigma_c * cha * psicha * psicha / (rhoa * ha)
                    vsmax = max(vsmax, 2.0 * cha)       # cleaning time-step (physics.md 9.2)
            acc[a, 0] = ax
            acc[a, 1] = ay
            acc[a, 2] = az
            udot[a] = du
            udot_id[a] = du_id
            dtc = fcour * ha / vsmax if vsmax > 0.0 else np.inf
            if kmax > 0.0:
                t = 2.0 * eta_diff * ha * ha / (kmax * rhoa)
                if t < dtc:
                    dtc = t
            dt[a] = dtc
