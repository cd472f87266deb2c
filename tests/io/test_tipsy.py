"""Tipsy I/O (issue 16 item 5): tipsy binaries written here by hand with struct / numpy, in
GASOLINE units from a .param (dKpcUnit = 1e-3, dMsolUnit = 1: 1 pc, 1 Msun, G = 1), converted
to a gdsph IC and checked against cgs values computed here from the definitions and the
constants written out (CODATA 2018, IAU 2015), not taken from the code."""
from __future__ import annotations

import math
import struct

import h5py
import numpy as np
import pytest
import yaml

from gdsph_cli import cli as cli_mod
from gdsph_cli.errors import InputError
from gdsph_cli.io import tipsy
from gdsph_cli.io.snapshot import read_snapshot, write_snapshot

# by hand: G (CODATA 2018), GM_sun (IAU 2015), pc = 648000/pi au, k_B, m_H as gdsph takes it
G = 6.67430e-8
MSUN = 1.3271244e26 / G                       # 1.98841e33 g
PC = 648000.0 / math.pi * 1.495978707e13      # 3.0857e18 cm
KB = 1.380649e-16
MH = 1.6735575e-24
V_U = math.sqrt(G * MSUN / PC)                # 6.558e3 cm/s = 0.0656 km/s
T_U = PC / V_U
B_U = math.sqrt(4.0 * math.pi * MSUN / PC ** 3) * V_U   # sqrt(4 pi rho_u) v_u, gauss

PARAM = "dKpcUnit = 1e-3   # 1 pc\ndMsolUnit = 1.0\ndMeanMolWeight = 2.0\ndConstGamma = 1.4\n"


def gas_rows(n: int, seed: int = 3) -> np.ndarray:
    """n gas rows (12 float32) with O(1) values inside the box [-0.5, 0.5)^3."""
    rng = np.random.default_rng(seed)
    g = np.zeros((n, 12), dtype=np.float32)
    g[:, 0] = 1.0 / n
    g[:, 1:4] = rng.uniform(-0.45, 0.45, (n, 3))
    g[:, 4:7] = rng.normal(size=(n, 3))
    g[:, 7] = 1.0                       # rho
    g[:, 8] = rng.uniform(10.0, 100.0, n)   # temp, K
    g[:, 9] = 0.2                       # hsmooth (the softening in GASOLINE)
    return g


def write_by_hand(path, gas, dark=None, *, bo=">", pad=True, time=0.25):
    dark = np.zeros((0, 9), np.float32) if dark is None else dark
    n = len(gas) + len(dark)
    head = struct.pack(bo + "diiiii", time, n, 3, len(gas), len(dark), 0)
    with open(path, "wb") as f:
        f.write(head + (struct.pack(bo + "i", 0) if pad else b""))
        f.write(gas.astype(bo + "f4").tobytes())
        f.write(dark.astype(bo + "f4").tobytes())


def aux_by_hand(path, values, bo=">", n=None):
    values = np.asarray(values)
    with open(path, "wb") as f:
        f.write(struct.pack(bo + "i", len(values) if n is None else n))
        f.write(values.astype(bo + "f4").tobytes())


def main(*argv) -> int:
    with pytest.raises(SystemExit) as ei:
        cli_mod.main([str(a) for a in argv])
    return ei.value.code


def one_error_line(capsys, status) -> str:
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln]
    assert status == 2, err
    assert len(err) == 1 and "Traceback" not in err[0], err
    return err[0]


def test_units_by_hand():
    u = tipsy.GasolineUnits(1e-3, 1.0)
    assert u.mass_g == pytest.approx(1.98841e33, rel=1e-5)
    assert u.length_cm == pytest.approx(3.0857e18, rel=1e-4)
    assert u.velocity_cm_s == pytest.approx(V_U, rel=1e-12)
    assert u.velocity_cm_s / 1e5 == pytest.approx(0.0656, rel=1e-3)      # km/s
    assert u.time_s == pytest.approx(T_U, rel=1e-12)
    assert u.gauss == pytest.approx(B_U, rel=1e-12)
    assert u.gauss == pytest.approx(1.9126e-7, rel=1e-3)


