"""Structure-of-arrays particle state with a ghost region.

Layout: every field array has a leading dimension ``n_local + n_ghost``. Entries
``[0, n_local)`` are owned by this rank; entries ``[n_local, n_total)`` are ghosts:
periodic images and (in MPI runs) halo copies of other ranks' particles, filled by
`parallel.halo.Halo`. A pass loops over local particles and reads neighbours from the
whole array, so a serial run and a parallel run use the same kernels.

Which fields exist depends on the physics a scene turns on (``features``): a
feature that is off allocates nothing.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange


@dataclass(frozen=True)
class FieldSpec:
    name: str
    ncomp: int            # 1 (scalar) or 3 (vector)
    dtype: type
    feature: str          # allocated only when this feature is on
    ghost: bool           # neighbours read it, so ghosts carry a copy
    doc: str


F8, I8 = np.float64, np.int64

# One row per field. `feature` names are the ones produced by config.features().
FIELDS: tuple[FieldSpec, ...] = (
    # --- core state -------------------------------------------------------
    FieldSpec("pos", 3, F8, "core", True, "position r"),
    FieldSpec("vel", 3, F8, "core", True, "velocity v (half-step value during a KDK step)"),
    FieldSpec("vpred", 3, F8, "core", True, "predicted velocity at the force time (physics.md 9.1)"),
    FieldSpec("mass", 1, F8, "core", True, "particle mass m"),
    FieldSpec("ids", 1, I8, "core", True, "ParticleIDs, unique and persistent"),
    FieldSpec("u", 1, F8, "core", True, "specific internal energy (half-step value)"),
    FieldSpec("upred", 1, F8, "core", True, "predicted specific internal energy"),
    FieldSpec("h", 1, F8, "core", True, "smoothing length h (kernel support is 2h)"),
    # --- derived every step ----------------------------------------------
    FieldSpec("rho", 1, F8, "core", True, "density (physics.md 3.1)"),
    FieldSpec("P", 1, F8, "core", True, "pressure"),
    FieldSpec("cs", 1, F8, "core", True, "sound speed"),
    FieldSpec("nngb", 1, F8, "core", False, "number of neighbours within 2h"),
    FieldSpec("divv", 1, F8, "core", True, "velocity divergence (normalised gradient estimate)"),
    FieldSpec("acc", 3, F8, "core", False, "dv/dt"),
    FieldSpec("udot", 1, F8, "core", False, "du/dt"),
    FieldSpec("udot_id", 1, F8, "core", False, "its p dV part, from the drift velocity (sph/ideal.py)"),
    FieldSpec("divv_dr", 1, F8, "core", False, "div v^{n+1/2} at r^n: the drift of h (sph/ideal.py)"),
    FieldSpec("dt", 1, F8, "core", False, "particle time-step limit"),
    FieldSpec("vsig", 1, F8, "core", False, "signal speed of the viscosity switch: max over a and its neighbours (physics.md 8.2.5); v_f,a with the switch off"),
    # --- f_a correction, GDSPH only (physics.md 3.3) ------------------------
    FieldSpec("fa", 1, F8, "fa", True, "Wadsley et al. 2017 divv corrector f_a"),
    # --- artificial viscosity switch (physics.md 8.2) ----------------------
    FieldSpec("alpha", 1, F8, "av_switch", True, "Cullen-Dehnen viscosity coefficient"),
    FieldSpec("dvds", 1, F8, "av_switch", True, "shock indicator dv/ds at the last force time"),
    FieldSpec("dvds_S", 1, F8, "av_switch", True, "dv/ds / |S| of the last step (limiter R_a)"),
    FieldSpec("t_dvds", 1, F8, "av_switch", False, "time at which dvds was measured"),
    FieldSpec("gradP", 3, F8, "av_switch", False, "shock-normal estimate sum m_b u_b grad W"),
    # --- turbulent thermal diffusion (physics.md 8.4) ----------------------
    FieldSpec("Dturb", 1, F8, "diffusion", True, "turbulent diffusion coefficient h^2 |S|"),
    # --- ideal MHD (physics.md 5-7, 10); code units with mu0 = 1 -----------------------
    FieldSpec("B", 3, F8, "mhd", True, "magnetic field (half-step value during a KDK step)"),
    FieldSpec("Bpred", 3, F8, "mhd", True, "predicted magnetic field"),
    FieldSpec("dBdt", 3, F8, "mhd", False, "dB/dt: induction + resistivity + cleaning"),
    FieldSpec("dBdt_id", 3, F8, "mhd", False, "its induction part, from the drift velocity"),
    FieldSpec("divB", 1, F8, "mhd", False, "div B, antisymmetric operator (physics.md 5.6)"),
    FieldSpec("J", 1, F8, "mhd", False, "|curl B| (current density, mu0 = 1)"),
    FieldSpec("divB_err", 1, F8, "mhd", False, "eps_divB = h |div B| / |B| (physics.md 10)"),
    FieldSpec("a0", 3, F8, "mhd", False, "ideal-MHD acceleration: shock normal (paper eq. 30)"),
    FieldSpec("psi_ch", 1, F8, "cleaning", True, "psi / c_h, the evolved cleaning field (physics.md 7)"),
    FieldSpec("psi_ch_pred", 1, F8, "cleaning", True, "predicted psi / c_h"),
    FieldSpec("dpsi_ch", 1, F8, "cleaning", False, "d(psi/c_h)/dt"),
    FieldSpec("psi", 1, F8, "cleaning", False, "psi = c_h (psi/c_h), for output"),
    FieldSpec("dEclean", 1, F8, "cleaning", False,
              "m sigma_c c_h (psi/c_h)^2 / (rho h): rate at which the psi damping removes energy"),
    FieldSpec("acc_tens", 3, F8, "tensile", False,
              "-Bhat B (div B)^sym / rho: the tensile correction's share of dv/dt (physics.md 5.3)"),
    # --- block time-steps (physics.md 9.3): the integer timeline of the base step -----------
    FieldSpec("rung", 1, I8, "block", True, "time-step rung r: dt = dt_base / 2^r"),
    FieldSpec("tick0", 1, I8, "block", True, "tick at which the particle's current step began"),
    FieldSpec("tick1", 1, I8, "block", False, "tick at which it ends (its next force time)"),
    # --- self-gravity (physics.md 5.7) ------------------------------------
    FieldSpec("phi", 1, F8, "gravity", False, "gravitational potential per unit mass"),
    FieldSpec("gq", 1, F8, "gravity", True, "zeta/Omega of the softening's grad-h term (PM07)"),
    # --- an EOS without u (isothermal, barotropic; physics.md 10) -------------------------
    FieldSpec("dQlost", 1, F8, "heat_dropped", False,
              "m (du/dt - du/dt_ideal): the rate at which the heat of AV and resistivity is "
              "dropped (u carries only the compressional energy)"),
)

FIELD_BY_NAME = {f.name: f for f in FIELDS}


# Row copies of the ghost exchange and the spatial sort, threaded: with numpy fancy indexing
# they were a third of the (serial) neighbour stage (scripts/bench.py --scene). Every field is
# 8 bytes wide, so each is handled as an (N, ncomp) float64 view and copied bit-exactly.
@njit(parallel=True, cache=True)
def _gather_rows(src, idx, out, j0):
    """out[i, j0:j0+c] = src[idx[i], :]"""
    c = src.shape[1]
    for i in prange(idx.shape[0]):
        s = idx[i]
        for k in range(c):
            out[i, j0 + k] = src[s, k]


@njit(parallel=True, cache=True)
def _scatter_rows(rows, j0, dst, start):
    """dst[start + i, :] = rows[i, j0:j0+c]"""
    c = dst.shape[1]
    for i in prange(rows.shape[0]):
        for k in range(c):
            dst[start + i, k] = rows[i, j0 + k]


@njit(parallel=True, cache=True)
def _permute_rows(a, perm, tmp):
    """a[:n] = a[perm] through the scratch tmp (n, c)."""
    n = perm.shape[0]
    c = a.shape[1]
    for i in prange(n):
        s = perm[i]
        for k in range(c):
            tmp[i, k] = a[s, k]
    for i in prange(n):
        for k in range(c):
            a[i, k] = tmp[i, k]


def _rows(a: np.ndarray) -> np.ndarray:
    """(N, ncomp) float64 view of an 8-byte field array. Field arrays are leading slices of
    C-contiguous buffers; anything else would make reshape copy and the writes through
    this view vanish, so it is refused."""
    if not a.flags.c_contiguous:
        raise ValueError("particle field arrays must be C-contiguous")
    v = a.view(np.float64) if a.dtype != np.float64 else a
    return v.reshape(a.shape[0], -1)


def _leading_view(a: np.ndarray, n_rows: int) -> np.ndarray | None:
    """a's owning buffer cut to n_rows, if a is a leading slice of a buffer that long."""
    b = a.base
    if (isinstance(b, np.ndarray) and b.dtype == a.dtype and b.shape[1:] == a.shape[1:]
            and b.flags.c_contiguous and b.shape[0] >= n_rows
            and b.ctypes.data == a.ctypes.data):
        return b[:n_rows]
    return None


