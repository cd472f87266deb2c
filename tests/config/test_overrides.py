"""--set dotted.key=value overrides: values read as YAML, errors name --set."""
from __future__ import annotations

import pytest

from gdsph_cli import config as C
from gdsph_cli.errors import InputError


@pytest.fixture
def params(tmp_path, fake_generator):
    p = tmp_path / "params.yaml"
    p.write_text("ic: {generator: fake_tube, nx: 4}\nsph: {kernel: wendland_c4}\n")
    return str(p)


def set_error(params, *overrides) -> str:
    with pytest.raises(InputError) as ei:
        C.load_config(params, list(overrides))
    msg = str(ei.value)
    assert "\n" not in msg
    return msg


def test_values_parsed_as_yaml(params):
    cfg = C.load_config(params, ["sph.kernel=cubic", "sph.neighbours=64", "sph.fa_correction=false",
                                 "time.max_steps=null", "time.t_end=2", "time.dt_max=1e-3",
                                 "ic.box=[1, 2, 3]", "ic.mode='1.0'"])
    assert cfg.sph.kernel == "cubic" and cfg.sph.neighbours == 64 and cfg.sph.fa_correction is False
    assert cfg.time.max_steps is None and cfg.time.t_end == 2.0 and cfg.time.dt_max == 1e-3
    assert cfg.ic.options["box"] == (1.0, 2.0, 3.0) and cfg.ic.options["mode"] == "1.0"


def test_override_wins_over_file_and_last_wins(params):
    cfg = C.load_config(params, ["ic.nx=8", "ic.nx=16"])
    assert cfg.ic.nx == 16 and cfg.ic.options["nx"] == 16


def test_override_creates_missing_section(params):
    cfg = C.load_config(params, ["eos.gamma=1.4"])
    assert cfg.eos.gamma == 1.4 and cfg.ic.options["gamma"] == 1.4   # ic.gamma follows eos.gamma


def test_value_with_equals_sign(params):
    cfg = C.load_config(params, ["output.dir=runs/a=b"])
    assert cfg.output.dir == "runs/a=b"


@pytest.mark.parametrize("override,key,words", [
    ("sph.kernal=cubic", "sph.kernal", ["unknown key", "did you mean 'sph.kernel'"]),
    ("sphh.kernel=cubic", "sphh", ["unknown key", "did you mean 'sph'"]),
    ("ic.rho_lef=2", "ic.rho_lef", ["did you mean 'ic.rho_left'"]),
    ("sph.neighbours=lots", "sph.neighbours", ["expected an integer", "'lots'"]),
    ("time.courant=2", "time.courant", ["in (0, 1]"]),
    ("sph.kernel=cubik", "sph.kernel", ["expected one of", "did you mean 'cubic'"]),
    ("ic.generator=nope", "ic.generator", ["unknown IC generator"]),
    ("eos.type=isothermal", "eos.cs0", ["required"]),
])
def test_bad_override_names_set(params, override, key, words):
    msg = set_error(params, override)
    src = "--set" if key != "eos.cs0" else params   # a missing companion key is the file's
    assert msg.startswith(f"{src}: {key}: "), msg
    for w in words:
        assert w in msg, (w, msg)


@pytest.mark.parametrize("override", ["sph.kernel", "=3", "sph.=3", ".kernel=3", "sph..kernel=3"])
def test_malformed_override(params, override):
    msg = set_error(params, override)
    assert msg.startswith("--set: ") and "expected dotted.key=value" in msg


def test_override_below_a_scalar(params):
    msg = set_error(params, "sph.kernel.order=3")
    assert msg.startswith("--set: sph.kernel.order: ") and "not a mapping" in msg


def test_bad_yaml_value(params):
    msg = set_error(params, "ic.box=[1, 2")
    assert msg.startswith("--set: ") and "YAML" in msg


def test_file_errors_still_name_the_file(tmp_path, fake_generator):
    p = tmp_path / "p.yaml"
    p.write_text("ic: {generator: fake_tube}\nsph: {kernal: cubic}\n")
    msg = set_error(str(p), "sph.kernel=cubic")
    assert msg.startswith(f"{p}: sph.kernal: ")


def test_apply_overrides_alone(fake_generator):
    d = {"ic": {"generator": "fake_tube"}, "time": {"t_end": 1.0}}
    out = C.apply_overrides(d, ["time.t_end=3", "viscosity.enabled=false"], "--set")
    assert out["time"]["t_end"] == 3 and out["viscosity"] == {"enabled": False}
    assert d == {"ic": {"generator": "fake_tube"}, "time": {"t_end": 1.0}}   # input untouched
    with pytest.raises(InputError, match=r"^--set: time\.t_ned: unknown key; did you mean 'time\.t_end'"):
        C.apply_overrides(d, ["time.t_ned=3"], "--set")


def test_ic_file_override_relative_to_cwd(tmp_path, monkeypatch, fake_generator):
    scene = tmp_path / "scene"
    scene.mkdir()
    p = scene / "p.yaml"
    p.write_text("ic: {generator: fake_tube}\n")
    (tmp_path / "mine.h5").write_bytes(b"")
    monkeypatch.chdir(tmp_path)
    cfg = C.load_config(str(p), ["ic.generator=null", "ic.nx=null", "ic.file=mine.h5"])
    assert cfg.ic.file == str(tmp_path / "mine.h5") and cfg.ic.generator is None
    msg = set_error(str(p), "ic.generator=null", "ic.file=nope.h5")
    assert msg.startswith("--set: ic.file: expected an existing IC file")


def test_exactly_one_ic_source_blames_the_right_place(tmp_path, fake_generator):
    p = tmp_path / "p.yaml"
    p.write_text("sph: {kernel: cubic}\n")
    assert set_error(str(p), "ic.nx=8").startswith(f"{p}: ic: expected exactly one")
    p.write_text("ic: {file: x.h5}\n")
    assert set_error(str(p), "ic.file=null").startswith("--set: ic: expected exactly one")


def test_ic_file_replaces_the_generator(tmp_path, monkeypatch, fake_generator):
    """--set ic.file=F on a generator scene: the generator and its options go, ic.seed stays;
    --set ic.generator=NAME on a file scene drops the file."""
    p = tmp_path / "p.yaml"
    p.write_text("ic: {generator: fake_tube, nx: 4, rho_left: 2.0, seed: 3}\n")
    (tmp_path / "x.h5").write_bytes(b"")
    monkeypatch.chdir(tmp_path)
    cfg = C.load_config(str(p), ["ic.file=x.h5"])
    assert cfg.ic.file == str(tmp_path / "x.h5") and cfg.ic.generator is None
    assert cfg.ic.options == {} and cfg.ic.nx is None and cfg.ic.seed == 3
    p.write_text("ic: {file: x.h5}\n")
    cfg = C.load_config(str(p), ["ic.generator=fake_tube", "ic.nx=8"])
    assert cfg.ic.file is None and cfg.ic.generator == "fake_tube" and cfg.ic.nx == 8
    # options given after the file still belong to no generator: an error naming --set
    p.write_text("ic: {generator: fake_tube}\n")
    assert set_error(str(p), "ic.file=x.h5", "ic.nx=8").startswith("--set: ic.nx: only used with")
