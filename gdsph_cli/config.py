"""Run configuration: a parameter file -> a validated, fully resolved ``Config``; ``--set``
overrides; the resolved dump (used_params.yaml). The public interface of docs/design.md.

The work is split by job:
  schema.py      the sections (dataclasses; each field's allowed values next to it)
  validation.py  the one checking system, shared with the IC generators' Params
  yaml_io.py     YAML text <-> plain dicts
  config.py      (here) building a Config from a dict: unknown keys, checks across keys, the
                 ic section resolved against its generator's Params, overrides, the dump.
Errors are ``InputError`` with one line ``<source>: <dotted.key>: <what is expected>``,
where ``<source>`` is the YAML file or ``--set`` for a command-line override.

The generators are looked up in gdsph_cli.ics (its registry, ``ics.GENERATORS``); ics imports
neither this module nor anything that imports it (tests/config/test_layering.py).
"""
from __future__ import annotations

import dataclasses
import difflib
import math
import os
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

from . import ics
from .errors import InputError
from .schema import (IC_BASE_KEYS, KERNELS, RULES, SECTIONS, Config, DiffusionConfig,  # noqa: F401
                     EOSConfig, GravityConfig, ICConfig, MHDConfig, OutputConfig, ParallelConfig,
                     SPHConfig,
                     TimeConfig, UnitsConfig, ViscosityConfig)
from .validation import (AT_LEAST_1, NONNEG, POSITIVE, Bad, Choice, Range,  # noqa: F401
                         check_fields, check_value, coerce, describe_type, field_default,
                         field_types, is_optional, rule_of, show, suggest, yaml_safe)
from .yaml_io import _Dumper, _Loader, parse_yaml_value, read_yaml, write_yaml  # noqa: F401

_is_optional = is_optional          # the names the tests and config_doc have used
_show = show
_yaml_safe = yaml_safe

# ---------------------------------------------------------------------------
# building a Config from a plain dict
# ---------------------------------------------------------------------------


@dataclass
class _Ctx:
    """Where values came from, so an error names the file or ``--set``."""
    source: str
    overridden: Mapping[str, str] = field(default_factory=dict)  # dotted key -> label
    base_dir: str = "."
    check_files: bool = True

    def source_of(self, key: str) -> str:
        for k, label in self.overridden.items():
            if key == k or key.startswith(k + ".") or k.startswith(key + "."):
                return label
        return self.source

    def error(self, key: str, what: str, blame: Sequence[str] = ()) -> InputError:
        """One-line error on ``key``; ``blame``: the keys whose source is named (default key)."""
        sources = [self.source_of(k) for k in (blame or [key])]
        src = next((s for s in sources if s != self.source), self.source)
        return InputError(f"{src}: {key}: {what}")


def _unknown_key(ctx: _Ctx, prefix: str, key, allowed) -> InputError:
    dotted = f"{prefix}.{key}" if prefix else str(key)
    close = difflib.get_close_matches(str(key), [str(a) for a in allowed], n=1, cutoff=0.6)
    hint = ""
    if close:
        hint = f"; did you mean '{prefix}.{close[0]}'?" if prefix else f"; did you mean '{close[0]}'?"
    return ctx.error(dotted, f"unknown key{hint} (expected one of: {', '.join(map(str, allowed))})")


def _check_value(ctx: _Ctx, key: str, value, tp, rule=None):
    try:
        return check_value(value, tp, rule)
    except Bad as e:
        raise ctx.error(key, str(e)) from None


def _section_dict(ctx: _Ctx, name: str, raw) -> dict:
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise ctx.error(name, f"expected a mapping of {name} settings, got {show(raw)}")
    return raw


def _build_section(ctx: _Ctx, name: str, cls, raw: dict):
    tps = field_types(cls)
    rules = {f.name: rule_of(f) for f in dataclasses.fields(cls)}
    kwargs = {}
    for key, value in raw.items():
        if key not in tps:
            raise _unknown_key(ctx, name, key, list(tps))
        kwargs[key] = _check_value(ctx, f"{name}.{key}", value, tps[key], rules[key])
    return cls(**kwargs)


