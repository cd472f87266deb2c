"""Field-loop advection, uniform density (Wissing & Shen 2020 Sect. 3.2; Gardiner & Stone 2005).

The loop (A_z = A0 (R0 - r), beta = 2e6, a passive field) is advected with v = (2, 1, 0): after
t = 2 it has crossed the periodic box twice and the exact solution is the initial loop, so any
loss of E_mag is numerical (artificial resistivity, cleaning, lattice noise). Issue bars: at most
0.5 % of E_mag lost by t = 2, mean eps_divB = h|div B|/|B| at most 1e-2 (paper: "around 1e-2").
The mean is taken over the particles that carry the field, |B| > 0.1 A0: outside the loop
|B| -> 0 and the ratio is ill-conditioned (log.csv's all-particle mean is 1-100 there; the
paper's Fig. 17 notes the same for the loop's outskirts).

Energy bookkeeping: AV, resistivity and conductivity move energy between E_kin, E_mag and heat
and conserve E_tot; divergence cleaning is the one term that removes field energy from E_tot
(Tricco & Price 2012). So E_tot(t) - E_tot(0) = -E_clean(t) (log.csv), within 10 % of E_clean.

Measured at nx = 48 (this module, snapshots every 0.5; 2026-12-18, after the viscosity-switch
fix cacb000 and 3f4eb38, where E_clean became what the psi damping removed; the same run as
docs/validation/advection_loop/): E_mag loss 0.329 %; mean eps_divB over |B| > 0.1 A0: 0.0136
at t = 0 (the discretised IC), 0.0020-0.0026 at t = 0.5-2; bookkeeping dE_tot = -1.7800e-10
against -E_clean = -1.7730e-10 (0.4 %; two thirds of the gap is E_psi, 4.7e-13); nx = 32
without outputs: -6.3227e-10 against -6.3065e-10 (0.26 %); nx = 24 (the CI size since
2026-12-25, 18 s against 45): -5.8409e-10 against -5.8089e-10 (0.55 %).

CI size: nx = 48 (the scene default, 48 x 28 x 12 = 16128 particles), one run shared by the
first three tests; the run without outputs uses nx = 24.
"""
import numpy as np
import pytest

from gdsph_cli.analysis.runs import run_scene

SCENE = "advection-loop"
NX, T_END = 48, 2.0


def loop_overrides(nx=NX, snapshot_dt=0.5):
    return {"ic.nx": nx, "sph.formulation": "gdsph", "time.t_end": T_END,
            "output": {"snapshot_dt": snapshot_dt}}


@pytest.fixture(scope="module")
def loop_run(tmp_path_factory):
    r = run_scene(SCENE, loop_overrides(), outdir=tmp_path_factory.mktemp("advection_loop"))
    return r.cfg.ic.options, r.log, [r.snapshot(i) for i in range(len(r.snapshots))]


@pytest.mark.slow
def test_loop_keeps_its_magnetic_energy(loop_run):
    ic, log, snaps = loop_run
    assert log["time"][-1] == pytest.approx(T_END)
    loss = 1.0 - log["E_mag"][-1] / log["E_mag"][0]
    print(f"E_mag lost by t = {T_END}: {100 * loss:.3f} %")
    assert np.all(np.isfinite(log["E_mag"]))
    assert loss <= 0.005


@pytest.mark.slow
def test_loop_divergence_error(loop_run):
    """Mean eps_divB over the loop at every snapshot after the start. The t = 0 value is the
    SPH divergence of the discretised IC (its field jumps at the loop's edge and turns at its
    axis), which the solver has not touched yet; it is printed, not bounded."""
    ic, log, snaps = loop_run
    B_cut = 0.1 * ic["A0"]
    means = []
    for s in snaps:
        eps = s.arrays["divB_err"]
        field = np.linalg.norm(s.arrays["B"], axis=1) > B_cut
        assert field.sum() > 100                    # the loop is still there
        means.append((round(s.time, 3), float(eps[field].mean())))
    print("mean eps_divB over |B| > 0.1 A0:", means)
    assert means[0][0] == 0.0
    assert max(m for t, m in means[1:]) <= 1e-2


@pytest.mark.slow
def test_loop_energy_bookkeeping(loop_run):
    ic, log, snaps = loop_run
    check_bookkeeping(log)


@pytest.mark.slow
def test_loop_energy_bookkeeping_without_outputs(tmp_path):
    """A smaller run without snapshots, at the scene's default Courant factor."""
    check_bookkeeping(run_scene(SCENE, loop_overrides(nx=24, snapshot_dt=None), outdir=tmp_path).log)


def check_bookkeeping(log):
    dE = log["E_tot"][-1] - log["E_tot"][0]
    removed = log["E_clean"][-1]
    print(f"E_tot(t) - E_tot(0) = {dE:.4e}, -E_clean = {-removed:.4e}")
    assert removed > 0.0                                # cleaning removed field energy
    assert abs(dE + removed) <= 0.1 * abs(removed)
