"""`gdsph profile SNAPSHOT --exact sod|brio-wu|sedov` (analysis/profile.py).

References independent of the code's own solvers: Toro's star states of his Test 1 (Toro 2009,
table 4.2: p* = 0.30313, u* = 0.92745, rho*_L = 0.42632, rho*_R = 0.26557, gamma = 1.4); the
Athena++ table of gdsph_cli/data/refs read here with the csv module, at its own grid points and,
by self-similarity, at half the time and half the distance; the strong-shock jump conditions
behind a Sedov blast (rho = (gamma+1)/(gamma-1) rho0, v = 2 D/(gamma+1), P = 2 rho0 D^2/(gamma+1),
D = dR/dt = 2R / 5t) with R = 1.152 (E t^2 / rho0)^(1/5) for gamma = 5/3 (Kamm & Timmes 2007).
Snapshots are written directly (write_snapshot); one tiny run checks the command end to end.
"""
from __future__ import annotations

import csv
import re

import numpy as np
import pytest

from gdsph_cli.analysis.shocktube_mhd import reference_path
from gdsph_cli.io.snapshot import write_snapshot



def run_cli(*args) -> int:
    from gdsph_cli.cli import main
    with pytest.raises(SystemExit) as e:
        main([str(a) for a in args])
    return e.value.code

TORO = dict(p=0.30313, u=0.92745, rho_l=0.42632, rho_r=0.26557)


def _write(path, x, rho, vel, P, *, cfg, time, box=(4.0, 0.5, 0.5), B=None, pos=None, gamma=1.4):
    n = len(x)
    if pos is None:
        rng = np.random.default_rng(1)
        pos = np.column_stack([x, rng.uniform(0, box[1], n), rng.uniform(0, box[2], n)])
    vel = np.asarray(vel, dtype=float)
    if vel.ndim == 1:
        vel = np.column_stack([vel, np.zeros(n), np.zeros(n)])
    arrays = dict(pos=pos, vel=vel, mass=np.full(n, 1e-3), ids=np.arange(n), rho=np.asarray(rho, float),
                  h=np.full(n, 0.05), P=np.asarray(P, float), u=np.asarray(P) / ((gamma - 1.0) * np.asarray(rho)))
    if B is not None:
        arrays["B"] = B
    write_snapshot(str(path), arrays, time=time, box=box, periodic=(True, True, True), cfg=cfg)
    return path


def _sod_cfg(gamma=1.4):
    return {"ic": {"generator": "sod", "rho_left": 1.0, "P_left": 1.0, "P_right": 0.1, "gamma": gamma},
            "eos": {"type": "adiabatic", "gamma": gamma}, "sph": {"kernel": "wendland_c4"}}


def _l1_lines(out: str) -> dict[str, float]:
    return {m.group(1): float(m.group(2)) for m in re.finditer(r"^L1\((\w+)\) = (\S+)$", out, re.M)}


@pytest.fixture
def toro_snapshot(tmp_path):
    """Particles on the plateaus of Toro's Test 1 at t = 0.1 around the interface at x = 2:
    the left state (x = 1), the star states left (2.05) and right (2.13) of the contact
    (u* t = 0.0927), the right state (x = 3); the mirrored interface at x = 0 is avoided."""
    t = 0.1
    x = np.repeat([1.0, 2.05, 2.13, 3.0], 25)
    rho = np.repeat([1.0, TORO["rho_l"], TORO["rho_r"], 0.125], 25)
    v = np.repeat([0.0, TORO["u"], TORO["u"], 0.0], 25)
    P = np.repeat([1.0, TORO["p"], TORO["p"], 0.1], 25)
    return tmp_path / "sod.h5", dict(x=x, rho=rho, vel=v, P=P, cfg=_sod_cfg(), time=t)


def test_sod_on_toros_star_states(toro_snapshot, tmp_path, capsys):
    path, kw = toro_snapshot
    _write(path, **kw)
    assert run_cli("profile", path, "--exact", "sod", "--quantity", "rho,vx,P,u") == 0
    l1 = _l1_lines(capsys.readouterr().out)
    assert set(l1) == {"rho", "vx", "P", "u"}
    for q, v in l1.items():          # Toro's table has five digits; u = P / (0.4 rho) is ~2
        assert v < (5e-5 if q == "u" else 1e-5), (q, v)