@pytest.mark.parametrize("bo,pad", [(">", True), ("<", True), ("<", False), (">", False)])
def test_ic_convert_values_in_cgs(tmp_path, monkeypatch, bo, pad):
    """The IC's /Units are the tipsy units; mass, box, velocity, u and B in cgs by hand."""
    monkeypatch.chdir(tmp_path)
    n = 64
    gas = gas_rows(n)
    write_by_hand("c.00000", gas, bo=bo, pad=pad)
    (tmp_path / "c.00000.param").write_text(PARAM + "bPeriodic = 1\ndPeriod = 1.0\nbPackedVector = 1\n")
    B = np.tile([0.0, 0.1, 0.3], (n, 1))
    aux_by_hand("c.00000.BField", B, bo)               # packed, as the .param says
    h = np.full(n, 0.15)
    aux_by_hand("c.00000.smoothlength", h, bo)
    assert main("ic", "convert", "c.00000", "-o", "c.h5") == 0
    with h5py.File("c.h5") as f:
        units = dict(f["Units"].attrs)
    assert units["UnitLength_in_cm"] == pytest.approx(PC, rel=1e-12)
    assert units["UnitMass_in_g"] == pytest.approx(MSUN, rel=1e-12)
    assert units["UnitVelocity_in_cm_per_s"] == pytest.approx(V_U, rel=1e-12)
    assert units["UnitMagneticField_in_gauss"] == pytest.approx(B_U, rel=1e-12)
    s = read_snapshot("c.h5")
    assert s.kind == "ic" and s.n == n and s.time == 0.25
    assert s.arrays["mass"].sum() * units["UnitMass_in_g"] == pytest.approx(MSUN, rel=1e-6)  # 1 Msun
    assert np.allclose(s.box * units["UnitLength_in_cm"], PC) and s.periodic.all()       # 1 pc box
    # GASOLINE's box is centred on 0, gdsph's starts at 0
    assert np.allclose(s.arrays["pos"], gas[:, 1:4] + 0.5, atol=1e-7)
    assert np.allclose(s.arrays["vel"] * units["UnitVelocity_in_cm_per_s"], gas[:, 4:7] * V_U, rtol=1e-6)
    u_cgs = KB * gas[:, 8].astype(float) / ((1.4 - 1.0) * 2.0 * MH)
    assert np.allclose(s.arrays["u"] * V_U ** 2, u_cgs, rtol=1e-6)
    assert np.allclose(s.arrays["B"] * units["UnitMagneticField_in_gauss"], B * B_U, rtol=1e-6)
    assert np.allclose(s.arrays["h"], 0.15)            # FILE.smoothlength, not hsmooth (softening)
    assert np.array_equal(s.arrays["ids"], np.arange(1, n + 1))
    assert s.cfg["units"]["time_s"] == pytest.approx(T_U, rel=1e-12)
    assert s.cfg["eos"]["gamma"] == 1.4


def test_vector_layouts_and_component_files_agree(tmp_path):
    """FILE.BField all-x-then-y-then-z (GASOLINE default), packed, and FILE.BFieldx|y|z."""
    n = 8
    gas = gas_rows(n)
    B = np.arange(3 * n, dtype=float).reshape(n, 3) / 10.0
    out = {}
    for kind in ("split", "packed", "components"):
        d = tmp_path / kind
        d.mkdir()
        write_by_hand(d / "f", gas, bo="<", pad=False)
        (d / "f.param").write_text(PARAM + ("bPackedVector = 1\n" if kind == "packed" else ""))
        if kind == "split":
            aux_by_hand(d / "f.BField", B.T.ravel(), "<", n=n)
        elif kind == "packed":
            aux_by_hand(d / "f.BField", B.ravel(), "<", n=n)
        else:
            for c in range(3):
                aux_by_hand(d / f"f.BField{'xyz'[c]}", B[:, c], ">")   # ChaNGa: XDR arrays
        ic, _ = tipsy.to_icdata(str(d / "f"), str(d / "f.param"))
        out[kind] = ic.arrays["B"]
    for kind, b in out.items():
        assert np.allclose(b, B, rtol=1e-6), kind


