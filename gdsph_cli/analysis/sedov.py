"""Sedov-Taylor point explosion in a uniform, cold ideal gas (spherical, 3D).

The blast wave radius is R(t) = xi0(gamma) (E t^2 / rho0)^(1/5). Behind the strong shock the flow
is self-similar in xi = r / R(t). We use the closed-form parametric solution of Sedov (1959),
as written in Landau & Lifshitz, *Fluid Mechanics* (2nd ed.), sect. 106 (see also Kamm &
Timmes 2007, LA-UR-07-2849, "standard" case): with

    v = (2 r / 5 t) V,    rho = rho0 G,    c^2 = (4 r^2 / 25 t^2) Z,    p = rho c^2 / gamma,

the parameter V runs from 2/(gamma+1) at the shock (xi = 1) to 1/gamma at the centre (xi = 0)
and xi^5(V), G(V), Z(V) are closed-form products of powers (L&L sect. 106). The parameter used
here is s = gamma V - 1, handled through ln s so that the centre (s -> 0, where xi ~ s^(nu2/5))
is resolved without underflow.

xi0 follows from requiring that the energy inside the shock equals E (L&L sect. 106):

    E = (16 pi / 25) xi0^5 E I,    I = int_0^1 xi^4 G (V^2 / 2 + Z / (gamma (gamma - 1))) dxi,

evaluated by quadrature in ln s (numpy only). Published values: xi0(1.4) = 1.033 (Taylor
1950; L&L), xi0(5/3) = 1.152 (Kamm & Timmes 2007, alpha = 0.4936).

Supported: 1 < gamma < 2 (the exponents nu4, nu5 are singular at gamma = 2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["SedovProfile", "xi0", "shock_radius", "profiles", "radial", "binned",
           "measure_shock_radius", "half_rise_radius"]


@dataclass(frozen=True)
class _Exponents:
    """Landau & Lifshitz sect. 106 exponents nu1..nu5 for spherical symmetry."""

    gamma: float
    nu1: float
    nu2: float
    nu3: float
    nu4: float
    nu5: float

    @classmethod
    def of(cls, gamma: float) -> "_Exponents":
        g = float(gamma)
        if not 1.0 < g < 2.0:
            raise ValueError(f"Sedov solution implemented for 1 < gamma < 2, got gamma = {gamma}")
        nu1 = -(13.0 * g * g - 7.0 * g + 12.0) / ((3.0 * g - 1.0) * (2.0 * g + 1.0))
        nu2 = 5.0 * (g - 1.0) / (2.0 * g + 1.0)
        nu3 = 3.0 / (2.0 * g + 1.0)
        nu4 = -nu1 / (2.0 - g)
        nu5 = -2.0 / (2.0 - g)
        return cls(g, nu1, nu2, nu3, nu4, nu5)

    @property
    def ln_s_shock(self) -> float:
        """ln s at the shock, s = gamma V - 1 with V = 2/(gamma+1)."""
        g = self.gamma
        return float(np.log((g - 1.0) / (g + 1.0)))


@dataclass(frozen=True)
class _Similarity:
    """ln xi, ln G, ln Z, V and d ln xi / d ln s along the parameter ln s."""

    ln_xi: np.ndarray
    ln_g: np.ndarray
    ln_z: np.ndarray
    v: np.ndarray
    dln_xi: np.ndarray


def _similarity(ln_s: np.ndarray, ex: _Exponents) -> _Similarity:
    g = ex.gamma
    s = np.exp(ln_s)  # may underflow to 0 near the centre; only ln s enters singular terms
    v = (1.0 + s) / g
    a = (g + 1.0) / (7.0 - g) * (5.0 - (3.0 * g - 1.0) * v)  # = 1 at the shock
    b_ln = np.log((g + 1.0) / (g - 1.0)) + ln_s  # ln[(g+1)/(g-1) (gamma V - 1)]
    one_minus_v = (g - 1.0 - s) / g
    c = (g + 1.0) / (g - 1.0) * one_minus_v
    # L&L sect. 106: xi^5(V), G(V), and Z(V) from the energy integral of the similarity equations
    ln_xi5 = -2.0 * np.log(0.5 * (g + 1.0) * v) + ex.nu1 * np.log(a) + ex.nu2 * b_ln
    ln_g = (
        np.log((g + 1.0) / (g - 1.0)) + ex.nu3 * b_ln + ex.nu4 * np.log(a) + ex.nu5 * np.log(c)
    )
    ln_z = np.log(0.5 * g * (g - 1.0) * one_minus_v * v * v) - ln_s
    # d ln(xi^5) / d ln s, from dV/ds = 1/gamma
    dln_xi5 = s * (-2.0 / (g * v) - ex.nu1 * (3.0 * g - 1.0) / (g * (5.0 - (3.0 * g - 1.0) * v)))
    dln_xi5 = dln_xi5 + ex.nu2
    return _Similarity(ln_xi5 / 5.0, ln_g, ln_z, v, dln_xi5 / 5.0)


def _ln_s_range(ex: _Exponents, ln_xi_min: float) -> tuple[float, float]:
    """A ln s interval whose image in ln xi reaches below ``ln_xi_min`` (xi ~ s^(nu2/5))."""
    hi = ex.ln_s_shock
    lo = hi - 5.0 * (20.0 - ln_xi_min) / ex.nu2
    return lo, hi


def _energy_integral(gamma: float, n: int = 40001) -> float:
    """I = int_0^1 xi^4 G (V^2/2 + Z/(gamma(gamma-1))) dxi, by Simpson's rule in ln s."""
    ex = _Exponents.of(gamma)
    lo, hi = _ln_s_range(ex, ln_xi_min=-25.0)  # xi^5 weighting: xi < e^-25 contributes nothing
    ln_s = np.linspace(lo, hi, n)
    sim = _similarity(ln_s, ex)
    kinetic = np.exp(5.0 * sim.ln_xi + sim.ln_g) * 0.5 * sim.v**2
    thermal = np.exp(5.0 * sim.ln_xi + sim.ln_g + sim.ln_z) / (gamma * (gamma - 1.0))
    integrand = (kinetic + thermal) * sim.dln_xi  # xi^4 dxi = xi^5 d ln xi
    h = ln_s[1] - ln_s[0]
    return float(h / 3.0 * (integrand[0] + integrand[-1] + 4.0 * integrand[1:-1:2].sum()
                            + 2.0 * integrand[2:-1:2].sum()))


