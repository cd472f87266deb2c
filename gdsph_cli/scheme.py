"""The scheme of a run: what it computes, decided once from the Config (design.md "Scheme").

Modelled on PySPH's `Scheme`: one object that owns
  * which features are on (`features`, the names of particles.FIELDS' `feature` column) and
    the options and constants of each (flags such as `mhd`, `tensile`, `turb`; `alpha0`, ...);
  * which fields each feature allocates (`fields`, `new_particles`);
  * which passes run and what each reads and writes (`passes`, `PassSpec`); the solver takes
    the fields each pass refreshes in the ghosts from here.
The Solver, the driver and the integrator ask the scheme instead of re-deriving flags from the
Config or from which arrays exist. The passes' inputs are built from it (sph/bundles.py).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from . import kernels
from .eos import EOSParams
from .particles import FIELDS, FieldSpec, Particles


from .units import G_CGS  # noqa: E402,F401  (CODATA 2018, cm^3 g^-1 s^-2)


def gravitational_constant(cfg) -> float:
    """G in code units: gravity.G as given, or the physical G in the run's units."""
    if cfg.gravity.G is not None:
        return float(cfg.gravity.G)
    u = cfg.units
    return G_CGS * u.mass_g * u.time_s ** 2 / u.length_cm ** 3


def features_of(cfg) -> frozenset[str]:
    """Feature names used by particles.FIELDS (design.md "Features")."""
    f = {"core"}
    if cfg.sph.formulation == "gdsph" and cfg.sph.fa_correction:
        f.add("fa")
    if cfg.viscosity.enabled and cfg.viscosity.switch == "cullen_dehnen":
        f.add("av_switch")
    if cfg.diffusion.thermal or cfg.diffusion.shock:
        f.add("diffusion")
    if cfg.mhd.enabled:
        f.add("mhd")
        if cfg.mhd.cleaning:
            f.add("cleaning")
        if cfg.mhd.tensile_correction:
            f.add("tensile")
    if getattr(cfg.time, "block_steps", False):
        f.add("block")
    if cfg.gravity.enabled:
        f.add("gravity")
    if cfg.eos.type != "adiabatic":
        f.add("heat_dropped")       # u carried as the compressional energy (physics.md 10)
    return frozenset(f)


@dataclass(frozen=True)
class PassSpec:
    """One pass of a step: the kernel that runs it, the particle fields it reads (of a and of
    its neighbours) and writes (of the active local particles), and the ghost fields the
    solver refreshes before and after it. Only fields of features that are on are listed."""
    name: str
    kernel: str
    reads: tuple[str, ...]
    writes: tuple[str, ...]
    refresh_before: tuple[str, ...] = ()
    refresh_after: tuple[str, ...] = ()


