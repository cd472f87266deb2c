"""Rotor, magnetised blast and MHD Kelvin-Helmholtz (paper Sects. 3.5-3.7) at CI size.

Each runs to the paper's end time (KH: t = 1.2, into the nonlinear growth) at reduced
resolution and is checked against what holds independently of the code:
* finite fields throughout (the run stops loudly otherwise);
* the energy budget: AV, resistivity and conduction conserve E_tot, so
  E_tot + E_psi changes by -E_clean + W_tensile (the psi damping removes field energy, the
  tensile correction does work, physics.md 5.3, 7 and 10) up to what the scheme itself does not conserve:
  the time-integration error and, in the dB/dt form with the averaged kernel gradient, the
  mismatch between the SPH divergence in the induction / magnetic-pressure terms and the
  summation density in E_mag = sum m B^2 / 2 rho. Bounded here by 1e-3 of E_tot(0) (2e-3 for
  the beta_out = 0.02 blast), and where W_tensile dominates, booking it must halve the residual:
  measured
  rotor 2.8e-4, blast (beta_out = 0.02) 1.03e-3 at Courant 0.4, 1.08e-3 at 0.2, 1.10e-3 at 0.1
  (so not a time-step error), blast (2e-3) 1.8e-4, MHD KH 0.7-1.3e-4;
* the rotor spins down (magnetic braking: torsional Alfven waves carry the gas's angular
  momentum into the field, Toth 2000), so the gas's L_z falls;
* MHD KH: the mode grows faster with GDSPH than with TSPH (paper Sect. 3.7, as in hydro), checked
  by scripts/validate/mhd_kh.py (see the end of this file).
scripts/validate/{rotor,blast,mhd_kh}.py run the same at higher resolution with figures.
"""
import numpy as np
import pytest

from gdsph_cli.analysis.runs import run_scene


def _run(scene, tmp, ic, t_end, formulation="gdsph", snapshot_dt=None):
    """The scene with ``ic`` options changed, one formulation, to ``t_end``; the finished Run."""
    overrides = {**{f"ic.{k}": v for k, v in ic.items()}, "sph.formulation": formulation,
                 "time.t_end": t_end, "output": {"snapshot_dt": snapshot_dt}}
    r = run_scene(scene, overrides, outdir=tmp)
    assert r.log["time"][-1] == pytest.approx(t_end)
    return r


def _budget(log, without_tensile=False):
    """|dE_tot - (-E_clean + W_tensile)| / E_tot(0), with dE_tot including the energy held by
    the cleaning field, E_psi (log.csv; the hyperbolic cleaning moves energy between E_mag and
    E_psi, only the damping, E_clean, removes it); with `without_tensile` also the same
    residual with W_tensile left out, to show that booking the correction's work matters."""
    dE = (log["E_tot"][-1] + log["E_psi"][-1]) - (log["E_tot"][0] + log["E_psi"][0])
    booked = -log["E_clean"][-1] + log["W_tensile"][-1]
    print(f"dE_tot = {dE:.4e}, -E_clean + W_tensile = {booked:.4e} "
          f"(E_clean {log['E_clean'][-1]:.3e}, W_tensile {log['W_tensile'][-1]:.3e}), "
          f"E_tot(0) = {log['E_tot'][0]:.5g}; <eps_divB> max {log['divB_mean'].max():.3g}")
    E0 = abs(log["E_tot"][0])
    res = abs(dE - booked) / E0
    if without_tensile:
        return res, abs(dE + log["E_clean"][-1]) / E0
    return res


@pytest.mark.slow
def test_rotor_spins_down_and_keeps_its_energy_budget(tmp_path):
    log = _run("mhd-rotor", tmp_path, {"nx": 24}, 0.15).log
    assert np.all(np.isfinite(log["E_tot"]))
    res, res_no_w = _budget(log, without_tensile=True)
    assert res < 1e-3                       # measured 2.8e-4
    assert res < 0.5 * res_no_w             # the correction's work is what closes it
    print(f"L_z: {log['Lz'][0]:.5g} -> {log['Lz'][-1]:.5g}")
    assert log["Lz"][-1] < 0.9 * log["Lz"][0]


@pytest.mark.slow
@pytest.mark.parametrize("beta_out", [0.02, 2e-3])
def test_blast_keeps_its_energy_budget(tmp_path, beta_out):
    log = _run("mhd-blast", tmp_path, {"nx": 16, "beta_out": beta_out}, 0.02).log
    assert np.all(np.isfinite(log["E_tot"]))
    res, res_no_w = _budget(log, without_tensile=True)
    assert res < 2e-3
    if beta_out < 0.01:
        # strong field: the correction's work dominates the budget (measured residual 1.8e-4
        # with it, 5.2e-4 without); at beta_out = 0.02 the scheme's own mismatch (1.0e-3) is
        # larger than W_tensile, so only the bound applies there
        assert res < 1e-3 and res < 0.5 * res_no_w


# MHD KH (nx = 24, 8 layers, both formulations to t = 1.2: 167 s of CI) left pytest to keep CI
# under 30 minutes: `python scripts/validate/mhd_kh.py --nx 24 --t-end 1.2` checks the same bars,
# PASS/FAIL (budget below 1e-3 of E_tot(0), measured 0.7-1.3e-4; GDSPH's mode ahead of TSPH's).
# The hydro KH claim (tests/scenes/test_kh.py) stays in CI.
