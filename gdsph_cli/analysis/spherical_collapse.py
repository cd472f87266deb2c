"""1D spherical Lagrangian hydrodynamics with self-gravity: the reference for the Evrard collapse.

Independent of the SPH code (no kernels, no tree): a staggered-mesh Lagrangian scheme on mass
shells, in the energy-compatible form of Caramana, Burton, Shashkov & Whalen (1998, J. Comput.
Phys. 146, 227, "CBSW") with the artificial viscosity of Caramana, Shashkov & Whalen (1998,
J. Comput. Phys. 144, 70, "CSW").

Mesh. Nodes i = 0..N at radii r_i (r_0 = 0, held at the centre) carry the velocity v_i; zones
j = 0..N-1 between r_j and r_j+1 carry the fixed mass dm_j and the specific internal energy e_j.
rho_j = dm_j / V_j with V_j = 4 pi (r_j+1^3 - r_j^3) / 3, P_j = (gamma - 1) rho_j e_j. Node i
has the mass m_i = (dm_i-1 + dm_i) / 2 (half of each neighbouring zone).

Forces. Zone j pushes on its nodes with the corner forces (P_j + q_j) dV_j/dr_j+1 = (P_j + q_j)
A_j+1 outwards and -(P_j + q_j) A_j, A = 4 pi r^2 (the exact gradient of the zone volume).
Outside the last node is vacuum (P = q = 0). Gravity on node i is m_i g_i with
g_i = -G M_i / r_i^2, M_i = sum_{j < i} dm_j the mass inside r_i (exact for spherical symmetry
while shells do not cross, which pressure prevents). It is minus the gradient of the discrete
potential energy E_pot = -G sum_i m_i M_i / r_i, a quadrature in the mass coordinate of
-G int M dm / r (on equal-mass shells exactly the trapezoidal rule); that E_pot is the one
reported and conserved.

Artificial viscosity (CSW eqs. 9 and 18-20, one zone per "edge" in 1D): in compression
(dv_j = v_j+1 - v_j < 0)
    q_j = rho_j (1 - psi_j) [c2 (gamma+1)/4 |dv| + sqrt((c2 (gamma+1)/4)^2 dv^2 + c1^2 c_j^2)] |dv|
and 0 otherwise; psi_j is Christensen's limiter of the ratios of the neighbouring velocity
gradients (dv/dr) to the zone's own, psi = max(0, min(1, (r_l + r_r)/2, 2 r_l, 2 r_r)), so q
vanishes in homologous (linear-velocity) flow and switches on at shocks. Mirror symmetry gives
r_l = 1 in the central zone; the outer zone uses r_r = r_l.

Time stepping (CBSW sect. 4, predictor-corrector, second order): with the forces F^n, predict
v*, the midpoint state (r, e at t + dt/2, velocity (v^n + v*)/2), evaluate F^{n+1/2} there, then
    v^{n+1} = v^n + dt F^{n+1/2} / m,   vbar = (v^n + v^{n+1}) / 2,   r^{n+1} = r^n + dt vbar,
    dm_j (e_j^{n+1} - e_j^n) = -dt (P_j + q_j)^{n+1/2} (A_j+1 vbar_j+1 - A_j vbar_j).
The same corner forces move the nodes and heat the zones, so E_kin + E_therm changes by exactly
the work of gravity, dt sum_i F_grav,i vbar_i (round-off); E_tot = E_kin + E_therm + E_pot
then changes only by the midpoint rule's error for that work, O(dt^3) per step. The step is
dt = min(C dr_j / (c_j + 2 |dv_j|), C_g sqrt(r_i / |g_i|)) over zones and nodes, clipped to hit
the requested output times; a step that would invert a zone or make e < 0 is halved and redone.

Set-ups: ``evrard_shells`` (Evrard 1988, MNRAS 235, 911: G = M = R = 1, rho = 1/(2 pi r),
u = 0.05, gamma = 5/3, at rest) and ``uniform_sphere_shells`` (the cold-collapse check), both
with equal-mass shells. The precomputed high-resolution reference lives in
gdsph_cli/data/refs/ (``reference_path``; regenerate with ``scripts/validate/evrard_reference.py``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np
from numba import njit

__all__ = [
    "Shells",
    "Profile",
    "CollapseResult",
    "evrard_shells",
    "uniform_sphere_shells",
    "solve",
    "evrard",
    "potential_energy",
    "evrard_potential_energy_exact",
    "cold_collapse_radius",
    "free_fall_time",
    "shock_radius",
    "reference_path",
    "read_reference",
    "write_reference",
    "PROFILE_FILE",
    "ENERGY_FILE",
    "PPM_ENERGIES",
]

PROFILE_FILE = "evrard_t0.8_n10000.csv"
ENERGY_FILE = "evrard_energy_n10000.csv"

# Published energies, (t, E) pairs: the 1D PPM solution of Steinmetz & Mueller (1993, A&A 268,
# 391) as plotted in Frontiere et al. (2022, ApJS 264, 34, CRK-HACC) Fig. 8, read off that figure
# to +-0.02 by a third party (a public plotting script found by code search; we did not read the
# figure ourselves): the extrema of E_kin, E_therm, E_pot and the values at t = 2.
PPM_ENERGIES = {
    "e_kin": ((0.87, 0.45), (2.0, 0.22)),
    "e_therm": ((1.06, 1.75), (2.0, 0.73)),
    "e_pot": ((1.05, -2.51), (2.0, -1.55)),
}


@dataclass(frozen=True)
class Shells:
    """A Lagrangian mesh: node radii r (N+1, r[0] = 0), node velocities v (N+1), zone masses dm
    (N) and zone specific internal energies e (N)."""

    r: np.ndarray
    v: np.ndarray
    dm: np.ndarray
    e: np.ndarray

    def __post_init__(self):
        n = self.dm.size
        if n < 2 or self.r.shape != (n + 1,) or self.v.shape != (n + 1,) or self.e.shape != (n,):
            raise ValueError("Shells needs r, v of length N+1 and dm, e of length N >= 2")
        if self.r[0] != 0.0 or np.any(np.diff(self.r) <= 0.0):
            raise ValueError("Shells: r must start at 0 and increase strictly")
        if np.any(self.dm <= 0.0) or np.any(self.e < 0.0):
            raise ValueError("Shells: dm must be > 0 and e >= 0")


@dataclass(frozen=True)
class Profile:
    """Zone-centred profiles at time t. r is the zone's volume-centre radius
    ((r_j^3 + r_j+1^3)/2)^(1/3); m the mass inside it; v_r the mean of the two node velocities;
    entropy A = P / rho^gamma. r_nodes, v_nodes are the mesh itself."""

    t: float
    r: np.ndarray
    m: np.ndarray
    rho: np.ndarray
    v_r: np.ndarray
    pressure: np.ndarray
    u: np.ndarray
    entropy: np.ndarray
    r_nodes: np.ndarray
    v_nodes: np.ndarray


@dataclass(frozen=True)
class CollapseResult:
    """Profiles at the requested times and the energy curves sampled at ``t``."""

    profiles: dict
    t: np.ndarray
    e_kin: np.ndarray
    e_therm: np.ndarray
    e_pot: np.ndarray
    n_steps: int
    params: dict = field(default_factory=dict)

    @property
    def e_tot(self) -> np.ndarray:
        return self.e_kin + self.e_therm + self.e_pot

    def profile(self, t: float) -> Profile:
        """The stored profile nearest to time t (exact output times are hit by the stepper)."""
        key = min(self.profiles, key=lambda k: abs(k - t))
        if abs(key - t) > 1e-9 * max(1.0, abs(t)):
            raise KeyError(f"no profile at t = {t}; stored: {sorted(self.profiles)}")
        return self.profiles[key]


# ---------------------------------------------------------------------------- set-ups

def evrard_shells(n_shells: int, u0: float = 0.05, mass: float = 1.0, radius: float = 1.0) -> Shells:
    """Evrard (1988): rho = M / (2 pi R^2 r) for r < R, so M(r) = M (r/R)^2; equal-mass shells
    r_i = R sqrt(i / N) carry exactly the mass of the continuous profile."""
    n = int(n_shells)
    r = radius * np.sqrt(np.arange(n + 1) / n)
    return Shells(r=r, v=np.zeros(n + 1), dm=np.full(n, mass / n), e=np.full(n, float(u0)))


def uniform_sphere_shells(n_shells: int, u0: float = 0.0, mass: float = 1.0, radius: float = 1.0) -> Shells:
    """Uniform sphere at rest: equal-mass shells r_i = R (i / N)^(1/3)."""
    n = int(n_shells)
    r = radius * np.cbrt(np.arange(n + 1) / n)
    return Shells(r=r, v=np.zeros(n + 1), dm=np.full(n, mass / n), e=np.full(n, float(u0)))


# ---------------------------------------------------------------------------- analytic results

def evrard_potential_energy_exact(G: float = 1.0, mass: float = 1.0, radius: float = 1.0) -> float:
    """E_pot = -G int_0^M M(r) dm / r for rho = M / (2 pi R^2 r): M(r) = M r^2 / R^2, so
    M(r) / r = M r / R^2 with r = R sqrt(m / M), and E_pot = -(G M^2 / R) int_0^1 sqrt(x) dx
    = -2 G M^2 / (3 R)."""
    return -2.0 * G * mass**2 / (3.0 * radius)


def free_fall_time(G: float = 1.0, mass: float = 1.0, radius: float = 1.0) -> float:
    """t_ff = (pi/2) sqrt(R^3 / (2 G M)) of a cold uniform sphere (every shell arrives together)."""
    return 0.5 * np.pi * np.sqrt(radius**3 / (2.0 * G * mass))


def cold_collapse_radius(t, r0, m_enclosed, G: float = 1.0):
    """Pressureless collapse of a shell from rest at r0 around the fixed mass m_enclosed: the
    cycloid r = r0 cos^2(eta), t = sqrt(r0^3 / (2 G M)) (eta + sin(eta) cos(eta)), eta in
    [0, pi/2]; eta(t) by Newton's method (the right-hand side is monotone)."""
    t = np.asarray(t, dtype=float)
    r0 = np.asarray(r0, dtype=float)
    tau = t / np.sqrt(r0**3 / (2.0 * G * np.asarray(m_enclosed, dtype=float)))  # = eta + sin cos
    if np.any(tau > 0.5 * np.pi + 1e-12) or np.any(tau < 0.0):
        raise ValueError("cold_collapse_radius: t must lie in [0, t_ff(r0)]")
    # f(eta) = eta + sin cos - tau is increasing and concave: Newton from below (eta = tau/2,
    # where f <= 0) climbs monotonically to the root
    eta = np.minimum(0.5 * tau, 0.5 * np.pi)
    for _ in range(100):
        f = eta + np.sin(eta) * np.cos(eta) - tau
        df = 2.0 * np.cos(eta) ** 2
        step = np.where(df > 1e-300, f / np.maximum(df, 1e-300), 0.0)
        eta_new = np.clip(eta - step, 0.0, 0.5 * np.pi)
        if np.all(np.abs(eta_new - eta) < 1e-15):
            eta = eta_new
            break
        eta = eta_new
    return r0 * np.cos(eta) ** 2


