"""Cloud-collapse diagnostics (analysis/cloud.py) and `gdsph cloud` / `gdsph info` on a cloud run.

Synthetic particle sets whose answers follow by hand: a core of 64 dense particles fixes the centre
and frame; test particles at chosen R', z' with chosen velocities and fields give the outflow sums,
|B_phi|/|B_pol|, <|J|> and eps_divB directly. The J factor is checked against SI by hand
(1 G/cm = 1e-2 T/m, mu0 = 4 pi 1e-7 T m/A), rho_c and t_ff against physics.md 11.2.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import gdsph_cli
from gdsph_cli.analysis import cloud as C
from gdsph_cli.errors import InputError
from gdsph_cli.ics.cloud import CLOUD_UNITS
from gdsph_cli.io.snapshot import SnapshotData

UNITS = {"UnitLength_in_cm": CLOUD_UNITS["length_cm"], "UnitMass_in_g": CLOUD_UNITS["mass_g"],
         "UnitTime_in_s": CLOUD_UNITS["time_s"]}
AU = 1.495978707e13 / CLOUD_UNITS["length_cm"]                      # code lengths
KMS = 1e5 / (CLOUD_UNITS["length_cm"] / CLOUD_UNITS["time_s"])       # code velocities
BOX = 10.0
M = 1e-3                                                             # code mass = 1e-3 Msun


def run_cli(*args) -> int:
    from gdsph_cli.cli import main
    with pytest.raises(SystemExit) as e:
        main([str(a) for a in args])
    return e.value.code


def core(centre, v=(0.0, 0.0, 0.0)):
    """64 dense particles on a 4^3 lattice of spacing 1 AU about ``centre`` (their mean)."""
    g = (np.arange(4) - 1.5) * AU
    p = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3) + np.asarray(centre)
    return p, np.tile(np.asarray(v, dtype=float), (64, 1)), np.full(64, 1e6)


def snapshot(pos, vel, rho, B=None, J=None, eps=None, time=0.0):
    n = len(pos)
    arrays = {"pos": np.mod(np.asarray(pos, dtype=float), BOX), "vel": np.asarray(vel, dtype=float),
              "mass": np.full(n, M), "rho": np.asarray(rho, dtype=float), "h": np.full(n, 0.01),
              "B": np.zeros((n, 3)) if B is None else np.asarray(B, dtype=float),
              "J": np.zeros(n) if J is None else np.asarray(J, dtype=float),
              "divB_err": np.zeros(n) if eps is None else np.asarray(eps, dtype=float)}
    cfg = {"ic": {"generator": "cloud", "mass_msun": 1.0, "radius_pc": 0.015},
           "eos": {"type": "barotropic", "cs0": 0.2 * KMS}}
    return SnapshotData(arrays=arrays, time=time, box=np.full(3, BOX), periodic=np.ones(3, bool),
                        cfg=cfg, header={}, units=dict(UNITS))


def with_core(centre, v_core, extra_pos, extra_vel, **fields):
    """A core at ``centre`` moving with ``v_core`` plus test particles at offsets ``extra_pos``
    (code lengths) moving with ``extra_vel`` relative to the core."""
    cp, cv, crho = core(centre, v_core)
    n = len(extra_pos)
    pos = np.concatenate([cp, np.asarray(centre) + np.asarray(extra_pos, dtype=float)])
    vel = np.concatenate([cv, np.asarray(v_core) + np.asarray(extra_vel, dtype=float)])
    rho = np.concatenate([crho, np.ones(n)])
    full = {}
    for k, v in fields.items():                 # the core gets zeros
        v = np.asarray(v, dtype=float)
        full[k] = np.concatenate([np.zeros((64,) + v.shape[1:]), v])
    return snapshot(pos, vel, rho, **full)


def test_centre_of_a_shifted_and_of_a_wrapped_cloud():
    for centre in ((3.0, 4.0, 5.5), (0.0002, 5.0, 9.99999)):        # the second straddles two faces
        s = with_core(centre, (0.1, -0.2, 0.3), [[2.0, 0.0, 0.0]], [[5.0, 0.0, 0.0]])
        c, v = C.centre_and_frame(s.arrays["pos"], s.arrays["vel"], s.arrays["mass"],
                                  s.arrays["rho"], s.box, s.periodic)
        d = C.min_image(c - np.asarray(centre), s.box, s.periodic)
        assert np.abs(d).max() < 1e-12
        assert np.allclose(v, (0.1, -0.2, 0.3), rtol=0, atol=1e-14)
        diag = C.diagnose(s)
        want_au = C.min_image(np.asarray(centre) - 0.5 * BOX, s.box, s.periodic) / AU
        assert np.allclose(diag.centre_au, want_au, atol=1e-8)


def test_outflow_mass_momentum_and_largest_speed_each_side():
    # offsets (R', z') in AU and v_z' in km/s relative to the core, which itself moves
    x = [[100, 0, 200], [0, 100, 300], [100, 0, 200], [600, 0, 200], [100, 0, 20],
         [0, 50, -300], [0, 50, -300], [50, 0, -400]]
    vz = [1.0, 2.0, 0.1, 5.0, 5.0, -3.0, 1.0, -0.5]
    #     in   in  slow  R'>500 |z'|<50  in  inward  in
    s = with_core((5.0, 5.0, 5.0), (0.2 * KMS, 0.0, 0.7 * KMS), np.array(x, float) * AU,
                  [[0.0, 0.0, v * KMS] for v in vz])
    d = C.diagnose(s)
    m = M * CLOUD_UNITS["mass_g"] / 1.988409870698051e33            # Msun per particle
    assert d.outflow_up.n == 2 and d.outflow_down.n == 2
    assert d.outflow_up.mass_msun == pytest.approx(2 * m, rel=1e-12)
    assert d.outflow_up.momentum_msun_kms == pytest.approx(m * (1.0 + 2.0), rel=1e-9)
    assert d.outflow_up.v_max_kms == pytest.approx(2.0, rel=1e-9)
    assert d.outflow_down.mass_msun == pytest.approx(2 * m, rel=1e-12)
    assert d.outflow_down.momentum_msun_kms == pytest.approx(m * (3.0 + 0.5), rel=1e-9)
    assert d.outflow_down.v_max_kms == pytest.approx(3.0, rel=1e-9)
    assert d.thresholds["v_min_kms"] == pytest.approx(0.2, rel=1e-12)   # from eos.cs0
    # the thresholds are keywords: a 1.5 km/s floor keeps only the 2 and 3 km/s particles
    d2 = C.diagnose(s, v_min_kms=1.5)
    assert (d2.outflow_up.n, d2.outflow_down.n) == (1, 1)
    row = d.table_row()
    assert row["outflow_up_mass_msun"] == d.outflow_up.mass_msun and "t_over_tff" in row


def _phi_hat(p):
    R = math.hypot(p[0], p[1])
    return np.array([-p[1] / R, p[0] / R, 0.0])


def _R_hat(p):
    R = math.hypot(p[0], p[1])
    return np.array([p[0] / R, p[1] / R, 0.0])


def test_tower_field_ratio_including_a_purely_toroidal_field():
    x = np.array([[100, 0, 200], [0, -150, -500], [70, 70, 900]], float) * AU
    # B_phi only: the ratio is infinite, not an error
    B = np.array([3.0 * _phi_hat(p) for p in x])
    d = C.diagnose(with_core((5, 5, 5), (0, 0, 0), x, np.zeros_like(x), B=B))
    assert d.tower_n == 3
    assert math.isinf(d.tower_bphi_over_bpol) and math.isinf(d.tower_bphi_over_bpol_of_means)
    # B_R = 3, B_z = 4 (B_pol = 5) and B_phi = 10, 5, 0: ratios 2, 1, 0
    B = np.array([3 * _R_hat(p) + f * _phi_hat(p) + [0, 0, 4] for p, f in zip(x, (10.0, 5.0, 0.0))])
    d = C.diagnose(with_core((5, 5, 5), (0, 0, 0), x, np.zeros_like(x), B=B))
    assert d.tower_bphi_over_bpol == pytest.approx(1.0, rel=1e-12)
    assert d.tower_bphi_over_bpol_of_means == pytest.approx(15.0 / 15.0, rel=1e-12)
    # a particle outside the cylinder (R' = 400 AU) does not count
    x4 = np.concatenate([x, [[400 * AU, 0, 200 * AU]]])
    B4 = np.concatenate([B, [[0.0, 100.0, 0.0]]])
    assert C.diagnose(with_core((5, 5, 5), (0, 0, 0), x4, np.zeros_like(x4), B=B4)).tower_n == 3


def test_current_in_SI_against_the_hand_factor():
    # 1 G/cm = 1e-4 T / 1e-2 m; J = curl B / mu0 with mu0 = 4 pi 1e-7 T m / A
    assert C.AMP_PER_M2_PER_GAUSS_PER_CM == pytest.approx(7957.747, rel=1e-6)
    gauss = math.sqrt(4 * math.pi * CLOUD_UNITS["mass_g"]
                      / (CLOUD_UNITS["length_cm"] * CLOUD_UNITS["time_s"] ** 2))
    per_code = (gauss * 1e-4) / (CLOUD_UNITS["length_cm"] * 1e-2) / (4e-7 * math.pi)
    x = np.array([[100, 0, 200], [0, 100, -300]], float) * AU
    d = C.diagnose(with_core((5, 5, 5), (0, 0, 0), x, np.zeros_like(x), J=[1.0, 3.0]))
    assert d.tower_J_A_m2 == pytest.approx(2.0 * per_code, rel=1e-12)


def test_divB_error_in_disc_and_tower_and_Lz_and_B_against_rho():
    x = np.array([[100, 0, 10], [0, 300, -20], [100, 0, 200], [0, 100, -300]], float) * AU
    v = np.array([[0, 2.0, 0], [1.0, 0, 0], [0, 0, 0], [0, 0, 0]])
    s = with_core((5, 5, 5), (0, 0, 0), x, v, eps=[0.1, 0.3, 0.02, 0.04],
                  B=[[0, 0, 1e-3], [0, 0, 1e-3], [0, 0, 2e-3], [0, 0, 2e-3]])
    d = C.diagnose(s)
    assert d.disc_n == 64 + 2                               # the core lies in the disc too (eps 0)
    assert d.eps_divB_disc == pytest.approx((0.1 + 0.3) / 66, rel=1e-12)
    assert d.eps_divB_jet == pytest.approx(0.03, rel=1e-12)
    # L_z = sum m (x' v_y - y' v_x): 100 AU * 2 - 300 AU * 1
    assert d.Lz_code == pytest.approx(M * (100 * AU * 2.0 - 300 * AU * 1.0), rel=1e-9)
    # central gas: only the core (rho = 1e6 code = 1.55e-11 g/cm^3) is above 10 rho_c, B = 0
    assert list(d.B_rho_n) == [64] and d.B_rho_B_uG[0] == 0.0


def test_B_against_rho_medians_in_microgauss():
    x = np.array([[0, 0, 900], [0, 0, -900], [0, 900, 0]], float) * AU
    s = with_core((5, 5, 5), (0, 0, 0), x, np.zeros_like(x))
    s.arrays["rho"][64:] = 1e6                                # all in the core's bin
    s.arrays["B"][:64] = [0.0, 0.0, 1.0]
    gauss = math.sqrt(4 * math.pi * CLOUD_UNITS["mass_g"]
                      / (CLOUD_UNITS["length_cm"] * CLOUD_UNITS["time_s"] ** 2))
    d = C.diagnose(s, n_bins=1)
    assert list(d.B_rho_n) == [67]
    assert d.B_rho_B_uG[0] == pytest.approx(gauss * 1e6, rel=1e-12)   # the median is the core's


def test_nominal_density_and_free_fall_time():
    # physics.md 11.2 (4 digits, with Msun = 1.989e33 g): rho_c = 4.789e-18 g/cm^3, t_ff = 9.600e11 s
    s = with_core((5, 5, 5), (0, 0, 0), [[AU, 0, 0]], [[0, 0, 0]])
    s.time = 9.600e11 / CLOUD_UNITS["time_s"]
    d = C.diagnose(s)
    assert d.rho_c_cgs == pytest.approx(4.789e-18, rel=1e-3)
    assert d.t_over_tff == pytest.approx(1.0, rel=1e-3)
    assert d.rho_max_cgs == pytest.approx(1e6 * CLOUD_UNITS["mass_g"] / CLOUD_UNITS["length_cm"] ** 3)


def test_not_a_cloud_snapshot_is_refused():
    s = with_core((5, 5, 5), (0, 0, 0), [[AU, 0, 0]], [[0, 0, 0]])
    s.cfg["ic"]["generator"] = "sod"
    with pytest.raises(InputError, match="not a snapshot of a cloud run"):
        C.diagnose(s, path="x.h5")


# --- the CLI on a tiny run --------------------------------------------------------

CLOUD = Path(gdsph_cli.__file__).parent / "params" / "cloud.yaml"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def tiny_cloud(tmp_path_factory):
    out = tmp_path_factory.mktemp("tiny_cloud") / "run"
    sets = ["ic.nx=10", "time.max_steps=1", "parallel.threads=1"]
    assert run_cli("run", CLOUD, "-o", out, "-q", *[a for s in sets for a in ("--set", s)]) == 0
    return out / "snapshot_0000.h5"


def test_gdsph_cloud_writes_a_png_and_info_shows_the_diagnostics(tiny_cloud, tmp_path, capsys):
    fig = tmp_path / "fig.png"
    assert run_cli("cloud", tiny_cloud, tiny_cloud, "--title", "GDSPH nx=10", "--title", "again",
                   "-o", fig, "--res", "32") == 0
    assert fig.read_bytes()[:8] == PNG_MAGIC
    assert run_cli("info", tiny_cloud) == 0
    out = capsys.readouterr().out
    assert "cloud diagnostics" in out and "t_ff" in out and "outflow z' > 0" in out


def test_gdsph_cloud_on_another_scene_is_one_line_exit_2(tiny_sod, tmp_path, capsys):
    snap = tiny_sod / "snapshot_0001.h5"
    assert run_cli("cloud", snap, "-o", tmp_path / "f.png") == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "not a snapshot of a cloud run" in err and str(snap) in err
    assert not (tmp_path / "f.png").exists()
    assert run_cli("info", snap) == 0
    assert "cloud diagnostics" not in capsys.readouterr().out