def _lookup_generator(ctx: _Ctx, name: str):
    """The registered IC generator ``name`` (ics.GENERATORS, read when called: tests swap it)."""
    registry = getattr(ics, "GENERATORS", {}) or {}
    if name in registry:
        return registry[name]
    get = getattr(ics, "get_generator", None)
    if get is not None:
        try:
            return get(name)
        except InputError:
            pass
    known = sorted(registry)
    hint = suggest(name, known)
    listing = f" (known: {', '.join(known)})" if known else " (no IC generators are registered)"
    raise ctx.error("ic.generator", f"unknown IC generator {name!r}{hint}{listing}")


def generator_fields(gen) -> tuple[list[str], dict[str, Any], dict[str, Any]]:
    """Names, annotations and defaults of a generator's ``Params`` dataclass."""
    tps = field_types(gen.Params)
    defaults = {f.name: field_default(f) for f in dataclasses.fields(gen.Params)}
    return list(tps), tps, defaults


_IC_BASE_RULES = {f.name: rule_of(f) for f in dataclasses.fields(ICConfig)}


def _build_ic(ctx: _Ctx, raw: dict, eos: EOSConfig, eos_gamma_given: bool,
              sph: SPHConfig | None = None) -> ICConfig:
    """The ic section. A generator gamma not given in YAML follows eos.gamma (design.md);
    likewise a generator ``neighbours`` (initial h guess) follows sph.neighbours."""
    tps = field_types(ICConfig)
    base = {k: _check_value(ctx, f"ic.{k}", raw[k], tps[k], _IC_BASE_RULES[k])
            for k in IC_BASE_KEYS if k in raw}
    extra = {k: v for k, v in raw.items() if k not in IC_BASE_KEYS}
    generator, path = base.get("generator"), base.get("file")
    if (generator is None) == (path is None):
        got = "both" if generator is not None else "neither"
        raise ctx.error("ic", f"expected exactly one of ic.generator or ic.file, got {got}",
                        blame=("ic.generator", "ic.file"))
    if path is not None:
        for k in extra:
            if k != "options":
                raise _unknown_key(ctx, "ic", k, list(IC_BASE_KEYS))
        if raw.get("options"):
            raise ctx.error("ic.options", "generator parameters are not used with ic.file")
        if base.get("nx") is not None:
            raise ctx.error("ic.nx", "only used with ic.generator, not with ic.file")
        if not os.path.isabs(path):
            path = os.path.normpath(os.path.join(ctx.base_dir, path))
        if ctx.check_files and not os.path.isfile(path):
            raise ctx.error("ic.file", f"expected an existing IC file, {path!r} not found")
        return ICConfig(file=path, seed=base.get("seed", 0))

    # generator-specific keys: flat in ic:, or (as written by old dumps) under ic.options
    opts_raw = extra.pop("options", None) or {}
    if not isinstance(opts_raw, dict):
        raise ctx.error("ic.options", f"expected a mapping, got {show(opts_raw)}")
    extra = {**opts_raw, **extra}
    gen = _lookup_generator(ctx, generator)
    names, tps, defaults = generator_fields(gen)
    for shared in ("nx", "seed"):       # fixed ic keys that the generator may also take
        if shared in base and shared in names:
            extra.setdefault(shared, base[shared])
    if base.get("nx") is not None and "nx" not in names:
        raise ctx.error("ic.nx", f"generator {generator!r} has no nx parameter "
                                 f"(its parameters: {', '.join(names) or 'none'})")
    options = {}
    for key, value in extra.items():
        if key not in names:
            raise _unknown_key(ctx, "ic", key, list(IC_BASE_KEYS) + [n for n in names if n not in IC_BASE_KEYS])
        options[key] = _check_value(ctx, f"ic.{key}", value, tps[key], _IC_BASE_RULES.get(key))
    if "gamma" in names:                # the IC's gamma follows the EOS unless set (design.md)
        if "gamma" not in options:
            options["gamma"] = eos.gamma
        elif eos_gamma_given and not _same(options["gamma"], eos.gamma):
            raise ctx.error("ic.gamma", f"expected the same value as eos.gamma ({eos.gamma!r}) "
                                        f"or omitted, got {show(options['gamma'])}")
    if "neighbours" in names and "neighbours" not in options and sph is not None:
        options["neighbours"] = sph.neighbours
    for key in names:
        if key not in options:
            if defaults[key] is dataclasses.MISSING:
                raise ctx.error(f"ic.{key}", f"required by generator {generator!r}: "
                                             f"expected {describe_type(tps[key])}")
            try:                        # normalise like a value read back from YAML
                options[key] = coerce(defaults[key], tps[key])
            except Bad:
                options[key] = yaml_safe(defaults[key])
    options = {k: options[k] for k in names}
    # the generator's own rules (ranges, resolution bounds), on the resolved set
    check_fields(gen.Params(**options), lambda key, what: ctx.error(f"ic.{key}", what))
    nx = options["nx"] if "nx" in names else base.get("nx")
    seed = options["seed"] if "seed" in names else base.get("seed", 0)
    return ICConfig(generator=generator, nx=nx, seed=seed, options=options)