def potential_energy(r: np.ndarray, dm: np.ndarray, G: float = 1.0) -> float:
    """The discrete E_pot = -G sum_i m_i M_i / r_i whose gradient is the scheme's gravity."""
    m_node, m_in = _node_masses(dm)
    return float(-G * np.sum(m_node[1:] * m_in[1:] / r[1:]))


def _node_masses(dm):
    n = dm.size
    m_node = np.empty(n + 1)
    m_node[0] = 0.5 * dm[0]
    m_node[1:n] = 0.5 * (dm[:-1] + dm[1:])
    m_node[n] = 0.5 * dm[-1]
    m_in = np.concatenate(([0.0], np.cumsum(dm)))
    return m_node, m_in


# ---------------------------------------------------------------------------- the scheme

@njit(cache=True)
def _forces(r, v, e, dm, m_in, gamma, G, c1, c2, f_node, pq, grav):
    """Node hydro forces into f_node, the zones' P + q into pq, the node gravity accelerations
    into grav; returns the limits min dr / (c + 2|dv|) over zones and min sqrt(r/|g|) over nodes."""
    n = dm.size
    k2 = c2 * (gamma + 1.0) / 4.0
    c1sq = c1 * c1
    four_pi_3 = 4.0 * np.pi / 3.0
    dt_c = 1e300
    dt_g = 1e300
    g_prev = (v[1] - v[0]) / (r[1] - r[0])  # mirror symmetry: the zone inside the centre
    g_here = g_prev
    r3_in = r[0] * r[0] * r[0]
    for j in range(n):
        dr = r[j + 1] - r[j]
        g_next = (v[j + 2] - v[j + 1]) / (r[j + 2] - r[j + 1]) if j < n - 1 else g_here
        r3_out = r[j + 1] * r[j + 1] * r[j + 1]
        rho = dm[j] / (four_pi_3 * (r3_out - r3_in))
        r3_in = r3_out
        p = (gamma - 1.0) * rho * e[j]
        csq = gamma * p / rho
        dv = v[j + 1] - v[j]
        q = 0.0
        if dv < 0.0:
            rl = g_prev / g_here
            rr = g_next / g_here if j < n - 1 else rl  # outer zone: r_r = r_l
            psi = min(1.0, 0.5 * (rl + rr), 2.0 * rl, 2.0 * rr)
            if psi < 0.0:
                psi = 0.0
            adv = -dv
            q = rho * (1.0 - psi) * (k2 * adv + np.sqrt(k2 * k2 * adv * adv + c1sq * csq)) * adv
        pq[j] = p + q
        s = dr / (np.sqrt(csq) + 2.0 * abs(dv) + 1e-300)
        if s < dt_c:
            dt_c = s
        g_prev = g_here
        g_here = g_next
    f_node[0] = 0.0
    grav[0] = 0.0
    for i in range(1, n + 1):
        r2 = r[i] * r[i]
        outside = pq[i] if i < n else 0.0  # vacuum beyond the last node
        g = -G * m_in[i] / r2
        grav[i] = g
        f_node[i] = 4.0 * np.pi * r2 * (pq[i - 1] - outside)
        if g != 0.0:
            s = r[i] / abs(g)
            if s < dt_g:
                dt_g = s
    return dt_c, np.sqrt(dt_g)


