"""The configuration schema: one dataclass per section of a parameter file, each field with its
type (the annotation), default and allowed values (``setting(default, rule)``, validation.py)
on its own line (docs/design.md "Configuration").

Checks across keys (an adiabatic gamma > 1, cs0 for an isothermal EOS, alpha_min <= alpha_max,
exactly one of ic.generator and ic.file) are config.py's: they name the key to blame.

The ``ic`` section has four fixed keys (generator, file, nx, seed); every other key belongs to
the IC generator and is checked against that generator's ``Params`` dataclass. The resolved
generator parameters (all ``Params`` fields, defaults filled in) live in ``ICConfig.options``;
in YAML they sit flat in ``ic:``.
"""
from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass, field
from typing import Optional, Union

from . import units as U
from .kernels import KERNEL_IDS
from .validation import AT_LEAST_1, NONNEG, POSITIVE, Choice, Range, rule_of, setting

KERNELS = tuple(KERNEL_IDS)             # the one list of kernel names is kernels.py's

# the unit of each dimensional key: a YAML value may be a number in code units or a text with
# a unit ('0.2 km/s', units.parse_quantity), which config.py converts to code units
KEY_UNITS: dict[str, U.Unit] = {
    "eos.cs0": U.VELOCITY,
    "eos.rho0": U.DENSITY,
    "gravity.epsilon": U.LENGTH,
    "time.t_end": U.TIME,
    "time.dt_max": U.TIME,
    "time.rho_max_stop": U.DENSITY,
    "output.snapshot_dt": U.TIME,
    "output.checkpoint_dt": U.TIME,
    "output.checkpoint_wall_minutes": "min (wall clock)",
    "units.length_cm": "cm",
    "units.mass_g": "g",
    "units.time_s": "s",
}


@dataclass
class ICConfig:
    generator: Optional[str] = None
    file: Optional[str] = None          # relative: to the working directory; made absolute at load
    nx: Optional[int] = setting(None, AT_LEAST_1)
    seed: int = setting(0, NONNEG)
    options: dict = field(default_factory=dict)   # generator Params, resolved


@dataclass
class SPHConfig:
    formulation: str = setting("gdsph", Choice(("gdsph", "tsph")))   # gdsph (phi = 1) or tsph (phi = rho), physics.md 4
    kernel: str = setting("wendland_c4", Choice(KERNELS))           # physics.md 2
    neighbours: int = setting(200, Range(8, 1000))                  # N_neigh, physics.md 2.4
    fa_correction: bool = True          # Wadsley f_a, physics.md 3.3
    h_tolerance: float = setting(1.0e-4, Range(0.0, 0.1, lo_open=True))
    h_max_iterations: int = setting(30, AT_LEAST_1)
    leaf_size: int = setting(8, AT_LEAST_1)       # octree leaf capacity
    group_size: int = setting(32, AT_LEAST_1)     # particles sharing one candidate list (neighbours.py)


@dataclass
class EOSConfig:
    type: str = setting("adiabatic", Choice(("adiabatic", "isothermal", "barotropic")))
    gamma: float = setting(5.0 / 3.0, POSITIVE)   # > 1 for adiabatic: config.py checks it
    cs0: Optional[float] = setting(None, POSITIVE)  # isothermal / barotropic sound speed
    rho0: Optional[float] = setting(None, POSITIVE)  # barotropic transition density (physics.md 11.1)


@dataclass
class ViscosityConfig:
    enabled: bool = True
    switch: str = setting("cullen_dehnen", Choice(("cullen_dehnen", "none")))   # physics.md 8.2
    alpha: float = setting(1.0, NONNEG)
    beta: float = setting(2.0, NONNEG)
    alpha_max: float = setting(4.0, NONNEG)
    alpha_min: float = setting(0.0, NONNEG)
    decay_l: float = setting(0.1, POSITIVE)


@dataclass
class MHDConfig:
    enabled: bool = False               # off: no magnetic array exists, no term is computed
    tensile_correction: bool = True     # Borve et al. with the beta ramp, physics.md 5.3
    resistivity: bool = True            # artificial resistivity, physics.md 6
    alpha_B: float = setting(0.5, NONNEG)
    # weight of the compression term -B div v in dB/dt: "antisymmetric" as in the paper
    # (eq. 12), or "energy_conserving" (GDSPH only differs; mhd/induction.py)
    induction: str = setting("antisymmetric", Choice(("antisymmetric", "energy_conserving")))
    cleaning: bool = True               # constrained hyperbolic cleaning, physics.md 7
    clean_factor: float = setting(1.0, POSITIVE)   # f_clean
    sigma_c: float = setting(1.0, NONNEG)
    # a run whose |B|-weighted mean eps_divB, sum h|div B| / sum |B|, exceeds this stops
    # with the last good state written (runaway divergence is a loud failure). The paper's
    # suite stays below 0.03 (a paired, tensile-unstable lattice reaches 0.1); null: off.
    divB_error_limit: Optional[float] = setting(0.1, POSITIVE)


