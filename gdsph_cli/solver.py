"""The fixed sequence of passes that turns positions and predicted velocities/energies into
rates: ghosts -> tree -> density/h -> EOS -> gradients/switches -> forces (design.md).

The solver knows nothing of scenes: it gets a Particles object, a box and a Config, and the
run's Scheme (scheme.py; built from the Config when not given), which says which features and
passes are on.
"""
from __future__ import annotations

import time as _time
from collections import defaultdict
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from . import neighbours
from .parallel.comm import SerialComm
from .parallel.decomp import imbalance, orb, single_domain
from .parallel.halo import Halo, migrate
from .eos import apply_eos
from .errors import SimulationError
from .particles import Particles
from .scheme import Scheme
from .sph.density import density_pass, gradient_pass
from .sph.forces import force_pass, pressure_factors
from .sph.ideal import ideal_rates_pass
from .sph.pairs import scratch_for

_EMPTY1 = np.zeros(0)
_EMPTY3 = np.zeros((0, 3))


@dataclass
class PassStats:
    n_pairs_density: int = 0
    n_candidates: int = 0
    n_ghosts: int = 0
    rebuilds: int = 0
    rebalances: int = 0
    bytes_migrated: int = 0
    seconds: dict = field(default_factory=lambda: defaultdict(float))   # wall time per pass


