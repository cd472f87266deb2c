"""Uniform periodic lattice (cubic or hcp) with constant rho, P and a bulk velocity,
plus optional random velocity noise (the time-integration stability test).

For kernel / density tests and benchmarks. Equal masses m = rho V / N, so the mean density
is exactly rho; the hcp row and layer counts are rounded to tile the box (small strain,
``meta["strain"]``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from .base import (Generator, ICData, assemble, check_choice, check_gamma, check_int,
                   check_positive, internal_energy, params_meta)
from .lattice import LATTICES, make_lattice


@dataclass
class UniformParams:
    nx: int = 32                  # particles along x
    lattice: Literal["hcp", "cubic"] = "hcp"
    box: tuple[float, float, float] = (1.0, 1.0, 1.0)
    rho: float = 1.0
    P: float = 1.0
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    v_noise: float = 0.0          # rms of a random velocity per component: seeds lattice modes
    seed: int = 0                 # of that noise
    B: tuple[float, float, float] = (0.0, 0.0, 0.0)   # uniform field (code units, mu0 = 1)
    gamma: float = 5.0 / 3.0
    neighbours: int = 200


class Uniform(Generator):
    name = "uniform"
    summary = "uniform periodic lattice (hcp or cubic) with given rho, P and bulk velocity"
    Params = UniformParams

    def build(self, params: UniformParams) -> ICData:
        p = params
        check_choice("lattice", p.lattice, LATTICES)
        check_int("nx", p.nx, minimum=1)
        box = np.asarray(p.box, dtype=np.float64).reshape(3)
        for a, L in enumerate(box):
            check_positive(f"box[{a}]", float(L))
        for key in ("rho", "P", "neighbours"):
            check_positive(key, getattr(p, key))
        check_gamma(p.gamma)
        check_positive("v_noise", p.v_noise, strict=False)
        check_int("seed", p.seed, minimum=0)

        pos, lay = make_lattice(p.lattice, p.nx, box)
        mass = p.rho * float(np.prod(box)) / len(pos)
        meta = params_meta(self.name, p)
        meta.update(counts=list(lay.counts), strain=list(lay.strain), spacing=list(lay.spacing))
        vel = np.asarray(p.velocity, dtype=np.float64).reshape(3)
        if p.v_noise > 0.0:
            vel = vel + p.v_noise * np.random.default_rng(p.seed).standard_normal((len(pos), 3))
        ic = assemble(pos, vel, mass, internal_energy(p.P, p.rho, p.gamma), p.rho, box=box,
                      neighbours=p.neighbours, meta=meta)
        Bv = np.asarray(p.B, dtype=np.float64).reshape(3)
        if np.any(Bv != 0.0):
            ic.arrays["B"] = np.ascontiguousarray(np.broadcast_to(Bv, (len(pos), 3)))
        return ic