class Particles:
    """Named arrays for local + ghost particles.

    Attribute access returns the whole array (local and ghosts); ``local(name)``
    returns the owned part.
    """

    def __init__(self, n_local: int, features: set[str] | frozenset[str]):
        features = set(features) | {"core"}
        self.features = frozenset(features)
        self.specs = tuple(f for f in FIELDS if f.feature in features)
        self.n_local = int(n_local)
        self.n_ghost = 0
        self.arrays: dict[str, np.ndarray] = {}
        for f in self.specs:
            shape = (self.n_local,) if f.ncomp == 1 else (self.n_local, 3)
            self.arrays[f.name] = np.zeros(shape, dtype=f.dtype)

    # -- access -------------------------------------------------------------
    def __getattr__(self, name):
        arrays = self.__dict__.get("arrays")
        if arrays is not None and name in arrays:
            return arrays[name]
        raise AttributeError(name)

    def has(self, name: str) -> bool:
        return name in self.arrays

    def local(self, name: str) -> np.ndarray:
        return self.arrays[name][: self.n_local]

    @property
    def n_total(self) -> int:
        return self.n_local + self.n_ghost

    # -- ghosts -------------------------------------------------------------
    def resize_ghosts(self, n_ghost: int) -> None:
        """Make room for n_ghost ghosts (contents undefined until filled).

        Arrays are leading views of buffers with some headroom, so a ghost region about the
        size of the last one costs no allocation and no copy of the local part."""
        n = self.n_local
        self.n_ghost = int(n_ghost)
        need = n + self.n_ghost
        for f in self.specs:
            a = self.arrays[f.name]
            if a.shape[0] == need:
                continue
            v = _leading_view(a, need)
            if v is None:
                buf = np.empty((int(need * 1.15) + 16,) + a.shape[1:], dtype=a.dtype)
                buf[:n] = a[:n]
                v = buf[:need]
            self.arrays[f.name] = v

    # -- packing rows for MPI (all fields as raw 8-byte words, bit-exact) ---------
    def columns(self, names=None) -> list[tuple[str, int]]:
        """(field, ncomp) in a fixed order: the same on every rank."""
        return [(f.name, f.ncomp) for f in self.specs if names is None or f.name in names]

    def pack(self, idx: np.ndarray, names=None) -> np.ndarray:
        cols = self.columns(names)
        width = sum(c for _, c in cols)
        idx = np.ascontiguousarray(idx, dtype=np.int64)
        out = np.empty((len(idx), width), dtype=np.float64)
        j = 0
        for name, c in cols:
            _gather_rows(_rows(self.arrays[name]), idx, out, j)
            j += c
        return out

    def unpack(self, rows: np.ndarray, start: int, names=None) -> None:
        """Write rows into entries [start, start + len(rows)) (local or ghost region)."""
        cols = self.columns(names)
        rows = np.ascontiguousarray(rows, dtype=np.float64)
        j = 0
        for name, c in cols:
            _scatter_rows(rows, j, _rows(self.arrays[name]), int(start))
            j += c

    def replace_local(self, rows: np.ndarray) -> None:
        """New set of local particles from packed rows (after migration); drops ghosts."""
        n = rows.shape[0]
        self.n_local = n
        self.n_ghost = 0
        for f in self.specs:
            shape = (n,) if f.ncomp == 1 else (n, 3)
            self.arrays[f.name] = np.empty(shape, dtype=f.dtype)
        self.unpack(rows, 0)

    def drop_ghosts(self) -> None:
        n = self.n_local
        for k, a in self.arrays.items():
            self.arrays[k] = a[:n]          # a view: the buffer keeps its room for ghosts
        self.n_ghost = 0

    def reorder(self, perm: np.ndarray) -> None:
        """Permute the local particles in place (spatial sort); drops ghosts."""
        self.drop_ghosts()
        n = self.n_local
        perm = np.ascontiguousarray(perm, dtype=np.int64)
        tmp = np.empty(3 * n)
        for a in self.arrays.values():
            r = _rows(a)
            _permute_rows(r, perm, tmp[: r.size].reshape(r.shape))

    # -- state for I/O ------------------------------------------------------
    def local_arrays(self) -> dict[str, np.ndarray]:
        return {k: a[: self.n_local] for k, a in self.arrays.items()}

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray], features) -> "Particles":
        n = len(arrays["pos"])
        p = cls(n, features)
        for k, a in arrays.items():
            if k in p.arrays:
                p.arrays[k][...] = a
        return p
