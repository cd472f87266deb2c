"""What a snapshot holds (issue 17): the physical fields under GIZMO names by default, edited by
output.fields; single precision halves the file; yt and pynbody read both precisions; a snapshot
is refused by `gdsph restart`; the checkpoint keeps the whole state."""
from __future__ import annotations

import os

import h5py
import numpy as np
import pytest
import subprocess
import sys
from pathlib import Path

from gdsph_cli import config as C
from gdsph_cli import driver
from gdsph_cli.io.fields import DEFAULT, NAME_MAP
from gdsph_cli.io.snapshot import read_snapshot

OT = {"ic": {"generator": "orszag-tang", "nx": 16}, "mhd": {"enabled": True},
      "sph": {"kernel": "cubic", "neighbours": 58},
      "time": {"t_end": 1.0, "max_steps": 2}, "parallel": {"threads": 1}}


GDSPH = str(Path(sys.executable).parent / "gdsph")
PARAMS = Path(__file__).resolve().parents[2] / "params"


def _cli(*args):
    r = subprocess.run([GDSPH, *args], capture_output=True, text=True, timeout=300)
    r.output = r.stdout + r.stderr
    r.exit_code = r.returncode
    return r


def _run(tmp_path, name, **output):
    d = {k: dict(v) for k, v in OT.items()}
    out = tmp_path / name
    d["output"] = dict(output, dir=str(out))
    cfg = C.config_from_dict(d, f"<{name}>")
    assert driver.run(cfg, outdir=str(out), quiet=True) == 0
    return out


@pytest.fixture(scope="module")
def ot_runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("snapcontent")
    return {"double": _run(tmp, "double"), "single": _run(tmp, "single", precision="single"),
            "all": _run(tmp, "all", fields="all"),
            "edited": _run(tmp, "edited", fields=["-ArtificialViscosity", "SoundSpeed", "divB"])}


def _datasets(path):
    with h5py.File(path, "r") as f:
        return {k: (d.dtype, d.shape) for k, d in f["PartType0"].items()}


def _bytes_per_particle(path):
    """Dataset payload per particle (what grows with N; the header and config are a few kB)."""
    with h5py.File(path, "r") as f:
        g = f["PartType0"]
        n = g["Coordinates"].shape[0]
        return sum(d.dtype.itemsize * int(np.prod(d.shape)) for d in g.values()) / n, n


def test_default_mhd_snapshot_holds_the_physical_fields(ot_runs):
    ds = _datasets(ot_runs["double"] / "snapshot_0001.h5")
    want = {NAME_MAP[k] for k in DEFAULT if k != "phi"}       # no gravity in this run
    assert set(ds) == want
    per, n = _bytes_per_particle(ot_runs["double"] / "snapshot_0001.h5")
    assert per <= 200
    # the whole file, header and parameters included, stays close to the payload
    assert os.path.getsize(ot_runs["double"] / "snapshot_0001.h5") / n < per + 30


def test_single_precision_halves_the_floats(ot_runs):
    p = ot_runs["single"] / "snapshot_0001.h5"
    ds = _datasets(p)
    assert ds["ParticleIDs"][0] == np.int64
    assert all(dt == np.float32 for k, (dt, _) in ds.items() if k != "ParticleIDs")
    per, _ = _bytes_per_particle(p)
    assert per <= 110
    dbl = read_snapshot(str(ot_runs["double"] / "snapshot_0001.h5"))
    sgl = read_snapshot(str(p))
    with h5py.File(p, "r") as f:
        assert f["Header"].attrs["Flag_DoublePrecision"] == 0
    # the same state rounded to float32 (the runs are deterministic)
    for k in ("pos", "rho", "B", "h"):
        np.testing.assert_allclose(sgl.arrays[k], dbl.arrays[k], rtol=1e-6, atol=1e-7)


def test_psi_is_the_physical_cleaning_field(ot_runs):
    """Psi = c_h (psi/c_h) with c_h = f_clean sqrt(c_s^2 + B^2/rho) (physics.md 7; f_clean = 1
    here), from the full-state snapshot's own arrays."""
    s = read_snapshot(str(ot_runs["all"] / "snapshot_0001.h5"))
    a = s.arrays
    ch = np.sqrt(a["cs"] ** 2 + np.einsum("ij,ij->i", a["B"], a["B"]) / a["rho"])
    d = read_snapshot(str(ot_runs["double"] / "snapshot_0001.h5"))
    o1, o2 = np.argsort(a["ids"]), np.argsort(d.arrays["ids"])
    np.testing.assert_allclose(d.arrays["psi"][o2], (ch * a["psi_ch"])[o1], rtol=1e-12, atol=1e-300)
    assert np.abs(d.arrays["psi"]).max() > 0.0


