"""SPH kernels in 3D with compact support 2h (physics.md section 2).

Internally every kernel is written in the support radius H = 2h and u = r/H in [0, 1):
    W(r, h)   = sigma / H^3 * f(u)
    dW/dr     = sigma / H^4 * f'(u)
    g = (1/r) dW/dr = sigma / H^5 * f'(u)/u        (grad_a W_ab = r_ab g, physics.md 1)
    dW/dh     = -2 sigma / H^4 * (3 f(u) + u f'(u))
f'(u)/u is written out analytically so that g is finite as r -> 0.

The kernel is chosen at run time by an integer id, so one compiled pass serves every
kernel (the branch is the same for every pair and costs next to nothing; see
scripts/bench.py). Functions are `@njit(inline="always")` so the pair loops inline them.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

CUBIC, QUINTIC, WENDLAND_C2, WENDLAND_C4, WENDLAND_C6 = 0, 1, 2, 3, 4

# The one list of kernel names (sph.kernel's choices, schema.KERNELS, are its keys, in this order).
KERNEL_IDS = {
    "wendland_c2": WENDLAND_C2,
    "wendland_c4": WENDLAND_C4,
    "wendland_c6": WENDLAND_C6,
    "cubic": CUBIC,
    "quintic": QUINTIC,
}

# sigma in W = sigma/H^3 f(u), H = 2h (3D normalisation).
_SIGMA = np.array([
    8.0 / math.pi,                 # M4: 1/(pi h^3) = 8/(pi H^3)            (physics.md 2.2)
    3.0 ** 7 / (40.0 * math.pi),   # M6 rescaled to support 2h             (physics.md 2.3)
    21.0 / (2.0 * math.pi),        # Wendland C2 (Dehnen & Aly 2012)
    495.0 / (32.0 * math.pi),      # Wendland C4                           (physics.md 2.1)
    1365.0 / (64.0 * math.pi),     # Wendland C6
])

# Dehnen & Aly (2012) self-contribution correction W(0)[1 - eps (N/100)^-p], Wendland only
# (physics.md 2.1: ChaNGa applies it for C4; the same fit exists for C2 and C6).
_SELF_EPS = np.array([0.0, 0.0, 0.0294, 0.01342, 0.0116])
_SELF_POW = np.array([0.0, 0.0, 0.977, 1.579, 2.236])


def kernel_id(name: str) -> int:
    return KERNEL_IDS[name]


def eta_for_neighbours(n_ngb: float) -> float:
    """h = eta (m/rho)^(1/3) with N_ngb = (32 pi/3) h^3 rho/m (physics.md 2.4)."""
    return (3.0 * n_ngb / (32.0 * math.pi)) ** (1.0 / 3.0)


def self_factor(kid: int, n_ngb: float, correct: bool = True) -> float:
    """Factor multiplying the self-contribution m_a W(0, h_a) in the density sum."""
    if not correct or _SELF_EPS[kid] == 0.0:
        return 1.0
    return 1.0 - _SELF_EPS[kid] * (n_ngb / 100.0) ** (-_SELF_POW[kid])


# Written without jumps on u: (x)_+ = max(x, 0) gives the cut-off at u = 1 and the pieces of
# the splines, and the cubic's two pieces of f'/u are both computed and one selected, so the
# pair loops (where u is different for every pair) do not pay for mispredicted branches. The
# kernel id is branched on (the same for all pairs), and the quintic's f'/u near u = 0 (rare).

@njit(inline="always", cache=True, error_model="numpy")
def f_u(kid, u):
    """Dimensionless kernel shape f(u), u = r/(2h); zero for u >= 1."""
    t = max(1.0 - u, 0.0)
    t2 = t * t
    if kid == 3:
        return t2 * t2 * t2 * (1.0 + 6.0 * u + (35.0 / 3.0) * u * u)
    if kid == 0:
        s = max(0.5 - u, 0.0)
        return 2.0 * t2 * t - 8.0 * s * s * s
    if kid == 2:
        return t2 * t2 * (1.0 + 4.0 * u)
    if kid == 4:
        t4 = t2 * t2
        return t4 * t4 * (1.0 + 8.0 * u + 25.0 * u * u + 32.0 * u * u * u)
    # quintic M6 on support 1
    s1 = max(2.0 / 3.0 - u, 0.0)
    s2 = max(1.0 / 3.0 - u, 0.0)
    q1 = s1 * s1
    q2 = s2 * s2
    return t2 * t2 * t - 6.0 * q1 * q1 * s1 + 15.0 * q2 * q2 * s2


@njit(inline="always", cache=True, error_model="numpy")
def df_u(kid, u):
    """f'(u)."""
    t = max(1.0 - u, 0.0)
    t2 = t * t
    if kid == 3:
        return -(56.0 / 3.0) * u * t2 * t2 * t * (1.0 + 5.0 * u)
    if kid == 0:
        s = max(0.5 - u, 0.0)
        return -6.0 * t2 + 24.0 * s * s
    if kid == 2:
        return -20.0 * u * t2 * t
    if kid == 4:
        t4 = t2 * t2
        return -22.0 * u * t4 * t2 * t * (1.0 + 7.0 * u + 16.0 * u * u)
    s1 = max(2.0 / 3.0 - u, 0.0)
    s2 = max(1.0 / 3.0 - u, 0.0)
    q1 = s1 * s1
    q2 = s2 * s2
    return -5.0 * t2 * t2 + 30.0 * q1 * q1 - 75.0 * q2 * q2


