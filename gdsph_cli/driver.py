"""The run loop: initial conditions, steps, outputs, progress, signals, failure handling.

Output cadence (output.*): a snapshot at the start time, at every multiple of snapshot_dt
(the step is shortened to land on it) and at the end; a checkpoint every checkpoint_dt of
simulation time (not landed on: that would change the step sequence and break bit-exact
restarts), every checkpoint_wall_minutes of wall time, and whenever the run ends (t_end,
max_steps, SIGINT/SIGTERM, a file named STOP in the output directory).

A run that ends early returns a non-zero status after its checkpoint: EXIT_STOP_FILE (3) for
STOP (renamed to STOP.consumed, so a restart goes on), 128 + the signal's number for SIGTERM
(143); SIGINT raises KeyboardInterrupt instead (so an in-process caller such as pytest stops
as well), which the CLI turns into 130. A new run refuses an output directory that already
holds a run unless told to overwrite it (run(..., overwrite=True), `gdsph run --overwrite`).
"""
from __future__ import annotations

import collections
import math
import os
import signal
import sys
import time as _time

import numpy as np

from . import config as config_mod
from .diagnostics import PREDICTED, check_divergence, check_finite, conserved
from .errors import InputError, SimulationError
from .integrate import global_dt, kdk_step
from .parallel.comm import get_comm
from .particles import Particles
from .scheme import Scheme
from .solver import Solver
from .units import free_fall_time

LOG_NAME = "log.csv"
STOP_NAME = "STOP"                  # a file of this name in the output directory stops the run
STOP_CONSUMED = "STOP.consumed"     # ... and is renamed to this when the run has stopped
# the files of a run in its output directory (a new run refuses to mix with them)
RUN_FILES = (LOG_NAME, "snapshot_*.h5", "checkpoint_*.h5", "snapshot_*.hdf5", "checkpoint_*.hdf5",
             "used_params.yaml", STOP_NAME, STOP_CONSUMED)
# exit statuses of a run that stopped early, after writing its checkpoint (README "Using it"):
# a STOP file 3, a signal 128 + its number (SIGINT 130, SIGTERM 143), like a shell
EXIT_STOP_FILE = 3
# steps between spatial sorts of the particles: the sort and permutation of every array were
# a fifth of the serial neighbour stage, and locality barely changes in a few steps
SORT_EVERY = 8
# the ETA extrapolates the wall time per unit of simulation time (and per step) over this
# many recent steps; the first step of a process, which compiles kernels, is never among them
ETA_STEPS = 32


# ---------------------------------------------------------------------------
# set-up
# ---------------------------------------------------------------------------
def load_initial_conditions(cfg, meta: dict | None = None):
    """(arrays, box, periodic, time) from the configured generator or IC file; ``meta``, if
    given, is updated with what the IC records of its scene (the cloud's t_ff, ...)."""
    if cfg.ic.generator is not None:
        gen = config_mod.ic_generator(cfg)
        ic = gen.build(config_mod.ic_params(cfg))
        if meta is not None:
            meta.update(ic.meta)
        return ic.arrays, ic.box, ic.periodic, float(ic.time)
    from .io.snapshot import read_snapshot
    snap = read_snapshot(cfg.ic.file)
    if meta is not None:
        meta.update(snap.meta or {})
    return snap.arrays, snap.box, snap.periodic, float(snap.time)


def init_particles(cfg, arrays, scheme: Scheme | None = None) -> Particles:
    """The scheme's particles (default: built from cfg) from IC arrays, with the start-up
    values of the fields the IC does not hold."""
    sch = scheme if scheme is not None else Scheme.from_config(cfg)
    p = sch.particles_from_arrays(arrays)
    n = p.n_local
    p.vpred[:n] = p.vel[:n]
    p.upred[:n] = p.u[:n]
    if sch.av_switch:
        p.t_dvds[:n] = -1.0          # no switch history yet: start-up value (physics.md 8.2.8)
        p.alpha[:n] = sch.alpha_min
    if sch.fa:
        p.fa[:n] = 1.0
    if sch.mhd:
        if "B" not in arrays:
            raise InputError("initial conditions: mhd.enabled is true but the IC has no "
                             "MagneticField; expected a B array (or set mhd.enabled: false)")
        p.Bpred[:n] = p.B[:n]
    if sch.cleaning:
        p.psi_ch_pred[:n] = p.psi_ch[:n]
    if np.any(p.h[:n] <= 0):
        # no usable initial h: estimate from a uniform density over the box
        raise InputError("initial conditions: SmoothingLength must be positive for every particle")
    return p


