"""The fixed sequence of passes that turns positions and predicted velocities/energies into
rates: ghosts -> tree -> density/h -> EOS -> gradients/switches -> forces (design.md).

The solver knows nothing of scenes: it gets a Particles object, a box and a Config, and the
run's Scheme (scheme.py; built from the Config when not given), which says which features and
passes are on. Each pass gets its inputs as named bundles (sph/bundles.py).
"""
from __future__ import annotations

import time as _time
from collections import defaultdict
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from . import kernels, neighbours
from .gravity.gradh import gradh_force_pass, gradh_q_pass
from .gravity.softening import DPH
from .gravity.tree import accelerations, build_tree, periodic_shifts
from .parallel.comm import SerialComm
from .parallel.decomp import imbalance, orb, single_domain
from .parallel.halo import Halo, migrate
from .eos import apply_eos, compressional_energy
from .errors import InputError, SimulationError
from .particles import Particles
from .scheme import Scheme
from .sph import bundles as bd
from .sph.density import density_pass, gradient_pass
from .sph.forces import force_pass, pressure_factors
from .sph.ideal import ideal_rates_pass
from .sph.pairs import scratch_for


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
        self.vf = None
        self.ch = bd.EMPTY1
        self.fac = None           # pair factors of the last EOS update (sph/bundles.Factors)
        self.eos = sch.eos
        self.skin = 0.05   # h may grow 5 % before the lists are rebuilt (measured best, scripts/bench.py)
        self.group_size = int(getattr(cfg.sph, "group_size", 32))
        self.stats = PassStats()
        self.tree = None          # neighbours.NeighbourTree of the last build
        self.nd = None            # its candidate lists (the groups listed so far)
        self.halo = Halo(self.comm, self.box, self.periodic)
        self.domains = single_domain(self.box) if self.comm.size == 1 else None
        self.imbalance_max = float(getattr(cfg.parallel, "imbalance", 1.1) or 1.1)
        # an EOS without u: the next EOS pass sets u = e(rho), the compressional energy the
        # p dV rate then carries (physics.md 5.7); the driver asks for it at a run's start
        self.u_from_rho = False
        if sch.periodic_images and not self.periodic.all():
            raise InputError("gravity.boundary: periodic_images needs a box periodic on all three "
                             f"axes, got periodic = {self.periodic.tolist()}; expected isolated")

    # ------------------------------------------------------------------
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
        if self.tree is None:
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
        self.tree = neighbours.build_tree(p.pos, p.h, n, self.cfg.sph.leaf_size, self.skin,
                                          self.group_size)
        self.nd = neighbours.lists(self.tree, np.zeros(self.tree.n_groups, dtype=np.bool_))
        self.scratch = scratch_for(self.nd)
        self.h_build = p.local("h").copy()
        self.stats.n_ghosts = p.n_ghost

    def _nb(self, need=None, groups=None):
        """The lists for a pass over the local particles of the mask `need` (or the groups
        `groups`; neither: every group). Candidate lists are made on demand for the groups
        not listed yet since the tree was built, so a block-time-step sub-step pays only for
        its active particles' groups (and the limiter's, integrate_block.assign_rungs)."""
        tree = self.tree
        if groups is None:
            groups = (np.ones(tree.n_groups, dtype=np.bool_) if need is None
                      else tree.groups_of(need))
        if (groups & ~self.nd.listed).any():
            self.nd = neighbours.extend(tree, self.nd, groups)
            self.scratch = scratch_for(self.nd)
            self.stats.n_candidates = self.nd.n_candidates
        return bd.nb(self.nd, self.scratch)

    def density(self, active):
        """h-rho iteration for the active particles, rebuilding lists when h outgrows them."""
        p = self.parts
        sch = self.scheme
        flag = np.zeros(p.n_local, dtype=np.int64)
        hrho = bd.hrho(sch, flag)
        act = active
        for attempt in range(12):
            flag[:] = 0
            # arrays are re-allocated by a rebuild: bundles are made afresh for each sweep
            density_pass(bd.core(sch, p), bd.step(sch, p, act), hrho, self._nb(act))
            grown = p.local("h") > (1.0 + self.skin) * self.h_build
            redo = (flag > 0) | (grown & active)
            if not self.comm.allreduce_max(int(redo.any() or grown.any())):
                break
            # some h left its candidate radius: rebuild ghosts + tree, redo those particles;
            # particles that only ran out of iterations (flag 2) go on with the same lists
            if self.comm.allreduce_max(int((flag == 1).any() or grown.any())):
                self.stats.rebuilds += 1
                self._build_ghosts_and_tree()
            act = redo | grown
            act &= active
        else:
            # the last sweep's flags: 1 = h outgrew its lists, 2 = not converged (density_pass)
            bad = np.flatnonzero(redo | grown)
            nbad = int(self.comm.allreduce_sum(len(bad)))
            ids = [int(p.ids[bad[0]])] if len(bad) else []
            ids = [i for lst in self.comm.allgather(ids) for i in lst] or ["?"]
            outgrew = self.comm.allreduce_max(int((flag == 1).any() or grown.any()))
            why = (f"h would have to grow more than 12 times by {1 + self.skin}" if outgrew else
                   "sph.h_max_iterations Newton-bisection steps did not meet sph.h_tolerance, "
                   "12 times over")
            raise SimulationError(f"h-rho iteration did not converge for {nbad} particles "
                                  f"(e.g. ParticleID {ids[0]}): {why}")
        self.halo.refresh(p, sch.pass_("density").refresh_after)

    def eos_update(self, active_idx):
        """P and c_s of the active particles, then for every particle (ghosts too) the signal
        speeds and the pair factors that the gradient and force passes share."""
        p = self.parts
        e = self.eos
        if self.u_from_rho and self.scheme.drops_heat:
            n = p.n_local
            p.u[:n] = compressional_energy(e, p.rho[:n])
            p.upred[:n] = p.u[:n]
            self.halo.refresh(p, ("u", "upred"))
            self.u_from_rho = False
        apply_eos(e.kind, e.gamma, e.cs0, e.rho0, p.rho, p.upred, p.P, p.cs, active_idx)
        self.halo.refresh(p, self.scheme.pass_("eos").refresh_after)
        self.signal_speeds()
        self.fac = self._pair_factors(self.vf)

    def signal_speeds(self):
        """v_f = sqrt(c_s^2 + B^2/rho), the fast speed of AV, switch and Courant (paper sect.
        2.5); c_h = f_clean v_f and psi = c_h (psi/c_h) for cleaning (physics.md 7). Computed
        for ghosts too, from fields they already carry."""
        p = self.parts
        sch = self.scheme
        if not sch.mhd:
            self.vf = p.cs
            return
        B = p.Bpred
        self.vf = np.sqrt(p.cs ** 2 + np.einsum("ij,ij->i", B, B) / p.rho)
        if sch.cleaning:
            self.ch = sch.clean_factor * self.vf
            p.psi[:] = self.ch * p.psi_ch_pred

    def gradients(self, active, time):
        p = self.parts
        sch = self.scheme
        if sch.av_switch:
            new = (p.alpha.copy(), p.dvds.copy(), p.dvds_S.copy())
        else:
            new = (bd.EMPTY1, bd.EMPTY1, bd.EMPTY1)
        gradient_pass(bd.core(sch, p), self.fac, bd.step(sch, p, active), self._nb(active),
                      bd.visc(sch, p, time, new), bd.diff(sch, p), bd.mhd(sch, p))
        if sch.av_switch:
            n = p.n_local
            act = active
            p.alpha[:n][act] = new[0][:n][act]
            p.dvds[:n][act] = new[1][:n][act]
            p.dvds_S[:n][act] = new[2][:n][act]
            p.t_dvds[:n][act] = time
        self.halo.refresh(p, sch.pass_("gradients").refresh_after)

    def forces(self, active):
        p = self.parts
        sch = self.scheme
        force_pass(bd.core(sch, p), self.fac, bd.step(sch, p, active), self._nb(active),
                   bd.visc(sch, p), bd.diff(sch, p), bd.mhd(sch, p), bd.clean(sch, p, self.ch))
        n = p.n_local
        if sch.drops_heat:
            # P = P(rho): u is the compressional energy e(rho), moved by the ideal p dV rate
            # alone; the dissipative heat leaves the gas and is booked as Q_lost (physics.md 5.7, 10)
            act = np.flatnonzero(active[:n])
            p.dQlost[act] = p.mass[act] * (p.udot[act] - p.udot_id[act])
            p.udot[act] = p.udot_id[act]
        a2 = np.einsum("ij,ij->i", p.acc[:n], p.acc[:n])
        with np.errstate(divide="ignore"):
            dt_acc = sch.eta_acc * np.sqrt(p.h[:n] / np.sqrt(a2))
        np.minimum(p.dt[:n], dt_acc, out=p.dt[:n])
        if sch.eta_u > 0.0 and not sch.drops_heat:
            # u may fall by at most the fraction eta_u in a step (physics.md 9.2), so the
            # predicted u, and P, stay positive where the gas expands or cools fast. The
            # ideal p dV rate alone moves u over the drift (integrate.py), the heat comes in
            # the kicks: so the fall is the lower of the total and the ideal rate
            act = np.flatnonzero(active[:n])
            ud = np.minimum(p.udot[act], p.udot_id[act])
            fall = ud < 0.0
            dt_u = np.full(act.size, np.inf)
            dt_u[fall] = sch.eta_u * p.upred[act][fall] / -ud[fall]
            p.dt[act] = np.minimum(p.dt[act], dt_u)

    def gravity(self, active):
        """Self-gravity of the local particles on the active ones (physics.md 5.7): adds g to
        acc, sets the potential phi, and limits dt by eta_acc sqrt(eps/|a|) with the total
        acceleration (the hydro-only limit of forces() stays: it is the stricter one where
        pressure and gravity balance)."""
        p = self.parts
        sch = self.scheme
        n = p.n_local
        eps = p.h[:n] if sch.soft_kernel else np.full(n, sch.epsilon)
        kid = sch.kid if sch.soft_kernel else kernels.CUBIC
        pos, mass, soft, act_src = self._gravity_sources(eps, active)
        tree = build_tree(pos, mass, soft, self.cfg.sph.leaf_size)
        shifts = periodic_shifts(self.box) if sch.periodic_images else None
        g, phi, _ = accelerations(tree, act_src, G=sch.G, theta=sch.theta,
                                  quadrupole=sch.quadrupole, kid=kid, shifts=shifts,
                                  group_size=self.group_size)
        g, phi = g[:n], phi[:n]
        if sch.soft_kernel:
            # the grad-h term of eps = h (PM07): q = zeta/Omega of the active particles (an
            # inactive neighbour keeps the q of its last force time, physics.md 5.7), the ghosts'
            # copies, then the pairs. Isolated: periodic images are not sources of zeta (another
            # rank's halo copies are), but they are density neighbours, so the pair pass takes them.
            src = np.ones(p.n_total, dtype=np.bool_)
            if not sch.periodic_images and self.periodic.any():
                # an image was shifted by a box length out of [0, L); a halo copy was not
                x = p.pos[n:p.n_total]
                src[n:] = np.all((x >= 0.0) & (x < self.box), axis=1)
            gradh_q_pass(sch.kid, sch.sigma, sch.self_fac, p.pos, p.mass, p.h, p.rho, active,
                         self._nb(active), DPH, src, p.gq)
            self.halo.refresh(p, ("gq",))
            gradh_force_pass(sch.kid, sch.sigma, sch.G, p.pos, p.mass, p.h, p.gq, active,
                             self._nb(active), p.acc)
        act = np.flatnonzero(active)
        p.acc[act] += g[act]
        p.phi[act] = phi[act]
        a = np.sqrt(np.einsum("ij,ij->i", p.acc[act], p.acc[act]))
        with np.errstate(divide="ignore"):
            dt_acc = sch.eta_acc * np.sqrt(np.minimum(eps[act], p.h[act]) / a)
        p.dt[act] = np.minimum(p.dt[act], dt_acc)

    def _gravity_sources(self, eps, active):
        """The sources of the tree: every particle of every rank (positions, masses,
        softenings gathered on each rank, this rank's own first), and the mask of this rank's
        active ones as targets. Each rank builds the same whole tree and walks it for its own
        targets only: the replicated-tree scheme, O(N) memory per rank (40 bytes per particle:
        4 MB at 1e5) and an O(N) build repeated on each rank, for a walk that is split."""
        p = self.parts
        n = p.n_local
        if self.comm.size == 1:
            return p.pos[:n], p.mass[:n], eps, active
        rows = np.empty((n, 5))
        rows[:, :3] = p.pos[:n]
        rows[:, 3] = p.mass[:n]
        rows[:, 4] = eps
        every = self.comm.allgatherv_rows(rows)
        counts = np.array(self.comm.allgather(n), dtype=np.int64)
        off = int(counts[:self.comm.rank].sum())
        every = np.concatenate([every[off:off + n], every[:off], every[off + n:]])
        act = np.zeros(len(every), dtype=np.bool_)
        act[:n] = active[:n]
        return (np.ascontiguousarray(every[:, :3]), np.ascontiguousarray(every[:, 3]),
                np.ascontiguousarray(every[:, 4]), act)

    def _pair_factors(self, vf):
        """Per-particle factors of the symmetric pair passes (sph/forces.pressure_factors)."""
        p = self.parts
        sch = self.scheme
        fac = bd.factors(p, vf, sch.mhd)
        pressure_factors(bd.core(sch, p), bd.mhd(sch, p), fac)
        return fac

    def ideal_rates(self, active_idx):
        """du/dt (p dV), dB/dt (induction) and div v at the positions, densities, pressures
        and fields of the last force pass, with the current velocity v^{n+1/2}
        (sph/ideal.py): the first end of the trapezoid over the drift, and the drift of h.
        Writes udot_id, dBdt_id, divv_dr."""
        p = self.parts
        sch = self.scheme
        with self._timed("ideal"):
            self.halo.refresh(p, sch.pass_("ideal").refresh_before)
            fac = self._pair_factors(bd.EMPTY1)      # v_f is not used by this pass
            active = np.zeros(p.n_local, dtype=np.bool_)
            active[active_idx] = True
            ideal_rates_pass(bd.core(sch, p), fac, bd.step(sch, p, active), self._nb(active),
                             bd.mhd(sch, p))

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
        # (block time-steps pass a rung-selection callable, integrate_block.block_step)
        active = np.ones(p.n_local, dtype=np.bool_) if active is None else active(p)
        with self._timed("neighbours"):
            self._nb(active)             # the candidate lists of the active groups
        with self._timed("density"):
            self.density(active)
            idx = np.flatnonzero(active)
            self.eos_update(idx)
        with self._timed("gradients"):
            self.gradients(active, time)
        with self._timed("forces"):
            self.forces(active)
        if self.scheme.gravity:
            with self._timed("gravity"):
                self.gravity(active)