@njit(inline="always", cache=True, error_model="numpy")
def dfu_over_u(kid, u):
    """f'(u)/u, finite at u = 0."""
    t = max(1.0 - u, 0.0)
    t2 = t * t
    if kid == 3:
        return -(56.0 / 3.0) * t2 * t2 * t * (1.0 + 5.0 * u)
    if kid == 0:
        inner = -12.0 + 18.0 * u                  # f'/u for u < 1/2
        outer = -6.0 * t2 / max(u, 0.5)           # f'/u for u >= 1/2
        return inner if u < 0.5 else outer
    if kid == 2:
        return -20.0 * t2 * t
    if kid == 4:
        t4 = t2 * t2
        return -22.0 * t4 * t2 * t * (1.0 + 7.0 * u + 16.0 * u * u)
    if u < 1e-8:
        # the three quartic terms cancel at u = 0; use the second derivative there
        return 20.0 * (1.0 - 6.0 * (2.0 / 3.0) ** 3 + 15.0 * (1.0 / 3.0) ** 3)
    return df_u(kid, u) / u


@njit(inline="always", cache=True, error_model="numpy")
def W(kid, sigma, r, h):
    """W(r, h) with support 2h. `sigma` is kernel_sigma(kid)."""
    H = 2.0 * h
    iH = 1.0 / H
    return sigma * iH * iH * iH * f_u(kid, r * iH)


@njit(inline="always", cache=True, error_model="numpy")
def g_r(kid, sigma, r, h):
    """g = (1/r) dW/dr (negative inside the support)."""
    H = 2.0 * h
    iH = 1.0 / H
    iH2 = iH * iH
    return sigma * iH2 * iH2 * iH * dfu_over_u(kid, r * iH)


@njit(inline="always", cache=True, error_model="numpy")
def dW_dh(kid, sigma, r, h):
    """Partial derivative of W(r, h) with respect to h at fixed r."""
    H = 2.0 * h
    iH = 1.0 / H
    u = r * iH
    iH2 = iH * iH
    return -2.0 * sigma * iH2 * iH2 * (3.0 * f_u(kid, u) + u * df_u(kid, u))


@njit(inline="always", cache=True, error_model="numpy")
def W_dWdh(kid, sigma, r, h):
    """(W, dW/dh) together: the h-rho iteration needs both, and they share f(u) and f'(u)."""
    H = 2.0 * h
    iH = 1.0 / H
    u = r * iH
    iH2 = iH * iH
    c3 = sigma * iH2 * iH
    f = f_u(kid, u)
    return c3 * f, -2.0 * c3 * iH * (3.0 * f + u * df_u(kid, u))


def kernel_sigma(kid: int) -> float:
    return float(_SIGMA[kid])


def fourier_transform(kid: int, k: float, h: float, n: int = 4001) -> float:
    """W~(k) = 4 pi int_0^2h W(r) sin(kr)/(kr) r^2 dr, the 3D Fourier transform (W~(0) = 1).
    In the continuum limit an SPH gradient of a plane wave exp(i k.x) is i k W~(k): the
    smoothed gradient. It sets the dispersion of waves (analysis/alfven.py)."""
    u = (np.arange(n) + 0.5) / n                  # midpoint rule on u = r / 2h in (0, 1)
    fu = np.array([f_u(kid, x) for x in u])
    kr = k * 2.0 * h * u
    # W r^2 dr = sigma f(u) u^2 du for W = sigma / H^3 f(u), r = H u
    return float(4.0 * math.pi * _SIGMA[kid] * np.sum(fu * np.sinc(kr / math.pi) * u * u) / n)
