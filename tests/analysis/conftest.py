"""A tiny Sod run shared by the analysis tests (profile, the analysis example): the README's
``gdsph run params/sod.yaml --set ic.nx=16 --set time.t_end=0.05`` (2592 particles, a few seconds)
with physical units, so that the readers' unit conversions are exercised too."""
from __future__ import annotations

from pathlib import Path

import pytest

import gdsph_cli

SOD = Path(gdsph_cli.__file__).parent / "params" / "sod.yaml"
# a parsec, a solar mass and a megayear (any values not all 1 would do)
UNITS = {"length_cm": 3.0857e18, "mass_g": 1.989e33, "time_s": 3.15576e13}


def run_cli(*args) -> int:
    from gdsph_cli.cli import main
    with pytest.raises(SystemExit) as e:
        main([str(a) for a in args])
    return e.value.code


@pytest.fixture(scope="session")
def tiny_sod(tmp_path_factory):
    """Output directory of the tiny Sod run (snapshot_0001.h5 at t = 0.05)."""
    out = tmp_path_factory.mktemp("tiny_sod") / "run"
    sets = ["ic.nx=16", "time.t_end=0.05", "parallel.threads=1"] + [f"units.{k}={v}" for k, v in UNITS.items()]
    status = run_cli("run", SOD, "-o", out, "-q", *[a for s in sets for a in ("--set", s)])
    assert status == 0
    assert (out / "snapshot_0001.h5").exists()
    return out