def _same(a, b) -> bool:
    try:
        return a == b or math.isclose(float(a), float(b), rel_tol=1e-12)
    except (TypeError, ValueError):
        return False


def _check_eos(ctx: _Ctx, eos: EOSConfig, gamma_key: str = "eos.gamma") -> None:
    if eos.type == "adiabatic" and not eos.gamma > 1.0:
        raise ctx.error(gamma_key, f"expected a number > 1 for an adiabatic EOS, got {eos.gamma!r}")
    if eos.type in ("isothermal", "barotropic") and eos.cs0 is None:
        raise ctx.error("eos.cs0", f"required (a number > 0) when eos.type is {eos.type}")
    if eos.type == "barotropic" and eos.rho0 is None:
        raise ctx.error("eos.rho0", "required (a number > 0) when eos.type is barotropic")


def _scene_units(ctx: _Ctx, raws: dict) -> dict:
    """The units section: as written; else the code units of the scene's generator
    (``Generator.units``, e.g. the cloud's R_c, M_c, G = 1) or of the IC file (its ``/Units``).
    Units that contradict the generator's or the file's are refused: the particle values would
    be read in the wrong units."""
    given = raws["units"]
    ic = raws["ic"]
    own, whose = None, ""
    name = ic.get("generator")
    if isinstance(name, str) and ic.get("file") is None:
        gen = (getattr(ics, "GENERATORS", {}) or {}).get(name)
        own = getattr(gen, "units", None)
        whose = f"generator {name!r}"
    elif isinstance(ic.get("file"), str) and ctx.check_files:
        path = ic["file"]
        if not os.path.isabs(path):
            path = os.path.normpath(os.path.join(ctx.base_dir, path))
        own = _file_units(path)
        whose = f"IC file {path!r}"
    if not own:
        return given
    if not given:
        return dict(own)
    for k, v in own.items():
        g = given.get(k, 1.0)
        if not (isinstance(g, (int, float)) and _same(g, v)):
            raise ctx.error(f"units.{k}", f"expected {v:.10g} (the code units of the {whose}) "
                                          f"or no units section, got {show(g)}")
    return given


def _file_units(path: str) -> dict | None:
    """length_cm, mass_g, time_s of an IC file's or snapshot's /Units (None: none or unreadable;
    reading the file proper reports what is wrong with it)."""
    try:
        import h5py
        with h5py.File(path, "r") as f:
            if "Units" not in f:
                return None
            a = f["Units"].attrs
            return {"length_cm": float(a["UnitLength_in_cm"]), "mass_g": float(a["UnitMass_in_g"]),
                    "time_s": float(a["UnitTime_in_s"])}
    except (OSError, KeyError, ValueError):
        return None


def _quantities_in_code_units(ctx: _Ctx, raws: dict, units: UnitsConfig) -> dict:
    """Values written with a unit ('0.2 km/s', schema.KEY_UNITS) -> numbers in code units."""
    from . import units as U
    from .schema import KEY_UNITS
    system = U.UnitSystem(units.length_cm, units.mass_g, units.time_s)
    out = {k: dict(v) for k, v in raws.items()}
    for key, dims in KEY_UNITS.items():
        sec, _, name = key.partition(".")
        value = out.get(sec, {}).get(name)
        if not isinstance(value, str) or isinstance(dims, str):
            continue
        want = f"a number in code units or a quantity in {U.describe_dims(dims)} or alike, such as " \
               f"'{_EXAMPLE.get(tuple(dims), '1 ' + U.describe_dims(dims))}'"
        try:
            cgs, got = U.parse_quantity(value)
        except ValueError as e:
            raise ctx.error(key, f"expected {want}: {e}") from None
        if tuple(got) != tuple(dims):
            raise ctx.error(key, f"expected {want}, got {value!r} ({U.describe_dims(got)})")
        out[sec][name] = U.code_value(cgs, dims, system)
    return out