def xi0(gamma: float) -> float:
    """Dimensionless constant of R(t) = xi0 (E t^2 / rho0)^(1/5) for a spherical blast."""
    return float((25.0 / (16.0 * np.pi * _energy_integral(gamma))) ** 0.2)


def shock_radius(E: float, rho0: float, t, gamma: float):
    """Sedov-Taylor shock radius R(t) = xi0(gamma) (E t^2 / rho0)^(1/5)."""
    return xi0(gamma) * (E * np.asarray(t, dtype=float) ** 2 / rho0) ** 0.2


@dataclass(frozen=True)
class SedovProfile:
    """Radial profiles at time t; outside the shock the gas is at rest with rho0 and p = 0."""

    r: np.ndarray
    rho: np.ndarray
    p: np.ndarray
    v: np.ndarray  # radial velocity
    shock_radius: float


def _ln_s_of_xi(ln_xi: np.ndarray, ex: _Exponents, iterations: int = 200) -> np.ndarray:
    """Invert the monotone map ln s -> ln xi by vectorised bisection."""
    lo_val, hi_val = _ln_s_range(ex, float(np.min(ln_xi, initial=0.0)))
    lo = np.full_like(ln_xi, lo_val)
    hi = np.full_like(ln_xi, hi_val)
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        below = _similarity(mid, ex).ln_xi < ln_xi
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    return 0.5 * (lo + hi)


def profiles(r, E: float, rho0: float, t: float, gamma: float) -> SedovProfile:
    """Density, pressure and radial velocity of the Sedov-Taylor blast at radii r, time t > 0."""
    if not (E > 0.0 and rho0 > 0.0 and t > 0.0):
        raise ValueError(f"need E > 0, rho0 > 0, t > 0, got E={E}, rho0={rho0}, t={t}")
    ex = _Exponents.of(gamma)
    r = np.asarray(r, dtype=float)
    radius = float(shock_radius(E, rho0, t, gamma))
    xi = np.abs(r) / radius
    inside = xi < 1.0
    rho = np.full_like(r, float(rho0))
    p = np.zeros_like(r)
    v = np.zeros_like(r)
    if np.any(inside):
        ln_xi = np.log(np.maximum(xi[inside], 1e-250))
        sim = _similarity(_ln_s_of_xi(ln_xi, ex), ex)
        scale = 2.0 * np.abs(r[inside]) / (5.0 * t)  # 2 r / 5 t
        g = np.exp(sim.ln_g)
        rho[inside] = rho0 * g
        v[inside] = scale * sim.v
        p[inside] = rho0 * np.exp(sim.ln_g + sim.ln_z + 2.0 * np.log(np.maximum(scale, 1e-300))) / gamma
        at_centre = xi[inside] == 0.0  # p is finite at r = 0: take the r -> 0 limit
        if np.any(at_centre):
            p_in = p[inside]
            p_in[at_centre] = _central_pressure(E, rho0, t, ex)
            p[inside] = p_in
    return SedovProfile(r=r, rho=rho, p=p, v=v, shock_radius=radius)