@njit(cache=True)
def _work(r, vbar, pq, dm, de_dt):
    """de_j/dt = -(P + q)_j (A_j+1 vbar_j+1 - A_j vbar_j) / dm_j (the compatible energy update)."""
    n = dm.size
    flux_in = 0.0  # A_0 vbar_0 = 0 at the centre
    for j in range(n):
        flux_out = 4.0 * np.pi * r[j + 1] * r[j + 1] * vbar[j + 1]
        de_dt[j] = -pq[j] * (flux_out - flux_in) / dm[j]
        flux_in = flux_out


@njit(cache=True)
def _energies(r, v, e, dm, m_node, m_in, G):
    n = dm.size
    ek = 0.0
    ep = 0.0
    for i in range(1, n + 1):
        ek += 0.5 * m_node[i] * v[i] * v[i]
        ep -= G * m_node[i] * m_in[i] / r[i]
    et = 0.0
    for j in range(n):
        et += dm[j] * e[j]
    return ek, et, ep


@njit(cache=True)
def _record(k, kp, r, v, e, dm, m_node, m_in, G, is_profile, energies, r_out, v_out, e_out):
    """Output k: its energies, and the state as profile kp where is_profile[k]; the next kp."""
    ek, et, ep = _energies(r, v, e, dm, m_node, m_in, G)
    energies[k, 0] = ek
    energies[k, 1] = et
    energies[k, 2] = ep
    if is_profile[k]:
        r_out[kp] = r
        v_out[kp] = v
        e_out[kp] = e
        kp += 1
    return kp