_EXAMPLE = {(1, 0, -1, 0): "0.2 km/s", (-3, 1, 0, 0): "1e-14 g/cm^3", (0, 0, 1, 0): "4.7e5 yr",
            (1, 0, 0, 0): "100 AU"}


def _build(d, ctx: _Ctx) -> Config:
    if d is None:
        d = {}
    if not isinstance(d, dict):
        raise InputError(f"{ctx.source}: (top level): expected a mapping of sections "
                         f"({', '.join(SECTIONS)}), got {show(d)}")
    for name in d:
        if name not in SECTIONS:
            raise _unknown_key(ctx, "", name, list(SECTIONS))
    raws = {name: _section_dict(ctx, name, d.get(name)) for name in SECTIONS}
    raws["units"] = _scene_units(ctx, raws)
    units = _build_section(ctx, "units", UnitsConfig, raws["units"])
    raws = _quantities_in_code_units(ctx, raws, units)
    built = {name: _build_section(ctx, name, cls, raws[name])
             for name, cls in SECTIONS.items() if name not in ("ic", "units")}
    built["units"] = units
    _check_eos(ctx, built["eos"])
    v = built["viscosity"]
    if v.alpha_min > v.alpha_max:
        raise ctx.error("viscosity.alpha_min", f"expected <= viscosity.alpha_max ({v.alpha_max:g}), "
                                               f"got {v.alpha_min:g}")
    g = built["gravity"]
    if g.enabled and g.softening == "fixed" and g.epsilon is None:
        raise ctx.error("gravity.epsilon", "required (a length > 0) when gravity.softening is fixed")
    if not built["output"].dir:
        raise ctx.error("output.dir", "expected a non-empty directory name")
    from .io.fields import check_spec
    why = check_spec(built["output"].fields)
    if why:
        raise ctx.error("output.fields", f"expected {why}")
    eos_gamma_given = "gamma" in raws["eos"]
    ic = _build_ic(ctx, raws["ic"], built["eos"], eos_gamma_given, built["sph"])
    if "gamma" in ic.options and "gamma" in raws["ic"] and not eos_gamma_given:
        # only ic.gamma given: the EOS follows it, so the IC and the run agree
        built["eos"] = dataclasses.replace(built["eos"], gamma=float(ic.options["gamma"]))
        _check_eos(ctx, built["eos"], "ic.gamma")
    built["ic"] = ic
    return Config(**built)


# ---------------------------------------------------------------------------
# public interface (docs/design.md)
# ---------------------------------------------------------------------------


def config_from_dict(d: dict, source: str, *, base_dir: str | None = None,
                     check_files: bool = True,
                     overridden: Mapping[str, str] | None = None) -> Config:
    """Validate a plain dict (as read from YAML) into a Config; errors name ``source``.

    ``base_dir``: relative ``ic.file`` paths are resolved against it (default: the working
    directory, as for every relative path of a parameter file, --set and -o; README).
    ``check_files=False`` skips the IC-file existence check (restart from a checkpoint).
    ``overridden``: dotted keys set on the command line -> the label errors should name.
    """
    if base_dir is None:
        base_dir = os.getcwd()
    ctx = _Ctx(source, dict(overridden or {}), base_dir, check_files)
    return _build(d, ctx)


def parse_override(text: str, source: str = "--set") -> tuple[str, Any]:
    """'a.b=value' -> ('a.b', parsed value)."""
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key or any(not part for part in key.split(".")):
        raise InputError(f"{source}: {text!r}: expected dotted.key=value (e.g. sph.kernel=cubic)")
    return key, parse_yaml_value(value, source)


