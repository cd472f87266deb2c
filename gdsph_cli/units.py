"""Units of fields, log.csv columns and parameters: conversion factors and the text of labels.

A dimension is the tuple of powers (length, mass, time, magnetic field) of one code unit. One code
length is ``UnitLength_in_cm`` cm, one code mass ``UnitMass_in_g`` g, one code time
``UnitTime_in_s`` s (config section ``units``, the snapshot's ``/Units``); one code unit of B is
``UnitMagneticField_in_gauss`` G = sqrt(4 pi M / (L T^2)) (mu0 = 1 in code units, physics.md 11.3),
so B carries its own power rather than being spelt in L, M, T.

Quantities: a parameter with a unit (config_doc.KEY_UNITS) may be given in YAML as a number in
code units or as text with a unit, ``0.2 km/s``, ``1e-14 g/cm^3``, ``4.7e5 yr`` (``parse_quantity``);
the config converts it to code units with the run's ``units``.

Labels: with physical units (``UnitSystem.physical``, the snapshot's L, M, T not all 1) values are
shown in cgs, ``g cm^-3``; otherwise in code units, ``code mass / code length^3``.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Mapping, Union

Dims = tuple[float, float, float, float]          # powers of (length, mass, time, B)

DIMENSIONLESS: Dims = (0, 0, 0, 0)
LENGTH: Dims = (1, 0, 0, 0)
MASS: Dims = (0, 1, 0, 0)
TIME: Dims = (0, 0, 1, 0)
VELOCITY: Dims = (1, 0, -1, 0)
DENSITY: Dims = (-3, 1, 0, 0)
ENERGY: Dims = (2, 1, -2, 0)
SPECIFIC_ENERGY: Dims = (2, 0, -2, 0)
PRESSURE: Dims = (-1, 1, -2, 0)                    # also an energy density
MOMENTUM: Dims = (1, 1, -1, 0)
ANGULAR_MOMENTUM: Dims = (2, 1, -1, 0)
MAGNETIC: Dims = (0, 0, 0, 1)
CURRENT: Dims = (-1, 0, 0, 1)                      # |curl B| (mu0 = 1)
PSI: Dims = (1, 0, -1, 1)                          # cleaning field psi: B times a speed

# physical constants (cgs): CODATA 2018, IAU 2012/2015 nominal values
G_CGS = 6.67430e-8                 # cm^3 g^-1 s^-2
MSUN_G = 1.988409870698051e33      # IAU 2015 GM_sun / G
PC_CM = 3.0856775814913673e18      # IAU 2015
AU_CM = 1.495978707e13             # IAU 2012
YR_S = 3.15576e7                   # Julian year
K_B_CGS = 1.380649e-16             # erg K^-1
M_H_G = 1.6735575e-24              # hydrogen atom



def free_fall_time(rho, G: float = G_CGS):
    """t_ff = sqrt(3 pi / (32 G rho)) of a uniform sphere of density rho (cgs unless G is given
    in code units); the collapse's clock (driver progress, the cloud scene and its analysis)."""
    return (3.0 * math.pi / (32.0 * G * rho)) ** 0.5


_CODE_NAMES = ("code length", "code mass", "code time", "code B")
_CGS_NAMES = ("cm", "g", "s", "G")
_CGS_ORDER = (1, 0, 2, 3)                          # g cm s G: "g cm^-3", "g cm s^-1"
# composite units with a name of their own
_CODE_NAMED = {ENERGY: "code energy", PRESSURE: "code energy / code length^3",
               SPECIFIC_ENERGY: "code energy / code mass"}
_CGS_NAMED = {ENERGY: "erg", PRESSURE: "erg cm^-3", SPECIFIC_ENERGY: "erg g^-1",
              VELOCITY: "cm s^-1"}


def add(a: Dims, b: Dims) -> Dims:
    return tuple(x + y for x, y in zip(a, b))      # type: ignore[return-value]


def _power(name: str, p: float) -> str:
    return name if p == 1 else f"{name}^{p:g}"


def code_unit(dims: Dims) -> str:
    """'code mass / code length^3'; 'dimensionless' for (0, 0, 0, 0)."""
    dims = tuple(dims)
    if dims in _CODE_NAMED:
        return _CODE_NAMED[dims]
    num = [_power(_CODE_NAMES[i], dims[i]) for i in _CGS_ORDER if dims[i] > 0]
    den = [_power(_CODE_NAMES[i], -dims[i]) for i in _CGS_ORDER if dims[i] < 0]
    if not num and not den:
        return "dimensionless"
    top = " ".join(num) if num else "1"
    if not den:
        return top
    return f"{top} / {den[0]}" if len(den) == 1 else f"{top} / ({' '.join(den)})"


