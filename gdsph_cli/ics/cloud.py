"""The magnetised, rotating cloud collapse of the paper's Sect. 4 (Hennebelle & Fromang 2008;
Hopkins & Raives 2016; docs/physics.md 11): a uniform sphere of M_c = 1 Msun and R_c = 0.015 pc at
the centre of a periodic cube of 0.15 pc, in a medium ``density_contrast`` (360) times less dense,
rigidly rotating about z with period 4.7e5 yr (E_rot/E_grav = 0.045), threaded by a uniform field
B0 z from the mass-to-flux ratio ``mu`` in units of the critical one (physics.md 11.1):

    B0 = M_c / (pi R_c^2 mu) * (3 pi / c1) * sqrt(G / 5)  ~ 607 uG / mu   (Gaussian units)

``mu: .inf`` gives B = 0 (the hydro run). The parameters are physical (the unit is in the key's
name); the particles are written in the scene's code units ``CloudUnits``: L_u = 0.015 pc,
M_u = 1 Msun, G = 1 (so t_u = sqrt(L_u^3 / (G M_u)) = 2.74e4 yr, rho_c = 3/(4 pi), t_ff = 1.11,
B0(mu = 10) = 0.0714: every value O(1)), which a run of the scene takes as its ``units``.

Particles have equal masses. The medium is a cubic lattice of n_m^3 points that tiles the box
(n_m the integer nearest to the box over the spacing that the contrast asks for), with the ball
removed; the cloud is a cubic lattice (or a cut of the shipped glass) about (density_contrast)^(1/3)
times finer, cut to the ball, its spacing adjusted so that the ball holds about the number of
points that gives the contrast with equal masses (at most 8 corrections of the spacing; the last
is kept). A ball cut from a lattice gains whole shells of points at a time, so the contrast is
met only to a shell: 376 at nx = 12, 363 at 25, 360.0 at 50 (the header's ``contrast``); n_cloud is nx^3 to within the rounding of n_m (the paper's
nx = 50: 44^3 in the box, 50^3-ish in the cloud). The IC records what it
made (n_cloud, n_medium, the contrast it got, rho_c, t_ff, B0 in uG) in its header.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..units import G_CGS, MSUN_G, PC_CM, YR_S, UnitSystem, free_fall_time
from ..validation import Range, setting
from .base import POSITIVE, Generator, ICData, assemble, params_meta
from .glass import glass_positions

# the scene's code units: L_u = 0.015 pc, M_u = 1 Msun, G = 1
_L_U = 0.015 * PC_CM
_M_U = MSUN_G
CLOUD_UNITS = {"length_cm": _L_U, "mass_g": _M_U, "time_s": math.sqrt(_L_U ** 3 / (G_CGS * _M_U))}


def critical_field_gauss(mass_g: float, radius_cm: float, mu: float, c1: float = 0.53) -> float:
    """B0 of a uniform sphere with mass-to-flux ratio mu (critical = 1; Mouschovias & Spitzer
    1976; physics.md 11.1): B0 = M / (pi R^2 mu) (3 pi / c1) sqrt(G / 5)."""
    if math.isinf(mu):
        return 0.0
    return mass_g / (math.pi * radius_cm ** 2 * mu) * (3.0 * math.pi / c1) * math.sqrt(G_CGS / 5.0)


@dataclass
class CloudParams:
    nx: int = setting(25, Range(4, 400))      # about nx^3 particles in the cloud (the paper: 12, 25, 50, 100, 250)
    lattice: Literal["cubic", "glass"] = "cubic"   # of the cloud (the medium is a cubic lattice)
    mu: float = setting(10.0, Range(0.0, lo_open=True))   # mass-to-flux ratio / critical; .inf: no field
    mass_msun: float = setting(1.0, POSITIVE)             # cloud mass M_c [Msun]
    radius_pc: float = setting(0.015, POSITIVE)           # cloud radius R_c [pc]
    box_pc: float = setting(0.15, POSITIVE)               # side of the periodic cube [pc]
    density_contrast: float = setting(360.0, Range(1.0, lo_open=True, finite=True))  # rho_c / rho_medium
    period_yr: float = setting(4.7e5, Range(0.0, lo_open=True))   # rotation period of the cloud [yr]; .inf: none
    c1: float = setting(0.53, POSITIVE)                   # Mouschovias & Spitzer's constant of the critical ratio
    neighbours: int = setting(200, POSITIVE)


def _cloud_points(kind: str, d: float, R: float) -> np.ndarray:
    """Points of spacing d filling the ball |x| < R, centred on the origin (no point at it)."""
    if kind == "glass":
        n = int(math.ceil(2.0 * R / d / 16.0)) * 16          # whole 16^3 tiles of the glass
        side = n * d
        pos = glass_positions(n, np.full(3, side)) - 0.5 * side
    else:
        k = int(math.ceil(R / d)) + 1
        g = (np.arange(-k, k) + 0.5) * d
        pos = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    return pos[np.einsum("ij,ij->i", pos, pos) < R * R]


class Cloud(Generator):
    name = "cloud"
    summary = ("rotating magnetised 1 Msun cloud in a periodic 0.15 pc box (paper Sect. 4); "
               "mu sets B, barotropic EOS")
    Params = CloudParams
    units = CLOUD_UNITS

    def make(self, p: CloudParams) -> ICData:
        us = UnitSystem(**CLOUD_UNITS)
        R = p.radius_pc * PC_CM / us.length_cm
        L = p.box_pc * PC_CM / us.length_cm
        M = p.mass_msun * MSUN_G / us.mass_g
        if not 2.0 * R < L:
            from ..errors import InputError
            raise InputError(f"ic.box_pc: expected more than the cloud's diameter "
                             f"({2 * p.radius_pc:g} pc), got {p.box_pc:g}")
        # spacings: nx^3 in the ball, the medium (contrast)^(1/3) coarser, rounded to tile the box
        d_c0 = R * (4.0 * math.pi / 3.0) ** (1.0 / 3.0) / p.nx
        n_m = max(2, int(round(L / (d_c0 * p.density_contrast ** (1.0 / 3.0)))))
        d_m = L / n_m
        centre = np.full(3, 0.5 * L)
        g = (np.arange(n_m) + 0.5) * d_m
        med = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3) - centre
        med = med[np.einsum("ij,ij->i", med, med) >= R * R]
        # the cloud's spacing: as many points in the ball as the contrast asks for with equal
        # masses (a lattice cut to a ball holds fewer than V / d^3: correct d a few times)
        want = p.density_contrast * len(med) * (4.0 / 3.0 * math.pi * R ** 3) \
            / (L ** 3 - 4.0 / 3.0 * math.pi * R ** 3)
        d_c = d_m / p.density_contrast ** (1.0 / 3.0)
        for _ in range(8):
            cloud = _cloud_points(p.lattice, d_c, R)
            if abs(len(cloud) / want - 1.0) < 2e-3:
                break
            d_c *= (len(cloud) / want) ** (1.0 / 3.0)
        n_c, n_med = len(cloud), len(med)
        m = M / n_c
        rho_c = M / (4.0 / 3.0 * math.pi * R ** 3)
        rho_out = n_med * m / (L ** 3 - 4.0 / 3.0 * math.pi * R ** 3)
        pos = np.concatenate([cloud, med]) + centre
        # rigid rotation of the cloud about z through its centre; the medium at rest
        omega = 0.0 if math.isinf(p.period_yr) else 2.0 * math.pi / (p.period_yr * YR_S / us.time_s)
        vel = np.zeros_like(pos)
        vel[:n_c, 0] = -omega * cloud[:, 1]
        vel[:n_c, 1] = omega * cloud[:, 0]
        rho = np.concatenate([np.full(n_c, rho_c), np.full(n_med, rho_out)])
        B0_gauss = critical_field_gauss(M * us.mass_g, R * us.length_cm, p.mu, p.c1)
        meta = params_meta(self.name, p)
        meta.update(centre=centre.tolist(), n_cloud=n_c, n_medium=n_med, rho_c=rho_c,
                    rho_medium=rho_out, contrast=rho_c / rho_out, R_c=R,
                    t_ff=float(free_fall_time(rho_c, 1.0)), omega=omega, B0=B0_gauss / us.gauss,
                    B0_uG=B0_gauss * 1e6,
                    E_rot_over_E_grav=(0.2 * M * R ** 2 * omega ** 2) / (0.6 * M ** 2 / R))
        # u is not evolved with the barotropic EOS (physics.md 11.1); a cold placeholder
        ic = assemble(pos, vel, m, 1e-6, rho, box=np.full(3, L), neighbours=p.neighbours,
                      meta=meta, periodic=(True, True, True))
        B = np.zeros((len(pos), 3))
        B[:, 2] = B0_gauss / us.gauss
        ic.arrays["B"] = B
        return ic