def test_sod_offset_is_the_l1(toro_snapshot, tmp_path, capsys):
    path, kw = toro_snapshot
    kw["rho"] = kw["rho"] + 0.01
    kw["P"] = kw["P"] * np.where(kw["x"] > 2.5, 1.2, 1.0)      # 25 of 100 particles, by 0.02
    _write(path, **kw)
    out = tmp_path / "sod.png"
    assert run_cli("profile", path, "--exact", "sod", "-o", out) == 0
    l1 = _l1_lines(capsys.readouterr().out)
    assert l1["rho"] == pytest.approx(0.01, abs=2e-5)
    assert l1["P"] == pytest.approx(0.25 * 0.02, abs=2e-5)
    assert l1["vx"] < 1e-5
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _reference_table():
    with open(reference_path(), newline="") as fh:
        rows = list(csv.DictReader(fh))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


@pytest.mark.parametrize("t, stretch", [(0.2, 1.0), (0.1, 0.5)])
def test_brio_wu_against_the_athena_table(tmp_path, capsys, t, stretch):
    """Particles carrying the table's values at x = 2 + stretch * x_table: zero error; at t = 0.1
    the solution is the t = 0.2 one compressed by 2 in x (self-similar in x / t)."""
    ref = _reference_table()
    keep = np.abs(ref["x"]) < 0.3                        # inside the wave region at t = 0.2
    x = 2.0 + stretch * ref["x"][keep]
    n = len(x)
    vel = np.column_stack([ref["vx"][keep], ref["vy"][keep], np.zeros(n)])
    B = np.column_stack([np.full(n, 0.75), ref["By"][keep], np.zeros(n)])
    cfg = {"ic": {"generator": "brio-wu", "rho_left": 1.0, "P_left": 1.0, "P_right": 0.1, "Bx": 0.75,
                  "By_left": 1.0, "By_right": -1.0, "gamma": 2.0}, "eos": {"type": "adiabatic", "gamma": 2.0}}
    path = _write(tmp_path / "bw.h5", x, ref["rho"][keep], vel, ref["P"][keep], cfg=cfg, time=t, B=B,
                  gamma=2.0)
    assert run_cli("profile", path, "--exact", "brio-wu", "--quantity", "rho,vx,vy,By,P,u") == 0
    out = capsys.readouterr().out
    l1 = _l1_lines(out)
    assert set(l1) == {"rho", "vx", "vy", "By", "P", "u"}
    for q, v in l1.items():
        assert v < 1e-9, (q, v)
    assert "wave region" in out


def test_brio_wu_refuses_other_states(tmp_path, capsys):
    cfg = {"ic": {"generator": "brio-wu", "gamma": 5.0 / 3.0, "By_left": 0.5},
           "eos": {"type": "adiabatic", "gamma": 5.0 / 3.0}}
    x = np.linspace(1.9, 2.1, 50)
    B = np.column_stack([np.full(50, 0.75), np.ones(50), np.zeros(50)])
    path = _write(tmp_path / "bw.h5", x, np.ones(50), np.zeros(50), np.ones(50), cfg=cfg, time=0.1, B=B)
    assert run_cli("profile", path, "--exact", "brio-wu") == 2
    _one_line(capsys, "gamma 1.66667", "By_left 0.5", "standard states")