@dataclass
class DiffusionConfig:
    thermal: bool = True                # turbulent diffusion, physics.md 8.4
    C: float = setting(0.03, NONNEG)
    shock: bool = False                 # shock conduction


@dataclass
class GravityConfig:
    enabled: bool = False               # off: no potential array, no tree walk (physics.md 5.7)
    G: Optional[float] = setting(None, POSITIVE)   # null: the physical G in the run's units
    theta: float = setting(0.5, Range(0.0, 1.5, lo_open=True))   # opening angle, bmax < theta d
    multipole: str = setting("quadrupole", Choice(("monopole", "quadrupole")))
    softening: str = setting("kernel", Choice(("kernel", "fixed")))   # kernel: eps = h (PM07)
    epsilon: Optional[float] = setting(None, POSITIVE)   # fixed softening length
    boundary: str = setting("isolated", Choice(("isolated", "periodic_images")))


@dataclass
class TimeConfig:
    t_end: float = setting(1.0, POSITIVE)
    max_steps: Optional[int] = setting(None, AT_LEAST_1)
    courant: float = setting(0.4, Range(0.0, 1.0, lo_open=True))    # eta_C, physics.md 9.2
    eta_acc: float = setting(0.175, POSITIVE)
    eta_diff: float = setting(0.1, POSITIVE)
    # which pairs set the diffusion time-step (physics.md 9.2): all (GASOLINE), or gather only
    diffusion_dt_pairs: str = setting("all", Choice(("all", "gather")))
    eta_u: Optional[float] = setting(None, POSITIVE)    # dt <= eta_u u / |du/dt| where u falls
    dt_max: Optional[float] = setting(None, POSITIVE)
    block_steps: bool = True            # hierarchical block time-steps, physics.md 9.3
    rho_max_stop: Optional[float] = setting(None, POSITIVE)   # stop once the densest particle reaches it


@dataclass
class OutputConfig:
    dir: str = "out"
    snapshot_dt: Optional[float] = setting(None, POSITIVE)
    checkpoint_dt: Optional[float] = setting(None, POSITIVE)
    checkpoint_wall_minutes: float = setting(30.0, POSITIVE)
    # snapshot datasets: null = the physical fields (io/fields.py DEFAULT), "all" = every array of
    # the run, or a list editing the default: "DivB" adds, "-ArtificialViscosity" removes
    fields: Union[str, list[str], None] = None
    precision: str = setting("double", Choice(("double", "single")))   # snapshots only; "single" halves them (GIZMO's default)
    compression: Optional[str] = setting(None, Choice(("gzip", "lzf")))  # gzip or lzf (with shuffle); off: see docs/bench.md
    files_per_snapshot: int = setting(1, AT_LEAST_1)   # n > 1: NAME.K.hdf5, one per rank group; n <= ranks


@dataclass
class UnitsConfig:
    length_cm: float = setting(1.0, POSITIVE)
    mass_g: float = setting(1.0, POSITIVE)
    time_s: float = setting(1.0, POSITIVE)


@dataclass
class ParallelConfig:
    threads: Optional[int] = setting(None, AT_LEAST_1)   # Numba threads per rank; default cores / ranks
    imbalance: float = setting(1.1, Range(1.0, lo_open=True))   # re-decompose when max/mean rank work exceeds this


@dataclass
class Config:
    ic: ICConfig = field(default_factory=ICConfig)
    sph: SPHConfig = field(default_factory=SPHConfig)
    eos: EOSConfig = field(default_factory=EOSConfig)
    viscosity: ViscosityConfig = field(default_factory=ViscosityConfig)
    diffusion: DiffusionConfig = field(default_factory=DiffusionConfig)
    mhd: MHDConfig = field(default_factory=MHDConfig)
    gravity: GravityConfig = field(default_factory=GravityConfig)
    time: TimeConfig = field(default_factory=TimeConfig)
    output: OutputConfig = field(default_factory=OutputConfig)
    units: UnitsConfig = field(default_factory=UnitsConfig)
    parallel: ParallelConfig = field(default_factory=ParallelConfig)


SECTIONS: dict[str, type] = {f.name: typing.get_type_hints(Config)[f.name]
                             for f in dataclasses.fields(Config)}
IC_BASE_KEYS = ("generator", "file", "nx", "seed")

# dotted key -> rule, for the reference and the tests (the rules themselves sit on the fields)
RULES = {f"{name}.{f.name}": rule_of(f) for name, cls in SECTIONS.items()
         for f in dataclasses.fields(cls) if rule_of(f) is not None}
