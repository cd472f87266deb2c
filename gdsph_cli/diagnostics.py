"""Global diagnostics for log.csv (physics.md 10) and the NaN guard."""
from __future__ import annotations

import numpy as np

from .errors import SimulationError

# Fields a step evolves; a NaN/inf in any of them stops the run (brief: failures are loud).
EVOLVED = ("pos", "vel", "u", "h", "rho", "acc", "udot", "alpha", "B", "psi_ch")


KEYS = ("E_kin", "E_therm", "E_mag", "E_pot", "px", "py", "pz", "Lx", "Ly", "Lz",
        "divB_sum", "n")


def conserved(parts, comm=None) -> dict:
    """Global sums (over every rank when `comm` is given)."""
    d = _local_sums(parts)
    dmax = d.pop("divB_max")
    if comm is not None and comm.size > 1:
        v = comm.allreduce_sum(np.array([d[k] for k in KEYS]))
        d = {k: float(x) for k, x in zip(KEYS, v)}
        dmax = float(comm.allreduce_max(dmax))
    d["E_tot"] = d["E_kin"] + d["E_therm"] + d["E_mag"] + d["E_pot"]
    # eps_divB = h |div B| / |B| (physics.md 10): mean and max over all particles
    d["divB_mean"] = d.pop("divB_sum") / max(d.pop("n"), 1.0)
    d["divB_max"] = dmax
    return d


def _local_sums(parts) -> dict:
    n = parts.n_local
    m = parts.mass[:n]
    v = parts.vel[:n]
    x = parts.pos[:n]
    ekin = 0.5 * float(np.sum(m * np.einsum("ij,ij->i", v, v)))
    eth = float(np.sum(m * parts.u[:n]))
    mom = (m[:, None] * v).sum(axis=0)
    L = (m[:, None] * np.cross(x, v)).sum(axis=0)
    emag = 0.0
    if parts.has("B"):
        B = parts.B[:n]
        emag = 0.5 * float(np.sum(m * np.einsum("ij,ij->i", B, B) / parts.rho[:n]))
    dsum = dmax = 0.0
    if parts.has("divB_err") and n:
        e = parts.divB_err[:n]
        dsum, dmax = float(e.sum()), float(e.max())
    return {
        "divB_sum": dsum, "divB_max": dmax, "n": float(n),
        "E_kin": ekin, "E_therm": eth, "E_mag": emag, "E_pot": 0.0,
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


def check_divergence(parts, limit, comm=None) -> None:
    """Raise SimulationError when the mean eps_divB = h |div B| / |B| over all particles (the
    divB_mean of log.csv, paper eq. 29) exceeds `limit`: a field whose divergence error is a
    sizeable fraction of |B| / h is no longer a magnetic field (the tensile correction then
    acts on monopoles), so the run stops loudly rather than go on producing garbage."""
    if limit is None or not parts.has("divB_err"):
        return
    n = parts.n_local
    s = np.array([float(parts.divB_err[:n].sum()), float(n)])
    if comm is not None and comm.size > 1:
        s = comm.allreduce_sum(s)
    mean = s[0] / max(s[1], 1.0)
    if not mean <= limit:
        raise SimulationError(
            f"runaway divergence error: mean h|div B|/|B| = {mean:.3g} exceeds "
            f"mhd.divB_error_limit = {limit:g} (raise it, or improve cleaning: "
            f"mhd.clean_factor, time.courant)")


def _check_local(parts) -> None:
    n = parts.n_local
    for name in EVOLVED:
        if not parts.has(name):
            continue
        a = parts.arrays[name][:n]
        bad = ~np.isfinite(a)
        if bad.ndim > 1:
            bad = bad.any(axis=1)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise SimulationError(
                f"non-finite {name} in {int(bad.sum())} particle(s), first ParticleID "
                f"{int(parts.ids[i])} at position {parts.pos[i].tolist()}")
    u = parts.u[:n]
    if (u < 0).any():
        i = int(np.flatnonzero(u < 0)[0])
        raise SimulationError(f"negative internal energy u = {u[i]:.3e} for ParticleID "
                              f"{int(parts.ids[i])}: time-step too long for the cooling/expansion")
