"""Per-particle fields derived from a snapshot, for rendering and analysis.

``FIELDS`` maps a name to ``Field(function, label, needs, dims)``: ``function(snap, centre)`` returns
an (N,) array in code units, ``label`` is the colour-bar text, ``needs`` the snapshot arrays
(Particles names) it reads and ``dims`` its dimension (gdsph_cli/units.py), from which the figures
take the unit and the cgs factor. ``get_field`` turns an unknown name, or one the snapshot lacks the arrays for (Bmag of a
hydro run), into a one-line InputError with a did-you-mean.

Units are code units with mu0 = 1 (physics.md): P_mag = B^2 / 2, J = |curl B|.
"""
from __future__ import annotations

import difflib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .. import units as U
from ..errors import InputError
from ..io.snapshot import NAME_MAP, SnapshotData


@dataclass(frozen=True)
class Field:
    function: Callable[[SnapshotData, np.ndarray | None], np.ndarray]
    label: str
    needs: tuple[str, ...]
    dims: U.Dims = U.DIMENSIONLESS


def density(snap: SnapshotData) -> np.ndarray:
    """rho_b; an IC file has none, so the intended density m (eta / h)^3 of h = eta (m/rho)^(1/3)
    (physics.md 2.4, eta from sph.neighbours of the stored config)."""
    a = snap.arrays
    if "rho" in a:
        return np.asarray(a["rho"], dtype=np.float64)
    from ..kernels import eta_for_neighbours
    n_ngb = float(((snap.cfg or {}).get("sph") or {}).get("neighbours") or 200)
    return np.asarray(a["mass"], dtype=np.float64) * (eta_for_neighbours(n_ngb) / a["h"]) ** 3


def volume(snap: SnapshotData) -> np.ndarray:
    """m_b / rho_b, the particle volume of the SPH interpolant."""
    return np.asarray(snap.arrays["mass"], dtype=np.float64) / density(snap)


def box_centre(snap: SnapshotData) -> np.ndarray:
    return 0.5 * np.asarray(snap.box, dtype=np.float64)


def _norm(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return np.sqrt(np.sum(v * v, axis=1)) if v.ndim == 2 else np.abs(v)


def _radial_velocity(snap: SnapshotData, centre) -> np.ndarray:
    """v . r_hat about ``centre`` (default the box centre), minimum image on periodic axes."""
    c = box_centre(snap) if centre is None else np.asarray(centre, dtype=np.float64).reshape(3)
    d = np.asarray(snap.arrays["pos"], dtype=np.float64) - c
    box = np.asarray(snap.box, dtype=np.float64)
    for a in range(3):
        if snap.periodic[a]:
            d[:, a] -= box[a] * np.round(d[:, a] / box[a])
    r = np.sqrt(np.sum(d * d, axis=1))
    vr = np.sum(np.asarray(snap.arrays["vel"]) * d, axis=1)
    return np.divide(vr, r, out=np.zeros_like(vr), where=r > 0.0)


def _array(name: str, component: int | None = None):
    def f(snap: SnapshotData, centre=None) -> np.ndarray:
        a = np.asarray(snap.arrays[name], dtype=np.float64)
        return a[:, component] if component is not None else a
    return f


FIELDS: dict[str, Field] = {
    "density": Field(lambda s, c=None: density(s), "density rho", ("mass", "h"), U.DENSITY),
    "pressure": Field(_array("P"), "pressure P", ("P",), U.PRESSURE),
    "u": Field(_array("u"), "specific internal energy u", ("u",), U.SPECIFIC_ENERGY),
    "vmag": Field(lambda s, c=None: _norm(s.arrays["vel"]), "|v|", ("vel",), U.VELOCITY),
    "vx": Field(_array("vel", 0), "v_x", ("vel",), U.VELOCITY),
    "vy": Field(_array("vel", 1), "v_y", ("vel",), U.VELOCITY),
    "vz": Field(_array("vel", 2), "v_z", ("vel",), U.VELOCITY),
    "vr": Field(_radial_velocity, "radial velocity v_r", ("pos", "vel"), U.VELOCITY),
    "Ekin": Field(lambda s, c=None: 0.5 * density(s) * _norm(s.arrays["vel"]) ** 2,
                  "kinetic energy density rho v^2/2", ("vel",), U.PRESSURE),
    "Bmag": Field(lambda s, c=None: _norm(s.arrays["B"]), "|B|", ("B",), U.MAGNETIC),
    "Bx": Field(_array("B", 0), "B_x", ("B",), U.MAGNETIC),
    "By": Field(_array("B", 1), "B_y", ("B",), U.MAGNETIC),
    "Bz": Field(_array("B", 2), "B_z", ("B",), U.MAGNETIC),
    # B^2/2 in code units (mu0 = 1) is B_G^2 / (8 pi) in cgs: a pressure
    "Pmag": Field(lambda s, c=None: 0.5 * _norm(s.arrays["B"]) ** 2, "magnetic pressure B^2/2",
                  ("B",), U.PRESSURE),
    "J": Field(lambda s, c=None: _norm(s.arrays["J"]), "current density |curl B|", ("J",), U.CURRENT),
    "eps_divB": Field(_array("divB_err"), "div B error h |div B| / |B|", ("divB_err",)),
    "psi": Field(_array("psi"), "cleaning field psi", ("psi",), U.PSI),
    "alpha": Field(_array("alpha"), "viscosity alpha", ("alpha",)),
    "h": Field(_array("h"), "smoothing length h", ("h",), U.LENGTH),
}


def _suggest(name: str, names) -> str:
    close = difflib.get_close_matches(name, list(names), n=1, cutoff=0.5)
    if not close:
        low = {n.lower(): n for n in names}
        close = [low[name.lower()]] if name.lower() in low else []
    return f"did you mean {close[0]!r}? " if close else ""


def available(snap: SnapshotData) -> list[str]:
    """The field names this snapshot has the arrays for."""
    return [n for n, f in FIELDS.items() if all(k in snap.arrays for k in f.needs)]


def get_field(name: str, snap: SnapshotData | None = None, *, source: str = "--field") -> Field:
    """The registry entry; InputError if unknown or if ``snap`` lacks what it needs."""
    if name not in FIELDS:
        raise InputError(f"{source} {name!r}: unknown field; {_suggest(name, FIELDS)}"
                         f"fields are {', '.join(FIELDS)}")
    f = FIELDS[name]
    if snap is not None:
        missing = [k for k in f.needs if k not in snap.arrays]
        if missing:
            have = available(snap)
            lacks = ", ".join(NAME_MAP.get(k, k) for k in missing)
            raise InputError(f"{source} {name!r}: the snapshot has no {lacks} (needed for {name}); "
                             f"fields this snapshot has: {', '.join(have)}")
    return f


def evaluate(name: str, snap: SnapshotData, centre=None, *, source: str = "--field") -> np.ndarray:
    """Values of field ``name`` at the particles, (N,)."""
    return np.asarray(get_field(name, snap, source=source).function(snap, centre), dtype=np.float64)
