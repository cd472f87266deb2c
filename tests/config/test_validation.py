"""Config validation: every bad input gives one InputError line naming file, key and what is expected."""
from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from gdsph_cli import config as C
from gdsph_cli.errors import InputError

DESIGN = Path(__file__).resolve().parents[2] / "docs" / "design.md"


def write(tmp_path, text: str, name: str = "params.yaml") -> str:
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def error_of(path: str, overrides=()) -> str:
    with pytest.raises(InputError) as ei:
        C.load_config(path, overrides)
    msg = str(ei.value)
    assert "\n" not in msg, msg
    return msg


GOOD_IC = "ic: {generator: fake_tube}\n"

# (yaml body, dotted key the message must name, words it must contain)
BAD = [
    ("sph: {kernal: cubic}", "sph.kernal", ["unknown key", "did you mean 'sph.kernel'"]),
    ("sph: {neighbors: 100}", "sph.neighbors", ["did you mean 'sph.neighbours'"]),
    ("sphh: {kernel: cubic}", "sphh", ["unknown key", "did you mean 'sph'"]),
    ("time: {t_edn: 1.0}", "time.t_edn", ["did you mean 'time.t_end'"]),
    ("sph: {neighbours: many}", "sph.neighbours", ["expected an integer", "'many'"]),
    ("sph: {neighbours: 64.5}", "sph.neighbours", ["expected an integer"]),
    ("sph: {neighbours: 0}", "sph.neighbours", ["expected an integer in [8, 1000]", "got 0"]),
    ("sph: {neighbours: -5}", "sph.neighbours", ["in [8, 1000]"]),
    ("sph: {neighbours: 100000}", "sph.neighbours", ["in [8, 1000]"]),
    ("sph: {fa_correction: 1}", "sph.fa_correction", ["expected true or false", "got 1"]),
    ("sph: {kernel: wendland_c5}", "sph.kernel", ["expected one of wendland_c2, wendland_c4",
                                                   "quintic", "did you mean"]),
    ("sph: {kernel: null}", "sph.kernel", ["expected a string", "null"]),
    ("sph: {formulation: sph}", "sph.formulation", ["expected one of gdsph, tsph"]),
    ("sph: {h_tolerance: 0}", "sph.h_tolerance", ["in (0, 0.1]"]),
    ("sph: 3", "sph", ["expected a mapping"]),
    ("time: {courant: 0}", "time.courant", ["in (0, 1]", "got 0"]),
    ("time: {courant: 1.5}", "time.courant", ["in (0, 1]", "got 1.5"]),
    ("time: {courant: .nan}", "time.courant", ["in (0, 1]"]),
    ("time: {t_end: 0}", "time.t_end", ["expected a number > 0"]),
    ("time: {t_end: -1.0}", "time.t_end", ["> 0"]),
    ("time: {t_end: '1.0'}", "time.t_end", ["expected a number", "'1.0'"]),
    ("time: {max_steps: 0}", "time.max_steps", ["expected an integer >= 1"]),
    ("time: {max_steps: true}", "time.max_steps", ["expected an integer or null", "true"]),
    ("eos: {gamma: 1.0}", "eos.gamma", ["> 1", "adiabatic"]),
    ("eos: {gamma: 0.5}", "eos.gamma", ["> 1"]),
    ("eos: {type: isothermal}", "eos.cs0", ["required", "isothermal"]),
    ("eos: {type: barotropic, cs0: 2.0e4}", "eos.rho0", ["required", "barotropic"]),
    ("eos: {type: barotropic, rho0: 1.0e-14}", "eos.cs0", ["required", "barotropic"]),
    ("eos: {type: polytropic}", "eos.type", ["expected one of adiabatic, isothermal, barotropic"]),
    ("eos: {type: isothermal, cs0: -1}", "eos.cs0", ["expected a number > 0"]),
    ("viscosity: {switch: balsara}", "viscosity.switch", ["expected one of cullen_dehnen, none"]),
    ("viscosity: {alpha_min: 5.0}", "viscosity.alpha_min", ["<= viscosity.alpha_max"]),
    ("viscosity: {decay_l: 0}", "viscosity.decay_l", ["> 0"]),
    ("diffusion: {C: -0.03}", "diffusion.C", [">= 0"]),
    ("output: {dir: ''}", "output.dir", ["non-empty"]),
    ("output: {snapshot_dt: 0}", "output.snapshot_dt", ["> 0"]),
    ("output: {dir: 5}", "output.dir", ["expected a string"]),
    ("units: {length_cm: 0}", "units.length_cm", ["> 0"]),
    ("parallel: {threads: 0}", "parallel.threads", [">= 1"]),
    ("parallel: {threads: two}", "parallel.threads", ["expected an integer or null"]),
]


