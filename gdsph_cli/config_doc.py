"""The parameter reference (`gdsph params`, docs/parameters.md), generated from the schema.

Walks the configuration dataclasses of schema.py (``SECTIONS``): every key with its type
(``describe_type`` of the annotation), default, allowed values (the rule on the field,
validation.py), unit (``KEY_UNITS``) and meaning. The meaning is ``MEANINGS`` if it has the key,
else the comment after the field in schema.py's source, else the comment lines right above the
field. Then every IC generator's keys (its ``Params`` and their rules, the comments read by
ics.base.param_docs) and the log.csv columns
(gdsph_cli/units.py ``LOG_COLUMNS``). A test regenerates the text and compares it with the
committed docs/parameters.md, so the reference cannot drift from the code: after changing a key,
run ``gdsph params -o docs/parameters.md``.
"""
from __future__ import annotations

import dataclasses
import inspect
import re
import typing

from . import config as C
from . import units as U

# what a key means, where schema.py's own comment is missing or too terse for a newcomer
MEANINGS: dict[str, str] = {
    "ic.generator": "IC generator that builds the initial conditions (`gdsph list`); its own keys "
                    "sit flat in `ic:` (see the generators below). Exactly one of ic.generator, ic.file",
    "ic.file": "initial conditions from this HDF5 file (written by `gdsph ic`, or a snapshot) instead "
               "of a generator; relative to the working directory",
    "ic.nx": "resolution: particles along x (the generator's nx)",
    "ic.seed": "random seed of the generator (glass, noise); also the generator's seed where it has one",
    "sph.formulation": "force formulation: gdsph (geometric density average, phi = 1) or tsph "
                       "(traditional SPH, phi = rho), physics.md 4",
    "sph.kernel": "smoothing kernel, support 2h (physics.md 2)",
    "sph.neighbours": "neighbour number N_neigh; sets h = eta (m/rho)^(1/3) (physics.md 2.4)",
    "sph.fa_correction": "Wadsley f_a correction of the symmetrised kernel gradient, GDSPH only "
                         "(physics.md 3.3)",
    "sph.h_tolerance": "relative change of h at which the h-rho iteration stops (physics.md 3.2)",
    "sph.h_max_iterations": "most Newton-Raphson iterations of the h-rho solve (physics.md 3.2)",
    "sph.leaf_size": "particles per octree leaf (speed only)",
    "gravity.enabled": "self-gravity (physics.md 5.7); off: no potential array and no tree walk",
    "gravity.G": "gravitational constant in code units; null: the physical G (CODATA 2018) in the "
                 "run's units",
    "gravity.theta": "tree opening angle: a node of size b_max (from its centre of mass) at distance d "
                     "is used as a multipole when b_max < theta d (docs/gravity.md)",
    "gravity.multipole": "multipole order of tree nodes: monopole or quadrupole",
    "gravity.softening": "kernel: eps = h with the SPH kernel's own mass profile and the grad-h term "
                         "(Price & Monaghan 2007); fixed: a cubic-spline softening of length epsilon",
    "gravity.epsilon": "fixed softening length (Newtonian beyond 2 epsilon); required with "
                       "softening: fixed",
    "gravity.boundary": "isolated: the particles only; periodic_images: the box and its 26 "
                        "neighbouring replicas summed directly (no Ewald sum)",
    "sph.group_size": "particles sharing one neighbour-candidate list (speed only; neighbours.py)",
    "eos.type": "equation of state: adiabatic P = (gamma - 1) rho u; isothermal P = cs0^2 rho; "
                "barotropic (physics.md 11.1)",
    "eos.gamma": "adiabatic index; a generator's ic.gamma follows it unless set",
    "mhd.enabled": "ideal MHD (physics.md 5); off: no magnetic array exists, no term is computed",
    "mhd.tensile_correction": "tensile-instability correction (Borve et al., with the beta ramp; "
                              "physics.md 5.3)",
    "viscosity.enabled": "artificial viscosity (physics.md 8.1); false: none at all",
    "viscosity.switch": "alpha switch: cullen_dehnen (GASOLINE2, physics.md 8.2) or none "
                        "(constant alpha = viscosity.alpha)",
    "viscosity.alpha": "alpha_0, the coefficient of the linear (signal-speed) AV term (physics.md 8.1)",
    "viscosity.beta": "beta_0, the coefficient of the quadratic AV term (physics.md 8.1)",
    "viscosity.alpha_max": "largest alpha the switch sets (physics.md 8.2)",
    "viscosity.alpha_min": "floor of alpha, and its value at the start (physics.md 8.2)",
    "viscosity.decay_l": "l of the decay time tau = h / (l v_sig) of alpha (physics.md 8.2)",
    "diffusion.thermal": "turbulent-mixing thermal diffusion (physics.md 8.4)",
    "diffusion.C": "coefficient C of the turbulent diffusion (physics.md 8.4)",
    "diffusion.shock": "shock conduction, the paper's eqs. 31-33 (physics.md 8.3); off in every scene",
    "mhd.alpha_B": "coefficient of the artificial resistivity (physics.md 6)",
    "mhd.clean_factor": "f_clean: cleaning wave speed c_h = f_clean v_f (physics.md 7); > 1 also "
                        "shortens the time-step",
    "mhd.sigma_c": "damping constant of the cleaning, tau = h / (sigma_c c_h) (physics.md 7)",
    "time.t_end": "end time of the run",
    "time.max_steps": "stop after this many steps (null: no limit)",
    "time.courant": "Courant factor eta_C (physics.md 9.2)",
    "time.eta_acc": "acceleration time-step factor, dt <= eta_acc sqrt(h / |a|) (physics.md 9.2)",
    "time.eta_diff": "diffusion time-step factor, dt <= 2 eta_diff h^2 / (kappa rho) (physics.md 9.2)",
    "time.diffusion_dt_pairs": "pairs whose kappa sets the diffusion time-step: all (gather and "
                               "scatter, as GASOLINE) or gather (r < 2 h_a only: a scatter-only "
                               "neighbour has h_b > h_a and couples ~(h_a/h_b)^3 as weakly; physics.md 9.2)",
    "time.eta_u": "internal-energy time-step factor: dt <= eta_u u / |du/dt| where u falls (the "
                  "lower of the total and the ideal p dV rate), so a "
                  "step cannot take u (and P) below 0 (adiabatic gas; null: off, as the paper's "
                  "code; physics.md 9.2)",
    "time.dt_max": "largest time-step (null: no cap)",
    "time.block_steps": "hierarchical block time-steps: power-of-two rungs, only the particles of "
                        "the current rung are updated (physics.md 9.3); false: one global step",
    "output.dir": "output directory: snapshots, checkpoints, log.csv, used_params.yaml; relative to "
                  "the working directory (gdsph run -o overrides it)",
    "output.snapshot_dt": "time between snapshots, landed on exactly (null: only at the start and the end)",
    "output.checkpoint_dt": "time between checkpoints, not landed on (null: none by simulation time)",
    "output.checkpoint_wall_minutes": "wall-clock time between checkpoints; a checkpoint is also "
                                      "written whenever the run ends",
    "units.length_cm": "one code length in cm (the snapshots' /Units, read by yt and pynbody)",
    "units.mass_g": "one code mass in g",
    "units.time_s": "one code time in s",
}

