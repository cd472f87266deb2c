"""Neighbour selection inside a pass, shared by every pair loop.

Measured (scripts/bench.py): testing a leaf's candidates one by one with a branch costs about
5 ns per candidate, mostly branch misses, and there are 3-4 candidates per true neighbour.
So each leaf first copies its candidates' positions and support radii into contiguous
per-thread buffers; each particle then computes all distances in a branch-free loop that
the compiler vectorises, and compacts the indices of the true neighbours without a branch.
The pair loops then run over that short list only.
"""
from __future__ import annotations

import numba
import numpy as np
from numba import njit

from ..kernels import dfu_over_u


class Scratch:
    """Per-thread buffers for `load_leaf` / `select_*` (allocated once per pass)."""

    def __init__(self, max_candidates: int):
        nt = numba.config.NUMBA_NUM_THREADS
        m = max(1, int(max_candidates))
        self.f = np.empty((nt, 5, m))              # cx, cy, cz, ch2, r2
        self.i = np.empty((nt, m), dtype=np.int64)  # selected candidate slots
        self.m = np.empty((nt, 3, 3))               # a 3x3 tensor (grad v) per thread


def scratch_for(nd) -> Scratch:
    mc = int(np.diff(nd.cstart).max()) if nd.cstart.shape[0] > 1 else 1
    return Scratch(mc)


@njit(inline="always", cache=True)
def any_active(parts, k0, k1, active) -> bool:
    """Whether leaf particles parts[k0:k1] include an active one: a pass skips the others'
    leaves before loading their candidates (block time-steps: a sub-step has few)."""
    for k in range(k0, k1):
        if active[parts[k]]:
            return True
    return False


@njit(inline="always", cache=True, error_model="numpy")
def load_leaf(cand, c0, c1, pos, h, buf):
    """Copy the candidates' x, y, z and (2h)^2 into buf[0:4, :nc]."""
    for j in range(c1 - c0):
        b = cand[c0 + j]
        buf[0, j] = pos[b, 0]
        buf[1, j] = pos[b, 1]
        buf[2, j] = pos[b, 2]
        hb = h[b]
        buf[3, j] = 4.0 * hb * hb


@njit(inline="always", cache=True, error_model="numpy")
def distances2(xa, ya, za, buf, nc):
    """r_aj^2 of every candidate into buf[4, :nc] (a branch-free loop the compiler vectorises)."""
    for j in range(nc):
        dx = xa - buf[0, j]
        dy = ya - buf[1, j]
        dz = za - buf[2, j]
        buf[4, j] = dx * dx + dy * dy + dz * dz


@njit(inline="always", cache=True, error_model="numpy")
def select_gather(xa, ya, za, R2, buf, nc, sel):
    """Slots j with 0 < r_aj^2 < R2 (a's own support); distances left in buf[4]."""
    distances2(xa, ya, za, buf, nc)
    m = 0
    for j in range(nc):
        r2 = buf[4, j]
        sel[m] = j
        m += (r2 < R2) & (r2 > 0.0)
    return m


@njit(inline="always", cache=True, error_model="numpy")
def select_pairs(xa, ya, za, R2, buf, nc, sel):
    """Slots j with 0 < r_aj^2 < max(R2, (2h_j)^2): gather and scatter neighbours."""
    distances2(xa, ya, za, buf, nc)
    m = 0
    for j in range(nc):
        r2 = buf[4, j]
        sel[m] = j
        m += ((r2 < R2) | (r2 < buf[3, j])) & (r2 > 0.0)
    return m


@njit(inline="always", cache=True, error_model="numpy")
def neighbour(jj, sel, cand, c0, buf, xa, ya, za):
    """The jj-th selected neighbour: its index b, r_ab^2 and r_ab = r_a - r_b."""
    j = sel[jj]
    return cand[c0 + j], buf[4, j], xa - buf[0, j], ya - buf[1, j], za - buf[2, j]


@njit(inline="always", cache=True, error_model="numpy")
def grad_wbar(kid, r, iHa, iHb, gna, gnb, do_fa, faa, fab):
    """Gk with grad_a Wbar_ab = r_ab Gk: the f_a-weighted kernel-gradient average of both
    smoothing lengths (physics.md 3.3). The one pair gradient of every symmetric pass."""
    return grad_wbar_and_plain(kid, r, iHa, iHb, gna, gnb, do_fa, faa, fab)[0]


@njit(inline="always", cache=True, error_model="numpy")
def grad_wbar_and_plain(kid, r, iHa, iHb, gna, gnb, do_fa, faa, fab):
    """(Gk, Gk0): `grad_wbar` and the same average without f_a, from one evaluation of the
    two kernel gradients (Gk0 feeds the energy-conserving induction, mhd/induction.py)."""
    ga = gna * dfu_over_u(kid, r * iHa)
    gb = gnb * dfu_over_u(kid, r * iHb)
    g0 = 0.5 * (ga + gb)
    if do_fa:
        return 0.5 * (faa * ga + fab * gb), g0
    return g0, g0


@njit(inline="always", cache=True, error_model="numpy")
def antisym_weight(tsph, mb, IRa, IRb):
    """m_b phi_b / (phi_a rho_b) of the antisymmetric operators (physics.md 4): m_b / rho_a
    for TSPH (phi = rho), m_b / rho_b for GDSPH (phi = 1). The one place of that switch."""
    return mb * (IRa if tsph else IRb)
