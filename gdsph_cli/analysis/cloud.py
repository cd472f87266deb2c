"""Diagnostics of the magnetised cloud collapse (paper Sect. 4, docs/cloud.md, physics.md 11), in
physical units, from one snapshot of a cloud run (config ic.generator = 'cloud').

Frame: the centre C is the mass-weighted position of the ``n_dense`` (64) densest particles and
v_C their mass-weighted mean velocity; primes are relative to C and v_C (minimum image on periodic
axes), the axes stay the box's (z' along the initial rotation axis and field). R' = sqrt(x'^2 +
y'^2); B_R = (B_x x' + B_y y') / R', B_phi = (B_y x' - B_x y') / R', B_pol = sqrt(B_R^2 + B_z^2).

* t / t_ff with t_ff = sqrt(3 pi / (32 G rho_c)) of the nominal cloud, rho_c = M_c / (4/3 pi R_c^3)
  from cfg ic.mass_msun, ic.radius_pc (the generator's formula, not the particles).
* outflow, separately for z' > 0 and z' < 0: gas with v_z' sign(z') > v_min at R' < r_cyl and
  |z'| > z_min: its mass, axial momentum sum m v_z' sign(z') and largest v_z' sign(z').
* tower: in R' < tower_r, tower_z[0] < |z'| < tower_z[1], the mass-weighted mean of |B_phi|/|B_pol|
  (also the ratio of the mass-weighted means) and the mass-weighted mean |J|, J = |curl B| / mu0.
* B(rho): medians of |B| in log-rho bins of the central gas, rho > dense_factor rho_c.
* eps_divB (snapshot field DivBError, h |div B| / |B|) mean in the disc (|z'| < disc_z, R' <
  disc_r) and in the tower cylinder.
* L_z of all gas about C: sum m (x' v_y - y' v_x) with the lab-frame velocity.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from .. import units as U
from ..errors import InputError
from ..units import AU_CM, MSUN_G, PC_CM, YR_S, UnitSystem, free_fall_time

KMS = 1e5                                   # cm/s
DEFAULT_CS0_KMS = 0.2                       # the scene's c_s0 when a config lacks eos.cs0
# J: one G/cm of curl B in SI. J = curl B / mu0 with B in T and lengths in m:
# 1 G/cm = 1e-4 T / 1e-2 m = 1e-2 T/m, over mu0 = 4 pi 1e-7 T m/A: 1e-2 / (4 pi 1e-7) =
# 1e5 / (4 pi) = 7957.7 A/m^2. A code |curl B| is (B unit in G) / (length unit in cm) G/cm.
AMP_PER_M2_PER_GAUSS_PER_CM = 1e5 / (4.0 * math.pi)


def is_cloud(snap) -> bool:
    """The snapshot's run built its particles with the cloud generator (cfg ic.generator)."""
    return ((getattr(snap, "cfg", None) or {}).get("ic") or {}).get("generator") == "cloud"


def require_cloud(snap, path: str) -> None:
    """InputError (one line) unless ``snap`` is of a cloud run."""
    if not is_cloud(snap):
        gen = ((snap.cfg or {}).get("ic") or {}).get("generator")
        what = f"ic.generator is {gen!r}" if gen else "its config names no ic.generator"
        raise InputError(f"{path}: not a snapshot of a cloud run ({what}); expected one written by "
                         f"`gdsph run params/cloud.yaml`")


def nominal_density_cgs(cfg: dict) -> float:
    """rho_c = M_c / (4/3 pi R_c^3) of the generator's options cfg['ic'] (g/cm^3)."""
    ic = cfg["ic"]
    M = float(ic.get("mass_msun", 1.0)) * MSUN_G
    R = float(ic.get("radius_pc", 0.015)) * PC_CM
    return M / (4.0 / 3.0 * math.pi * R ** 3)


def free_fall_time_cgs(rho_cgs: float) -> float:
    return float(free_fall_time(rho_cgs))


