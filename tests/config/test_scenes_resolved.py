"""Every shipped scene resolves to the same configuration as before the scene files became deltas.

scenes_resolved.json holds config_to_dict of every gdsph_cli/params/*.yaml as the code resolved
it before the refactoring (issue 14, items 3-4: schema/validation/YAML split, scenes written as
what they change from the defaults). A key added to the schema later is not in the file: it must
then resolve to its default in every scene (a scene that sets it updates the file on purpose).
"""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from gdsph_cli import config as C

PARAMS = Path(__file__).resolve().parents[2] / "gdsph_cli" / "params"
BEFORE = json.loads((Path(__file__).parent / "scenes_resolved.json").read_text(encoding="utf-8"))


def test_every_scene_is_in_the_reference():
    assert sorted(BEFORE) == sorted(p.stem for p in PARAMS.glob("*.yaml"))


@pytest.mark.parametrize("scene", sorted(BEFORE))
def test_scene_resolves_as_before(scene):
    cfg = C.load_config(str(PARAMS / f"{scene}.yaml"))
    got = C.config_to_dict(cfg)
    defaults = C.config_to_dict(C.config_from_dict({"ic": {"generator": cfg.ic.generator}}, "<defaults>"))
    for section, values in got.items():
        want = BEFORE[scene].get(section, {})
        for key, value in values.items():
            expected = want[key] if key in want else defaults[section][key]
            assert value == expected, (scene, f"{section}.{key}", value, expected)
    assert set(BEFORE[scene]) <= set(got)
    for section, values in BEFORE[scene].items():
        assert set(values) <= set(got[section]), (scene, section)
    assert C.config_from_dict(BEFORE[scene], f"<{scene} before>") == cfg
    assert C.config_from_dict(C.scene_dict(PARAMS / f"{scene}.yaml"), f"<{scene}>") == cfg


# --- the scene files are deltas: each key they set changes something, and says why ----------

REPO = PARAMS.parents[1]


def test_params_is_the_packaged_directory():
    """params/ (for `gdsph run params/NAME.yaml` in a checkout) is a link to gdsph_cli/params/
    (what an install ships and `gdsph list` shows): one copy of every scene."""
    link = REPO / "params"
    assert link.is_symlink() and link.resolve() == PARAMS.resolve()


def _leaves(d: dict, prefix: str = ""):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from _leaves(v, f"{prefix}{k}.")
        else:
            yield f"{prefix}{k}", v


@pytest.mark.parametrize("scene", sorted(BEFORE))
def test_scene_sets_only_what_differs_from_the_defaults(scene):
    path = str(PARAMS / f"{scene}.yaml")
    raw = C.read_yaml(path)
    full = C.config_to_dict(C.load_config(path))
    for key, _ in _leaves(raw):
        if key in ("ic.generator", "output.dir"):
            continue
        section, name = key.split(".")
        without = {s: dict(v) for s, v in raw.items()}
        del without[section][name]
        try:
            default = C.config_to_dict(C.config_from_dict(without, path))[section][name]
        except C.InputError:
            continue                        # the scene needs it (eos.cs0 of a barotropic EOS)
        assert full[section][name] != default, f"{scene}: {key} is the default ({default!r})"


@pytest.mark.parametrize("scene", sorted(BEFORE))
def test_every_choice_has_a_comment(scene):
    for line in (PARAMS / f"{scene}.yaml").read_text(encoding="utf-8").splitlines():
        stripped = line.strip()
        if line.startswith(" ") and stripped and not stripped.startswith("#") \
                and not stripped.startswith(("generator:", "dir:")):
            assert "#" in line, f"{scene}: no reason given for '{stripped}'"