def test_sedov_jump_conditions_and_radius(tmp_path, capsys):
    gamma, E, rho0 = 5.0 / 3.0, 1.0, 1.0
    R = 0.3
    t = (R / 1.152) ** 2.5 * (rho0 / E) ** 0.5           # R = 1.152 (E t^2 / rho0)^(1/5)
    D = 0.4 * R / t
    rng = np.random.default_rng(2)
    n = 400
    dirs = rng.normal(size=(n, 3))
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    # 0.1 % behind the shock: within 1 % of the jump values (the profile's slope there)
    r = 0.999 * R
    pos = 0.5 + r * dirs
    rho = np.full(n, rho0 * (gamma + 1) / (gamma - 1))
    vel = (2.0 / (gamma + 1) * D) * dirs
    P = np.full(n, 2.0 / (gamma + 1) * rho0 * D * D)
    cfg = {"ic": {"generator": "sedov", "energy": E, "rho": rho0, "gamma": gamma},
           "eos": {"type": "adiabatic", "gamma": gamma}}
    path = _write(tmp_path / "sedov.h5", pos[:, 0], rho, vel, P, cfg=cfg, time=t, box=(1.0, 1.0, 1.0),
                  pos=pos, gamma=gamma)
    assert run_cli("profile", path, "--exact", "sedov", "-o", tmp_path / "s.png") == 0
    out = capsys.readouterr().out
    l1 = _l1_lines(out)
    assert l1["rho"] < 0.012 * rho[0] and l1["vr"] < 0.005 * vel[0] @ dirs[0] and l1["P"] < 0.01 * P[0], l1
    m = re.search(r"against Sedov-Taylor (\S+)", out)
    assert m and float(m.group(1)) == pytest.approx(R, rel=1e-3)
    # outside the shock: gas at rest with rho0 and no pressure; an offset shows as itself
    pos = 0.5 + 0.4 * dirs
    path = _write(tmp_path / "ambient.h5", pos[:, 0], np.full(n, rho0 + 0.01), np.zeros((n, 3)),
                  np.zeros(n), cfg=cfg, time=t, box=(1.0, 1.0, 1.0), pos=pos, gamma=gamma)
    assert run_cli("profile", path, "--exact", "sedov") == 0
    l1 = _l1_lines(capsys.readouterr().out)
    assert l1["rho"] == pytest.approx(0.01, rel=1e-9) and l1["vr"] == 0.0 and l1["P"] == 0.0


def _one_line(capsys, *words):
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gdsph: error: "), err
    assert "Traceback" not in err
    for w in words:
        assert w in lines[0], (w, lines[0])


def test_wrong_scene_and_bad_input_exit_2(toro_snapshot, tmp_path, capsys):
    path, kw = toro_snapshot
    _write(path, **kw)
    assert run_cli("profile", path, "--exact", "sedov") == 2
    _one_line(capsys, "not a sedov snapshot", "ic.generator 'sod'")
    assert run_cli("profile", path, "--exact", "brio-wu") == 2
    _one_line(capsys, "not a brio-wu snapshot")
    assert run_cli("profile", path, "--exact", "sod", "--quantity", "rho,By") == 2
    _one_line(capsys, "--quantity", "'By'", "rho, vx, P, u")
    assert run_cli("profile", path, "--exact", "kh") == 2
    _one_line(capsys, "--exact", "sod")
    kw["cfg"] = None
    _write(path, **kw)
    assert run_cli("profile", path, "--exact", "sod") == 2
    _one_line(capsys, "no stored configuration")
    kw["cfg"], kw["time"] = _sod_cfg(), 5.0              # waves of the two interfaces have met
    _write(path, **kw)
    assert run_cli("profile", path, "--exact", "sod") == 2
    _one_line(capsys, "t = 5", "interact")
    assert run_cli("profile", tmp_path / "missing.h5", "--exact", "sod") == 2
    _one_line(capsys, "missing.h5")


def test_tiny_sod_run(tiny_sod, tmp_path, capsys):
    """End to end on a real run: three L1 lines, a figure with one panel per quantity. The bound
    is the jump: a run that resolved nothing would be off by O(0.1-1) over the waves' width."""
    out = tmp_path / "profile.png"
    assert run_cli("profile", tiny_sod / "snapshot_0001.h5", "--exact", "sod", "-o", out) == 0
    text = capsys.readouterr().out
    l1 = _l1_lines(text)
    assert list(l1) == ["rho", "vx", "P"]
    assert 0 < l1["rho"] < 0.05 and 0 < l1["vx"] < 0.1 and 0 < l1["P"] < 0.05, l1
    assert "t = 0.05" in text and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