def min_image(d: np.ndarray, box, periodic) -> np.ndarray:
    d = np.array(d, dtype=np.float64, copy=True)
    box = np.asarray(box, dtype=np.float64).reshape(3)
    for a in range(3):
        if periodic[a]:
            d[..., a] -= box[a] * np.round(d[..., a] / box[a])
    return d


def centre_and_frame(pos, vel, mass, rho, box, periodic, n_dense: int = 64):
    """Mass-weighted position (about the densest particle, minimum image) and mean velocity of the
    ``n_dense`` densest particles; the position wrapped into the box on periodic axes."""
    pos, vel, mass, rho = (np.asarray(a, dtype=np.float64) for a in (pos, vel, mass, rho))
    k = max(1, min(int(n_dense), len(rho)))
    idx = np.argpartition(-rho, k - 1)[:k]
    ref = pos[idx[np.argmax(rho[idx])]]
    m = mass[idx]
    c = ref + (m[:, None] * min_image(pos[idx] - ref, box, periodic)).sum(axis=0) / m.sum()
    box = np.asarray(box, dtype=np.float64)
    c = np.where(np.asarray(periodic, dtype=bool), np.mod(c, box), c)
    return c, (m[:, None] * vel[idx]).sum(axis=0) / m.sum()


@dataclass
class Outflow:
    """Gas leaving the midplane on one side (z' > 0 or z' < 0)."""
    mass_msun: float
    momentum_msun_kms: float          # sum m v_z' sign(z')
    v_max_kms: float                  # largest v_z' sign(z'); nan if no such gas
    n: int


@dataclass
class CloudDiagnostics:
    time_yr: float
    t_ff_yr: float
    t_over_tff: float
    rho_c_cgs: float                  # nominal cloud density (g/cm^3)
    rho_max_cgs: float                # g/cm^3
    centre_au: tuple                  # C relative to the box centre (AU)
    frame_velocity_kms: tuple         # v_C
    outflow_up: Outflow               # z' > 0
    outflow_down: Outflow             # z' < 0
    tower_bphi_over_bpol: float       # mass-weighted mean of |B_phi| / |B_pol| (inf if some B_pol = 0)
    tower_bphi_over_bpol_of_means: float   # sum m |B_phi| / sum m |B_pol|
    tower_J_A_m2: float               # mass-weighted mean |J| (A/m^2)
    tower_n: int
    eps_divB_disc: float
    eps_divB_jet: float               # in the tower cylinder
    disc_n: int
    Lz_code: float
    Lz_cgs: float                     # g cm^2 / s
    B_rho_rho_cgs: np.ndarray = field(repr=False)    # bin centres (geometric), g/cm^3
    B_rho_B_uG: np.ndarray = field(repr=False)       # median |B| per bin
    B_rho_n: np.ndarray = field(repr=False)          # particles per bin
    thresholds: dict = field(default_factory=dict)

    def table_row(self) -> dict:
        """One flat row of named scalars (units in the names), for scripts and tables."""
        row = {k: v for k, v in asdict(self).items()
               if isinstance(v, (int, float)) and not isinstance(v, bool)}
        for side, o in (("up", self.outflow_up), ("down", self.outflow_down)):
            for k, v in asdict(o).items():
                row[f"outflow_{side}_{k}"] = v
        return row

    def lines(self) -> list[str]:
        """The human-readable block of `gdsph info`."""
        th = self.thresholds
        c = ", ".join(f"{x:.4g}" for x in self.centre_au)
        v = ", ".join(f"{x:.3g}" for x in self.frame_velocity_kms)
        out = [f"cloud diagnostics (analysis/cloud.py; centre C = the {th['n_dense']} densest "
               f"particles, primes relative to C and its velocity):",
               f"  t = {self.time_yr:.5g} yr = {self.t_over_tff:.4f} t_ff (t_ff = {self.t_ff_yr:.5g} yr "
               f"of rho_c = {self.rho_c_cgs:.4g} g/cm^3); rho_max = {self.rho_max_cgs:.4g} g/cm^3",
               f"  C - box centre = ({c}) AU; v_C = ({v}) km/s"]
        for name, o in (("z' > 0", self.outflow_up), ("z' < 0", self.outflow_down)):
            out.append(f"  outflow {name} (R' < {th['r_cyl_au']:g} AU, |z'| > {th['z_min_au']:g} AU, "
                       f"v_z' sign z' > {th['v_min_kms']:.3g} km/s): {o.mass_msun:.4g} Msun, "
                       f"{o.momentum_msun_kms:.4g} Msun km/s, v_max {o.v_max_kms:.4g} km/s ({o.n} particles)")
        out.append(f"  tower (R' < {th['tower_r_au']:g} AU, {th['tower_z_au'][0]:g} < |z'| < "
                   f"{th['tower_z_au'][1]:g} AU, {self.tower_n} particles): <|B_phi|/|B_pol|>_m = "
                   f"{self.tower_bphi_over_bpol:.4g}, <|B_phi|>_m/<|B_pol|>_m = "
                   f"{self.tower_bphi_over_bpol_of_means:.4g}, <|J|>_m = {self.tower_J_A_m2:.4g} A/m^2")
        out.append(f"  eps_divB mean: disc (|z'| < {th['disc_z_au']:g} AU, R' < {th['disc_r_au']:g} AU, "
                   f"{self.disc_n} particles) {self.eps_divB_disc:.4g}; tower {self.eps_divB_jet:.4g}")
        out.append(f"  L_z about C = {self.Lz_code:.8g} code = {self.Lz_cgs:.6g} g cm^2/s")
        if len(self.B_rho_n):
            pairs = "; ".join(f"{r:.3g}: {b:.4g} ({n})" for r, b, n in
                              zip(self.B_rho_rho_cgs, self.B_rho_B_uG, self.B_rho_n))
            out.append(f"  median |B| [uG] against rho [g/cm^3] (n) for rho > "
                       f"{th['dense_factor']:g} rho_c: {pairs}")
        else:
            out.append(f"  no gas denser than {th['dense_factor']:g} rho_c")
        return out


