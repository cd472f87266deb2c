"""Global diagnostics for log.csv (physics.md 10) and the NaN guard."""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from .errors import SimulationError

# Fields a step evolves; a NaN/inf in any of them stops the run (brief: failures are loud).
EVOLVED = ("pos", "vel", "u", "h", "rho", "acc", "udot", "alpha", "B", "psi_ch")


# each evolved field's predicted value (physics.md 9.1, 9.3)
PREDICTED = {"vel": "vpred", "u": "upred", "B": "Bpred", "psi_ch": "psi_ch_pred"}

KEYS = ("E_kin", "E_therm", "E_mag", "E_pot", "E_psi", "px", "py", "pz", "Lx", "Ly", "Lz",
        "divB_sum", "n")


def conserved(parts, comm=None, predicted=False) -> dict:
    """Global sums (over every rank when `comm` is given); `predicted`: of the predicted
    v, u, B, psi/c_h (block time-steps: the state of every particle at the current time,
    where v, u, B, psi/c_h of a particle in mid-step are its half-step values). E_therm is
    sum m u with every EOS: with one that has no u, u is the compressional energy (physics.md 10)."""
    d = _local_sums(parts, predicted)
    dmax = d.pop("divB_max")
    rmax = d.pop("rho_max")
    if comm is not None and comm.size > 1:
        v = comm.allreduce_sum(np.array([d[k] for k in KEYS]))
        d = {k: float(x) for k, x in zip(KEYS, v)}
        dmax = float(comm.allreduce_max(dmax))
        rmax = float(comm.allreduce_max(rmax))
    d["rho_max"] = rmax
    d["E_tot"] = d["E_kin"] + d["E_therm"] + d["E_mag"] + d["E_pot"]
    # eps_divB = h |div B| / |B| (physics.md 10): mean and max over all particles
    d["divB_mean"] = d.pop("divB_sum") / max(d.pop("n"), 1.0)
    d["divB_max"] = dmax
    return d


def _local_sums(parts, predicted=False) -> dict:
    n = parts.n_local
    f = PREDICTED if predicted else {k: k for k in PREDICTED}
    m = parts.mass[:n]
    v = parts.arrays[f["vel"]][:n]
    x = parts.pos[:n]
    ekin = 0.5 * float(np.sum(m * np.einsum("ij,ij->i", v, v)))
    eth = float(np.sum(m * parts.arrays[f["u"]][:n]))
    mom = (m[:, None] * v).sum(axis=0)
    L = (m[:, None] * np.cross(x, v)).sum(axis=0)
    emag = 0.0
    if parts.has("B"):
        B = parts.arrays[f["B"]][:n]
        emag = 0.5 * float(np.sum(m * np.einsum("ij,ij->i", B, B) / parts.rho[:n]))
    # energy held in the cleaning field (Tricco & Price 2012): the hyperbolic terms move
    # energy between E_mag and E_psi, only the damping removes it (physics.md 7, 10)
    epsi = 0.0
    if parts.has("psi_ch"):
        q = parts.arrays[f["psi_ch"]][:n]
        epsi = 0.5 * float(np.sum(m * q * q / parts.rho[:n]))
    # E_pot = 1/2 sum m phi, phi including each particle's softened self-potential (5.7)
    epot = 0.5 * float(np.sum(m * parts.phi[:n])) if parts.has("phi") else 0.0
    dsum = dmax = 0.0
    if parts.has("divB_err") and n:
        e = parts.divB_err[:n]
        dsum, dmax = float(e.sum()), float(e.max())
    return {
        "divB_sum": dsum, "divB_max": dmax, "n": float(n),
        "rho_max": float(parts.rho[:n].max()) if n else 0.0,
        "E_kin": ekin, "E_therm": eth, "E_mag": emag, "E_pot": epot, "E_psi": epsi,
        "px": float(mom[0]), "py": float(mom[1]), "pz": float(mom[2]),
        "Lx": float(L[0]), "Ly": float(L[1]), "Lz": float(L[2]),
    }


def check_finite(parts, comm=None) -> None:
    """Raise SimulationError naming the first non-finite evolved field and particle; with a
    communicator every rank raises the same error (the first rank's message)."""
    msg = None
    try:
        _check_local(parts)
    except SimulationError as e:
        msg = str(e)
    if comm is not None and comm.size > 1:
        msgs = [m for m in comm.allgather(msg) if m]
        msg = msgs[0] if msgs else None
    if msg:
        raise SimulationError(msg)


def check_divergence(parts, limit, comm=None) -> float:
    """Raise SimulationError when the |B|-weighted mean divergence error
        <eps_divB>_B = sum_a h_a |div B|_a / sum_a |B_a|
    exceeds `limit`: a field whose divergence error is a sizeable fraction of |B| / h is no
    longer a magnetic field (the tensile correction then acts on monopoles), so the run stops
    loudly rather than go on producing garbage. Weighted by |B| because the plain mean of
    h |div B| / |B| (log.csv divB_mean, the paper's eq. 29) diverges wherever a particle
    holds a vanishing field, as outside the advection loop, and says nothing there.
    Returns the value."""
    if limit is None or not parts.has("divB"):
        return 0.0
    n = parts.n_local
    absB = np.sqrt(np.einsum("ij,ij->i", parts.B[:n], parts.B[:n]))
    s = np.array([float(np.dot(parts.h[:n], np.abs(parts.divB[:n]))), float(absB.sum())])
    if comm is not None and comm.size > 1:
        s = comm.allreduce_sum(s)
    value = s[0] / s[1] if s[1] > 0.0 else 0.0
    if not value <= limit:
        raise SimulationError(
            f"runaway divergence error: |B|-weighted mean h|div B|/|B| = {value:.3g} exceeds "
            f"mhd.divB_error_limit = {limit:g} (raise it, or clean harder: mhd.clean_factor)")
    return value


@njit(parallel=True, cache=True)
def _n_nonfinite(a):
    """Number of non-finite entries of a float array (one pass, no temporaries)."""
    v = a.reshape(-1)
    c = 0
    for i in prange(v.shape[0]):
        if not np.isfinite(v[i]):
            c += 1
    return c


def _check_local(parts) -> None:
    n = parts.n_local
    for name in EVOLVED:
        if not parts.has(name):
            continue
        a = parts.arrays[name][:n]
        if _n_nonfinite(np.ascontiguousarray(a)) == 0:
            continue
        bad = ~np.isfinite(a)
        if bad.ndim > 1:
            bad = bad.any(axis=1)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise SimulationError(
                f"non-finite {name} in {int(bad.sum())} particle(s), first ParticleID "
                f"{int(parts.ids[i])} at position {parts.pos[i].tolist()}")
    u = parts.u[:n]
    # with an EOS without u (dQlost allocated) u is e(rho) - e(rho0), negative below rho0
    if not parts.has("dQlost") and (u < 0).any():
        i = int(np.flatnonzero(u < 0)[0])
        raise SimulationError(f"negative internal energy u = {u[i]:.3e} for ParticleID "
                              f"{int(parts.ids[i])}: time-step too long for the cooling/expansion")