def test_aux_over_all_particles_keeps_the_gas(tmp_path):
    """Aux arrays hold all n particles, gas first: the first ngas values are the gas's."""
    gas, dark = gas_rows(5), np.ones((3, 9), np.float32)
    write_by_hand(tmp_path / "f", gas, dark)
    (tmp_path / "f.param").write_text(PARAM)
    aux_by_hand(tmp_path / "f.smoothlength", [0.1, 0.2, 0.3, 0.4, 0.5, 9.0, 9.0, 9.0])
    with pytest.raises(InputError, match="3 star|3 dark.*--gas-only"):
        tipsy.to_icdata(str(tmp_path / "f"), str(tmp_path / "f.param"))
    ic, _ = tipsy.to_icdata(str(tmp_path / "f"), str(tmp_path / "f.param"), gas_only=True)
    assert np.allclose(ic.arrays["h"], [0.1, 0.2, 0.3, 0.4, 0.5])
    assert not ic.periodic.any()                       # isolated: a box 2h clear of the gas
    assert np.all(ic.arrays["pos"] >= 2 * 0.5 - 1e-12)


def test_aux_n_mismatch_names_the_file(tmp_path):
    write_by_hand(tmp_path / "f", gas_rows(6))
    (tmp_path / "f.param").write_text(PARAM)
    aux_by_hand(tmp_path / "f.BField", np.zeros(3 * 5), n=5)
    with pytest.raises(InputError) as ei:
        tipsy.to_icdata(str(tmp_path / "f"), str(tmp_path / "f.param"))
    msg = str(ei.value)
    assert msg.startswith(f"{tmp_path / 'f.BField'}: N = 5") and "expected 6" in msg


def test_round_trip_snapshot_tipsy_snapshot(tmp_path, monkeypatch):
    """gdsph snapshot (units pc, Msun, yr: not GASOLINE's time unit) -> tipsy -> gdsph: the
    physical values survive; the tipsy temperature is checked by hand."""
    monkeypatch.chdir(tmp_path)
    rng = np.random.default_rng(7)
    n = 27
    L, M, T = PC, MSUN, 3.15576e7 * 1e5                # 1 pc, 1 Msun, 1e5 yr
    box = np.array([1.0, 1.0, 0.5])
    arrays = {"pos": rng.uniform(0, 1, (n, 3)) * box, "vel": rng.normal(size=(n, 3)),
              "mass": np.full(n, 1.0 / n), "ids": np.arange(10, 10 + n, dtype=np.int64),
              "u": rng.uniform(0.5, 2.0, n), "h": rng.uniform(0.1, 0.2, n),
              "rho": rng.uniform(0.5, 2.0, n), "B": rng.normal(size=(n, 3))}
    units = {"length_cm": L, "mass_g": M, "time_s": T}
    cfg = {"eos": {"gamma": 5.0 / 3.0}, "units": units}
    write_snapshot("snap.h5", arrays, time=0.5, box=box, periodic=[True] * 3, cfg=cfg, units=units)
    assert main("convert", "snap.h5", "--to", "tipsy", "-o", "snap.std") == 0
    t = tipsy.read_tipsy("snap.std")
    assert t.byteorder == ">" and t.padded and len(t.gas) == n
    v_u = math.sqrt(G * M / L)
    temp = arrays["u"] * (L / T) ** 2 * (2.0 / 3.0) * MH / KB
    assert np.allclose(t.gas_column("temp"), temp, rtol=1e-6)
    assert np.allclose(t.gas[:, 4:7], arrays["vel"] * (L / T) / v_u, rtol=1e-6)
    assert t.time == pytest.approx(0.5 * T / (L / v_u), rel=1e-12)
    assert "dKpcUnit = 0.001" in (tmp_path / "snap.std.param").read_text()
    assert main("ic", "convert", "snap.std", "-o", "back.h5") == 0
    s = read_snapshot("back.h5")
    su = s.units
    assert np.allclose(s.box * su["UnitLength_in_cm"], box * L)
    assert np.allclose(np.mod(s.arrays["pos"], s.box) * su["UnitLength_in_cm"], arrays["pos"] * L,
                       rtol=1e-6, atol=1e-6 * L)
    assert np.allclose(s.arrays["vel"] * su["UnitVelocity_in_cm_per_s"], arrays["vel"] * L / T, rtol=1e-6)
    assert np.allclose(s.arrays["u"] * su["UnitVelocity_in_cm_per_s"] ** 2, arrays["u"] * (L / T) ** 2,
                       rtol=1e-6)
    gauss = math.sqrt(4 * math.pi * M / (L * T * T))
    assert np.allclose(s.arrays["B"] * su["UnitMagneticField_in_gauss"], arrays["B"] * gauss, rtol=1e-6)
    assert np.allclose(s.arrays["mass"] * su["UnitMass_in_g"], arrays["mass"] * M, rtol=1e-6)
    assert np.allclose(s.arrays["h"], arrays["h"], rtol=1e-6)
    assert np.array_equal(s.arrays["ids"], arrays["ids"])
    assert s.time * su["UnitTime_in_s"] == pytest.approx(0.5 * T, rel=1e-6)