def _mean(x, w=None) -> float:
    if len(x) == 0:
        return float("nan")
    return float(np.mean(x)) if w is None else float(np.sum(w * x) / np.sum(w))


def cylindrical_field(d, B):
    """B_R, B_phi, B_z about the z' axis at offsets d (R' = 0: B_R = B_phi = 0)."""
    R = np.hypot(d[:, 0], d[:, 1])
    safe = np.where(R > 0.0, R, 1.0)
    BR = np.where(R > 0.0, (B[:, 0] * d[:, 0] + B[:, 1] * d[:, 1]) / safe, 0.0)
    Bphi = np.where(R > 0.0, (B[:, 1] * d[:, 0] - B[:, 0] * d[:, 1]) / safe, 0.0)
    return BR, Bphi, B[:, 2]


def _outflow(mask_side, vz_out, m, m_msun, v_kms) -> Outflow:
    if not np.any(mask_side):
        return Outflow(0.0, 0.0, float("nan"), 0)
    mm, vv = m[mask_side] * m_msun, vz_out[mask_side] * v_kms
    return Outflow(float(mm.sum()), float(np.sum(mm * vv)), float(vv.max()), int(mask_side.sum()))


@dataclass
class Frame:
    """A cloud snapshot's arrays (code units) about its centre: the units, particles, the centre
    c and frame velocity vc of the densest gas, and d = the particles' offsets from c (nearest
    periodic image)."""
    us: UnitSystem
    pos: np.ndarray
    vel: np.ndarray
    m: np.ndarray
    rho: np.ndarray
    B: np.ndarray
    J: np.ndarray                     # |curl B|; NaN without MHD
    c: np.ndarray
    vc: np.ndarray
    d: np.ndarray


