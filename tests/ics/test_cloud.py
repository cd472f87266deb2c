"""The magnetised cloud IC (issue 16, physics.md 11) against the numbers physics.md 11.2 derives by
hand from the paper's set-up, and the unit machinery that lets its parameter file be physical."""
from __future__ import annotations

import math

import numpy as np
import pytest

from gdsph_cli import config as C
from gdsph_cli import units as U
from gdsph_cli.errors import InputError
from gdsph_cli.ics import get_generator
from gdsph_cli.ics.cloud import CLOUD_UNITS

YR = 3.15576e7


@pytest.fixture(scope="module")
def cloud25():
    g = get_generator("cloud")
    return g.build(g.Params(nx=25))


def _system():
    return U.UnitSystem(**CLOUD_UNITS)


def test_code_units_have_G_one():
    u = CLOUD_UNITS
    assert U.G_CGS * u["mass_g"] * u["time_s"] ** 2 / u["length_cm"] ** 3 == pytest.approx(1.0, rel=1e-12)
    # physics.md 11.2: t_ff = 9.600e11 s = 3.042e4 yr for rho_c = 4.789e-18 g/cm^3
    rho_c = 1.98841e33 / (4 / 3 * math.pi * (0.015 * 3.0857e18) ** 3)
    assert rho_c == pytest.approx(4.789e-18, rel=1e-3)


def test_cloud_mass_radius_density(cloud25):
    us = _system()
    a, meta = cloud25.arrays, cloud25.meta
    nc = meta["n_cloud"]
    c = np.asarray(meta["centre"])
    r = np.linalg.norm(a["pos"] - c, axis=1) * us.length_cm / 3.0857e18     # pc
    assert np.all(r[:nc] < 0.015) and np.all(r[nc:] >= 0.015)
    assert a["mass"][:nc].sum() * us.mass_g == pytest.approx(1.98841e33, rel=1e-6)   # 1 Msun
    assert np.ptp(a["mass"]) == 0.0                                               # equal masses
    assert nc ** (1 / 3) == pytest.approx(25, rel=0.03)                           # ~ nx^3
    assert meta["contrast"] == pytest.approx(360, rel=0.01)
    box_pc = cloud25.box * us.length_cm / 3.0857e18
    assert np.allclose(box_pc, 0.15, rtol=1e-4) and cloud25.periodic.all()
    # the medium's particles fill the box: density from the count, as the contrast says
    V_out = (0.15 * 3.0857e18) ** 3 - 4 / 3 * math.pi * (0.015 * 3.0857e18) ** 3
    rho_out = (len(r) - nc) * a["mass"][0] * us.mass_g / V_out
    assert rho_out == pytest.approx(4.789e-18 / 360, rel=0.011)


def test_rotation(cloud25):
    """v = Omega z x r in the cloud with P = 4.7e5 yr; E_rot/E_grav = 0.045 (physics.md 11.1)."""
    us = _system()
    a, meta = cloud25.arrays, cloud25.meta
    nc = meta["n_cloud"]
    d = a["pos"][:nc] - np.asarray(meta["centre"])
    v = a["vel"][:nc]
    omega = (2 * math.pi / (4.7e5 * YR)) * us.time_s                            # code units
    assert np.allclose(v[:, 0], -omega * d[:, 1], rtol=0, atol=1e-12)
    assert np.allclose(v[:, 1], omega * d[:, 0], rtol=0, atol=1e-12)
    assert np.all(v[:, 2] == 0) and np.all(a["vel"][nc:] == 0)
    # E_rot/E_grav of the particles: sum m v^2/2 over 3/5 G M^2 / R (G = 1 in these units)
    e_rot = 0.5 * np.sum(a["mass"][:nc] * np.einsum("ij,ij->i", v, v))
    assert e_rot / (0.6 * 1.0 ** 2 / 1.0) == pytest.approx(0.045, rel=0.03)