@dataclass(frozen=True)
class Scheme:
    features: frozenset
    # formulation and kernel (physics.md 3-4)
    formulation: str
    tsph: bool
    kernel: str
    kid: int
    sigma: float
    eta: float
    self_fac: float
    h_tolerance: float
    h_max_iterations: int
    fa: bool                 # f_a correction (GDSPH)
    # EOS
    eos: EOSParams
    drops_heat: bool         # P does not depend on u: u takes the ideal p dV rate only, and the
                             # heat of AV, resistivity and conduction is booked as Q_lost (10)
    # artificial viscosity and its switch (physics.md 8.1, 8.2)
    av: bool
    av_switch: bool
    alpha0: float
    beta0: float
    alpha_max: float
    alpha_min: float
    decay_l: float
    # thermal diffusion (8.3, 8.4); `diffusion` feature = either
    turb: bool
    shock: bool
    C_turb: float
    # MHD (5-7); constants are 0 when MHD is off
    mhd: bool
    tensile: bool
    resistivity: bool
    ec_induction: bool
    alpha_B: float
    cleaning: bool
    clean_factor: float
    sigma_c: float
    divB_error_limit: float | None
    # self-gravity (5.7, docs/gravity.md); G = 0 when off
    gravity: bool
    G: float
    theta: float
    quadrupole: bool
    soft_kernel: bool          # eps = h (kernel softening) or the fixed `epsilon`
    epsilon: float
    periodic_images: bool
    # time-step criteria (9.2)
    courant: float
    eta_diff: float
    diff_dt_gather: bool     # the diffusion time-step over gather pairs only (9.2)
    eta_u: float             # dt <= eta_u u / |du/dt| where u falls (9.2); 0: off
    eta_acc: float
    block_steps: bool = False    # hierarchical block time-steps (9.3; integrate_block.py)
    passes: tuple[PassSpec, ...] = field(default=(), compare=False)

    @classmethod
    def from_config(cls, cfg) -> "Scheme":
        s, v, d, t = cfg.sph, cfg.viscosity, cfg.diffusion, cfg.time
        m = cfg.mhd
        g = cfg.gravity
        feats = features_of(cfg)
        kid = kernels.kernel_id(s.kernel)
        eos = EOSParams.from_config(cfg.eos)
        mhd = "mhd" in feats
        sch = cls(
            features=feats, formulation=s.formulation, tsph=s.formulation == "tsph",
            kernel=s.kernel, kid=kid, sigma=kernels.kernel_sigma(kid),
            eta=kernels.eta_for_neighbours(s.neighbours),
            self_fac=kernels.self_factor(kid, s.neighbours),
            h_tolerance=s.h_tolerance, h_max_iterations=s.h_max_iterations,
            fa="fa" in feats, eos=eos, drops_heat=not eos.depends_on_u,
            av=bool(v.enabled), av_switch="av_switch" in feats, alpha0=v.alpha, beta0=v.beta,
            alpha_max=v.alpha_max, alpha_min=v.alpha_min, decay_l=v.decay_l,
            turb=bool(d.thermal), shock=bool(d.shock), C_turb=d.C,
            mhd=mhd, tensile="tensile" in feats, resistivity=mhd and bool(m.resistivity),
            ec_induction=mhd and m.induction == "energy_conserving",
            alpha_B=float(m.alpha_B) if mhd else 0.0, cleaning="cleaning" in feats,
            clean_factor=float(m.clean_factor) if mhd else 0.0,
            sigma_c=float(m.sigma_c) if mhd else 0.0,
            divB_error_limit=m.divB_error_limit if mhd else None,
            gravity=g.enabled, G=gravitational_constant(cfg) if g.enabled else 0.0,
            theta=g.theta, quadrupole=g.multipole == "quadrupole",
            soft_kernel=g.softening == "kernel", epsilon=float(g.epsilon or 0.0),
            periodic_images=g.enabled and g.boundary == "periodic_images",
            courant=t.courant, eta_diff=t.eta_diff, eta_acc=t.eta_acc,
            diff_dt_gather=t.diffusion_dt_pairs == "gather", eta_u=float(t.eta_u or 0.0),
            block_steps="block" in feats)
        object.__setattr__(sch, "passes", sch._passes())
        return sch

    # -- fields ---------------------------------------------------------------
    def on(self, feature: str) -> bool:
        return feature in self.features

    @property
    def fields(self) -> tuple[FieldSpec, ...]:
        """The fields this run allocates (particles.FIELDS of the features that are on)."""
        return tuple(f for f in FIELDS if f.feature in self.features)

    @property
    def field_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.fields)

    def new_particles(self, n: int) -> Particles:
        return Particles(n, self.features)

    def particles_from_arrays(self, arrays: dict) -> Particles:
        return Particles.from_arrays(arrays, self.features)

    # -- passes ---------------------------------------------------------------
    def pass_(self, name: str) -> PassSpec:
        for p in self.passes:
            if p.name == name:
                return p
        raise KeyError(name)

    def _passes(self) -> tuple[PassSpec, ...]:
        def on(*pairs):
            """Names whose condition is true: on(("fa", self.fa), ...)."""
            return tuple(n for n, c in pairs if c)
        fa, sw, mhd, cl = self.fa, self.av_switch, self.mhd, self.cleaning
        vf = ("cs",) + on(("Bpred", mhd))                   # v_f of AV, switch, Courant
        grad_w = on(("fa", fa), ("alpha", sw), ("dvds", sw), ("dvds_S", sw), ("t_dvds", sw),
                    ("Dturb", self.turb))
        return (
            PassSpec("neighbours", "neighbours.build", ("pos", "h"), (),
                     refresh_after=tuple(f.name for f in self.fields if f.ghost)),
            PassSpec("density", "sph.density.density_pass", ("pos", "mass", "h"),
                     ("h", "rho", "nngb"), refresh_after=("h", "rho")),
            PassSpec("eos", "eos.apply_eos + Solver.signal_speeds",
                     ("rho", "upred") + on(("Bpred", mhd), ("psi_ch_pred", cl)),
                     ("P", "cs") + on(("psi", cl)), refresh_after=("P", "cs")),
            PassSpec("gradients", "sph.density.gradient_pass",
                     ("pos", "vpred", "mass", "h", "rho") + vf
                     + on(("upred", sw), ("alpha", sw), ("dvds", sw), ("dvds_S", sw),
                          ("t_dvds", sw), ("a0", sw and mhd)),
                     ("divv", "vsig") + grad_w,
                     refresh_after=on(("fa", fa), ("alpha", sw), ("dvds_S", sw),
                                      ("Dturb", self.turb)) + ("divv",)),
            PassSpec("forces", "sph.forces.force_pass",
                     ("pos", "vpred", "vel", "mass", "h", "rho", "P") + vf
                     + on(("upred", self.turb or self.shock), ("fa", fa), ("alpha", sw),
                          ("Dturb", self.turb), ("psi", cl), ("psi_ch_pred", cl)),
                     ("acc", "udot", "udot_id", "dt")
                     + on(("dBdt", mhd), ("dBdt_id", mhd), ("divB", mhd), ("J", mhd),
                          ("divB_err", mhd), ("a0", mhd), ("acc_tens", self.tensile),
                          ("dpsi_ch", cl), ("dEclean", cl))),
            *((PassSpec("gravity", "gravity.tree.accelerations + gravity.gradh (q pass, ghost "
                        "refresh of gq, pair pass)", ("pos", "mass", "h", "rho", "gq"),
                        ("acc", "phi", "dt", "gq"), refresh_after=("gq",)),) if self.gravity else ()),
            PassSpec("ideal", "sph.ideal.ideal_rates_pass",
                     ("pos", "vel", "mass", "h", "rho", "P") + on(("fa", fa), ("Bpred", mhd)),
                     ("divv_dr", "udot_id") + on(("dBdt_id", mhd)),
                     refresh_before=("vel",)),
        )

    def describe(self) -> str:
        """Features, allocated fields and passes, one line each (for logs and debugging)."""
        lines = [f"scheme: {self.formulation}, kernel {self.kernel}; features "
                 + ", ".join(sorted(self.features)),
                 "fields: " + " ".join(self.field_names)]
        for p in self.passes:
            lines.append(f"pass {p.name} ({p.kernel}): reads {' '.join(p.reads)}; writes "
                         f"{' '.join(p.writes) or '-'}")
        return "\n".join(lines)
