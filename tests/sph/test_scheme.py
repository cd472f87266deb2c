"""The scheme object and the named pass inputs (issue 14, design.md "Scheme", "Pass inputs")."""
import ast
import importlib
import inspect
import pathlib

import numpy as np
import pytest

from gdsph_cli import config as C
from gdsph_cli.particles import FIELD_BY_NAME
from gdsph_cli.scheme import Scheme
from gdsph_cli.sph import bundles

ROOT = pathlib.Path(__file__).resolve().parents[2] / "gdsph_cli"
PASS_MODULES = [f"gdsph_cli.{p.parent.name}.{p.stem}" for d in ("sph", "mhd")
                for p in sorted((ROOT / d).glob("*.py")) if p.stem != "__init__"]


def _cfg(**sections):
    d = {"ic": {"file": "x.h5"}}
    d.update(sections)
    return C.config_from_dict(d, "<test>", check_files=False)


def _jitted(mod):
    for name, obj in vars(mod).items():
        if hasattr(obj, "py_func") and obj.py_func.__module__ == mod.__name__:
            yield name, obj


@pytest.mark.parametrize("modname", PASS_MODULES)
def test_no_pass_takes_more_than_12_parameters(modname):
    mod = importlib.import_module(modname)
    for name, fn in _jitted(mod):
        if fn.targetoptions.get("parallel"):
            n = len(inspect.signature(fn.py_func).parameters)
            assert n <= 12, f"{modname}.{name} takes {n} parameters; put them in a bundle"


@pytest.mark.parametrize("modname", PASS_MODULES)
def test_bundle_fields_are_unpacked_one_per_line(modname):
    """`a, b = bundle.a, bundle.b` before a prange loop lost the loop's array writes (Numba
    0.68.1: pressure_factors left X, iH, gn unwritten); `a = bundle.a` per line is fine."""
    mod = importlib.import_module(modname)
    tree = ast.parse(inspect.getsource(mod))
    for fn in tree.body:
        if not isinstance(fn, ast.FunctionDef):
            continue
        params = {a.arg for a in fn.args.args}
        for st in fn.body:
            if isinstance(st, ast.Assign) and isinstance(st.targets[0], ast.Tuple):
                used = {n.id for n in ast.walk(st.value) if isinstance(n, ast.Name)}
                assert not used & params, (f"{modname}.{fn.name} line {st.lineno}: unpack "
                                           f"bundle fields one per line")


@pytest.mark.parametrize("sections", [
    {},
    {"sph": {"formulation": "tsph"}, "viscosity": {"switch": "none"},
     "diffusion": {"thermal": False, "shock": True}},
    {"mhd": {"enabled": True}},
    {"mhd": {"enabled": True, "cleaning": False, "tensile_correction": False,
             "resistivity": False, "induction": "energy_conserving"},
     "eos": {"type": "isothermal", "cs0": 1.0}},
])
def test_scheme_fields_and_passes(sections):
    cfg = _cfg(**sections)
    sch = Scheme.from_config(cfg)
    assert sch.features == C.features(cfg)
    assert set(sch.field_names) == {f.name for f in sch.fields}
    assert sch.new_particles(3).features == sch.features
    names = set(sch.field_names)
    for p in sch.passes:
        for kind in ("reads", "writes", "refresh_before", "refresh_after"):
            missing = set(getattr(p, kind)) - names
            assert not missing, f"pass {p.name} {kind} fields that are not allocated: {missing}"
        for f in p.refresh_before + p.refresh_after:
            assert FIELD_BY_NAME[f].ghost, f"{p.name} refreshes {f}, which ghosts do not carry"
    assert sch.mhd == cfg.mhd.enabled
    assert sch.tensile == (cfg.mhd.enabled and cfg.mhd.tensile_correction)
    assert sch.cleaning == ("psi_ch" in names)
    assert "scheme:" in sch.describe()


def test_solver_refuses_particles_of_another_scheme():
    from gdsph_cli.particles import Particles
    from gdsph_cli.solver import Solver
    cfg = _cfg(mhd={"enabled": True})
    with pytest.raises(ValueError, match="scheme"):
        Solver(cfg, Particles(4, C.features(_cfg())), [1, 1, 1], [True] * 3)


def test_off_features_pass_empty_arrays():
    cfg = _cfg()
    sch = Scheme.from_config(cfg)
    p = sch.new_particles(5)
    m = bundles.mhd(sch, p)
    assert not m.on and all(getattr(m, f).size == 0 for f in m._fields
                            if isinstance(getattr(m, f), np.ndarray))
    c = bundles.clean(sch, p, bundles.EMPTY1)
    assert not c.on and c.psi.size == 0