def _central_pressure(E: float, rho0: float, t: float, ex: _Exponents) -> float:
    """lim_{r->0} p: evaluated at xi = 1e-200, where p has converged (p ~ xi^0 at the centre)."""
    radius = float(shock_radius(E, rho0, t, ex.gamma))
    r_tiny = 1e-200 * radius
    prof = profiles(np.array([r_tiny]), E, rho0, t, ex.gamma)
    return float(prof.p[0])


# ---------------------------------------------------------------------------
# measuring a particle snapshot (scripts/validate/sedov.py, gdsph profile --exact sedov)
CENTRE = np.array([0.5, 0.5, 0.5])      # the sedov scene's blast centre, box [0, 1)^3


def radial(pos, vel, centre=CENTRE):
    """Distance from ``centre`` and radial velocity v . r_hat (no periodic wrap: the blast sits
    inside the box)."""
    d = np.asarray(pos, dtype=float) - np.asarray(centre, dtype=float)
    r = np.linalg.norm(d, axis=1)
    vr = np.einsum("ij,ij->i", np.asarray(vel, dtype=float), d) / np.maximum(r, 1e-300)
    return r, vr


def binned(r, q, dr, r_max):
    """Bin centres and the particle mean of q in bins [k dr, (k + 1) dr) up to r_max (empty: NaN)."""
    edges = np.arange(0.0, r_max + 0.5 * dr, dr)
    n, _ = np.histogram(r, edges)
    s, _ = np.histogram(r, edges, weights=q)
    with np.errstate(invalid="ignore", divide="ignore"):
        return 0.5 * (edges[1:] + edges[:-1]), np.where(n > 0, s / np.maximum(n, 1), np.nan)


def measure_shock_radius(pos, rho, dr=0.01, r_max=0.5, centre=CENTRE):
    """(radius, density) of the peak of the shell-averaged density profile.

    Particle-mean rho in radial shells of width ``dr``, the peak refined by a parabola through the
    highest shell and its two neighbours. In the exact solution rho is largest, (gamma+1)/(gamma-1)
    rho0, right behind the shock and falls steeply inward, so the peak marks the shock without a
    threshold that would move with how far the SPH jump is smeared; shell averages over thousands
    of particles make it insensitive to particle noise. Biased inward by a fraction of h.
    """
    r = np.linalg.norm(np.asarray(pos, dtype=float) - np.asarray(centre, dtype=float), axis=1)
    rc, prof = binned(r, rho, dr, r_max)
    p = np.where(np.isfinite(prof), prof, -np.inf)
    i = int(np.argmax(p))
    if 0 < i < len(p) - 1 and np.all(np.isfinite(p[i - 1:i + 2])):
        a, b, c = p[i - 1], p[i], p[i + 1]
        den = a - 2.0 * b + c
        shift = 0.5 * (a - c) / den if den < 0 else 0.0
        return float(rc[i] + shift * dr), float(b)
    return float(rc[i]), float(p[i])


def half_rise_radius(pos, rho, rho0, dr=0.01, r_max=0.5, centre=CENTRE):
    """Radius outside the density peak where the shell-mean profile falls to (rho0 + rho_peak) / 2
    (biased outward, where measure_shock_radius is biased inward)."""
    r = np.linalg.norm(np.asarray(pos, dtype=float) - np.asarray(centre, dtype=float), axis=1)
    rc, prof = binned(r, rho, dr, r_max)
    p = np.where(np.isfinite(prof), prof, -np.inf)
    i = int(np.argmax(p))
    half = 0.5 * (rho0 + p[i])
    for j in range(i, len(p) - 1):
        if p[j] >= half > p[j + 1]:
            return float(rc[j] + (p[j] - half) / (p[j] - p[j + 1]) * dr)
    return float("nan")
