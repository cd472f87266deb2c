"""Induction equation, antisymmetric operator, physics.md 5.5:
    dB_a/dt = -sum_b m_b [ws_ab v_ab (B_a . gradW) - wc_ab B_a (v_ab . gradW)],
the shear term (B.grad)v with ws_ab = 1/rho_b (GDSPH, phi = 1) or 1/rho_a (TSPH, phi = rho),
the compression term -B div v with wc_ab (`compression_rate`; mhd.induction).
"""
from numba import njit


@njit(inline="always", cache=True, error_model="numpy")
def compression_rate(energy_conserving, wm, mb, IRa, vgW, vgW0):
    """m_b wc_ab (v_ab . gradW) of the compression term -B_a (div v)_a.

    The paper (eq. 12, phi = 1) weights it as the shear term, wc = ws = 1/rho_b. Then the
    work of the magnetic pressure force does not match the change of E_mag = sum m B^2/2rho,
    whose density is the summation density with the rate sum_b m_b v_ab . grad W (no f_a).
    GDSPH leaves dE/dt = sum_a (m_a/rho_a) B_a^2/2 sum_b m_b (v_ab.gradW/rho_b -
    v_ab.gradW0/rho_a), W0 without f_a (docs/validation/orszag_tang/README.md). The
    energy-conserving weight is the mean of the two, (v.gradW/rho_b + v.gradW0/rho_a)/2: it
    cancels that sum exactly, leaving the kernel-average error TSPH has too. For TSPH (wm =
    m_b/rho_a, no f_a) both choices are the same term.
    vgW = v_ab . grad Wbar with f_a, vgW0 = the same without f_a.
    """
    if energy_conserving:
        return 0.5 * (wm * vgW + mb * IRa * vgW0)
    return wm * vgW


@njit(inline="always", cache=True, error_model="numpy")
def induction_pair(energy_conserving, wm, mb, IRa, d0, d1, d2, Bax, Bay, Baz, BagW, vgW, vgW0):
    """Pair term of dB_a/dt. wm = m_b ws_ab; d = v_ab; BagW = B_a . gradW; vgW, vgW0 =
    v_ab . gradW with and without f_a (`compression_rate`)."""
    cvg = compression_rate(energy_conserving, wm, mb, IRa, vgW, vgW0)
    return (-wm * d0 * BagW + cvg * Bax, -wm * d1 * BagW + cvg * Bay,
            -wm * d2 * BagW + cvg * Baz)