@pytest.mark.parametrize("body,key,words", BAD, ids=[b for b, _, _ in BAD])
def test_bad_value_names_file_key_and_expectation(tmp_path, fake_generator, body, key, words):
    path = write(tmp_path, GOOD_IC + body + "\n")
    msg = error_of(path)
    assert msg.startswith(f"{path}: {key}: "), msg
    for w in words:
        assert w in msg, (w, msg)


IC_BAD = [
    ("ic: {}", "ic", ["exactly one of ic.generator or ic.file", "neither"]),
    ("sph: {}", "ic", ["exactly one of ic.generator or ic.file"]),
    ("ic: {generator: fake_tube, file: x.h5}", "ic", ["both"]),
    ("ic: {generator: fake_tub}", "ic.generator", ["unknown IC generator", "did you mean 'fake_tube'"]),
    ("ic: {generator: fake_tube, rho_lef: 2.0}", "ic.rho_lef", ["unknown key", "did you mean 'ic.rho_left'"]),
    ("ic: {generator: fake_tube, nx: 4.5}", "ic.nx", ["expected an integer"]),
    ("ic: {generator: fake_tube, nx: 0}", "ic.nx", [">= 1"]),
    ("ic: {generator: fake_tube, rho_left: dense}", "ic.rho_left", ["expected a number", "'dense'"]),
    ("ic: {generator: fake_tube, box: [1, 2]}", "ic.box", ["expected a list of 3 numbers"]),
    ("ic: {generator: fake_tube, gamma: 1.4}\neos: {gamma: 1.6}", "ic.gamma",
     ["same value as eos.gamma (1.6)", "got 1.4"]),
    ("ic: {generator: fake_tube, gamma: 1.0}", "ic.gamma", ["> 1"]),
    ("ic: {file: nope.h5}", "ic.file", ["existing IC file", "nope.h5"]),
    ("ic: {file: ic.h5, rho_left: 2.0}", "ic.rho_left", ["unknown key"]),
    ("ic: {file: ic.h5, nx: 8}", "ic.nx", ["only used with ic.generator"]),
]


@pytest.mark.parametrize("body,key,words", IC_BAD, ids=[b for b, _, _ in IC_BAD])
def test_bad_ic_section(tmp_path, fake_generator, body, key, words):
    (tmp_path / "ic.h5").write_bytes(b"")       # existence only; reading it is io's job
    path = write(tmp_path, body + "\n")
    msg = error_of(path)
    assert msg.startswith(f"{path}: {key}: "), msg
    for w in words:
        assert w in msg, (w, msg)


def test_unknown_generator_without_registry_entries(tmp_path):
    path = write(tmp_path, "ic: {generator: no_such_scene}\n")
    msg = error_of(path)
    assert msg.startswith(f"{path}: ic.generator: unknown IC generator 'no_such_scene'")


def test_top_level_must_be_mapping(tmp_path):
    path = write(tmp_path, "- a\n- b\n")
    msg = error_of(path)
    assert msg.startswith(f"{path}: ") and "expected a mapping of sections" in msg


def test_yaml_syntax_error_reports_line(tmp_path):
    text = "ic:\n  generator: fake_tube\nsph:\n  kernel: [cubic\n  neighbours: 64\n"
    path = write(tmp_path, text)
    with pytest.raises(InputError) as ei:
        C.load_config(path)
    msg = str(ei.value)
    assert "\n" not in msg and msg.startswith(f"{path}: line ") and "YAML syntax error" in msg
    # the parser's own problem mark, 1-based: compare with PyYAML directly
    try:
        yaml.safe_load(text)
    except yaml.MarkedYAMLError as e:
        assert f"line {e.problem_mark.line + 1}," in msg