def test_output_fields_all_and_edits(ot_runs):
    full = _datasets(ot_runs["all"] / "snapshot_0001.h5")
    assert {"Bpred", "acc", "psi_ch", "dBdt"} <= set(full)
    ed = _datasets(ot_runs["edited"] / "snapshot_0001.h5")
    assert "ArtificialViscosity" not in ed
    assert {"SoundSpeed", "DivergenceOfMagneticField", "MagneticField"} <= set(ed)


def test_unknown_field_is_a_one_line_error(tmp_path):
    r = _cli("run", str(PARAMS / "sod.yaml"), "-o", str(tmp_path / "x"),
             "--set", "output.fields=[Densty]")
    assert r.exit_code == 2
    msg = r.output.strip()
    assert "\n" not in msg and "output.fields" in msg and "'Densty'" in msg and "Density" in msg
    assert "Traceback" not in r.output


def test_field_of_physics_that_is_off_is_refused(tmp_path):
    r = _cli("run", str(PARAMS / "sod.yaml"), "-o", str(tmp_path / "x"),
             "--set", "ic.nx=16", "--set", "output.fields=[MagneticField]")
    assert r.exit_code == 2
    assert "MagneticField" in r.output and "not computed" in r.output


def test_restart_refuses_a_snapshot(ot_runs):
    r = _cli("restart", str(ot_runs["double"] / "snapshot_0001.h5"))
    assert r.exit_code == 2
    assert "snapshot" in r.output and "checkpoint" in r.output
    assert len(r.output.strip().splitlines()) == 1


def test_checkpoint_keeps_the_full_state(ot_runs):
    with h5py.File(ot_runs["double"] / "checkpoint_0000.h5", "r") as f:
        names = set(f["Particles"])
    assert {"Bpred", "psi_ch", "psi_ch_pred", "acc", "dBdt", "alpha", "dvds_S"} <= names


@pytest.mark.parametrize("precision", ["double", "single"])
def test_yt_and_pynbody_read_default_snapshots(ot_runs, precision):
    import pynbody
    from gdsph_cli.io.snapshot import yt_load
    path = str(ot_runs[precision] / "snapshot_0001.h5")
    ref = read_snapshot(path)
    order = np.argsort(ref.arrays["ids"])
    ds = yt_load(path)
    ad = ds.all_data()
    ids = ad["PartType0", "ParticleIDs"].d.astype(np.int64)
    rho = ad["gas", "density"].to("code_mass/code_length**3").d[np.argsort(ids)]
    np.testing.assert_allclose(rho, ref.arrays["rho"][order], rtol=1e-6)
    B = ad["PartType0", "MagneticField"].d[np.argsort(ids)]
    np.testing.assert_allclose(B, ref.arrays["B"][order], rtol=1e-6)
    f = pynbody.load(path)
    pid = np.asarray(f.gas["iord"]).astype(np.int64)
    np.testing.assert_allclose(np.asarray(f.gas["rho"])[np.argsort(pid)], ref.arrays["rho"][order],
                               rtol=1e-6)


@pytest.mark.parametrize("compression", ["gzip", "lzf"])
def test_compressed_snapshot_reads_back_exactly(ot_runs, tmp_path, compression):
    """Compression is lossless: gdsph, yt and pynbody read the filtered datasets bit for bit."""
    import pynbody
    from gdsph_cli.io.snapshot import write_snapshot, yt_load
    ref = read_snapshot(str(ot_runs["double"] / "snapshot_0001.h5"))
    path = str(tmp_path / "c.h5")
    write_snapshot(path, ref.arrays, time=ref.time, box=ref.box, periodic=ref.periodic, cfg=None,
                   units=ref.units or None, compression=compression)
    back = read_snapshot(path)
    for k, a in ref.arrays.items():
        assert np.array_equal(back.arrays[k], a), k
    with h5py.File(path, "r") as f:
        assert f["PartType0/Density"].compression == compression
    ad = yt_load(path).all_data()
    ids = ad["PartType0", "ParticleIDs"].d.astype(np.int64)
    order = np.argsort(ref.arrays["ids"])
    rho = ad["gas", "density"].to("code_mass/code_length**3").d[np.argsort(ids)]
    np.testing.assert_array_equal(rho, ref.arrays["rho"][order])
    g = pynbody.load(path).gas
    np.testing.assert_array_equal(np.asarray(g["rho"])[np.argsort(np.asarray(g["iord"]))],
                                  ref.arrays["rho"][order])
