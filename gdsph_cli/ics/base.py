"""IC generator registry, the ICData container and small helpers shared by the scenes.

A generator is a subclass of :class:`Generator` with a class attribute ``name``; defining
the class registers one instance in ``GENERATORS`` (design.md "IC generators").
"""
from __future__ import annotations

import dataclasses
import difflib
import math
from dataclasses import dataclass, field
from typing import Any, ClassVar, Sequence

import numpy as np

from ..errors import InputError
from ..kernels import eta_for_neighbours as eta_for     # the one eta (physics.md 2.4)
from ..validation import Depends, Range, check_params

GENERATORS: dict[str, "Generator"] = {}

REQUIRED_ARRAYS = ("pos", "vel", "mass", "u", "ids", "h")


@dataclass
class ICData:
    """Initial conditions: particle arrays (Particles names) plus the box they live in."""
    arrays: dict
    box: np.ndarray
    periodic: np.ndarray
    time: float = 0.0
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        self.box = np.asarray(self.box, dtype=np.float64).reshape(3)
        self.periodic = np.asarray(self.periodic, dtype=bool).reshape(3)
        missing = [k for k in REQUIRED_ARRAYS if k not in self.arrays]
        if missing:
            raise ValueError(f"ICData is missing arrays {missing}")
        n = len(self.arrays["pos"])
        for k, a in self.arrays.items():
            if len(a) != n:
                raise ValueError(f"ICData array {k!r} has length {len(a)}, expected {n}")

    @property
    def n(self) -> int:
        return len(self.arrays["pos"])


class Generator:
    """Base class of IC generators. Subclasses set ``name``, ``summary`` and ``Params``."""
    name: ClassVar[str] = ""
    summary: ClassVar[str] = ""
    Params: ClassVar[type] = type(None)
    # the scene's own code units (length_cm, mass_g, time_s), for scenes set up in physical units
    # (the cloud); a run of it takes them unless its parameter file says otherwise (config.py)
    units: ClassVar[dict | None] = None

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        name = cls.__dict__.get("name")
        if not name:                       # abstract intermediate class
            return
        if not dataclasses.is_dataclass(cls.Params):
            raise TypeError(f"IC generator {name!r}: Params must be a dataclass")
        for f in dataclasses.fields(cls.Params):
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise TypeError(f"IC generator {name!r}: Params.{f.name} needs a default")
        old = GENERATORS.get(name)
        if old is not None and _qualname(type(old)) != _qualname(cls):
            raise TypeError(f"IC generator name {name!r} is used by {_qualname(type(old))} "
                            f"and {_qualname(cls)}")
        GENERATORS[name] = cls()           # same class re-imported (reload): replace

    def default_params(self):
        return self.Params()

    def build(self, params) -> ICData:
        """The ICs of ``params``, after checking every field against its rule (InputError
        ``ic.<key>: expected ...``; the generator's own ``make`` then only builds)."""
        check_params(params)
        return self.make(params)

    def make(self, params) -> ICData:
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"<IC generator {self.name!r}>"


def _qualname(cls) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


def get_generator(name: str) -> Generator:
    """The registered generator ``name``; InputError with a did-you-mean otherwise."""
    if isinstance(name, str) and name in GENERATORS:
        return GENERATORS[name]
    known = sorted(GENERATORS)
    msg = f"unknown IC generator {name!r}"
    close = closest_name(name, known) if isinstance(name, str) else None
    msg += f"; did you mean {close!r}?" if close else ";"
    msg += f" known: {', '.join(known) if known else '(none registered)'}"
    raise InputError(msg)


