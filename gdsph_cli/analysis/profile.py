"""`gdsph profile SNAPSHOT --exact SCENE`: a snapshot's 1D profile against its reference solution.

Scenes and references (the functions the validation scripts use, scripts/validate/):
* ``sod``: the exact Riemann solution of the periodic two-interface tube
  (riemann.sod_periodic_profile), states and gamma from the snapshot's stored configuration;
  profile along x over the whole box.
* ``brio-wu``: the Athena++ grid solution shipped in gdsph_cli/data/refs
  (shocktube_mhd.reference_path), shifted to the interface at x = Lx / 2 and rescaled
  self-similarly to the snapshot's time; compared only in the wave region of that interface
  (shocktube_mhd.wave_window), as the validation does. The reference is for the standard states
  and gamma = 2, so a snapshot with other states is refused.
* ``sedov``: the Sedov-Taylor solution (sedov.profiles) with E, rho0 and gamma of the stored
  configuration, along r from the box centre, within the inscribed sphere r < min(box) / 2.

L1 = particle mean |q - q_exact| (analysis.errors.l1_error; Price 2012, sect. 5), in code units.
A snapshot that is not of the scene (its stored ic.generator), or a time at which the reference
does not hold, is an InputError.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import units as U
from ..errors import InputError
from .errors import l1_error

SCENES = ("sod", "brio-wu", "sedov")
QUANTITIES: dict[str, tuple[str, ...]] = {
    "sod": ("rho", "vx", "P", "u"),
    "brio-wu": ("rho", "vx", "vy", "By", "P", "u"),
    "sedov": ("rho", "vr", "P"),
}
DEFAULT_QUANTITIES: dict[str, tuple[str, ...]] = {
    "sod": ("rho", "vx", "P"),
    "brio-wu": ("rho", "vx", "vy", "By", "P"),
    "sedov": ("rho", "vr", "P"),
}
REFERENCES = {"sod": "the exact Riemann solution",
              "brio-wu": "the Athena++ solution (gdsph_cli/data/refs)",
              "sedov": "the Sedov-Taylor solution"}
DIMS = {"rho": U.DENSITY, "vx": U.VELOCITY, "vy": U.VELOCITY, "vr": U.VELOCITY, "P": U.PRESSURE,
        "u": U.SPECIFIC_ENERGY, "By": U.MAGNETIC}
LABELS = {"rho": "rho", "vx": "v_x", "vy": "v_y", "vr": "v_r", "P": "P", "u": "u", "By": "B_y"}


@dataclass
class Comparison:
    """Particles and reference of one snapshot; every array in code units."""
    scene: str
    time: float
    coord: str                              # "x" or "r"
    q: np.ndarray                           # (N,) particle coordinate
    particles: dict[str, np.ndarray]        # quantity -> (N,) particle values
    exact: dict[str, np.ndarray]            # quantity -> (N,) reference at the particles
    selected: np.ndarray                    # (N,) bool: the particles the L1 is taken over
    curve_q: np.ndarray                     # fine grid of the coordinate for the reference curve
    curve: dict[str, np.ndarray]            # quantity -> reference on curve_q
    l1: dict[str, float]
    bin_width: float
    where: str                              # the region compared, in words
    notes: list[str] = field(default_factory=list)
    window: tuple[float, float] | None = None


def parse_quantities(text: str | None, scene: str, source: str = "--quantity") -> tuple[str, ...]:
    """'rho,vx' -> ('rho', 'vx'); InputError naming the unknown ones and the valid names."""
    if text is None:
        return DEFAULT_QUANTITIES[scene]
    names = tuple(t.strip() for t in text.split(",") if t.strip())
    valid = QUANTITIES[scene]
    bad = [n for n in names if n not in valid]
    if bad or not names:
        what = f"unknown {', '.join(map(repr, bad))}" if bad else "no quantity"
        raise InputError(f"{source} {text!r}: {what} for --exact {scene}; expected a comma-separated "
                         f"list of {', '.join(valid)}")
    return names


def _scene_config(snap, scene: str, path: str) -> tuple[dict, dict]:
    cfg = snap.cfg or {}
    if not cfg:
        raise InputError(f"{path}: no stored configuration, so not recognisable as a {scene} "
                         f"snapshot; --exact {scene} needs a snapshot of a run of params/{scene}.yaml")
    ic = cfg.get("ic") or {}
    gen = ic.get("generator")
    if gen != scene:
        what = f"ic.generator {gen!r}" if gen is not None else f"ic.file {ic.get('file')!r}"
        raise InputError(f"{path}: not a {scene} snapshot (its stored configuration has {what}); "
                         f"--exact {scene} needs a snapshot of a run of params/{scene}.yaml")
    return ic, cfg.get("eos") or {}


def _gamma(eos: dict, path: str) -> float:
    if eos.get("type", "adiabatic") != "adiabatic":
        raise InputError(f"{path}: eos.type {eos.get('type')!r}; the reference solutions are for an "
                         "adiabatic ideal gas")
    return float(eos.get("gamma", 5.0 / 3.0))


def _pressure(a: dict, gamma: float) -> np.ndarray:
    return np.asarray(a["P"] if "P" in a else (gamma - 1.0) * a["rho"] * a["u"], dtype=float)


def _need(a: dict, names, path: str) -> None:
    from ..io.snapshot import NAME_MAP
    missing = [n for n in names if n not in a]
    if missing:
        raise InputError(f"{path}: missing dataset(s) {', '.join(NAME_MAP.get(n, n) for n in missing)}, "
                         "needed for the profile")


def compare(snap, scene: str, quantities=None, path: str = "snapshot") -> Comparison:
    """Particles of ``snap`` (SnapshotData) against the reference of ``scene``."""
    if scene not in SCENES:
        raise InputError(f"--exact {scene!r}: expected one of {', '.join(SCENES)}")
    quantities = tuple(quantities or DEFAULT_QUANTITIES[scene])
    ic, eos = _scene_config(snap, scene, path)
    gamma = _gamma(eos, path)
    a = snap.arrays
    _need(a, ("pos", "vel", "rho"), path)
    if scene == "sod":
        return _sod(snap, ic, gamma, quantities, path)
    if scene == "brio-wu":
        _need(a, ("B",), path)
        return _brio_wu(snap, ic, gamma, quantities, path)
    return _sedov(snap, ic, gamma, quantities, path)


def _finish(scene, snap, coord, q, parts, exact, sel, curve_q, curve, quantities, where,
            bin_width, notes=(), window=None) -> Comparison:
    l1 = {k: l1_error(q[sel], parts[k][sel], exact[k][sel]) for k in quantities}
    return Comparison(scene, float(snap.time), coord, q, {k: parts[k] for k in quantities},
                      {k: exact[k] for k in quantities}, sel, curve_q,
                      {k: curve[k] for k in quantities}, l1, float(bin_width), where, list(notes),
                      window)


def _bin_width(snap, sel=None) -> float:
    """Half the median smoothing length: bins that resolve what the particles resolve."""
    h = np.asarray(snap.arrays["h"], dtype=float)
    return 0.5 * float(np.median(h if sel is None else h[sel]))


def _sod(snap, ic, gamma, quantities, path) -> Comparison:
    from . import riemann
    from .shocktube import sod_states
    left, right = sod_states(ic)
    L = float(snap.box[0])
    a = snap.arrays
    x = np.mod(np.asarray(a["pos"][:, 0], dtype=float), L)
    try:
        rho_e, v_e, P_e = riemann.sod_periodic_profile(x, snap.time, L, gamma, left, right)
        xx = np.linspace(0.0, L, 4001)
        curve_rho, curve_v, curve_P = riemann.sod_periodic_profile(xx, snap.time, L, gamma, left, right)
    except ValueError as e:
        raise InputError(f"{path}: t = {snap.time:g}: {e}; the exact solution holds only until then") from None
    parts = {"rho": np.asarray(a["rho"], dtype=float), "vx": np.asarray(a["vel"][:, 0], dtype=float),
             "P": _pressure(a, gamma)}
    parts["u"] = np.asarray(a["u"], dtype=float) if "u" in a else parts["P"] / ((gamma - 1.0) * parts["rho"])
    exact = {"rho": rho_e, "vx": v_e, "P": P_e, "u": P_e / ((gamma - 1.0) * rho_e)}
    curve = {"rho": curve_rho, "vx": curve_v, "P": curve_P, "u": curve_P / ((gamma - 1.0) * curve_rho)}
    sel = np.ones(len(x), dtype=bool)
    return _finish("sod", snap, "x", x, parts, exact, sel, xx, curve, quantities,
                   f"all {len(x)} particles", _bin_width(snap))


# the states and gamma of the packaged Brio-Wu reference (gdsph_cli/data/refs/README)
_BRIO_WU_REFERENCE = {"rho_left": 1.0, "P_left": 1.0, "P_right": 0.1, "Bx": 0.75, "By_left": 1.0,
                      "By_right": -1.0}


def _brio_wu(snap, ic, gamma, quantities, path) -> Comparison:
    from .shocktube_mhd import (brio_wu_states, particle_quantities, read_reference,
                                reference_at, reference_path, wave_window)
    differ = [f"{k} {ic.get(k)!r}" for k, v in _BRIO_WU_REFERENCE.items()
              if k in ic and not np.isclose(float(ic[k]), v, rtol=1e-12)]
    if gamma != 2.0:
        differ.insert(0, f"gamma {gamma:g}")
    if differ:
        raise InputError(f"{path}: {', '.join(differ)}; the packaged Brio-Wu reference is for the "
                         "standard states (rho 1 / 0.125, P 1 / 0.1, Bx 0.75, By 1 / -1, gamma 2)")
    if not snap.time > 0.0:
        raise InputError(f"{path}: t = {snap.time:g}; the Brio-Wu reference needs t > 0")
    left, right = brio_wu_states(ic)
    L = float(snap.box[0])
    xi = 0.5 * L                           # the scene's interface (the other one at x = 0 == L)
    win = wave_window(snap.time, xi, L, gamma, left, right)
    if not win.clean:
        raise InputError(f"{path}: t = {snap.time:g}: the waves of the two interfaces overlap "
                         f"(wave region [{win.lo:.3g}, {win.hi:.3g}]); the reference holds only before")
    ref = read_reference(reference_path())
    p = particle_quantities(snap, gamma)
    x = np.asarray(p["x"], dtype=float)
    sel = (x >= win.lo) & (x <= win.hi)
    if not sel.any():
        raise InputError(f"{path}: no particle in the wave region [{win.lo:.3g}, {win.hi:.3g}]")
    exact = {k: reference_at(ref, x, k, xi, snap.time) for k in QUANTITIES["brio-wu"]}
    xx = np.linspace(max(win.lo - 0.25 * (win.hi - win.lo), 0.0),
                     min(win.hi + 0.25 * (win.hi - win.lo), L), 2001)
    curve = {k: reference_at(ref, xx, k, xi, snap.time) for k in QUANTITIES["brio-wu"]}
    return _finish("brio-wu", snap, "x", x, p, exact, sel, xx, curve, quantities,
                   f"the {int(sel.sum())} particles in the wave region x in [{win.lo:.4g}, {win.hi:.4g}]",
                   _bin_width(snap, sel), window=(win.lo, win.hi))


def _sedov(snap, ic, gamma, quantities, path) -> Comparison:
    from .sedov import measure_shock_radius, profiles, radial, shock_radius
    if not snap.time > 0.0:
        raise InputError(f"{path}: t = {snap.time:g}; the Sedov-Taylor solution needs t > 0")
    if not 1.0 < gamma < 2.0:
        raise InputError(f"{path}: gamma {gamma:g}; the Sedov-Taylor solution is implemented for "
                         "1 < gamma < 2")
    E, rho0 = float(ic.get("energy", 1.0)), float(ic.get("rho", 1.0))
    centre = 0.5 * np.asarray(snap.box, dtype=float)
    a = snap.arrays
    r, vr = radial(a["pos"], a["vel"], centre)
    r_max = 0.5 * float(np.min(snap.box))
    sel = r < r_max
    ex = profiles(r, E, rho0, snap.time, gamma)
    rr = np.linspace(0.0, r_max, 2001)
    cv = profiles(rr, E, rho0, snap.time, gamma)
    parts = {"rho": np.asarray(a["rho"], dtype=float), "vr": vr, "P": _pressure(a, gamma)}
    exact = {"rho": ex.rho, "vr": ex.v, "P": ex.p}
    curve = {"rho": cv.rho, "vr": cv.v, "P": cv.p}
    R_exact = float(shock_radius(E, rho0, snap.time, gamma))
    R_num, _ = measure_shock_radius(a["pos"], a["rho"], dr=0.01 * r_max / 0.5, r_max=r_max,
                                    centre=centre)
    notes = [f"shock radius {R_num:.4g} (peak of the shell-mean density) against Sedov-Taylor "
             f"{R_exact:.4g} ({100.0 * (R_num / R_exact - 1.0):+.1f} %)"]
    return _finish("sedov", snap, "r", r, parts, exact, sel, rr, curve, quantities,
                   f"the {int(sel.sum())} particles within r < {r_max:.3g} of the centre",
                   0.01 * r_max / 0.5, notes)


# ---------------------------------------------------------------------------
def figure(c: Comparison, path: str, *, units=None, title: str = "", max_points: int = 20000):
    """One panel per quantity: the particles as points, their binned mean, the reference.
    Axes in cgs if ``units`` (gdsph_cli.units.UnitSystem) is physical, else code units."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from .render import _save, _tex
    from .sedov import binned

    units = units if units is not None else U.UnitSystem()
    names = list(c.particles)
    ncol = min(3, len(names))
    nrow = -(-len(names) // ncol)
    fig = Figure(figsize=(3.8 * ncol, 3.1 * nrow), dpi=100)
    FigureCanvasAgg(fig)
    L = units.factor(U.LENGTH)
    # where the reference is drawn: the whole tube (sod), around the wave region (brio-wu),
    # the inscribed sphere (sedov)
    show = (c.q >= c.curve_q[0]) & (c.q <= c.curve_q[-1])
    idx = np.flatnonzero(show)
    if len(idx) > max_points:
        idx = np.sort(np.random.default_rng(0).choice(idx, max_points, replace=False))
    lo_q = float(min(c.curve_q[0], c.q[show].min())) if show.any() else float(c.curve_q[0])
    hi_q = float(max(c.curve_q[-1], c.q[show].max())) if show.any() else float(c.curve_q[-1])
    for k, name in enumerate(names):
        ax = fig.add_subplot(nrow, ncol, k + 1)
        f = units.factor(DIMS[name])
        ax.plot(c.q[idx] * L, c.particles[name][idx] * f, ".", ms=1.5, color="C0", alpha=0.3,
                rasterized=True, label="particles")
        qs = c.q[show]
        centres, mean = binned(qs - lo_q, c.particles[name][show], c.bin_width, hi_q - lo_q)
        ok = np.isfinite(mean)
        ax.plot((centres[ok] + lo_q) * L, mean[ok] * f, "-", color="C1", lw=1.3, label="binned mean")
        ax.plot(c.curve_q * L, c.curve[name] * f, "k-", lw=0.9, label="reference")
        if c.window is not None:
            for xv in c.window:
                ax.axvline(xv * L, color="0.5", lw=0.6, ls=":")
        ax.set_xlabel(units.axis_label(c.coord))
        ax.set_ylabel(_tex(units.label(LABELS[name], DIMS[name])))
        ax.set_title(f"L1({name}) = {c.l1[name]:.4g}", fontsize=9)
    fig.axes[0].legend(fontsize=7, markerscale=4)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    _save(fig, path)
    return fig