# units of keys that have one (code units unless said otherwise); the others are numbers
from .schema import KEY_UNITS  # noqa: E402  (the one table: schema.py, config.py converts by it)

# conditions config.py checks across keys (not rules on one field)
EXTRA_ALLOWED: dict[str, str] = {
    "eos.gamma": "> 1 for an adiabatic EOS",
    "eos.cs0": "required for isothermal and barotropic",
    "eos.rho0": "required for barotropic",
    "viscosity.alpha_min": "<= viscosity.alpha_max",
}

# meanings of common generator keys whose generator gives none
IC_MEANINGS: dict[str, str] = {
    "lattice": "particle lattice: hcp (hexagonal close packed) or cubic",
    "rho": "density", "P": "pressure", "box": "box sides [Lx, Ly, Lz]",
    "velocity": "bulk velocity [vx, vy, vz]", "P_left": "pressure of the left state",
    "P_right": "pressure of the right state", "Bx": "B_x, uniform",
    "By_left": "B_y of the left state", "By_right": "B_y of the right state",
    "seed": "random seed",
}

HIDDEN = {"ic.options"}          # internal: the generator's keys, which sit flat in ic:


def source_comments(cls) -> dict[str, str]:
    """Field name -> the comment after it on its line, else the comment lines right above it."""
    try:
        lines = inspect.getsource(cls).splitlines()
    except (OSError, TypeError):
        return {}
    out: dict[str, str] = {}
    above: list[str] = []
    for line in lines:
        stripped = line.strip()
        if stripped.startswith("#"):
            above.append(stripped.lstrip("#").strip())
            continue
        m = re.match(r"^\s+(\w+)\s*:[^=]*=(.*)$", line)
        if m:
            tail = m.group(2)
            trailing = tail.split("#", 1)[1].strip() if "#" in tail else ""
            text = trailing or " ".join(above)
            if text:
                out[m.group(1)] = text
        above = []
    return out


def unit_text(u) -> str:
    if u is None:
        return ""
    return u if isinstance(u, str) else U.code_unit(u)


def show(v) -> str:
    """A value as YAML would spell it, floats to 10 significant digits."""
    if isinstance(v, tuple):
        v = list(v)
    if v is None:
        return "null"
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float):
        text = f"{v:.10g}"
        return text + ".0" if text.lstrip("-").isdigit() else text
    if isinstance(v, list):
        return "[" + ", ".join(show(x) for x in v) + "]"
    return str(v)


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _allowed(key: str, tp, rule=None) -> str:
    _, inner = C._is_optional(tp)
    if rule is None and typing.get_origin(inner) is typing.Literal:
        rule = C.Choice(typing.get_args(inner))
    text = rule.describe() if rule is not None else ""
    if text and (typing.get_origin(inner) in (tuple, list) or inner in (tuple, list)):
        text = "each " + text                           # a Range applies to every element
    extra = EXTRA_ALLOWED.get(key, "")
    return "; ".join(t for t in (text, extra) if t)