def cgs_unit(dims: Dims) -> str:
    """'g cm^-3'; 'dimensionless' for (0, 0, 0, 0)."""
    dims = tuple(dims)
    if dims in _CGS_NAMED:
        return _CGS_NAMED[dims]
    parts = [_power(_CGS_NAMES[i], dims[i]) for i in _CGS_ORDER if dims[i] != 0]
    return " ".join(parts) if parts else "dimensionless"


@dataclass(frozen=True)
class UnitSystem:
    """Code units in cgs; ``physical``: show values in cgs (else in code units)."""
    length_cm: float = 1.0
    mass_g: float = 1.0
    time_s: float = 1.0

    @classmethod
    def from_attrs(cls, attrs: Mapping | None) -> "UnitSystem":
        """From a snapshot's ``/Units`` attributes (SnapshotData.units); {} or None: code units."""
        a = attrs or {}
        return cls(float(a.get("UnitLength_in_cm", 1.0)), float(a.get("UnitMass_in_g", 1.0)),
                   float(a.get("UnitTime_in_s", 1.0)))

    @property
    def gauss(self) -> float:
        """One code unit of B in Gauss, sqrt(4 pi M / (L T^2)) (physics.md 11.3)."""
        return math.sqrt(4.0 * math.pi * self.mass_g / (self.length_cm * self.time_s ** 2))

    @property
    def physical(self) -> bool:
        return not (self.length_cm == 1.0 and self.mass_g == 1.0 and self.time_s == 1.0)

    def factor(self, dims: Dims) -> float:
        """cgs value of one code unit of ``dims`` if ``physical``, else 1 (values stay in code units)."""
        if not self.physical:
            return 1.0
        a, b, c, d = dims
        return self.length_cm ** a * self.mass_g ** b * self.time_s ** c * self.gauss ** d

    def unit(self, dims: Dims) -> str:
        """The unit shown for ``dims``: cgs if ``physical``, else code units."""
        return cgs_unit(dims) if self.physical else code_unit(dims)

    def axis_label(self, name: str) -> str:
        """A coordinate axis: 'x [cm]' or 'x [code units]'."""
        return f"{name} [cm]" if self.physical else f"{name} [code units]"

    def label(self, name: str, dims: Dims) -> str:
        """'density rho [g cm^-3]'; a dimensionless quantity says so."""
        return f"{name} [{self.unit(dims)}]"


# ---------------------------------------------------------------------------
# log.csv columns (io/log.py COLUMNS; physics.md 10): unit (dims in code units, or a fixed unit
# such as wall-clock seconds) and meaning. docs/parameters.md is generated from this table and a
# test checks that it covers every column.
Unit = Union[Dims, str]
LOG_COLUMNS: dict[str, tuple[Unit, str]] = {
    "time": (TIME, "simulation time after the step"),
    "step": ("count", "step number"),
    "dt": (TIME, "the step's time-step"),
    "n_active": ("count", "particles advanced in the step"),
    "E_kin": (ENERGY, "kinetic energy, sum m v^2 / 2"),
    "E_therm": (ENERGY, "thermal energy, sum m u (an EOS without u: the compressional energy, "
                        "physics.md 10)"),
    "E_mag": (ENERGY, "magnetic energy, sum m B^2 / (2 rho) (mu0 = 1)"),
    "E_pot": (ENERGY, "gravitational potential energy; 0 until self-gravity exists"),
    "E_tot": (ENERGY, "E_kin + E_therm + E_mag + E_pot"),
    "px": (MOMENTUM, "total momentum, x component, sum m v_x"),
    "py": (MOMENTUM, "total momentum, y component, sum m v_y"),
    "pz": (MOMENTUM, "total momentum, z component, sum m v_z"),
    "Lx": (ANGULAR_MOMENTUM, "total angular momentum about the origin, x component, sum m (r x v)_x"),
    "Ly": (ANGULAR_MOMENTUM, "total angular momentum about the origin, y component, sum m (r x v)_y"),
    "Lz": (ANGULAR_MOMENTUM, "total angular momentum about the origin, z component, sum m (r x v)_z"),
    "divB_mean": (DIMENSIONLESS, "mean over particles of eps_divB = h |div B| / |B| (0 where B = 0; "
                                 "physics.md 5.6, 10)"),
    "divB_max": (DIMENSIONLESS, "maximum over particles of eps_divB = h |div B| / |B|"),
    "wall_s": ("s (wall clock)", "wall-clock time of the step"),
    "updates_per_s": ("particle updates / s (wall clock)", "particle updates per wall-clock second"),
    "E_clean": (ENERGY, "energy removed so far by the psi damping of the divergence cleaning "
                        "(physics.md 7, 10)"),
    "W_tensile": (ENERGY, "work done so far by the tensile-instability correction (physics.md 5.3)"),
    "E_psi": (ENERGY, "energy held in the cleaning field, sum m (psi/c_h)^2 / (2 rho)"),
    "rho_max": (DENSITY, "largest density of any particle (time.rho_max_stop ends the run on it)"),
    "Q_lost": (ENERGY, "heat of AV and resistivity dropped so far by an EOS without u "
                       "(isothermal, barotropic; physics.md 10)"),
}