def test_yaml_tab_indentation_reports_line(tmp_path):
    path = write(tmp_path, "ic:\n\tgenerator: fake_tube\n")
    msg = error_of(path)
    assert msg.startswith(f"{path}: line 2, ")


def test_duplicate_key_is_an_error(tmp_path, fake_generator):
    path = write(tmp_path, "ic: {generator: fake_tube}\nsph:\n  kernel: cubic\n  kernel: quintic\n")
    msg = error_of(path)
    assert msg.startswith(f"{path}: line 4, ") and "duplicate key 'kernel'" in msg


def test_missing_parameter_file(tmp_path):
    msg = error_of(str(tmp_path / "nope.yaml"))
    assert msg == f"{tmp_path / 'nope.yaml'}: file not found"


def test_ic_file_relative_to_working_directory(tmp_path, monkeypatch):
    # one rule for every relative path (README): the working directory, not the YAML's
    sub = tmp_path / "scene"
    sub.mkdir()
    (sub / "ic.h5").write_bytes(b"")
    path = write(sub, "ic: {file: scene/ic.h5}\n")
    monkeypatch.chdir(tmp_path)                 # not the YAML's directory
    cfg = C.load_config(path)
    assert cfg.ic.file == str(sub / "ic.h5")
    path = write(sub, "ic: {file: ic.h5}\n")   # next to the YAML, but not in the cwd
    msg = error_of(path)
    assert msg.startswith(f"{path}: ic.file: ") and str(tmp_path / "ic.h5") in msg, msg


# --- types -------------------------------------------------------------------

def test_int_accepted_for_float_and_bool_rejected_for_int(fake_generator, tmp_path):
    cfg = C.config_from_dict({"ic": {"generator": "fake_tube"}, "time": {"t_end": 2}}, "x.yaml")
    assert cfg.time.t_end == 2.0 and isinstance(cfg.time.t_end, float)
    with pytest.raises(InputError, match=r"x.yaml: sph.leaf_size: expected an integer"):
        C.config_from_dict({"ic": {"generator": "fake_tube"}, "sph": {"leaf_size": True}}, "x.yaml")


def test_exponent_without_dot_is_a_float(tmp_path, fake_generator):
    # YAML 1.2 core schema reads 1e-4 as a float; PyYAML's 1.1 resolver alone would give a string
    path = write(tmp_path, GOOD_IC + "sph: {h_tolerance: 1e-5}\ntime: {dt_max: 2E-3}\n")
    cfg = C.load_config(path)
    assert cfg.sph.h_tolerance == 1e-5 and cfg.time.dt_max == 2e-3


def test_empty_sections_take_defaults(tmp_path, fake_generator):
    path = write(tmp_path, GOOD_IC + "sph:\ntime: {}\n")
    cfg = C.load_config(path)
    assert cfg.sph == C.SPHConfig() and cfg.time == C.TimeConfig()


# --- defaults are the ones written in docs/design.md --------------------------

def design_defaults() -> dict:
    text = DESIGN.read_text()
    block = text.split("Sections (dataclasses, every field typed, with a default):")[1]
    block = block.split("```yaml")[1].split("```")[0]
    block = re.sub(r",\s*<generator-specific keys>", "", block)
    return yaml.load(block, Loader=C._Loader)


def test_defaults_match_design_document(fake_generator):
    doc = design_defaults()
    cfg = C.config_from_dict({"ic": {"generator": "fake_tube"}}, "x.yaml")
    got = C.config_to_dict(cfg)
    assert set(doc) == set(got)
    for section, values in doc.items():
        if section == "ic":
            assert {k: got["ic"][k] for k in ("generator", "file", "seed")} == \
                {"generator": "fake_tube", "file": None, "seed": 0}
            continue
        assert got[section] == values, section


def test_kernels_of_the_issue():
    assert set(C.KERNELS) == {"wendland_c2", "wendland_c4", "wendland_c6", "cubic", "quintic"}
    assert C.SPHConfig().kernel == "wendland_c4"