def _type(tp) -> str:
    _, inner = C._is_optional(tp)
    if typing.get_origin(inner) is typing.Literal:         # the values go to "allowed"
        return "a string" + (" or null" if inner is not tp else "")
    return C.describe_type(tp)


def section_rows(name: str, cls) -> list[dict]:
    """One dict (key, type, default, allowed, unit, meaning) per key of section ``name``."""
    hints = typing.get_type_hints(cls)
    comments = source_comments(cls)
    rows = []
    for f in dataclasses.fields(cls):
        key = f"{name}.{f.name}"
        if key in HIDDEN:
            continue
        rows.append({"key": key, "type": _type(hints[f.name]), "default": show(C.field_default(f)),
                     "allowed": _allowed(key, hints[f.name], C.rule_of(f)),
                     "unit": unit_text(KEY_UNITS.get(key)),
                     "meaning": MEANINGS.get(key) or comments.get(f.name, "")})
    return rows


def generator_rows(gen) -> list[dict]:
    from .ics.base import param_docs
    names, tps, defaults = C.generator_fields(gen)
    rules = {f.name: C.rule_of(f) for f in dataclasses.fields(gen.Params)}
    docs = param_docs(gen.Params)
    follows = {"gamma": "follows eos.gamma unless set", "neighbours": "follows sph.neighbours unless set"}
    rows = []
    for k in names:
        d = defaults[k]
        own = docs.get(k) or IC_MEANINGS.get(k, "")
        meaning = "; ".join(x for x in (own, follows.get(k, "")) if x)
        rows.append({"key": f"ic.{k}", "type": _type(tps[k]),
                     "default": "required" if d is dataclasses.MISSING else show(d),
                     "allowed": _allowed(f"ic.{k}", tps[k], rules[k] or C.RULES.get(f"ic.{k}")),
                     "meaning": meaning})
    return rows


def _table(rows: list[dict], columns: list[tuple[str, str]]) -> list[str]:
    out = ["| " + " | ".join(title for _, title in columns) + " |",
           "|" + "|".join("---" for _ in columns) + "|"]
    for r in rows:
        cells = []
        for k, _ in columns:
            v = _cell(r.get(k, ""))
            cells.append(f"`{v}`" if k in ("key", "default", "column") and v else v)
        out.append("| " + " | ".join(cells) + " |")
    return out


def render_markdown() -> str:
    """The whole reference as markdown (docs/parameters.md)."""
    from .ics import GENERATORS
    lines = [
        "# gdsph parameters",
        "",
        "Generated by `gdsph params` from the configuration schema (`gdsph_cli/schema.py`, "
        "`gdsph_cli/config_doc.py`); do not edit by hand: `gdsph params -o docs/parameters.md` "
        "rewrites it and a test checks that it is current.",
        "",
        "A parameter file has the sections below; every key is optional (its default applies) except "
        "that `ic` needs exactly one of `ic.generator` and `ic.file`. Set any key on the command "
        "line with `gdsph run FILE --set section.key=value`; the resolved set of a run is written "
        "to `OUTDIR/used_params.yaml`. Quantities are in code units (section `units` says what "
        "one code unit is in cgs); \"unit\" is empty for pure numbers.",
        "",
    ]
    cols = [("key", "key"), ("type", "type"), ("default", "default"), ("allowed", "allowed"),
            ("unit", "unit"), ("meaning", "meaning")]
    for name, cls in C.SECTIONS.items():
        lines += [f"## {name}", ""]
        lines += _table(section_rows(name, cls), cols)
        lines.append("")
    lines += ["## ic: the generators' keys", "",
              "With `ic.generator: NAME` the generator's own keys sit flat in `ic:` (in code units). "
              "`gdsph ic NAME --help` lists the same, and which scenes set what.", ""]
    gcols = [("key", "key"), ("type", "type"), ("default", "default"), ("allowed", "allowed"),
             ("meaning", "meaning")]
    for gname in sorted(GENERATORS):
        gen = GENERATORS[gname]
        lines += [f"### {gname}", "", f"{getattr(gen, 'summary', '')}.", ""]
        lines += _table(generator_rows(gen), gcols)
        lines.append("")
    lines += ["## log.csv columns", "",
              "One row per step (`OUTDIR/log.csv`, floats as `%.17g`), always in code units "
              "whatever the run's `units`; definitions in docs/physics.md section 10. "
              "`gdsph plot OUTDIR --y COLUMN` plots them.", ""]
    from .io.log import COLUMNS
    rows = [{"column": c, "unit": U.log_unit(c), "meaning": U.LOG_COLUMNS[c][1] if c in U.LOG_COLUMNS else ""}
            for c in COLUMNS]
    lines += _table(rows, [("column", "column"), ("unit", "unit"), ("meaning", "meaning")])
    return "\n".join(lines) + "\n"
