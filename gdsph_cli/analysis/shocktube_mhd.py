"""MHD shock tubes (Brio & Wu 1988) against a tabulated grid solution.

The reference (``gdsph_cli/data/refs/brio_wu_t0.2_n2048.csv``, README there) has the interface at
x = 0 and is self-similar in x/t, so it is shifted to the scene's interface. The `brio-wu` scene
is periodic on [0, L) with a second, mirrored interface at x = 0 == L. Particles are compared
only inside the *wave region* of the interface at x_i, [x_i - c_f,L t, x_i + c_f,R t], bounded by
the fast magnetosonic speeds of the two initial states (the fastest MHD waves, so nothing of this
interface has gone further), after checking that the waves of the second interface (same speeds,
mirrored) have not reached it. L1 = particle mean of |q - q_ref(x)| (analysis.errors.l1_error,
as for Sod); ``l1_vol`` weights the particles by their volume m/rho instead.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass

import numpy as np

from .errors import l1_error

QUANTITIES = ("rho", "vx", "vy", "By", "P")


@dataclass(frozen=True)
class MHDState:
    rho: float
    P: float
    Bx: float
    By: float
    Bz: float = 0.0


def brio_wu_states(meta: dict | None = None) -> tuple[MHDState, MHDState]:
    """Left and right states of the scene (``ic`` meta or defaults of the brio-wu generator)."""
    m = meta or {}
    rl = float(m.get("rho_left", 1.0))
    bx = float(m.get("Bx", 0.75))
    return (MHDState(rl, float(m.get("P_left", 1.0)), bx, float(m.get("By_left", 1.0))),
            MHDState(rl / 8.0, float(m.get("P_right", 0.1)), bx, float(m.get("By_right", -1.0))))


def fast_speed(s: MHDState, gamma: float) -> float:
    """Fast magnetosonic speed along x (mu0 = 1):
    c_f^2 = [a^2 + b^2 + sqrt((a^2 + b^2)^2 - 4 a^2 b_x^2)] / 2, a^2 = gamma P / rho, b = B/sqrt(rho)."""
    a2 = gamma * s.P / s.rho
    b2 = (s.Bx**2 + s.By**2 + s.Bz**2) / s.rho
    bx2 = s.Bx**2 / s.rho
    return math.sqrt(0.5 * (a2 + b2 + math.sqrt(max((a2 + b2) ** 2 - 4.0 * a2 * bx2, 0.0))))


@dataclass(frozen=True)
class WaveWindow:
    lo: float                     # x_i - c_f,L t
    hi: float                     # x_i + c_f,R t
    other_lo_reach: float         # furthest +x reach of the interface at 0 (into the left state)
    other_hi_reach: float         # furthest -x reach of the interface at L (into the right state)

    @property
    def clean(self) -> bool:
        """True if the two interfaces' wave regions do not overlap."""
        return self.other_lo_reach < self.lo and self.hi < self.other_hi_reach


def wave_window(t: float, x_interface: float, box_x: float, gamma: float,
                left: MHDState, right: MHDState) -> WaveWindow:
    """Region reached by the waves of the interface at ``x_interface`` (left state below it) by
    time t, and how far the periodic image interface at x = 0 == box_x has got."""
    cl, cr = fast_speed(left, gamma), fast_speed(right, gamma)
    # at x = 0 the left state lies at x > 0 (fast waves cl into it), the right one at x < L (cr)
    return WaveWindow(x_interface - cl * t, x_interface + cr * t, cl * t, box_x - cr * t)


def reference_path(name: str = "brio_wu_t0.2_n2048.csv") -> str:
    """A tabulated reference solution: $GDSPH_REFS/name if that file exists (an override),
    else the copy shipped with the package, gdsph_cli/data/refs/name (README there)."""
    import os
    from pathlib import Path
    cands = []
    if os.environ.get("GDSPH_REFS"):
        cands.append(Path(os.environ["GDSPH_REFS"]) / name)
    packaged = Path(__file__).resolve().parents[1] / "data" / "refs" / name
    cands.append(packaged)
    for c in cands:
        if c.is_file():
            return str(c)
    return str(packaged)


def read_reference(path: str) -> dict[str, np.ndarray]:
    """Columns of a reference CSV (x, rho, P, vx, vy, By, u) as float arrays, x increasing."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    ref = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    order = np.argsort(ref["x"])
    return {k: v[order] for k, v in ref.items()}


def reference_at(ref: dict, x: np.ndarray, q: str, x_shift: float, t: float = 0.2,
                 t_ref: float = 0.2) -> np.ndarray:
    """Reference quantity q at positions x (interface at x_shift), self-similar rescaling to t."""
    xi = (np.asarray(x, dtype=float) - x_shift) * (t_ref / t)
    return np.interp(xi, ref["x"], ref[q])


def particle_quantities(snap, gamma: float) -> dict[str, np.ndarray]:
    a = snap.arrays
    P = a["P"] if "P" in a else (gamma - 1.0) * a["rho"] * a["u"]
    return {"x": a["pos"][:, 0], "rho": a["rho"], "P": P, "vx": a["vel"][:, 0],
            "vy": a["vel"][:, 1], "By": a["B"][:, 1], "Bx": a["B"][:, 0],
            "u": a["u"], "vol": a["mass"] / a["rho"]}


def binned_max_dev(x, q, q0: float, dx: float, length: float) -> float:
    """max over slabs of width dx of |<q>_slab - q0| / |q0| (empty slabs skipped)."""
    nb = max(int(length / dx), 1)
    k = np.minimum((np.asarray(x) / length * nb).astype(np.int64), nb - 1)
    cnt = np.bincount(k, minlength=nb)
    tot = np.bincount(k, weights=q, minlength=nb)
    m = cnt > 0
    return float(np.max(np.abs(tot[m] / cnt[m] - q0)) / abs(q0))


def brio_wu_errors(snap, ref: dict, gamma: float = 2.0, x_interface: float = 2.0,
                   meta: dict | None = None) -> dict:
    """L1 errors of rho, vx, vy, By, P in the wave window, and the B_x deviation everywhere.

    Raises ValueError if the second interface's waves have reached the window."""
    left, right = brio_wu_states(meta)
    win = wave_window(snap.time, x_interface, float(snap.box[0]), gamma, left, right)
    if not win.clean:
        raise ValueError(f"wave regions of the two interfaces overlap at t = {snap.time}: {win}")
    p = particle_quantities(snap, gamma)
    sel = (p["x"] >= win.lo) & (p["x"] <= win.hi)
    x = p["x"][sel]
    out = {"window": [win.lo, win.hi], "n_window": int(sel.sum())}
    for q in QUANTITIES:
        exact = reference_at(ref, x, q, x_interface, snap.time)
        out[q] = l1_error(x, p[q][sel], exact)
        out[f"{q}_vol"] = l1_error(x, p[q][sel], exact, weights=p["vol"][sel])
    bx0 = left.Bx
    out["Bx_max_rel_dev"] = float(np.max(np.abs(p["Bx"] - bx0)) / abs(bx0))
    # The same for the profile: B_x averaged over the cross-section in slabs one smoothing
    # length of the undisturbed left state wide (the resolution of a 1D plot of the tube).
    h = snap.arrays["h"]
    undisturbed = np.abs(p["rho"] - left.rho) < 0.01 * left.rho
    dx = float(np.median(h[undisturbed])) if undisturbed.any() else float(np.median(h))
    out["Bx_profile_max_rel_dev"] = binned_max_dev(p["x"], p["Bx"], bx0, dx, float(snap.box[0]))
    return out