@njit(cache=True)
def _integrate(r, v, e, dm, m_node, m_in, gamma, G, c1, c2, cfl, cfl_g, out_times, is_profile,
               max_steps):
    """Advance to each of out_times (increasing); record energies at all of them and (r, v, e)
    where is_profile. Returns (energies[n_out, 3], r_out, v_out, e_out, n_steps, status)."""
    n = dm.size
    n_out = out_times.size
    n_prof = 0
    for k in range(n_out):
        if is_profile[k]:
            n_prof += 1
    energies = np.zeros((n_out, 3))
    r_out = np.zeros((n_prof, n + 1))
    v_out = np.zeros((n_prof, n + 1))
    e_out = np.zeros((n_prof, n))
    f0 = np.empty(n + 1)
    f1 = np.empty(n + 1)
    g0 = np.empty(n + 1)
    g1 = np.empty(n + 1)
    pq0 = np.empty(n)
    pq1 = np.empty(n)
    de = np.empty(n)
    vp = np.empty(n + 1)
    vh = np.empty(n + 1)
    rh = np.empty(n + 1)
    eh = np.empty(n)
    vn = np.empty(n + 1)
    rn = np.empty(n + 1)
    en = np.empty(n)
    t = 0.0
    k = 0
    kp = 0
    steps = 0
    while k < n_out and out_times[k] <= 0.0:  # outputs at t = 0
        kp = _record(k, kp, r, v, e, dm, m_node, m_in, G, is_profile, energies, r_out, v_out,
                     e_out)
        k += 1
    while k < n_out:
        dt_c, dt_g = _forces(r, v, e, dm, m_in, gamma, G, c1, c2, f0, pq0, g0)
        dt = min(cfl * dt_c, cfl_g * dt_g)
        hit = False
        if t + dt >= out_times[k] - 1e-12 * out_times[k]:
            dt = out_times[k] - t
            hit = True
        while True:
            ok = True
            # predictor: full-step velocity, midpoint state
            for i in range(n + 1):
                vp[i] = v[i] + dt * (f0[i] / m_node[i] + g0[i])
                vh[i] = 0.5 * (v[i] + vp[i])
                rh[i] = r[i] + 0.5 * dt * vh[i]
            vp[0] = 0.0
            vh[0] = 0.0
            rh[0] = 0.0
            _work(r, vh, pq0, dm, de)
            for j in range(n):
                eh[j] = e[j] + 0.5 * dt * de[j]
                if rh[j + 1] <= rh[j] or eh[j] < 0.0:
                    ok = False
            if ok:
                # corrector: forces at the midpoint
                _forces(rh, vh, eh, dm, m_in, gamma, G, c1, c2, f1, pq1, g1)
                for i in range(n + 1):
                    vn[i] = v[i] + dt * (f1[i] / m_node[i] + g1[i])
                    vh[i] = 0.5 * (v[i] + vn[i])
                    rn[i] = r[i] + dt * vh[i]
                vn[0] = 0.0
                vh[0] = 0.0
                rn[0] = 0.0
                _work(rh, vh, pq1, dm, de)
                for j in range(n):
                    en[j] = e[j] + dt * de[j]
                    if rn[j + 1] <= rn[j] or en[j] < 0.0:
                        ok = False
            if ok:
                break
            dt *= 0.5
            hit = False
            if dt < 1e-14:
                return energies, r_out, v_out, e_out, steps, 1
        r[:] = rn
        v[:] = vn
        e[:] = en
        t = out_times[k] if hit else t + dt
        steps += 1
        if steps > max_steps:
            return energies, r_out, v_out, e_out, steps, 2
        if hit:
            kp = _record(k, kp, r, v, e, dm, m_node, m_in, G, is_profile, energies, r_out, v_out,
                         e_out)
            k += 1
    return energies, r_out, v_out, e_out, steps, 0