@pytest.mark.parametrize("mu", [75.0, 20.0, 10.0, 5.0, 2.0])
def test_field_from_mass_to_flux_ratio(mu):
    """B0 in the cloud within 1 % of 607.2 uG / mu (physics.md 11.2), along z, uniform."""
    g = get_generator("cloud")
    ic = g.build(g.Params(nx=12, mu=mu))
    B = ic.arrays["B"] * _system().gauss * 1e6                                    # uG
    assert np.allclose(B[:, :2], 0.0)
    assert np.allclose(B[:, 2], 607.2 / mu, rtol=0.01)


def test_hydro_cloud_has_no_field():
    g = get_generator("cloud")
    ic = g.build(g.Params(nx=12, mu=math.inf))
    assert np.all(ic.arrays["B"] == 0.0)


# --- units: the scene's own, and quantities with units in a parameter file ---------------

def test_quantities_by_hand():
    assert U.parse_quantity("0.2 km/s") == (pytest.approx(2.0e4), (1, 0, -1, 0))
    assert U.parse_quantity("1e-14 g/cm^3") == (pytest.approx(1e-14), (-3, 1, 0, 0))
    assert U.parse_quantity("1e-12 g cm^-3")[0] == pytest.approx(1e-12)
    assert U.parse_quantity("4.7e5 yr")[0] == pytest.approx(4.7e5 * YR)
    assert U.parse_quantity("607 uG") == (pytest.approx(6.07e-4), (0, 0, 0, 1))
    assert U.parse_quantity("0.15 pc")[0] == pytest.approx(0.15 * 3.0857e18, rel=1e-4)
    with pytest.raises(ValueError):
        U.parse_quantity("3 parsecs")
    with pytest.raises(ValueError):
        U.parse_quantity("km/s")


def test_cloud_run_takes_the_scene_units_and_converts_quantities():
    cfg = C.load_config("params/cloud.yaml")
    u = cfg.units
    assert (u.length_cm, u.mass_g, u.time_s) == pytest.approx(
        (CLOUD_UNITS["length_cm"], CLOUD_UNITS["mass_g"], CLOUD_UNITS["time_s"]))
    v_u = u.length_cm / u.time_s
    assert cfg.eos.cs0 == pytest.approx(2.0e4 / v_u, rel=1e-12)
    assert cfg.eos.rho0 == pytest.approx(1e-14 / (u.mass_g / u.length_cm ** 3), rel=1e-12)
    assert cfg.time.rho_max_stop == pytest.approx(1e-12 / (u.mass_g / u.length_cm ** 3), rel=1e-12)
    assert cfg.time.t_end == pytest.approx(6e4 * YR / u.time_s, rel=1e-12)


def test_wrong_dimension_or_units_refused():
    d = {"ic": {"generator": "cloud"}, "eos": {"type": "barotropic", "cs0": "0.2 km",
                                               "rho0": "1e-14 g/cm^3"}}
    with pytest.raises(InputError, match=r"^x.yaml: eos.cs0: expected .*0.2 km/s"):
        C.config_from_dict(d, "x.yaml")
    d["eos"]["cs0"] = "0.2 km/s"
    d["units"] = {"length_cm": 3.0857e18}
    with pytest.raises(InputError, match=r"^x.yaml: units.length_cm: expected 4.62"):
        C.config_from_dict(d, "x.yaml")


def test_ic_file_units_are_taken(tmp_path):
    """A run of an IC file written by `gdsph ic cloud` reads it in the file's units."""
    from gdsph_cli.io.snapshot import write_ic
    g = get_generator("cloud")
    cfg = C.config_from_dict({"ic": {"generator": "cloud", "nx": 12}}, "<t>")
    path = tmp_path / "c.h5"
    write_ic(str(path), g.build(C.ic_params(cfg)), C.config_to_dict(cfg))
    run = C.config_from_dict({"ic": {"file": str(path)}, "time": {"t_end": "1000 yr"}}, "<t>")
    assert run.units.length_cm == pytest.approx(CLOUD_UNITS["length_cm"])
    assert run.time.t_end == pytest.approx(1000 * YR / CLOUD_UNITS["time_s"])
