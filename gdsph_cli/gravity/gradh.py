"""The grad-h term of adaptive gravitational softening (Price & Monaghan 2007, PM07 sect. 3;
docs/physics.md 5.7).

With eps_a = h_a and h_a tied to rho_a (h = eta (m/rho)^(1/3), physics.md 3.2), the softened
E_pot = G/2 sum_a sum_b m_a m_b [phi(r_ab, h_a) + phi(r_ab, h_b)]/2 changes when h changes.
Its time derivative through h is balanced by the pair force

    a_a += -G/2 sum_b m_b [ q_a grad_a W_ab(h_a) + q_b grad_a W_ab(h_b) ],   q = zeta / Omega,
    zeta_a  = (dh_a/drho_a) sum_b m_b d phi(r_ab, h_a)/d h_a          (b = a included)
    Omega_a = 1 - (dh_a/drho_a) sum_b m_b d W(r_ab, h_a)/d h_a       (the density's own grad-h
                                                                       factor, self term incl.)

with dh/drho = -h/(3 rho). Both sums run over a's SPH neighbours (phi depends on h only inside
2h), so the term is two neighbour passes: `gradh_q_pass` (gather) and `gradh_force_pass`
(pairs). Without it a collapsing sphere with eps = h gains ~1 % of |E_pot| (tests/gravity).
"""
from __future__ import annotations

import math

import numba
from numba import njit, prange

from ..kernels import dW_dh, g_r
from ..sph.pairs import any_active, load_leaf, neighbour, select_gather, select_pairs
from .softening import dphi_deps


@njit(parallel=True, cache=True, error_model="numpy")
def gradh_q_pass(kid, sigma, self_fac, pos, mass, h, rho, active, nb, dph_t, src, q):
    """q_a = zeta_a / Omega_a of the active local particles (PM07). Omega sums every neighbour
    (it is the density's factor); zeta only the sources of E_pot, src[b] (isolated gravity in
    a periodic box: the periodic images are not sources, another rank's halo copies are)."""
    pstart = nb.pstart
    parts = nb.parts
    cstart = nb.cstart
    cand = nb.cand
    scratch_f = nb.scratch_f
    scratch_i = nb.scratch_i
    nleaf = pstart.shape[0] - 1
    for il in prange(nleaf):
        tid = numba.get_thread_id()
        buf = scratch_f[tid]
        sel = scratch_i[tid]
        c0 = cstart[il]
        c1 = cstart[il + 1]
        if not any_active(parts, pstart[il], pstart[il + 1], active):
            continue
        load_leaf(cand, c0, c1, pos, h, buf)
        for k in range(pstart[il], pstart[il + 1]):
            a = parts[k]
            if not active[a]:
                continue
            ha = h[a]
            xa = pos[a, 0]
            ya = pos[a, 1]
            za = pos[a, 2]
            m = select_gather(xa, ya, za, 4.0 * ha * ha, buf, c1 - c0, sel)
            ma = mass[a]
            sw = self_fac * ma * dW_dh(kid, sigma, 0.0, ha)
            sp = ma * dphi_deps(dph_t, kid, 0.0, ha)
            for jj in range(m):
                b, r2, dx, dy, dz = neighbour(jj, sel, cand, c0, buf, xa, ya, za)
                r = math.sqrt(r2)
                sw += mass[b] * dW_dh(kid, sigma, r, ha)
                if src[b]:
                    sp += mass[b] * dphi_deps(dph_t, kid, r, ha)
            dhdrho = -ha / (3.0 * rho[a])
            q[a] = dhdrho * sp / (1.0 - dhdrho * sw)


@njit(parallel=True, cache=True, error_model="numpy")
def gradh_force_pass(kid, sigma, G, pos, mass, h, q, active, nb, acc):
    """Add -G/2 sum_b m_b [q_a grad_a W(h_a) + q_b grad_a W(h_b)] to acc of the active ones,
    over every neighbour, ghosts included: the term is d E_pot/d h times d h/d r through the
    density sum, and rho sums periodic images too."""
    pstart = nb.pstart
    parts = nb.parts
    cstart = nb.cstart
    cand = nb.cand
    scratch_f = nb.scratch_f
    scratch_i = nb.scratch_i
    nleaf = pstart.shape[0] - 1
    for il in prange(nleaf):
        tid = numba.get_thread_id()
        buf = scratch_f[tid]
        sel = scratch_i[tid]
        c0 = cstart[il]
        c1 = cstart[il + 1]
        if not any_active(parts, pstart[il], pstart[il + 1], active):
            continue
        load_leaf(cand, c0, c1, pos, h, buf)
        for k in range(pstart[il], pstart[il + 1]):
            a = parts[k]
            if not active[a]:
                continue
            ha = h[a]
            qa = q[a]
            xa = pos[a, 0]
            ya = pos[a, 1]
            za = pos[a, 2]
            m = select_pairs(xa, ya, za, 4.0 * ha * ha, buf, c1 - c0, sel)
            ax = 0.0
            ay = 0.0
            az = 0.0
            for jj in range(m):
                b, r2, dx, dy, dz = neighbour(jj, sel, cand, c0, buf, xa, ya, za)
                r = math.sqrt(r2)
                w = mass[b] * (qa * g_r(kid, sigma, r, ha) + q[b] * g_r(kid, sigma, r, h[b]))
                ax += w * dx
                ay += w * dy
                az += w * dz
            c = -0.5 * G
            acc[a, 0] += c * ax
            acc[a, 1] += c * ay
            acc[a, 2] += c * az