def _profile(t, r, v, e, dm, gamma) -> Profile:
    vol = 4.0 * np.pi / 3.0 * (r[1:] ** 3 - r[:-1] ** 3)
    rho = dm / vol
    p = (gamma - 1.0) * rho * e
    m_in = np.concatenate(([0.0], np.cumsum(dm)))
    return Profile(
        t=float(t),
        r=np.cbrt(0.5 * (r[1:] ** 3 + r[:-1] ** 3)),
        m=0.5 * (m_in[1:] + m_in[:-1]),
        rho=rho,
        v_r=0.5 * (v[1:] + v[:-1]),
        pressure=p,
        u=e.copy(),
        entropy=p / rho**gamma,
        r_nodes=r.copy(),
        v_nodes=v.copy(),
    )


def solve(shells: Shells, t_end: float, profile_times=(), energy_dt: float = 0.01,
          gamma: float = 5.0 / 3.0, G: float = 1.0, c1: float = 1.0, c2: float = 1.0,
          cfl: float = 0.25, cfl_g: float = 0.02, max_steps: int = 50_000_000) -> CollapseResult:
    """Evolve ``shells`` to t_end. Energies every energy_dt (and at t_end and each profile
    time); profiles at ``profile_times`` (each must lie in [0, t_end]).

    c1, c2: the linear and quadratic viscosity coefficients (CSW eq. 9); cfl: the Courant
    factor on dr / (c + 2|dv|); cfl_g: the factor on sqrt(r / |g|) (the dynamical time that
    limits the step of a cold collapse)."""
    if not t_end > 0.0:
        raise ValueError(f"t_end must be > 0, got {t_end}")
    if not gamma > 1.0:
        raise ValueError(f"gamma must be > 1, got {gamma}")
    if not energy_dt > 0.0:
        raise ValueError(f"energy_dt must be > 0, got {energy_dt}")
    prof = sorted(float(t) for t in profile_times)
    if prof and (prof[0] < 0.0 or prof[-1] > t_end):
        raise ValueError(f"profile times must lie in [0, t_end = {t_end}], got {prof}")
    n_e = int(np.floor(t_end / energy_dt + 1e-9))
    grid = [t for t in np.arange(n_e + 1) * energy_dt if t < t_end * (1 - 1e-12)] + [float(t_end)]
    # the profile times exactly, replacing any energy sample within 1e-12 of one
    times = sorted(set(prof) | {t for t in grid if all(abs(t - p) > 1e-12 * max(1.0, p) for p in prof)})
    times = np.array(times, dtype=float)
    is_prof = np.array([t in prof for t in times])
    r = shells.r.astype(float).copy()
    v = shells.v.astype(float).copy()
    e = shells.e.astype(float).copy()
    dm = shells.dm.astype(float).copy()
    m_node, m_in = _node_masses(dm)
    energies, r_out, v_out, e_out, steps, status = _integrate(
        r, v, e, dm, m_node, m_in, float(gamma), float(G), float(c1), float(c2), float(cfl),
        float(cfl_g), times, is_prof, int(max_steps))
    if status == 1:
        raise RuntimeError("spherical_collapse: time step collapsed (a zone inverts or e < 0)")
    if status == 2:
        raise RuntimeError(f"spherical_collapse: more than max_steps = {max_steps} steps")
    profiles = {}
    for kp, t in enumerate(times[is_prof]):
        profiles[float(t)] = _profile(t, r_out[kp], v_out[kp], e_out[kp], dm, gamma)
    return CollapseResult(
        profiles=profiles, t=times, e_kin=energies[:, 0], e_therm=energies[:, 1],
        e_pot=energies[:, 2], n_steps=int(steps),
        params=dict(n_shells=dm.size, gamma=gamma, G=G, c1=c1, c2=c2, cfl=cfl, cfl_g=cfl_g,
                    t_end=t_end, energy_dt=energy_dt))


