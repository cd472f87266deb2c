"""docs/analysis_example.py on a snapshot of a tiny run (physical units): the project's yt loader,
pynbody and plain h5py agree on every particle's mass and density, and the total mass is the Sod
tube's, (rho_L + rho_R) (L/2) Ly Lz = (1 + 1/8) 2 Ly Lz code masses (mass is conserved exactly)."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import h5py
import numpy as np
import pytest


EXAMPLE = Path(__file__).resolve().parents[2] / "docs" / "analysis_example.py"


@pytest.fixture(scope="module")
def example():
    spec = importlib.util.spec_from_file_location("analysis_example", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_three_readers_agree(example, tiny_sod, tmp_path, capsys):
    snap = str(tiny_sod / "snapshot_0001.h5")
    readers = example.main([snap, "--outdir", str(tmp_path)])
    out = capsys.readouterr().out
    for png in ("yt_density_slice.png", "pynbody_density.png", "density_profile.png"):
        assert (tmp_path / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png
    assert out.count("total mass") == 3
    with h5py.File(snap, "r") as f:
        _, Ly, Lz = f["Header"].attrs["gdsph_BoxSize"]
        M, L = f["Units"].attrs["UnitMass_in_g"], f["Units"].attrs["UnitLength_in_cm"]
    assert M != 1.0 and L != 1.0                       # cgs conversions are exercised
    total = (1.0 + 1.0 / 8.0) * 2.0 * Ly * Lz * M
    base = readers["h5py"]
    for name, d in readers.items():
        assert d["mass"].sum() == pytest.approx(total, rel=1e-12), name
        np.testing.assert_array_equal(np.sort(d["ids"]), np.sort(base["ids"]))
        np.testing.assert_allclose(example.by_id(d, "mass"), example.by_id(base, "mass"), rtol=1e-12, err_msg=name)
        np.testing.assert_allclose(example.by_id(d, "rho"), example.by_id(base, "rho"), rtol=1e-12, err_msg=name)
        np.testing.assert_allclose(example.by_id(d, "pos"), example.by_id(base, "pos"), rtol=1e-12, err_msg=name)
    # the Sod densities: left state 1, right 1/8 (code units), far from the waves at t = 0.05
    x = base["pos"][:, 0] / L
    rho = base["rho"] * L**3 / M
    assert np.allclose(rho[(x > 0.8) & (x < 1.2)], 1.0, rtol=1e-2)
    assert np.allclose(rho[(x > 2.8) & (x < 3.2)], 0.125, rtol=1e-2)
