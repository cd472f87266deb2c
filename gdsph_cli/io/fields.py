"""Which particle arrays a snapshot holds (``output.fields``), under which dataset names.

A snapshot holds the physical fields a reader looks for, under their GIZMO/GADGET names
(``DEFAULT``); a checkpoint holds everything a bit-exact restart needs (io/checkpoint.py).
``output.fields`` edits the default set: a list whose entries add a dataset (``DivB``) or
remove one (``-ArtificialViscosity``), or ``all`` for every array of the run (debugging).
Names are dataset names or the solver's own array names (particles.FIELDS).
"""
from __future__ import annotations

from typing import Iterable, Sequence

# Particles name -> dataset name (GIZMO/GADGET where the field exists there). Arrays with other
# names are written under their own name.
NAME_MAP: dict[str, str] = {
    "pos": "Coordinates", "vel": "Velocities", "mass": "Masses", "ids": "ParticleIDs",
    "rho": "Density", "h": "SmoothingLength", "u": "InternalEnergy", "P": "Pressure",
    "alpha": "ArtificialViscosity", "B": "MagneticField", "divB_err": "DivBError", "psi": "Psi",
    "J": "CurrentDensity", "phi": "Potential", "cs": "SoundSpeed", "divB": "DivergenceOfMagneticField",
}
DATASET_MAP: dict[str, str] = {v: k for k, v in NAME_MAP.items()}

# the physical fields, in the order they are written; those the run does not have are skipped
DEFAULT: tuple[str, ...] = ("pos", "vel", "mass", "ids", "rho", "h", "u", "P", "alpha",
                            "B", "divB_err", "psi", "J", "phi")


def all_names() -> list[str]:
    """Every array a run can have (particles.FIELDS), as dataset names where they have one."""
    from ..particles import FIELDS
    return [NAME_MAP.get(f.name, f.name) for f in FIELDS]


def _internal(name: str) -> str | None:
    from ..particles import FIELD_BY_NAME
    if name in DATASET_MAP:
        return DATASET_MAP[name]
    if name in FIELD_BY_NAME:
        return name
    return None


def check_spec(spec) -> str | None:
    """None if ``spec`` (the value of output.fields) is valid, else what is expected."""
    if spec is None or spec == "all":
        return None
    if isinstance(spec, str):
        return "'all', null or a list of dataset names"
    bad = [s for s in spec if _internal(s[1:] if s.startswith("-") else s) is None]
    if bad:
        return (f"dataset names (prefix '-' to remove one from the default set), got unknown "
                f"{', '.join(map(repr, bad))}; valid names: {', '.join(all_names())}")
    return None


def select(spec, available: Iterable[str]) -> list[str]:
    """The Particles names a snapshot writes, given output.fields and the run's arrays."""
    avail = list(available)
    if spec == "all":
        return avail
    chosen = [n for n in DEFAULT if n in avail]
    for s in spec or ():
        name = _internal(s[1:] if s.startswith("-") else s)
        if s.startswith("-"):
            chosen = [n for n in chosen if n != name]
        elif name not in chosen and name in avail:
            chosen.append(name)
    return chosen


def missing(spec, available: Sequence[str]) -> list[str]:
    """Names that output.fields asks for and this run does not have (e.g. MagneticField
    without MHD): the run refuses them at start rather than write a file without them."""
    if spec is None or spec == "all":
        return []
    return [s for s in spec if not s.startswith("-") and _internal(s) not in available]