def log_unit(column: str) -> str:
    """The unit of a log.csv column as text ('code energy', 'dimensionless', 's (wall clock)').
    log.csv is written in code units whatever the run's ``units``."""
    unit = LOG_COLUMNS[column][0] if column in LOG_COLUMNS else "unknown unit"
    return unit if isinstance(unit, str) else code_unit(unit)


# ---------------------------------------------------------------------------
# quantities with units in parameter files: "0.2 km/s" -> (2e4, VELOCITY)
_UNIT_WORDS: dict[str, tuple[float, Dims]] = {
    "cm": (1.0, LENGTH), "m": (1e2, LENGTH), "km": (1e5, LENGTH), "AU": (AU_CM, LENGTH),
    "au": (AU_CM, LENGTH), "pc": (PC_CM, LENGTH), "kpc": (1e3 * PC_CM, LENGTH),
    "g": (1.0, MASS), "kg": (1e3, MASS), "Msun": (MSUN_G, MASS),
    "s": (1.0, TIME), "yr": (YR_S, TIME), "kyr": (1e3 * YR_S, TIME), "Myr": (1e6 * YR_S, TIME),
    "G": (1.0, MAGNETIC), "mG": (1e-3, MAGNETIC), "uG": (1e-6, MAGNETIC),
}
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_FACTOR = re.compile(r"([A-Za-z]+)(?:\^?([-+]?\d+(?:\.\d+)?))?$")


def scale(dims: Dims, a: float) -> Dims:
    return tuple(x * a for x in dims)               # type: ignore[return-value]


def parse_quantity(text: str) -> tuple[float, Dims]:
    """'0.2 km/s' -> (20000.0, VELOCITY): the value in cgs and its dimensions. Units are words of
    ``_UNIT_WORDS`` with optional powers (``cm^-3``, ``cm3``), multiplied by spaces or ``*`` and
    divided by ``/`` (everything after a ``/`` is in the denominator: ``g/cm^3``,
    ``erg/(g s)`` is not supported). ValueError with what is wrong."""
    m = re.match(rf"\s*({_NUMBER})\s*(.*?)\s*$", str(text))
    if not m:
        raise ValueError(f"expected a number and a unit such as '0.2 km/s', got {text!r}")
    value = float(m.group(1))
    rest = m.group(2)
    dims: Dims = DIMENSIONLESS
    num, _, den = rest.partition("/")
    for part, sign in ((num, 1), (den, -1)):
        for tok in re.split(r"[\s*]+", part.strip()):
            if not tok:
                continue
            f = _FACTOR.match(tok)
            if not f or f.group(1) not in _UNIT_WORDS:
                raise ValueError(f"unknown unit {tok!r} in {text!r} (known: "
                                 f"{', '.join(_UNIT_WORDS)})")
            c, d = _UNIT_WORDS[f.group(1)]
            p = sign * (float(f.group(2)) if f.group(2) else 1.0)
            value *= c ** p
            dims = add(dims, scale(d, p))
    return value, dims


def describe_dims(dims: Dims) -> str:
    """'cm s^-1' style text of dimensions, for error messages."""
    return cgs_unit(dims)


def code_value(cgs_value: float, dims: Dims, system: "UnitSystem") -> float:
    """A cgs value in the code units of ``system`` (whatever ``physical`` says)."""
    a, b, c, d = dims
    one = (system.length_cm ** a * system.mass_g ** b * system.time_s ** c
           * system.gauss ** d)
    return cgs_value / one