# --- generator parameters --------------------------------------------------------

def test_generator_options_resolved_with_defaults(fake_generator):
    cfg = C.config_from_dict({"ic": {"generator": "fake_tube", "rho_left": 2}}, "x.yaml")
    p = fake_generator.Params()
    assert cfg.ic.options == {"nx": p.nx, "gamma": p.gamma, "rho_left": 2.0, "mode": p.mode,
                              "box": p.box, "tags": []}
    assert cfg.ic.nx == p.nx
    assert C.ic_params(cfg) == fake_generator.Params(rho_left=2.0)


def test_ic_gamma_follows_eos_gamma(fake_generator):
    cfg = C.config_from_dict({"ic": {"generator": "fake_tube"}, "eos": {"gamma": 1.4}}, "x.yaml")
    assert cfg.ic.options["gamma"] == 1.4


def test_eos_gamma_follows_ic_gamma_when_only_ic_sets_it(fake_generator):
    cfg = C.config_from_dict({"ic": {"generator": "fake_tube", "gamma": 1.4}}, "x.yaml")
    assert cfg.eos.gamma == 1.4 and cfg.ic.options["gamma"] == 1.4


def test_equal_gammas_accepted(fake_generator):
    cfg = C.config_from_dict({"ic": {"generator": "fake_tube", "gamma": 1.4}, "eos": {"gamma": 1.4}},
                             "x.yaml")
    assert cfg.ic.options["gamma"] == cfg.eos.gamma == 1.4


def test_nx_flat_in_ic(fake_generator):
    cfg = C.config_from_dict({"ic": {"generator": "fake_tube", "nx": 8}}, "x.yaml")
    assert cfg.ic.nx == 8 and cfg.ic.options["nx"] == 8


# --- features (design.md "Features") ------------------------------------------------

@pytest.mark.parametrize("sph,visc,diff,expected", [
    ({}, {}, {}, {"core", "fa", "av_switch", "diffusion", "block"}),
    ({"formulation": "tsph"}, {}, {}, {"core", "av_switch", "diffusion", "block"}),
    ({"fa_correction": False}, {}, {}, {"core", "av_switch", "diffusion", "block"}),
    ({}, {"switch": "none"}, {}, {"core", "fa", "diffusion", "block"}),
    ({}, {"enabled": False}, {"thermal": False}, {"core", "fa", "block"}),
    ({}, {}, {"thermal": False, "shock": True}, {"core", "fa", "av_switch", "diffusion", "block"}),
])
def test_features(fake_generator, sph, visc, diff, expected):
    cfg = C.config_from_dict({"ic": {"generator": "fake_tube"}, "sph": sph, "viscosity": visc,
                              "diffusion": diff}, "x.yaml")
    assert C.features(cfg) == frozenset(expected)


def test_features_are_particle_field_features(fake_generator):
    """Every feature a field belongs to can be switched on, and MHD and gravity are off by
    default."""
    from gdsph_cli.particles import FIELDS
    cfg = C.config_from_dict({"ic": {"generator": "fake_tube"}}, "x.yaml")
    assert "mhd" not in C.features(cfg) and "cleaning" not in C.features(cfg)
    assert "gravity" not in C.features(cfg)
    cfg = C.config_from_dict({"ic": {"generator": "fake_tube"}, "mhd": {"enabled": True},
                              "gravity": {"enabled": True}, "time": {"block_steps": True},
                              "eos": {"type": "isothermal", "cs0": 1.0}},
                             "x.yaml")
    assert C.features(cfg) == {f.feature for f in FIELDS}


def test_packaged_scene_files_are_valid():
    from importlib import resources
    base = resources.files("gdsph_cli") / "params"
    scenes = sorted(p for p in base.iterdir() if p.name.endswith(".yaml")) if base.is_dir() else []
    if not scenes:
        pytest.skip("no packaged scenes (gdsph_cli/params/*.yaml) yet")
    for p in scenes:
        C.load_config(str(p))       # raises InputError naming the file and key if a scene is stale