def test_bad_input_is_one_line_exit_2(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    write_by_hand("f", gas_rows(4))
    (tmp_path / "f.param").write_text(PARAM)
    data = (tmp_path / "f").read_bytes()
    (tmp_path / "cut").write_bytes(data[:-7])                 # truncated
    (tmp_path / "cut.param").write_text(PARAM)
    msg = one_error_line(capsys, main("ic", "convert", "cut"))
    assert "cut: " in msg and "bytes" in msg and "header" in msg
    (tmp_path / "junk").write_bytes(b"\x7f" * 100)            # no consistent header
    msg = one_error_line(capsys, main("ic", "convert", "junk", "--param", "f.param"))
    assert "junk: header is not a tipsy header in either byte order" in msg
    msg = one_error_line(capsys, main("ic", "convert", "nope"))
    assert msg == "gdsph: error: nope: file not found"
    (tmp_path / "nounits.param").write_text("dMsolUnit = 1\n")
    msg = one_error_line(capsys, main("ic", "convert", "f", "--param", "nounits.param"))
    assert "nounits.param: no dKpcUnit" in msg
    (tmp_path / "f.BFieldx").write_bytes(struct.pack(">i", 4) + b"\0" * 16)
    msg = one_error_line(capsys, main("ic", "convert", "f"))
    assert "f.BFieldy" in msg and "not found" in msg
    (tmp_path / "f.BFieldx").unlink()
    msg = one_error_line(capsys, main("ic", "sod", "f"))
    assert "gdsph ic convert FILE" in msg


def test_run_takes_a_step_from_a_converted_tipsy_file(tmp_path, monkeypatch):
    """`gdsph run --ic OUT.h5` loads the converted file and steps (a 6^3 lattice, hydro)."""
    monkeypatch.chdir(tmp_path)
    nx = 6
    g = (np.arange(nx) + 0.5) / nx - 0.5
    pos = np.stack([a.ravel() for a in np.meshgrid(g, g, g, indexing="ij")], axis=1)
    gas = np.zeros((nx ** 3, 12), np.float32)
    gas[:, 0] = 1.0 / nx ** 3
    gas[:, 1:4] = pos
    gas[:, 8] = 50.0
    gas[:, 9] = 2.0 / nx
    write_by_hand("lat", gas, bo="<", pad=False)
    (tmp_path / "lat.param").write_text(PARAM + "bPeriodic = 1\n")
    assert main("ic", "convert", "lat", "-o", "lat.h5") == 0
    params = {"ic": {"generator": "sod"}, "eos": {"gamma": 1.4},     # units: the file's
              "sph": {"kernel": "cubic", "neighbours": 58}, "parallel": {"threads": 1},
              "time": {"t_end": 1.0, "max_steps": 1}, "output": {"dir": "out"}}
    (tmp_path / "p.yaml").write_text(yaml.safe_dump(params))
    assert main("run", "p.yaml", "--ic", "lat.h5", "-q") == 0
    rows = (tmp_path / "out" / "log.csv").read_text().splitlines()
    assert len(rows) >= 3                                      # header, step 0, step 1
    used = yaml.safe_load((tmp_path / "out" / "used_params.yaml").read_text())["units"]
    assert used["length_cm"] == pytest.approx(PC, rel=1e-12)
    assert used["time_s"] == pytest.approx(T_U, rel=1e-12)


def test_cloud_in_gasoline_units(tmp_path):
    """Issue 16's acceptance: the cloud of the paper's Sect. 4 written as a GASOLINE set-up would
    write it (1 pc, 1 Msun, G = 1; box centred on the origin; B in GASOLINE's unit) converts to
    the cloud in cgs: 1 Msun in the sphere (g), a 0.15 pc box (cm), v = Omega z x r with
    P = 4.7e5 yr (cm/s), B_z = 607.2 uG / mu at mu = 10 (gauss). Everything by hand here."""
    yr = 3.15576e7
    R, L = 0.015, 0.15                                  # pc = the length unit
    k = np.arange(-6, 6) + 0.5
    g3 = np.stack(np.meshgrid(k, k, k, indexing="ij"), -1).reshape(-1, 3) * (2 * R / 12)
    ball = g3[np.einsum("ij,ij->i", g3, g3) < R * R]
    n = len(ball)
    omega = 2 * math.pi / (4.7e5 * yr) * T_U            # rad per GASOLINE time unit
    gas = np.zeros((n, 12), dtype=np.float32)
    gas[:, 0] = 1.0 / n                                 # Msun
    gas[:, 1:4] = ball
    gas[:, 4] = -omega * ball[:, 1]
    gas[:, 5] = omega * ball[:, 0]
    gas[:, 7] = 1.0 / (4 / 3 * math.pi * R ** 3)
    gas[:, 8] = 10.0
    gas[:, 9] = 1e-3
    path = tmp_path / "cloud.std"
    write_by_hand(path, gas)
    B_gauss = 607.2e-6 / 10.0
    aux_by_hand(tmp_path / "cloud.std.BFieldz", np.full(n, B_gauss / B_U))
    aux_by_hand(tmp_path / "cloud.std.BFieldx", np.zeros(n))
    aux_by_hand(tmp_path / "cloud.std.BFieldy", np.zeros(n))
    param = tmp_path / "cloud.param"
    param.write_text(PARAM + f"bPeriodic = 1\ndPeriod = {L}\n")
    ic, sections = tipsy.to_icdata(str(path), str(param))
    u = sections["units"]
    v_u = u["length_cm"] / u["time_s"]
    assert ic.arrays["mass"].sum() * u["mass_g"] == pytest.approx(1.98841e33, rel=1e-6)
    assert np.allclose(ic.box * u["length_cm"], 0.15 * PC, rtol=1e-6)
    centre = 0.5 * ic.box
    r = (ic.arrays["pos"] - centre) * u["length_cm"]                       # cm
    om = 2 * math.pi / (4.7e5 * yr)                                         # s^-1
    assert np.allclose(ic.arrays["vel"][:, 0] * v_u, -om * r[:, 1], rtol=1e-5, atol=1e-3)
    assert np.allclose(ic.arrays["vel"][:, 1] * v_u, om * r[:, 0], rtol=1e-5, atol=1e-3)
    # B in gauss: code B x sqrt(4 pi P_u) of the converted run's units
    from gdsph_cli.units import UnitSystem
    gauss = UnitSystem(u["length_cm"], u["mass_g"], u["time_s"]).gauss
    assert np.allclose(ic.arrays["B"][:, 2] * gauss, 60.72e-6, rtol=1e-5)
    assert np.allclose(ic.arrays["B"][:, :2], 0.0)