class Solver:
    def __init__(self, cfg, parts: Particles, box, periodic, comm=None, scheme: Scheme | None = None):
        self.comm = comm if comm is not None else SerialComm()
        self.cfg = cfg
        self.scheme = sch = scheme if scheme is not None else Scheme.from_config(cfg)
        if parts.features != sch.features:
            raise ValueError(f"particles carry the features {sorted(parts.features)}, the scheme "
                             f"{sorted(sch.features)}: build them with scheme.new_particles")
        self.parts = parts
        self.box = np.asarray(box, dtype=np.float64)
        self.periodic = np.asarray(periodic, dtype=np.bool_)
        self.kid = sch.kid
        self.sigma = sch.sigma
        self.eta = sch.eta
        self.self_fac = sch.self_fac
        self.tsph = sch.tsph
        self.do_fa = sch.fa
        self.do_switch = sch.av_switch
        self.do_av = sch.av
        self.do_turb = sch.turb
        self.do_shock = sch.shock
        self.do_mhd = sch.mhd
        self.do_clean = sch.cleaning
        self.do_tensile = sch.tensile
        self.do_ar = sch.resistivity
        self.ec_ind = sch.ec_induction
        self.alpha_B = sch.alpha_B
        self.f_clean = sch.clean_factor
        self.sigma_c = sch.sigma_c
        self.vf = None
        self.ch = _EMPTY1
        self.eos = sch.eos
        self.skin = 0.05   # h may grow 5 % before the lists are rebuilt (measured best, scripts/bench.py)
        self.group_size = int(getattr(cfg.sph, "group_size", 32))
        self.stats = PassStats()
        self.nd = None
        self.halo = Halo(self.comm, self.box, self.periodic)
        self.domains = single_domain(self.box) if self.comm.size == 1 else None
        self.imbalance_max = float(getattr(cfg.parallel, "imbalance", 1.1) or 1.1)

    # ------------------------------------------------------------------
    def _arr(self, name, vec=False):
        p = self.parts
        if p.has(name):
            return p.arrays[name]
        return _EMPTY3 if vec else _EMPTY1

    def prepare_neighbours(self, sort: bool = True):
        """Wrap, (re)decompose and migrate, spatially sort, build ghosts and the tree.

        The sort only keeps memory reads local (the tree orders particles itself); in one
        step particles move ~0.1 h, so the driver asks for it every few steps (`sort`).
        With MPI it is done every time: migration rebuilds the local set in owner order."""
        p = self.parts
        p.drop_ghosts()
        if self.comm.size > 1:
            self._balance()
        self.stats.bytes_migrated += migrate(self.comm, p, self.domains, self.box, self.periodic)
        if sort or self.comm.size > 1:
            p.reorder(neighbours.spatial_order(p.local("pos")))
        self._build_ghosts_and_tree()

    def ensure_neighbours(self):
        """Lists and ghosts for the current positions, if there are none yet (a restart
        restores the rates from the checkpoint, not the lists). Serially it keeps the
        checkpoint's particle order, so a restarted run sums in the same order as the
        original; with MPI it migrates and re-orders, so it must run before a step takes any
        index of them."""
        if self.nd is None:
            self.prepare_neighbours(sort=False)

    def _balance(self):
        """ORB when there is none yet, or when the work imbalance passes the threshold."""
        p = self.parts
        w = p.local("nngb")
        if self.comm.allreduce_max(float(w.max()) if w.size else 0.0) <= 0.0:
            w = np.ones(p.n_local)
        work = float(w.sum())
        if self.domains is not None and imbalance(self.comm, work) <= self.imbalance_max:
            return
        self.domains = orb(self.comm, p.local("pos"), w, self.box)
        self.stats.rebalances += 1

    def _build_ghosts_and_tree(self):
        p = self.parts
        n = p.n_local
        hmax = self.comm.allreduce_max(float(p.local("h").max()) if n else 0.0)
        margin = 2.0 * (1.0 + self.skin) * hmax
        self.halo.build(p, self.domains, margin)
        self.nd = neighbours.build(p.pos, p.h, n, self.cfg.sph.leaf_size, self.skin,
                                   self.group_size)
        self.h_build = p.local("h").copy()
        self.scratch = scratch_for(self.nd)
        self.stats.n_ghosts = p.n_ghost
        self.stats.n_candidates = self.nd.n_candidates

    def density(self, active):
        """h-rho iteration for the active particles, rebuilding lists when h outgrows them."""
        p = self.parts
        s = self.cfg.sph
        flag = np.zeros(p.n_local, dtype=np.int64)
        act = active
        for attempt in range(12):
            nd = self.nd
            density_pass(self.kid, self.sigma, self.self_fac, self.eta, s.h_tolerance,
                         s.h_max_iterations, p.pos, p.mass, p.h, p.rho, p.nngb, act,
                         nd.pstart, nd.parts, nd.cstart, nd.cand, nd.rcand, flag,
                         self.scratch.f, self.scratch.i)
            grown = p.local("h") > (1.0 + self.skin) * self.h_build
            redo = (flag > 0) | (grown & active)
            if not self.comm.allreduce_max(int(redo.any() or grown.any())):
                break
            # some h left its candidate radius: rebuild ghosts + tree, redo those particles
            self.stats.rebuilds += 1
            self._build_ghosts_and_tree()
            act = redo | grown
            act &= active
            flag[:] = 0
        else:
            bad = np.flatnonzero(flag)
            nbad = int(self.comm.allreduce_sum(len(bad)))
            ids = [int(p.ids[bad[0]])] if len(bad) else []
            ids = [i for lst in self.comm.allgather(ids) for i in lst]
            raise SimulationError(f"h-rho iteration did not converge for {nbad} particles "
                                  f"(e.g. ParticleID {ids[0]}): h would have to grow more than "
                                  f"12 times by {1 + self.skin}")
        self.halo.refresh(p, self.scheme.pass_("density").refresh_after)

    def eos_update(self, active_idx):
        p = self.parts
        e = self.eos
        apply_eos(e.kind, e.gamma, e.cs0, e.rho0, p.rho, p.upred, p.P, p.cs, active_idx)
        self.halo.refresh(p, self.scheme.pass_("eos").refresh_after)
        self.signal_speeds()

    def signal_speeds(self):
        """v_f = sqrt(c_s^2 + B^2/rho), the fast speed of AV, switch and Courant (paper sect.
        2.5); c_h = f_clean v_f and psi = c_h (psi/c_h) for cleaning (physics.md 7). Computed
        for ghosts too, from fields they already carry."""
        p = self.parts
        if not self.do_mhd:
            self.vf = p.cs
            return
        B = p.Bpred
        self.vf = np.sqrt(p.cs ** 2 + np.einsum("ij,ij->i", B, B) / p.rho)
        if self.do_clean:
            self.ch = self.f_clean * self.vf
            p.psi[:] = self.ch * p.psi_ch_pred

    def gradients(self, active, time):
        p = self.parts
        nd = self.nd
        v = self.cfg.viscosity
        sw = self.do_switch
        if sw:
            alpha_new = p.alpha.copy()
            dvds_new = p.dvds.copy()
            dvdsS_new = p.dvds_S.copy()
        else:
            alpha_new = dvds_new = dvdsS_new = _EMPTY1
        vf = self.vf
        irho = 1.0 / p.rho
        gradient_pass(self.kid, self.sigma, p.pos, p.vpred, p.mass, p.h, p.rho, irho, p.upred, vf,
                      active, nd.pstart, nd.parts, nd.cstart, nd.cand,
                      self.do_fa, self._arr("fa"),
                      sw, v.alpha_max, v.alpha_min, v.decay_l, time,
                      self._arr("alpha"), self._arr("dvds"), self._arr("dvds_S"),
                      self._arr("t_dvds"),
                      alpha_new, dvds_new, dvdsS_new,
                      self.do_turb, self._arr("Dturb"),
                      p.divv, p.vsig, self.do_mhd, self._arr("a0", True),
                      self.scratch.f, self.scratch.i, self.scratch.m)
        if sw:
            n = p.n_local
            act = active
            p.alpha[:n][act] = alpha_new[:n][act]
            p.dvds[:n][act] = dvds_new[:n][act]
            p.dvds_S[:n][act] = dvdsS_new[:n][act]
            p.t_dvds[:n][act] = time
        self.halo.refresh(p, self.scheme.pass_("gradients").refresh_after)

    def forces(self, active):
        p = self.parts
        nd = self.nd
        v = self.cfg.viscosity
        d = self.cfg.diffusion
        t = self.cfg.time
        nt = p.n_total
        F, G, IR, X, Xm, iH, gn = self._pair_factors()
        B = p.Bpred if self.do_mhd else _EMPTY3
        force_pass(self.kid, self.tsph, F, G, IR, X, Xm, iH, gn, p.pos, p.vpred, p.vel,
                   p.mass, p.h,
                   p.rho, p.P, p.upred, self.vf, active,
                   nd.pstart, nd.parts, nd.cstart, nd.cand,
                   self.do_fa, self._arr("fa"),
                   self.do_av, self.do_switch, self._arr("alpha"), v.alpha, v.beta,
                   self.do_turb, d.C, self._arr("Dturb"), self.do_shock,
                   self.do_mhd, B, self.ec_ind, self.do_tensile, self.do_ar, self.alpha_B,
                   self.do_clean, self._arr("psi"), self._arr("psi_ch_pred"), self.ch,
                   self.sigma_c,
                   t.courant, t.eta_diff,
                   p.acc, p.udot, p.dt, self._arr("dBdt", True), self._arr("dpsi_ch"),
                   self._arr("divB"), self._arr("J"), self._arr("divB_err"),
                   self._arr("a0", True), self._arr("dEclean"), self._arr("acc_tens", True),
                   p.udot_id, self._arr("dBdt_id", True), self.scratch.f, self.scratch.i)
        if not self.eos.evolves_u:
            p.udot[:] = 0.0
            p.udot_id[:] = 0.0
        n = p.n_local
        a2 = np.einsum("ij,ij->i", p.acc[:n], p.acc[:n])
        with np.errstate(divide="ignore"):
            dt_acc = t.eta_acc * np.sqrt(p.h[:n] / np.sqrt(a2))
        np.minimum(p.dt[:n], dt_acc, out=p.dt[:n])

    def _pair_factors(self):
        """Per-particle factors of the symmetric pair passes (sph/forces.pressure_factors)."""
        p = self.parts
        nt = p.n_total
        F, G, IR, X, iH, gn = (np.empty(nt) for _ in range(6))
        Xm = np.empty(nt) if self.do_mhd else X
        B = p.Bpred if self.do_mhd else _EMPTY3
        pressure_factors(self.tsph, p.P, p.rho, p.h, self.sigma, self.do_mhd, B,
                         F, G, IR, X, Xm, iH, gn)
        return F, G, IR, X, Xm, iH, gn

    def ideal_rates(self, active_idx):
        """du/dt (p dV), dB/dt (induction) and div v at the positions, densities, pressures
        and fields of the last force pass, with the current velocity v^{n+1/2}
        (sph/ideal.py): the first end of the trapezoid over the drift, and the drift of h.
        Writes udot_id, dBdt_id, divv_dr."""
        p = self.parts
        evolve_u = self.eos.evolves_u
        with self._timed("ideal"):
            self.halo.refresh(p, self.scheme.pass_("ideal").refresh_before)
            _, G, IR, X, _, iH, gn = self._pair_factors()
            active = np.zeros(p.n_local, dtype=np.bool_)
            active[active_idx] = True
            nd = self.nd
            ideal_rates_pass(self.kid, self.tsph, G, IR, X, iH, gn, p.pos, p.vel, p.mass,
                             p.h, active, nd.pstart, nd.parts, nd.cstart, nd.cand,
                             self.do_fa, self._arr("fa"), evolve_u, self.do_mhd,
                             p.Bpred if self.do_mhd else _EMPTY3, self.ec_ind,
                             p.udot_id, self._arr("dBdt_id", True), p.divv_dr,
                             self.scratch.f, self.scratch.i)

    @contextmanager
    def _timed(self, name):
        t0 = _time.perf_counter()
        yield
        self.stats.seconds[name] += _time.perf_counter() - t0

    def compute_rates(self, time, active=None, sort=True):
        """All passes for the active set (default: every local particle)."""
        p = self.parts
        with self._timed("neighbours"):
            self.prepare_neighbours(sort)
        # the active set is chosen after migration and sorting, which re-order particles
        # (block time-steps will pass a rung-selection callable here)
        active = np.ones(p.n_local, dtype=np.bool_) if active is None else active(p)
        with self._timed("density"):
            self.density(active)
            idx = np.flatnonzero(active)
            self.eos_update(idx)
        with self._timed("gradients"):
            self.gradients(active, time)
        with self._timed("forces"):
            self.forces(active)
