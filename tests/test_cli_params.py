"""`gdsph params` and docs/parameters.md: the parameter reference generated from the schema.

The committed file must equal the generated text (so it cannot drift from config.py, the
generators and io/log.py); every key of config.Config and every log.csv column must be in it with
a meaning; the log.csv columns must also be the ones docs/physics.md section 10 defines.
"""
from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

from gdsph_cli import config as C
from gdsph_cli.config_doc import render_markdown
from gdsph_cli.io.log import COLUMNS

REPO = Path(__file__).resolve().parents[1]
DOC = REPO / "docs" / "parameters.md"


def run_cli(*args) -> int:
    from gdsph_cli.cli import main
    with pytest.raises(SystemExit) as e:
        main([str(a) for a in args])
    return e.value.code


@pytest.fixture(scope="module")
def text():
    return render_markdown()


def _rows(text: str) -> dict[str, list[str]]:
    """First cell (without backquotes) -> the row's cells, for every table row of the text."""
    out = {}
    for line in text.splitlines():
        if line.startswith("| `"):
            cells = [c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]]
            out.setdefault(cells[0].strip("`"), cells)
    return out


def test_committed_reference_is_current(text):
    assert DOC.read_text(encoding="utf-8") == text, (
        "docs/parameters.md is out of date: run `gdsph params -o docs/parameters.md`")


def test_every_config_key_has_type_default_and_meaning(text):
    rows = _rows(text)
    for name, cls in C.SECTIONS.items():
        for f in dataclasses.fields(cls):
            key = f"{name}.{f.name}"
            if key == "ic.options":                      # the generators' keys, listed per generator
                continue
            assert key in rows, key
            _, typ, default, _, _, meaning = rows[key]
            assert typ and default and meaning, (key, rows[key])
    # and nothing stale: every documented section key exists
    sections = {k for k in rows if "." in k and k.split(".")[0] in C.SECTIONS and not k.startswith("ic.")}
    assert sections <= {f"{n}.{f.name}" for n, c in C.SECTIONS.items() for f in dataclasses.fields(c)}


def test_resolved_config_keys_all_documented(text):
    """config_to_dict (what used_params.yaml holds) names no key the reference lacks."""
    from gdsph_cli.ics import GENERATORS
    cfg = C.config_from_dict({"ic": {"generator": "sod"}}, "<test>")
    for section, keys in C.config_to_dict(cfg).items():
        for k in keys:
            assert f"`{section}.{k}`" in text, (section, k)
    for gname in GENERATORS:
        assert f"### {gname}" in text


def test_units_and_allowed_values(text):
    rows = _rows(text)
    assert rows["time.t_end"][4] == "code time"
    assert rows["eos.rho0"][4] == "code mass / code length^3"
    assert rows["units.length_cm"][4] == "cm"
    assert rows["output.checkpoint_wall_minutes"][4] == "min (wall clock)"
    assert rows["sph.neighbours"][3] == "in [8, 1000]"
    assert "one of gdsph, tsph" in rows["sph.formulation"][3]
    assert "> 1 for an adiabatic EOS" in rows["eos.gamma"][3]


def test_every_log_column_documented_with_unit(text):
    section = text[text.index("## log.csv columns"):]
    rows = _rows(section)
    for c in COLUMNS:
        assert c in rows, c
        _, unit, meaning = rows[c]
        assert unit and meaning, (c, rows[c])
    assert rows["E_kin"][1] == "code energy" and rows["divB_mean"][1] == "dimensionless"
    from gdsph_cli.units import LOG_COLUMNS
    assert set(LOG_COLUMNS) == set(COLUMNS)


def test_log_columns_are_those_of_physics_md_section_10():
    physics = (REPO / "docs" / "physics.md").read_text(encoding="utf-8")
    sec = physics[physics.index("## 10."):physics.index("## 11.")]
    for c in COLUMNS:
        assert f"`{c}`" in sec or re.search(rf"`[^`]*\b{c}\b[^`]*`", sec), c


def test_gdsph_params_prints_and_writes(tmp_path, capsys, text):
    assert run_cli("params") == 0
    assert capsys.readouterr().out == text
    out = tmp_path / "p.md"
    assert run_cli("params", "-o", out) == 0
    assert out.read_text(encoding="utf-8") == text
    (tmp_path / "afile").write_text("x")
    assert run_cli("params", "-o", tmp_path / "afile" / "p.md") == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("gdsph: error: ") and "p.md" in err[0]