def frame_of(snap, path: str = "snapshot", n_dense: int = 64) -> Frame:
    """The Frame of a cloud snapshot (InputError for another scene's or one without units)."""
    require_cloud(snap, path)
    from .fields import density
    us = UnitSystem.from_attrs(snap.units)
    if not us.physical:
        raise InputError(f"{path}: no /Units (code units all 1); expected a cloud snapshot with its units")
    a = snap.arrays
    pos = np.asarray(a["pos"], dtype=np.float64)
    vel = np.asarray(a["vel"], dtype=np.float64)
    m = np.asarray(a["mass"], dtype=np.float64)
    rho = density(snap)
    n = len(m)
    B = np.asarray(a["B"], dtype=np.float64) if "B" in a else np.zeros((n, 3))
    J = np.asarray(a["J"], dtype=np.float64) if "J" in a else np.full(n, np.nan)
    if J.ndim == 2:
        J = np.sqrt(np.sum(J * J, axis=1))
    c, vc = centre_and_frame(pos, vel, m, rho, snap.box, snap.periodic, n_dense)
    return Frame(us, pos, vel, m, rho, B, J, c, vc, min_image(pos - c, snap.box, snap.periodic))


def diagnose(snap, *, n_dense: int = 64, v_min_kms: float | None = None, r_cyl_au: float = 500.0,
             z_min_au: float = 50.0, tower_r_au: float = 300.0, tower_z_au=(50.0, 1000.0),
             disc_z_au: float = 50.0, disc_r_au: float = 500.0, dense_factor: float = 10.0,
             n_bins: int = 8, path: str = "snapshot") -> CloudDiagnostics:
    """The cloud diagnostics of ``snap`` (module docstring). Thresholds, physical:

    n_dense (64): particles whose mass-weighted position and velocity are the centre and frame;
    v_min_kms (None: the run's eos.cs0, 0.2 km/s): outflow speed threshold; r_cyl_au (500),
    z_min_au (50): the outflow cylinder R' < r_cyl, |z'| > z_min; tower_r_au (300), tower_z_au
    ((50, 1000)): the tower cylinder; disc_z_au (50), disc_r_au (500): the disc of eps_divB;
    dense_factor (10): central gas rho > dense_factor rho_c for B(rho), in n_bins (8) log bins.
    """
    f = frame_of(snap, path, n_dense)
    us, pos, vel, m, rho, B, J = f.us, f.pos, f.vel, f.m, f.rho, f.B, f.J
    n = len(m)
    eps = np.asarray(snap.arrays["divB_err"], dtype=np.float64) if "divB_err" in snap.arrays \
        else np.full(n, np.nan)

    au = AU_CM / us.length_cm                                  # one AU in code lengths
    v_kms = us.length_cm / us.time_s / KMS                     # one code velocity in km/s
    m_msun = us.mass_g / MSUN_G
    if v_min_kms is None:
        cs0 = ((snap.cfg or {}).get("eos") or {}).get("cs0")
        v_min_kms = float(cs0) * v_kms if cs0 is not None else DEFAULT_CS0_KMS

    c, vc, d = f.c, f.vc, f.d
    dv = vel - vc
    R, z = np.hypot(d[:, 0], d[:, 1]), d[:, 2]

    # outflow: away from the midplane along the axis, each side
    vz_out = dv[:, 2] * np.sign(z)
    base = (R < r_cyl_au * au) & (np.abs(z) > z_min_au * au) & (vz_out > v_min_kms / v_kms)
    up = _outflow(base & (z > 0.0), vz_out, m, m_msun, v_kms)
    down = _outflow(base & (z < 0.0), vz_out, m, m_msun, v_kms)

    # tower
    BR, Bphi, Bz = cylindrical_field(d, B)
    Bpol = np.hypot(BR, Bz)
    tower = (R < tower_r_au * au) & (np.abs(z) > tower_z_au[0] * au) & (np.abs(z) < tower_z_au[1] * au)
    tw = tower & (R > 0.0) & ((np.abs(Bphi) > 0.0) | (Bpol > 0.0))    # a direction and a field
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(Bpol[tw] > 0.0, np.abs(Bphi[tw]) / np.where(Bpol[tw] > 0.0, Bpol[tw], 1.0), np.inf)
        means = np.sum(m[tw] * np.abs(Bphi[tw])) / np.sum(m[tw] * Bpol[tw]) if np.any(tw) else float("nan")
    bphi_bpol = float("nan") if not np.any(tw) else (
        float("inf") if np.isinf(ratio).any() else _mean(ratio, m[tw]))
    J_SI = us.gauss / us.length_cm * AMP_PER_M2_PER_GAUSS_PER_CM      # one code |curl B| in A/m^2
    J_tower = _mean(J[tower], m[tower]) * J_SI

    disc = (np.abs(z) < disc_z_au * au) & (R < disc_r_au * au)

    # B against rho of the central gas
    rho_c_cgs = nominal_density_cgs(snap.cfg)
    rho_u = us.mass_g / us.length_cm ** 3
    rho_cgs = rho * rho_u
    Bmag_uG = np.sqrt(np.sum(B * B, axis=1)) * us.gauss * 1e6
    dense = rho_cgs > dense_factor * rho_c_cgs
    rb, Bb, nb = [], [], []
    if np.any(dense):
        lo, hi = math.log10(dense_factor * rho_c_cgs), math.log10(rho_cgs[dense].max())
        edges = np.logspace(lo, hi if hi > lo else lo + 1e-6, int(n_bins) + 1)
        k = np.clip(np.searchsorted(edges, rho_cgs[dense], side="right") - 1, 0, int(n_bins) - 1)
        for i in range(int(n_bins)):
            sel = k == i
            if np.any(sel):
                rb.append(math.sqrt(edges[i] * edges[i + 1]))
                Bb.append(float(np.median(Bmag_uG[dense][sel])))
                nb.append(int(sel.sum()))

    Lz = float(np.sum(m * (d[:, 0] * vel[:, 1] - d[:, 1] * vel[:, 0])))
    t_ff_s = free_fall_time_cgs(rho_c_cgs)
    t_s = snap.time * us.time_s
    centre_au = (c - 0.5 * np.asarray(snap.box, dtype=np.float64)) / au
    return CloudDiagnostics(
        time_yr=t_s / YR_S, t_ff_yr=t_ff_s / YR_S, t_over_tff=t_s / t_ff_s, rho_c_cgs=rho_c_cgs,
        rho_max_cgs=float(rho.max()) * rho_u, centre_au=tuple(float(x) for x in centre_au),
        frame_velocity_kms=tuple(float(x) for x in vc * v_kms), outflow_up=up, outflow_down=down,
        tower_bphi_over_bpol=bphi_bpol, tower_bphi_over_bpol_of_means=float(means),
        tower_J_A_m2=J_tower, tower_n=int(tower.sum()),
        eps_divB_disc=_mean(eps[disc]), eps_divB_jet=_mean(eps[tower]), disc_n=int(disc.sum()),
        Lz_code=Lz, Lz_cgs=Lz * us.factor(U.ANGULAR_MOMENTUM),
        B_rho_rho_cgs=np.array(rb), B_rho_B_uG=np.array(Bb), B_rho_n=np.array(nb, dtype=np.int64),
        thresholds=dict(n_dense=int(n_dense), v_min_kms=float(v_min_kms), r_cyl_au=r_cyl_au,
                        z_min_au=z_min_au, tower_r_au=tower_r_au, tower_z_au=tuple(tower_z_au),
                        disc_z_au=disc_z_au, disc_r_au=disc_r_au, dense_factor=dense_factor,
                        n_bins=int(n_bins)))


def info_lines(path: str) -> list[str]:
    """`gdsph info`'s block for a cloud run's snapshot ([] for any other file)."""
    from ..io.snapshot import read_snapshot
    snap = read_snapshot(path)
    return diagnose(snap, path=path).lines() if is_cloud(snap) else []
