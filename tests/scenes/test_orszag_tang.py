"""Orszag-Tang vortex (Wissing & Shen 2020 Sect. 3.4; Price et al. 2018) at CI size.

Issue bars: the mean eps_divB = h|div B|/|B| (log.csv divB_mean; |B| is non-zero almost
everywhere in this problem) stays at or below 10^-2.5 (paper: 10^-3.5 - 10^-2.5), and the
energy budget closes: AV, resistivity and conduction conserve E_tot, the hyperbolic cleaning
moves energy between E_mag and E_psi and only its damping removes it (E_clean; Tricco & Price
2012), the tensile correction does the work W_tensile, so E_tot + E_psi + E_clean - W_tensile
is constant up to the semi-discrete residual of the ideal terms (test below).

CI size: nx = 16 for the budget (51 s on 2 cores; nx = 32 took 313 s and the check is as sharp at
16, measured below); the divergence bar runs in `scripts/validate/orszag_tang.py` (see below).

Measured after the cleaning fix of 2026-12-16 (which had left psi undamped): nx = 32, t = 0.5:
mean eps_divB max 10^-1.74 (the bar is not met; it was a strict xfail here); validate script, nx = 64 to
t = 1: 0.0028 at t = 0.25, 0.0099 at 0.5, 0.012 at 1 (GDSPH; TSPH 0.0035, 0.012, 0.013).
The budget at nx = 32, t = 0.25 (docs/validation/energy_budget/): the sum drifts by -7.6e-4
E_tot(0) (GDSPH) and -2.0e-4 (TSPH) at any Courant factor, the integral of R_W (+ R_G) to 1-4 %.
GDSPH at Courant 0.1 and t = 0.25 (2026-12-25): nx = 16, -8.66e-4 measured against -8.78e-4
explained (largest gap over the run 1.3 % of the residual); nx = 24, -8.20e-4 / -8.33e-4 (1.4 %).
"""
import numpy as np
import pytest

from gdsph_cli.analysis.runs import run_scene

SCENE = "orszag-tang"
NX = 16    # the budget's resolution (see the module docstring)


# The divergence bar (mean eps_divB <= 10^-2.5 to t = 0.5) is not met at CI size (10^-1.74 at
# nx = 32): it was a strict xfail here (105 s of CI) and is checked, PASS/FAIL, by
# `scripts/validate/orszag_tang.py` (nx = 64 to t = 1), which kept CI under 30 minutes.


def _budget_run(tmp_path, formulation, courant, induction="antisymmetric"):
    """OT nx = NX to t = 0.25 with full-state snapshots every 0.025: log.csv and, at each
    snapshot, the semi-discrete residual rate R = R_W (+ R_G) of the ideal terms, integrated."""
    from gdsph_cli.analysis.energy_budget import explained_residual
    r = run_scene(SCENE, {"ic.nx": NX, "sph.formulation": formulation, "mhd.induction": induction,
                          "time.t_end": 0.25, "time.courant": courant,
                          "output": {"snapshot_dt": 0.025, "fields": "all"}}, outdir=tmp_path)
    ts, measured, explained = explained_residual(r.cfg, r.snapshots, r.log)
    return r.log, ts, measured, explained


# GDSPH only in CI (the default formulation, with both residual terms R_W and R_G; 51 s on 2
# cores at nx = 16): TSPH, with issue 13's bar |S - S(0)| <= 3e-4 E_tot(0), is the same check in
# `scripts/validate/energy_budget.py --explain` (PASS/FAIL), which kept CI under 30 minutes.
@pytest.mark.slow
@pytest.mark.parametrize("formulation", ["gdsph"])
def test_orszag_tang_energy_budget_closes_up_to_the_known_residual(tmp_path, formulation):
    """E_tot + E_psi + E_clean - W_tensile (log.csv, docs/physics.md 10) changes only by the
    semi-discrete residual of the ideal terms, R_W + R_G (analysis/energy_budget.py: E_mag's
    summation density against the averaged-kernel operators; R_G only for the paper's GDSPH
    induction weights), evaluated independently of the pair loop on full-state snapshots and
    integrated in time. Measured (scripts/validate/energy_budget.py --explain, Courant 0.1):
    GDSPH -7.55e-4 E_tot(0) against -7.61e-4 explained at t = 0.25, TSPH -2.02e-4 against
    -2.09e-4; what remains is the time-integration error."""
    log, ts, measured, explained = _budget_run(tmp_path, formulation, 0.1)
    E0 = abs(log["E_tot"][0])
    print(formulation, "measured", measured / E0, "explained", explained / E0)
    scale = np.abs(explained).max()
    assert scale > 1e-5 * E0                       # the residual is there and sizeable
    assert np.abs(measured - explained).max() <= 0.1 * scale