def evrard(n_shells: int = 2000, profile_times=None, t_end: float = 3.0, **kwargs) -> CollapseResult:
    """The Evrard (1988) collapse: G = M = R = 1, rho = 1/(2 pi r), u = 0.05, gamma = 5/3.
    Profiles at ``profile_times`` (default: t = 0.8 if t_end reaches it)."""
    if profile_times is None:
        profile_times = (0.8,) if t_end >= 0.8 else ()
    return solve(evrard_shells(n_shells), t_end, profile_times, **kwargs)


def shock_radius(profile: Profile) -> float:
    """Radius of the outward shock: the node where the velocity jumps most steeply,
    min over zones of dv/dr (the converging jump), at the zone's centre."""
    grad = np.diff(profile.v_nodes) / np.diff(profile.r_nodes)
    j = int(np.argmin(grad))
    return float(profile.r[j])


# ---------------------------------------------------------------------------- reference files

def reference_path(name: str = PROFILE_FILE) -> str:
    """Path of a shipped reference file (gdsph_cli/data/refs), or of $GDSPH_REFS/name."""
    base = os.environ.get("GDSPH_REFS") or os.path.join(os.path.dirname(__file__), "..", "data", "refs")
    path = os.path.normpath(os.path.join(base, name))
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{path}: Evrard reference file not found (expected {name})")
    return path


def read_reference(name: str = PROFILE_FILE) -> dict:
    """Columns of a reference CSV (header lines start with '#') as a dict of arrays."""
    path = reference_path(name) if not os.path.isfile(name) else name
    header, skip = None, 0
    with open(path) as fh:
        for line in fh:
            skip += 1
            if not line.startswith("#"):
                header = line.strip().split(",")
                break
    if header is None:
        raise ValueError(f"{path}: no column header line")
    data = np.loadtxt(path, delimiter=",", skiprows=skip, ndmin=2)
    if data.shape[1] != len(header):
        raise ValueError(f"{path}: {data.shape[1]} columns, header names {len(header)}")
    return {name: data[:, i] for i, name in enumerate(header)}


def write_reference(path: str, columns: dict, comment: str, fmt: str = "%.7e") -> None:
    """CSV with '#' comment lines, one header line and the columns."""
    names = list(columns)
    data = np.column_stack([np.asarray(columns[k], dtype=float) for k in names])
    lines = "".join(f"# {c}\n" for c in comment.splitlines())
    with open(path, "w") as fh:
        fh.write(lines)
        fh.write(",".join(names) + "\n")
        np.savetxt(fh, data, delimiter=",", fmt=fmt)
