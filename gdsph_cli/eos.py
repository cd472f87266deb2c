"""Equations of state: P(rho, u) and the sound speed.

adiabatic:  P = (gamma - 1) rho u,                c_s^2 = gamma P / rho
isothermal: P = cs0^2 rho,                        c_s = cs0 (u is carried but not evolved)
barotropic: P = cs0^2 rho [1 + (rho/rho0)^(4/3)]^(1/2)   (physics.md 11.1, collapse scene)
            c_s^2 = dP/drho (the recommended choice of physics.md 11.1)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

ADIABATIC, ISOTHERMAL, BAROTROPIC = 0, 1, 2
EOS_IDS = {"adiabatic": ADIABATIC, "isothermal": ISOTHERMAL, "barotropic": BAROTROPIC}


@dataclass(frozen=True)
class EOSParams:
    kind: int
    gamma: float
    cs0: float
    rho0: float

    @classmethod
    def from_config(cls, eos) -> "EOSParams":
        return cls(EOS_IDS[eos.type], float(eos.gamma), float(eos.cs0 or 0.0),
                   float(eos.rho0 or 1.0))

    @property
    def depends_on_u(self) -> bool:
        """P = P(rho, u) (adiabatic); else P = P(rho) and u is only the compressional energy."""
        return self.kind == ADIABATIC


@njit(inline="always", cache=True, error_model="numpy")
def pressure_soundspeed(kind, gamma, cs0, rho0, rho, u):
    if kind == 0:
        P = (gamma - 1.0) * rho * u
        return P, np.sqrt(gamma * P / rho)
    if kind == 1:
        return cs0 * cs0 * rho, cs0
    x43 = (rho / rho0) ** (4.0 / 3.0)
    s = np.sqrt(1.0 + x43)
    P = cs0 * cs0 * rho * s
    c2 = cs0 * cs0 * (s + (2.0 / 3.0) * x43 / s)
    return P, np.sqrt(c2)


@njit(parallel=True, cache=True, error_model="numpy")
def apply_eos(kind, gamma, cs0, rho0, rho, u, P, cs, idx):
    """Fill P and c_s for the particles `idx`."""
    for k in prange(idx.shape[0]):
        i = idx[k]
        P[i], cs[i] = pressure_soundspeed(kind, gamma, cs0, rho0, rho[i], u[i])


def compressional_energy(eos: EOSParams, rho) -> np.ndarray:
    """e(rho) = int_{rho0}^{rho} P/rho'^2 drho', the specific energy that the p dV work of an
    EOS without u stores (issue 15 item 5; physics.md 10): with it the ideal terms conserve
    E_kin + E_pot + sum m e. Reference density rho0 (eos.rho0; 1 code unit when unset).
    isothermal: cs0^2 ln(rho/rho0); barotropic, with y = (rho/rho0)^(2/3) and
    F(y) = sqrt(1 + y^2) - ln((1 + sqrt(1 + y^2))/y):  3/2 cs0^2 [F(y) - F(1)]."""
    rho = np.asarray(rho, dtype=np.float64)
    c2 = eos.cs0 * eos.cs0
    if eos.kind == ISOTHERMAL:
        return c2 * np.log(rho / eos.rho0)
    if eos.kind == BAROTROPIC:
        def F(y):
            s = np.sqrt(1.0 + y * y)
            return s - np.log((1.0 + s) / y)
        return 1.5 * c2 * (F((rho / eos.rho0) ** (2.0 / 3.0)) - F(1.0))
    raise ValueError("compressional_energy: u is evolved with an adiabatic EOS")