def apply_overrides(d: dict, overrides: Sequence[str], source: str) -> dict:
    """A copy of ``d`` with each 'a.b=value' set (value parsed as YAML).

    ``ic.file=F`` replaces a generator: ic.generator and its options are dropped (ic.seed is
    kept); ``ic.generator=NAME`` likewise drops an ic.file.

    Unknown keys and bad values of overridden keys raise InputError naming ``source``
    (normally '--set'); problems elsewhere are left for config_from_dict to report.
    """
    out = _deepcopy(d if d is not None else {})
    if not isinstance(out, dict) or not overrides:
        return out
    labels: dict[str, str] = {}
    for text in overrides:
        key, value = parse_override(text, source)
        if key == "ic.file" and isinstance(value, str) and not os.path.isabs(value):
            value = os.path.abspath(value)      # command-line paths are relative to the cwd
        node = out
        parts = key.split(".")
        for i, part in enumerate(parts[:-1]):
            nxt = node.get(part)
            if nxt is None:
                nxt = node[part] = {}
            if not isinstance(nxt, dict):
                raise InputError(f"{source}: {key}: {'.'.join(parts[:i + 1])} is not a mapping")
            node = nxt
        node[parts[-1]] = value
        labels[key] = source
        if key == "ic.file" and value is not None:
            # an IC file replaces the scene's generator and all of its options (seed stays)
            out["ic"] = {k: v for k, v in out["ic"].items() if k in ("file", "seed")}
        elif key == "ic.generator" and value is not None:
            out["ic"].pop("file", None)         # ... and a generator replaces an IC file
    # check the overridden keys now, so errors name the command line, not the file
    try:
        _build(out, _Ctx("<params>", labels, os.getcwd(), check_files=True))
    except InputError as e:
        if str(e).startswith(f"{source}: "):
            raise
    return out


def load_config(path: str, overrides: Sequence[str] = ()) -> Config:
    """Read a parameter file, apply ``--set`` overrides, validate. Raises InputError.

    Relative paths in the file (ic.file, output.dir) are relative to the working directory,
    like those of --set and -o, not to the file's own directory.
    """
    raw = read_yaml(path)
    if raw is not None and not isinstance(raw, dict):
        raise InputError(f"{path}: (top level): expected a mapping of sections "
                         f"({', '.join(SECTIONS)}), got {show(raw)}")
    d = apply_overrides(raw or {}, overrides, "--set")
    labels = {parse_override(o)[0]: "--set" for o in overrides}
    return config_from_dict(d, path, overridden=labels)


def scene_dict(path) -> dict:
    """A parameter file as an editable dict with every section present (a scene file holds only
    what it changes from the defaults, so most sections are absent or short); config_from_dict
    of it gives the same Config as load_config(path)."""
    raw = read_yaml(str(path))
    if raw is not None and not isinstance(raw, dict):
        raise InputError(f"{path}: (top level): expected a mapping of sections "
                         f"({', '.join(SECTIONS)}), got {show(raw)}")
    d = _deepcopy(raw or {})
    for name in SECTIONS:
        if d.get(name) is None:
            d[name] = {}
    return d


def config_to_dict(cfg: Config) -> dict:
    """Fully resolved, YAML-safe dict; config_from_dict of it gives back ``cfg``."""
    out: dict[str, dict] = {}
    for name in SECTIONS:
        sec = getattr(cfg, name)
        if name == "ic":
            ic = {k: getattr(sec, k) for k in IC_BASE_KEYS}
            ic.update({k: v for k, v in sec.options.items() if k not in IC_BASE_KEYS})
            out[name] = yaml_safe(ic)
        else:
            out[name] = yaml_safe(dataclasses.asdict(sec))
    return out


def dump_config(cfg: Config, path: str) -> None:
    """Write the resolved configuration (used_params.yaml) atomically: every key, defaults too."""
    write_yaml(path, config_to_dict(cfg), "# gdsph: fully resolved parameters of this run; "
                                          "`gdsph run` on this file reproduces it\n")


def features(cfg: Config) -> frozenset[str]:
    """Feature names used by particles.FIELDS (design.md "Features"); the scheme decides them
    (scheme.features_of, Scheme.features)."""
    from .scheme import features_of
    return features_of(cfg)


def ic_generator(cfg: Config):
    """The registered generator named by ``cfg.ic.generator`` (None for an IC file)."""
    if cfg.ic.generator is None:
        return None
    return _lookup_generator(_Ctx("<config>"), cfg.ic.generator)


def ic_params(cfg: Config):
    """The generator's Params instance for ``cfg.ic`` (None for an IC file)."""
    gen = ic_generator(cfg)
    return None if gen is None else gen.Params(**cfg.ic.options)


def _deepcopy(v):
    if isinstance(v, dict):
        return {k: _deepcopy(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_deepcopy(x) for x in v]
    return v
