"""Orszag-Tang vortex (Wissing & Shen 2020 Sect. 3.4; Price et al. 2018) at CI size.

Issue bars: the mean eps_divB = h|div B|/|B| (log.csv divB_mean; |B| is non-zero almost
everywhere in this problem) stays at or below 10^-2.5 (paper: 10^-3.5 - 10^-2.5), and the
energy bookkeeping holds: AV, resistivity and conductivity conserve E_tot, divergence cleaning
is the one term that removes field energy from it (Tricco & Price 2012), so
E_tot(t) - E_tot(0) = -E_clean(t) within 10 % of E_clean.

CI size: nx = 32 (32 x 37 x 12 = 14208 particles) to t = 0.5, when the shocks have formed
(Orszag & Tang 1979; paper Fig. 5 at t = 0.5). One run shared by both tests.

Measured after the cleaning fix of 2026-12-16 (which had left psi undamped): nx = 32, t = 0.5:
mean eps_divB max 10^-1.74 (the bar is not met: strict xfail); validate script, nx = 64 to
t = 1: 0.0028 at t = 0.25, 0.0099 at 0.5, 0.012 at 1 (GDSPH; TSPH 0.0035, 0.012, 0.013).
The budget: besides cleaning, the tensile correction does work W_tensile (log.csv) and the
dB/dt form with the averaged kernel is not exactly energy-conserving, so at nx = 32, t = 0.25
dE_tot = -1.84e-5 against -E_clean = -2.6e-6 (strict xfail).
"""
from pathlib import Path

import numpy as np
import pytest
import yaml

import gdsph_cli
from gdsph_cli import config, driver
from gdsph_cli.io.log import read_log

SCENE = Path(gdsph_cli.__file__).parent / "params" / "orszag-tang.yaml"
NX, T_END = 32, 0.5
EPS_BAR = 10.0 ** -2.5


@pytest.fixture(scope="module")
def ot_log(tmp_path_factory):
    d = yaml.safe_load(SCENE.read_text())
    d["ic"].update(nx=NX)
    d["time"].update(t_end=T_END)
    out = tmp_path_factory.mktemp("orszag_tang")
    d["output"] = {"dir": str(out), "snapshot_dt": None}
    d["parallel"] = {"threads": 1}
    assert driver.run(config.config_from_dict(d, "<orszag-tang>"), outdir=str(out), quiet=True) == 0
    rows = read_log(str(out / "log.csv"))
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="issue bar <eps_divB> <= 10^-2.5 not met: at nx = 32 the "
                   "mean reaches 10^-1.74; nx = 64: above 10^-2.5 from t = 0.25 (0.012 at t = 1)")
def test_orszag_tang_divergence_error(ot_log):
    log = ot_log
    assert log["time"][-1] == pytest.approx(T_END)
    assert np.all(np.isfinite(log["E_tot"]))
    eps = log["divB_mean"]
    print(f"mean eps_divB: max 10^{np.log10(eps.max()):.2f}, end 10^{np.log10(eps[-1]):.2f}")
    assert eps.max() <= EPS_BAR


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="issue bar not met: in Orszag-Tang E_tot changes by more "
                   "than the cleaning removes (nx = 32, t = 0.25, Courant 0.2: dE_tot = -1.84e-5, "
                   "-E_clean = -2.6e-6): the tensile correction (W_tensile in log.csv) and the "
                   "averaged-kernel dB/dt form are not energy-conserving")
def test_orszag_tang_energy_bookkeeping(tmp_path):
    """Checked with the Courant factor 0.2 (at 0.4 the cleaning wave is under-resolved in time,
    see test_advection_loop.py)."""
    d = yaml.safe_load(SCENE.read_text())
    d["ic"].update(nx=NX)
    d["time"].update(t_end=0.25, courant=0.2)
    d["output"] = {"dir": str(tmp_path), "snapshot_dt": None}
    d["parallel"] = {"threads": 1}
    assert driver.run(config.config_from_dict(d, "<orszag-tang>"), outdir=str(tmp_path), quiet=True) == 0
    rows = read_log(str(tmp_path / "log.csv"))
    log = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    dE = log["E_tot"][-1] - log["E_tot"][0]
    removed = log["E_clean"][-1]
    print(f"E_tot(t) - E_tot(0) = {dE:.4e}, -E_clean = {-removed:.4e}, "
          f"W_tensile = {log['W_tensile'][-1]:.4e}, E_tot(0) = {log['E_tot'][0]:.6f}")
    assert removed > 0.0
    assert abs(dE + removed) <= 0.1 * abs(removed)