def set_threads(cfg, comm) -> None:
    """Numba threads per rank: parallel.threads, default cores / ranks."""
    import numba
    n = cfg.parallel.threads
    if n is None:
        n = max(1, (os.cpu_count() or 1) // comm.size)
    numba.set_num_threads(max(1, min(int(n), numba.config.NUMBA_NUM_THREADS)))


# ---------------------------------------------------------------------------
# the run
# ---------------------------------------------------------------------------
class Run:
    def __init__(self, cfg, outdir: str, quiet: bool, parts: Particles, box, periodic,
                 state: dict, restarted: bool, comm=None, scheme: Scheme | None = None):
        self.comm = comm if comm is not None else get_comm()
        self.root = self.comm.rank == 0
        quiet = quiet or not self.root
        self.cfg = cfg
        self.outdir = outdir
        self.quiet = quiet
        self.parts = parts
        self.box = np.asarray(box, dtype=np.float64)
        self.periodic = np.asarray(periodic, dtype=bool)
        self.state = state
        self.restarted = restarted
        self.scheme = scheme if scheme is not None else Scheme.from_config(cfg)
        self.solver = Solver(cfg, parts, self.box, self.periodic, self.comm, scheme=self.scheme)
        self.stop_reason = None
        self.exit_status = 0            # 0: t_end or max_steps; EXIT_STOP_FILE; 128 + signal
        self.stop_signal = None
        self._signal = None
        self._last_progress = 0.0
        self._progress_tty = sys.stdout.isatty()
        self._recent = collections.deque(maxlen=ETA_STEPS)   # (wall, time, step) after steps
        self._kernels_t0 = None         # set while the first step still has to compile

    # -- outputs ----------------------------------------------------------
    def cfg_dict(self):
        return config_mod.config_to_dict(self.cfg)

    def gathered(self, arrays=None, comm=None):
        """Every rank's local arrays concatenated on rank 0 of ``comm`` (default all ranks; one
        field at a time, so that rank holds at most the full set once); None on other ranks."""
        arrays = arrays if arrays is not None else self.parts.local_arrays()
        comm = self.comm if comm is None else comm
        if comm.size == 1:
            return arrays
        out = {}
        for k in sorted(arrays):
            g = comm.gatherv_rows(arrays[k])
            if comm.rank == 0:
                out[k] = g
        return out if comm.rank == 0 else None

    def _output_files(self, arrays, write, single_path, member_path) -> str:
        """Write one output with output.files_per_snapshot files (io/fileset.py): 1 = gathered
        on rank 0; n > 1 = file k gathered on the first rank of rank group k, so no rank holds
        more than its group's rows. ``write(path, data, **kw)`` writes one file; returns the
        path of the output (file 0 of a set)."""
        from .io import fileset
        n = self.cfg.output.files_per_snapshot
        if n == 1:
            data = self.gathered(arrays)
            if self.root:
                write(single_path, data)
            keep = [single_path]
        else:
            k = fileset.file_of_rank(self.comm.rank, self.comm.size, n)
            if getattr(self, "_group", None) is None:
                self._group = self.comm.split(k)     # the ranks of file k, for the run
            n_total = int(self.comm.allreduce_sum(len(arrays["pos"])))
            data = self.gathered(arrays, self._group)
            if self._group.rank == 0:
                write(member_path(k), data, file_index=k, num_files=n, n_total=n_total)
            keep = [member_path(j) for j in range(n)]
        self.comm.barrier()                          # the set is complete before anyone goes on
        if self.root:
            fileset.remove_stale(single_path, single_path[:-3], keep)
        return keep[0]

    def snapshot_arrays(self, arrays=None) -> dict:
        """The local arrays a snapshot holds (output.fields; io/fields.py): the physical fields
        by default, with psi in its physical form c_h (psi/c_h), c_h = f_clean sqrt(c_s^2 +
        B^2/rho) of the written state (physics.md 7)."""
        from .io.fields import select
        arrays = self.parts.local_arrays() if arrays is None else arrays
        if self.scheme.block_steps:
            # mid-cycle (a run stopped by max_steps or a signal) the state at this time is the
            # predicted one; at the end of a cycle, where outputs land, the two are equal
            arrays = dict(arrays, **{k: arrays[kp] for k, kp in PREDICTED.items() if k in arrays})
        out = {k: arrays[k] for k in select(self.cfg.output.fields, arrays)}
        if "psi" in out:
            a = arrays
            vf2 = a["cs"] ** 2 + np.einsum("ij,ij->i", a["B"], a["B"]) / a["rho"]
            out["psi"] = self.scheme.clean_factor * np.sqrt(vf2) * a["psi_ch"]
        return out

    def write_snapshot(self, arrays=None, time=None):
        from .io.snapshot import snapshot_path, write_snapshot
        s = self.state
        no = s["snap_no"]
        o = self.cfg.output

        def write(path, data, file_index=0, **kw):       # a snapshot file does not name its K
            write_snapshot(path, data, time=s["time"] if time is None else time, box=self.box,
                           periodic=self.periodic, cfg=self.cfg_dict(), units=self.cfg.units,
                           extra_header={"gdsph_step": s["step"]}, precision=o.precision,
                           compression=o.compression, **kw)
        path = self._output_files(self.snapshot_arrays(arrays), write,
                                  snapshot_path(self.outdir, no),
                                  lambda k: snapshot_path(self.outdir, no, k))
        s["snap_no"] += 1
        return path

    def write_checkpoint(self, arrays=None, state=None):
        from .io.checkpoint import checkpoint_path, write_checkpoint
        s = self.state
        st = dict(state if state is not None else s)
        no = s["ckpt_no"]
        s["ckpt_no"] += 1
        st["ckpt_no"] = s["ckpt_no"]
        st["snap_no"] = s["snap_no"]
        st["box"] = self.box.tolist()
        st["periodic"] = [bool(x) for x in self.periodic]
        st["ranks"] = self.comm.size
        cfg = self.cfg_dict()
        path = self._output_files(
            arrays if arrays is not None else self.parts.local_arrays(),
            lambda p, data, **kw: write_checkpoint(p, data, st, cfg, **kw),
            checkpoint_path(self.outdir, no), lambda k: checkpoint_path(self.outdir, no, k))
        self._last_ckpt_wall = _time.time()
        return path

    # -- progress ---------------------------------------------------------
    def progress(self, dt, ups, force=False):
        """After every step: record its end for the ETA; a progress line at most every 0.5 s
        (terminal) or 10 s (file)."""
        if self.quiet:
            return
        now = _time.time()
        s = self.state
        if not self._recent or self._recent[-1][2] != s["step"]:
            self._recent.append((now, s["time"], s["step"]))
        if self._kernels_t0 is not None and s["step"] > self._step_start:
            # a restart: its first step compiled (or loaded) the kernels
            sys.stdout.write(f"kernels ready, first step took {now - self._kernels_t0:.1f} s\n")
            self._kernels_t0 = None
        every = 0.5 if self._progress_tty else 10.0
        if not force and now - self._last_progress < every:
            return
        self._last_progress = now
        t_end = self.cfg.time.t_end
        eta = self._eta()
        # with a density stop the end is not known in advance: the ETA is an upper bound
        eta_name = "ETA" if self.cfg.time.rho_max_stop is None else "ETA(t_end)"
        line = (f"t = {s['time']:.6g} / {t_end:.6g}  step {s['step']}  dt {dt:.3e}  "
                f"{ups:.3g} updates/s  {eta_name} {_fmt_dur(eta)}")
        if self.scheme.gravity and s.get("t_ff"):
            line += f"  t/t_ff {s['time'] / s['t_ff']:.3f}  rho_max {self._rho_text()}"
        if self._progress_tty:
            sys.stdout.write("\r" + line.ljust(100))
        else:
            sys.stdout.write(line + "\n")
        sys.stdout.flush()

    def _rho_text(self) -> str:
        """rho_max for the progress line: in g cm^-3 when the run has physical units."""
        from .units import DENSITY, UnitSystem
        u = self.cfg.units
        us = UnitSystem(u.length_cm, u.mass_g, u.time_s)
        rho = getattr(self, "_rho_max", float("nan")) * us.factor(DENSITY)
        return f"{rho:.3g} {us.unit(DENSITY)}" if us.physical else f"{rho:.3g}"

    def _eta(self) -> float:
        """Seconds to t_end (or max_steps, if sooner) at the measured rate of the recent
        steps, wall time per unit of simulation time: not the elapsed time, which includes
        the compilation of the kernels. NaN until two steps have been measured."""
        if len(self._recent) < 2:
            return float("nan")
        (w0, t0, n0), (w1, t1, n1) = self._recent[0], self._recent[-1]
        eta = float("nan")
        if t1 > t0:
            eta = (w1 - w0) / (t1 - t0) * max(self.cfg.time.t_end - t1, 0.0)
        if self.cfg.time.max_steps is not None and n1 > n0:
            eta_s = (w1 - w0) / (n1 - n0) * max(self.cfg.time.max_steps - n1, 0)
            eta = min(eta, eta_s) if math.isfinite(eta) else eta_s
        return eta

    def _kernels_message(self) -> None:
        """One line before the first solver call: Numba compiles the kernels on the first run
        after an install or an edit of the package (about a minute), else loads them."""
        if self.quiet:
            return
        what = ("compiling kernels (first run on this machine only, about a minute) ..."
                if kernel_cache_cold() else "loading kernels ...")
        sys.stdout.write(what + ("\n" if self.restarted else " "))
        sys.stdout.flush()
        self._kernels_t0 = _time.time()

    # -- signals ----------------------------------------------------------
    def _on_signal(self, signum, frame):
        self._signal = signum

    def _decisions(self):
        """(stop reason or None, wall-clock checkpoint due): the same on every rank."""
        sig = self._signal if self._signal is not None else 0
        stop_file = wall_due = 0
        if self.root:
            stop_file = int(os.path.exists(os.path.join(self.outdir, STOP_NAME)))
            wall_due = int((_time.time() - self._last_ckpt_wall)
                           > 60.0 * self.cfg.output.checkpoint_wall_minutes)
        if self.comm.size > 1:
            sig, stop_file, wall_due = (int(x) for x in self.comm.allreduce_max(
                np.array([sig, stop_file, wall_due], dtype=np.int64)))
        why = None
        if sig:
            why = f"signal {signal.Signals(sig).name}"
            self.exit_status, self.stop_signal = 128 + sig, sig
        elif stop_file:
            why = "STOP file"
            self.exit_status = EXIT_STOP_FILE
        return why, bool(wall_due)

    def _consume_stop_file(self) -> str:
        """Rename outdir/STOP to STOP.consumed (rank 0), so that a restart does not stop at
        once; the words for the final message."""
        if not self.root:
            return ""
        src = os.path.join(self.outdir, STOP_NAME)
        try:
            os.replace(src, os.path.join(self.outdir, STOP_CONSUMED))
            return f"; {STOP_NAME} renamed to {STOP_CONSUMED}"
        except FileNotFoundError:
            return ""
        except OSError as e:
            return f"; could not rename {src} ({e.strerror}): remove it before a restart"

    # -- loop -------------------------------------------------------------
    def next_output_time(self):
        sdt = self.cfg.output.snapshot_dt
        if not sdt:
            return math.inf
        return self.state["next_snap_t"]

    def execute(self) -> int:
        from .io.fields import missing
        from .io.log import LogWriter
        cfg = self.cfg
        s = self.state
        lacking = missing(cfg.output.fields, list(self.parts.arrays))
        if lacking:
            raise InputError(f"output.fields: {', '.join(lacking)} not computed in this run (the "
                             f"physics that makes it is off); remove it or turn that physics on")
        set_threads(cfg, self.comm)
        log = None
        if self.root:
            log = LogWriter(os.path.join(self.outdir, LOG_NAME), append=self.restarted)
            if self.restarted:
                log.truncate_after(s["step"])
        old = {sig: signal.signal(sig, self._on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
        self._wall_start = _time.time()
        self._last_ckpt_wall = self._wall_start
        self._t_start = s["time"]
        self._step_start = s["step"]
        try:
            self._kernels_message()
            if not self.restarted:
                wall0 = _time.time()
                self.solver.u_from_rho = True       # (an EOS without u) u = e(rho) at t0
                self.solver.compute_rates(s["time"])
                if self._kernels_t0 is not None:
                    sys.stdout.write(f"done in {_time.time() - self._kernels_t0:.1f} s\n")
                    sys.stdout.flush()
                    self._kernels_t0 = None
                check_finite(self.parts, self.comm)
                if cfg.output.snapshot_dt:
                    s["next_snap_t"] = s["time"] + cfg.output.snapshot_dt
                if cfg.output.checkpoint_dt:
                    s["next_ckpt_t"] = s["time"] + cfg.output.checkpoint_dt
                self.write_snapshot()
                row = self._log(log, 0.0, self._n_global(), _time.time() - wall0)
                if self.scheme.gravity and not s.get("t_ff"):
                    # the free-fall time of the densest gas at t = 0, the clock of a collapse
                    s["t_ff"] = free_fall_time(row["rho_max"], self.scheme.G)
            return self._loop(log)
        finally:
            for sig, h in old.items():
                signal.signal(sig, h)
            if self._progress_tty and not self.quiet:
                sys.stdout.write("\n")
            if log is not None:
                log.close()

    def _n_global(self):
        return int(self.comm.allreduce_sum(self.parts.n_local))

    def _log(self, log, dt, n_active, wall):
        s = self.state
        row = {"time": s["time"], "step": s["step"], "dt": dt, "n_active": n_active,
               "wall_s": wall, "updates_per_s": n_active / wall if wall > 0 else 0.0}
        # block time-steps: the predicted values are every particle's state at this time
        row.update(conserved(self.parts, self.comm, predicted=self.scheme.block_steps))
        row["E_clean"] = s.get("E_clean", 0.0)
        row["W_tensile"] = s.get("W_tensile", 0.0)
        row["Q_lost"] = s.get("Q_lost", 0.0)
        if log is not None:
            log.write(row)
        self._rho_max = row["rho_max"]
        return row

    def _loop(self, log) -> int:
        cfg = self.cfg
        s = self.state
        t_end = cfg.time.t_end
        eps = 1e-12 * max(1.0, abs(t_end))
        while True:
            if s["time"] >= t_end - eps:
                self.stop_reason = "t_end"
                break
            if cfg.time.max_steps is not None and s["step"] >= cfg.time.max_steps:
                self.stop_reason = "max_steps"
                break
            why, wall_due = self._decisions()
            if why:
                self.stop_reason = why
                break
            t_next = min(t_end, self.next_output_time())
            sort = s["step"] % SORT_EVERY == 0
            if not self.scheme.block_steps:
                dt = self.comm.allreduce_min(global_dt(self.parts, cfg.time.dt_max))
                if not (dt > 0 and math.isfinite(dt)):
                    raise SimulationError(f"invalid time-step {dt!r} at t = {s['time']:.6g}")
                landing = s["time"] + dt >= t_next - eps
                if landing:
                    dt = t_next - s["time"]
            backup = self._backup()
            backup_state = dict(s)
            wall0 = _time.time()
            try:
                if self.scheme.block_steps:
                    rep = self._block_step(t_next, sort)
                else:
                    rep = kdk_step(self.solver, s["time"], dt, sort=sort)
                check_finite(self.parts, self.comm)
                if self.scheme.mhd:
                    check_divergence(self.parts, self.scheme.divB_error_limit, self.comm)
            except SimulationError as e:
                self._fail(e, backup, backup_state)
                raise
            if self.scheme.block_steps:
                s["time"], dt, n_act = rep.time, rep.dt, rep.n_active
            else:
                s["time"] = t_next if landing else rep.time
                n_act = self._n_global()
            s["step"] += 1
            s["E_clean"] = s.get("E_clean", 0.0) + self.comm.allreduce_sum(rep.clean_removed)
            s["W_tensile"] = s.get("W_tensile", 0.0) + self.comm.allreduce_sum(rep.tensile_work)
            s["Q_lost"] = s.get("Q_lost", 0.0) + self.comm.allreduce_sum(rep.heat_lost)
            wall = _time.time() - wall0
            row = self._log(log, dt, n_act, wall)
            self.progress(dt, n_act / wall if wall > 0 else 0.0)
            if cfg.time.rho_max_stop is not None and row["rho_max"] >= cfg.time.rho_max_stop:
                self.stop_reason = "rho_max"
                break
            if cfg.output.snapshot_dt and s["time"] >= s["next_snap_t"] - eps:
                if s["time"] < t_end - eps:
                    self.write_snapshot()
                s["next_snap_t"] += cfg.output.snapshot_dt
            ckpt_due = False
            if cfg.output.checkpoint_dt and s["time"] >= s["next_ckpt_t"] - eps:
                s["next_ckpt_t"] += cfg.output.checkpoint_dt
                ckpt_due = True
            if wall_due:
                ckpt_due = True
            if ckpt_due:
                self.write_checkpoint()
        el = _time.time() - self._wall_start
        nst = s["step"] - self._step_start
        self.progress(0.0, nst * self._n_global() / el if el > 0 else 0.0, force=True)
        self.write_snapshot()
        path = self.write_checkpoint()
        note = self._consume_stop_file() if self.exit_status == EXIT_STOP_FILE else ""
        if self.exit_status:
            note += f"; exit status {self.exit_status}"
        where = f"at t = {s['time']:.6g}, step {s['step']}; checkpoint {path}"
        if not self.quiet:
            sys.stdout.write(("\n" if self._progress_tty else "") +
                             f"stopped ({self.stop_reason}) {where}{note}\n")
            sys.stdout.flush()
        if self.stop_signal == signal.SIGINT:
            # in-process callers (pytest) stop too; the CLI turns this into exit status 130
            raise KeyboardInterrupt(f"stopped by SIGINT {where}")
        return self.exit_status

    def _block_step(self, t_next, sort):
        """One sub-step of the block time-steps (integrate_block.py); the clock lives in the
        run state, so checkpoints carry it."""
        from .integrate_block import Clock, block_step
        s = self.state
        clock = Clock.from_state(s)
        rep = block_step(self.solver, clock, s["time"], t_next, self.cfg.time.dt_max, sort=sort)
        s.update(clock.to_state())
        return rep

    def _backup(self) -> dict:
        """A copy of the local state before a step (the last good state if the step fails),
        into buffers kept from step to step: a fresh copy of every array per step cost
        ~2 % of a step in allocation and page faults."""
        buf = getattr(self, "_backup_buf", {})
        out = {}
        for k, v in self.parts.local_arrays().items():
            b = buf.get(k)
            if b is None or b.shape != v.shape or b.dtype != v.dtype:
                b = np.empty_like(v)
            np.copyto(b, v)
            out[k] = b
        self._backup_buf = out
        return out

    def _fail(self, err, backup, backup_state):
        """Write the last good state (snapshot and checkpoint), then let the error propagate."""
        cur = self.state
        st = dict(backup_state)
        st["snap_no"], st["ckpt_no"] = cur["snap_no"], cur["ckpt_no"]
        self.state = st
        try:
            snap = self.write_snapshot(backup, st["time"])
            ck = self.write_checkpoint(backup, st)
            err.args = (f"{err.args[0]} (step {st['step'] + 1}, t = {st['time']:.6g}); "
                        f"last good state at t = {st['time']:.6g} in {snap} and {ck}",)
        finally:
            self.state = cur


def kernel_cache_cold() -> bool:
    """Cheap guess whether Numba must compile the solver's kernels: no cached force pass in
    NUMBA_CACHE_DIR (set per source hash by gdsph_cli/__init__.py) or next to the sources."""
    dirs = [os.environ["NUMBA_CACHE_DIR"]] if os.environ.get("NUMBA_CACHE_DIR") else \
        [os.path.join(os.path.dirname(os.path.abspath(__file__)), "sph", "__pycache__")]
    for d in dirs:
        for _, _, files in os.walk(d):
            if any(f.startswith("forces.force_pass-") and f.endswith(".nbi") for f in files):
                return False
    return True


def _fmt_dur(sec) -> str:
    if not math.isfinite(sec):
        return "--:--:--"
    sec = int(sec)
    return f"{sec // 3600:02d}:{sec % 3600 // 60:02d}:{sec % 60:02d}"


def _new_state(time0: float, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    return {"time": float(time0), "step": 0, "snap_no": 0, "ckpt_no": 0, "E_clean": 0.0, "W_tensile": 0.0,
            "Q_lost": 0.0,
            "next_snap_t": math.inf, "next_ckpt_t": math.inf,
            "rng": rng.bit_generator.state}


# ---------------------------------------------------------------------------
# entry points used by the CLI
# ---------------------------------------------------------------------------
def distribute(comm, parts: Particles | None, feats) -> Particles:
    """Rank 0's particles split in consecutive blocks over the ranks (the first step's
    decomposition then moves them where they belong)."""
    if comm.size == 1:
        return parts
    rows = None
    counts = None
    if comm.rank == 0:
        n = parts.n_local
        rows = parts.pack(np.arange(n))
        counts = np.array([n * (r + 1) // comm.size - n * r // comm.size
                           for r in range(comm.size)], dtype=np.int64)
    mine = comm.scatterv_rows(rows, counts)
    p = Particles(0, feats)
    p.replace_local(mine)
    return p


def previous_run(outdir: str) -> list[str]:
    """The files of an earlier run in ``outdir`` that a new run would overwrite or mix with
    (log.csv, snapshots, checkpoints, used_params.yaml, STOP, STOP.consumed), sorted."""
    import glob
    found = []
    for pattern in RUN_FILES:
        found += glob.glob(os.path.join(glob.escape(outdir), pattern))
    return sorted(set(found))


def _check_outdir(outdir: str, overwrite: bool) -> None:
    """Refuse (InputError) an output directory that already holds a run, unless overwrite."""
    if os.path.exists(outdir) and not os.path.isdir(outdir):
        raise InputError(f"{outdir}: output directory is a file; expected a directory (-o DIR "
                         f"or output.dir)")
    if overwrite:
        return
    old = [os.path.basename(f) for f in previous_run(outdir)]
    n_snap = sum(f.startswith("snapshot_") for f in old)
    n_ck = sum(f.startswith("checkpoint_") for f in old)
    if LOG_NAME in old or n_snap or n_ck:
        what = ", ".join(x for x in (LOG_NAME if LOG_NAME in old else "",
                                     f"{n_snap} snapshot(s)" if n_snap else "",
                                     f"{n_ck} checkpoint(s)" if n_ck else "") if x)
        cks = sorted(f for f in old if f.startswith("checkpoint_"))
        cont = f", or continue it: gdsph restart {os.path.join(outdir, cks[-1])}" if cks else ""
        raise InputError(f"{outdir}: output directory already holds a run ({what}); pass "
                         f"--overwrite to replace it, choose another with -o DIR{cont}")


def run(cfg, *, source: str = "<config>", outdir: str | None = None, quiet: bool = False,
        overwrite: bool = False) -> int:
    """A new run into ``outdir`` (default output.dir). An output directory that already holds
    a run (log.csv, snapshots or checkpoints) is refused with an InputError before anything
    is written; ``overwrite`` removes that run's files (previous_run) once the initial
    conditions have loaded, then proceeds."""
    from .io.fileset import check_count
    comm = get_comm()
    check_count(cfg.output.files_per_snapshot, comm.size)
    outdir = outdir or cfg.output.dir
    if outdir != cfg.output.dir:
        cfg.output.dir = outdir
    scheme = Scheme.from_config(cfg)

    meta: dict = {}

    def _load():
        _check_outdir(outdir, overwrite)                           # before any file is touched
        arrays, box, periodic, t0 = load_initial_conditions(cfg, meta)   # bad IC: fail before output
        parts = init_particles(cfg, arrays, scheme)
        for old in previous_run(outdir) if overwrite else ():
            try:
                os.remove(old)
            except OSError as e:
                raise InputError(f"{old}: cannot remove the previous run's file for "
                                 f"--overwrite ({e.strerror})") from None
        os.makedirs(outdir, exist_ok=True)
        config_mod.dump_config(cfg, os.path.join(outdir, "used_params.yaml"))
        return parts, box, periodic, t0, meta.get("t_ff")
    loaded = on_root(comm, _load)
    parts = loaded[0] if comm.rank == 0 else None
    box, periodic, t0, t_ff = comm.bcast(loaded[1:] if comm.rank == 0 else None)
    parts = distribute(comm, parts, scheme.features)
    state = _new_state(t0, cfg.ic.seed)
    if t_ff:
        state["t_ff"] = float(t_ff)       # the scene's own free-fall time (its IC says it)
    return Run(cfg, outdir, quiet, parts, box, periodic, state, restarted=False,
               comm=comm, scheme=scheme).execute()


def on_root(comm, fn):
    """fn() on rank 0; its result, or its InputError/SimulationError, on every rank (so a bad
    input file stops all ranks with the same one-line message instead of a hang)."""
    res = err = None
    if comm.rank == 0:
        try:
            res = fn()
        except (InputError, SimulationError) as e:
            err = (type(e).__name__, str(e))
    if comm.size > 1:
        err = comm.bcast(err)
    if err is not None:
        raise (InputError if err[0] == "InputError" else SimulationError)(err[1])
    return res


def on_all(comm, fn):
    """fn() on every rank; an InputError on any rank is raised on all of them (the first
    rank's message), so that a rank's bad file stops the job with one line, not a hang."""
    res = err = None
    try:
        res = fn()
    except InputError as e:
        err = str(e)
    if comm.size > 1:
        errs = [e for e in comm.allgather(err) if e is not None]
        err = errs[0] if errs else None
    if err is not None:
        raise InputError(err)
    return res


def read_distributed(comm, cs, scheme: Scheme) -> Particles:
    """This rank's block of a checkpoint's particles, read by the rank itself: rows
    [N r / R, N (r + 1) / R), the consecutive blocks of ``distribute``, of either layout."""
    from .io.checkpoint import read_rows
    n, r, size = cs.n, comm.rank, comm.size
    arrays = on_all(comm, lambda: read_rows(cs, n * r // size, n * (r + 1) // size))
    return scheme.particles_from_arrays(arrays)


def restart(path: str, overrides=(), quiet: bool = False) -> int:
    from .io.checkpoint import open_checkpoint
    from .io.fileset import check_count
    for s in overrides:
        # the run continues (and truncates log.csv) in the checkpoint's directory, below
        if config_mod.parse_override(s)[0] == "output.dir":
            raise InputError(f"--set {s}: output.dir cannot be changed on restart; the run "
                             f"continues in the checkpoint's directory (copy the checkpoint "
                             f"into another directory to branch a run)")
    comm = get_comm()
    cs = comm.bcast(on_root(comm, lambda: open_checkpoint(path)))     # metadata, no particles
    ck_cfg, ck_state = cs.cfg, cs.state
    d = config_mod.apply_overrides(ck_cfg, list(overrides), "--set")
    cfg = config_mod.config_from_dict(d, path, check_files=False)
    check_count(cfg.output.files_per_snapshot, comm.size,
                f"; restart with --set output.files_per_snapshot={comm.size}")
    outdir = os.path.dirname(os.path.abspath(path))
    cfg.output.dir = outdir
    scheme = Scheme.from_config(cfg)

    missing = [k for k in ("pos", "vel", "u", "h", "mass", "ids") if k not in cs.names]
    if missing:
        raise InputError(f"{path}: checkpoint lacks the arrays {missing}; "
                         f"expected a gdsph checkpoint")
    parts = read_distributed(comm, cs, scheme)
    st = dict(ck_state)
    st.pop("ranks", None)
    box = st.pop("box")
    periodic = st.pop("periodic")
    for k in ("time", "step", "snap_no", "ckpt_no"):
        if k not in st:
            raise InputError(f"{path}: checkpoint state lacks {k!r}; expected a gdsph checkpoint")
    if int(st.get("block_ti", 0)) and not scheme.block_steps:
        # inside a base step the particles are at different times (physics.md 9.3)
        raise InputError(f"{path}: checkpoint was written inside a block-time-step base step; "
                         f"time.block_steps must stay true to restart it (use a checkpoint "
                         f"taken at an output time to switch)")
    if comm.rank == 0:
        config_mod.dump_config(cfg, os.path.join(outdir, "used_params.yaml"))
    run = Run(cfg, outdir, quiet, parts, box, periodic, st, restarted=True, comm=comm,
              scheme=scheme)
    if scheme.drops_heat and "dQlost" not in cs.names:
        # an isothermal/barotropic checkpoint of a gdsph that did not carry u (E_therm was
        # sum m e(rho)): u restarts as e(rho) at the first EOS pass, so E_therm goes on
        # continuously (to the first step's p dV work) and Q_lost counts from here
        run.solver.u_from_rho = True
    return run.execute()