def closest_name(name: str, known: Sequence[str]) -> str | None:
    """Fewest typos (edits or swaps of adjacent letters) first, then difflib similarity."""
    def score(k):
        return (_edit_distance(name.lower(), k.lower()),
                -difflib.SequenceMatcher(None, name, k).ratio())
    ranked = sorted(known, key=score)
    if ranked and score(ranked[0])[0] <= max(1, len(name) // 2):
        return ranked[0]
    close = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
    return close[0] if close else None


def _edit_distance(a: str, b: str) -> int:
    """Optimal-string-alignment distance (Levenshtein plus adjacent transpositions)."""
    d = [[i + j if i * j == 0 else 0 for j in range(len(b) + 1)] for i in range(len(a) + 1)]
    for i in range(1, len(a) + 1):
        for j in range(1, len(b) + 1):
            cost = a[i - 1] != b[j - 1]
            d[i][j] = min(d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost)
            if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                d[i][j] = min(d[i][j], d[i - 2][j - 2] + 1)
    return d[len(a)][len(b)]


# ---- shared physics helpers ------------------------------------------------

def smoothing_length(mass, rho, neighbours: float) -> np.ndarray:
    """Initial guess h = eta (m / rho)^(1/3) (physics.md 2.4)."""
    return eta_for(neighbours) * np.cbrt(np.asarray(mass, dtype=np.float64) / rho)


def internal_energy(P, rho, gamma: float) -> np.ndarray:
    """Specific internal energy of an ideal gas, u = P / ((gamma - 1) rho)."""
    return np.asarray(P, dtype=np.float64) / ((gamma - 1.0) * np.asarray(rho, dtype=np.float64))


def assemble(pos, vel, mass, u, rho, *, box, neighbours: float, meta: dict,
             periodic=(True, True, True)) -> ICData:
    """ICData with ids 0..N-1 and h from the intended density ``rho`` of each particle."""
    pos = np.ascontiguousarray(pos, dtype=np.float64)
    n = len(pos)
    mass = np.broadcast_to(np.asarray(mass, dtype=np.float64), (n,)).copy()
    arrays = {
        "pos": pos,
        "vel": np.ascontiguousarray(np.broadcast_to(vel, (n, 3)), dtype=np.float64).copy(),
        "mass": mass,
        "u": np.broadcast_to(np.asarray(u, dtype=np.float64), (n,)).copy(),
        "ids": np.arange(n, dtype=np.int64),
        "h": np.broadcast_to(smoothing_length(mass, rho, neighbours), (n,)).copy(),
    }
    return ICData(arrays=arrays, box=np.asarray(box, dtype=np.float64),
                  periodic=np.asarray(periodic, dtype=bool), meta=meta)


def param_docs(params_cls) -> dict[str, str]:
    """What each field of a generator's Params means, from the comment after the field in the
    source (``nx: int = 64   # particles along x``); fields without one are left out.
    Subclasses (mhd-kh's Params extends kh's) override their bases' comments."""
    import inspect
    import re
    docs: dict[str, str] = {}
    for klass in reversed(params_cls.__mro__):
        if not dataclasses.is_dataclass(klass) or klass is object:
            continue
        try:
            src = inspect.getsource(klass)
        except (OSError, TypeError):
            continue
        for m in re.finditer(r"^\s+(\w+)\s*:[^=\n]*=[^#\n]*#\s*(.+?)\s*$", src, re.M):
            docs[m.group(1)] = m.group(2)
    return docs


def params_meta(name: str, params) -> dict:
    """Scene parameters as plain values for the IC file header."""
    meta: dict[str, Any] = {"generator": name}
    for k, v in dataclasses.asdict(params).items():
        meta[k] = list(v) if isinstance(v, tuple) else v
    return meta


# ---- the rules of the generators' Params fields (validation.py checks them) ---------------

# a physical parameter (density, pressure, length, amplitude): finite
POSITIVE = Range(0.0, lo_open=True, finite=True)
NONNEG = Range(0.0, finite=True)
GAMMA = Range(1.0, lo_open=True, finite=True)           # adiabatic index of the IC's u

# Resolution along a scene's structured direction(s): at least two kernel supports across
# (2 x 2h = 4 eta spacings, physics.md 2.4: 7.3 at 200 neighbours, 4.8 at 58), and never fewer
# than MIN_ACROSS particles, so that a state or a wavelength has some particles that its
# neighbours do not all see across the periodic boundary.
MIN_ACROSS = 8


def _positive_number(x) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, bool) \
        and math.isfinite(x) and x > 0


def min_across(neighbours, multiple_of: int = 1) -> int:
    """Smallest particle count across that holds two kernel supports (see MIN_ACROSS)."""
    n = MIN_ACROSS
    if _positive_number(neighbours):
        n = max(n, math.ceil(4.0 * eta_for(neighbours) - 1e-9))
    return -(-n // multiple_of) * multiple_of


def resolution(across: str = "the box", multiple_of: int = 1, note: str = "") -> Depends:
    """Rule of the particle count along a resolved direction: >= min_across(p.neighbours)."""
    def rule(p):
        why = f"two kernel supports across {across}"
        if _positive_number(p.neighbours):
            why += f", {4.0 * eta_for(p.neighbours):.1f} spacings with {float(p.neighbours):g} neighbours"
        return Range(min_across(p.neighbours, multiple_of), multiple_of=multiple_of,
                     why=why + (f"; {note}" if note else ""))
    text = f">= 4 eta (two kernel supports across {across}) and >= {MIN_ACROSS}"
    return Depends(rule, text + (f", a multiple of {multiple_of}" if multiple_of > 1 else ""))


def at_least(other: str) -> Depends:
    """Rule: >= the field ``other`` of the same Params (no rule while that one is no number:
    its own check says so)."""
    def rule(p):
        lo = getattr(p, other)
        return Range(float(lo), finite=True, why=f"ic.{other}") if _positive_number(lo) else None
    return Depends(rule, f">= ic.{other}")


NX_ALONG_X = resolution(across="the box along x")      # thin boxes and the Alfven wave

# hcp layers stack ABAB: a thin box is periodic in z only with an even layer count
LAYERS = Depends(lambda p: Range(2, multiple_of=2, why="hcp layers stack ABAB, periodic only "
                                                     "with an even count")
                 if p.lattice == "hcp" else Range(1), ">= 1; even for hcp")
