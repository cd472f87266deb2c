"""Self-gravitating spheres in the full step, against analytic answers:
the pressureless uniform sphere's cycloid collapse, its potential energy -3/5 G M^2/R, and
energy conservation with gravity on."""
import numpy as np
import pytest

from gdsph_cli.analysis.spherical_collapse import cold_collapse_radius, free_fall_time
from gdsph_cli.io.snapshot import read_snapshot

NX_COLD = 32      # 17,256 particles, h ~ 0.1 R (58 neighbours)


def _half_mass_radius(s):
    x = s.arrays["pos"]
    m = s.arrays["mass"]
    c = (m[:, None] * x).sum(axis=0) / m.sum()
    r = np.sort(np.linalg.norm(x - c, axis=1))
    return r[len(r) // 2]


@pytest.mark.parametrize("formulation", ["gdsph", "tsph"])
def test_cold_sphere_falls_on_the_cycloid(run_scene, read_log, formulation):
    """r_half(t)/r_half(0) follows cos^2 b (analysis/spherical_collapse.py) while the sphere is far
    larger than h; the time it reaches 1/4 (0.94 t_ff) is within 2 % of the analytic one."""
    d = {"ic": {"generator": "cold-sphere", "nx": NX_COLD, "neighbours": 58},
         "sph": {"formulation": formulation, "kernel": "cubic", "neighbours": 58},
         "gravity": {"enabled": True, "G": 1.0}, "diffusion": {"thermal": False},
         "time": {"t_end": 1.08}, "output": {"snapshot_dt": 0.02}}
    out = run_scene(d, f"cold_{formulation}")
    snaps = [read_snapshot(str(p)) for p in sorted(out.glob("snapshot_*.h5"))]
    t = np.array([s.time for s in snaps])
    q = np.array([_half_mass_radius(s) for s in snaps])
    q /= q[0]
    exact = cold_collapse_radius(t, 1.0, 1.0)    # r/r0 of every shell (r0 = R, M(<R) = M)
    early = t <= 0.8
    assert np.max(np.abs(q[early] - exact[early])) < 0.01
    # time at which r_half = r_half(0)/4, by linear interpolation between snapshots
    assert q[-1] < 0.25
    tq = np.interp(-0.25, -q, t)
    tq_exact = np.interp(-0.25, -exact, t)
    tff = free_fall_time(1.0, 1.0, 1.0)
    print(formulation, "r_half/r_half(0):", np.round(q[-6:], 4), "exact", np.round(exact[-6:], 4))
    print(formulation, "t(r_half/4) =", tq, "exact", tq_exact, "t_ff", tff)
    assert abs(tq - tq_exact) < 0.02 * tq_exact
    log = read_log(out / "log.csv")
    # the discrete E_pot(0) is the continuum -3/5 less the softening of the ~2h-thick edge
    assert log["E_pot"][0] == pytest.approx(-0.6, rel=0.02)
    # energy: the time-integration error of the default eta_acc (it falls as dt^2,
    # test_cold_sphere_energy_converges); measured 3.5e-3 at nx = 16
    # with block time-steps (the default) only rows where every particle is synchronised
    # have an exact E_pot (physics.md 5.7)
    keep = (log["time"] <= np.interp(-0.3, -q, t)) & (log["n_active"] == log["n_active"].max())
    dE = np.abs(log["E_tot"][keep] - log["E_tot"][0]).max()
    print(formulation, "max |dE| / |E_pot(0)| =", dE / abs(log["E_pot"][0]))
    assert dE < 5e-3 * abs(log["E_pot"][0])


@pytest.mark.slow
def test_cold_sphere_energy_converges(run_scene, read_log):
    """With eps = h and the grad-h term (gravity/gradh.py) the semi-discrete scheme conserves
    E_tot: what is left is the leapfrog's error, which falls at least as dt^2. Without the
    term it stays at ~1e-2 |E_pot(0)| (measured: 1.04e-2 at eta_acc 0.175)."""
    err = []
    for eta in (0.175, 0.0875, 0.04375):
        d = {"ic": {"generator": "cold-sphere", "nx": 16, "neighbours": 58},
             "sph": {"kernel": "cubic", "neighbours": 58},
             "gravity": {"enabled": True, "G": 1.0}, "diffusion": {"thermal": False},
             "time": {"t_end": 0.9, "eta_acc": eta, "block_steps": False},   # one dt: dt^2
             "output": {"snapshot_dt": 0.9}}
        log = read_log(run_scene(d, f"cold_e{eta}") / "log.csv")
        err.append(np.abs(log["E_tot"] - log["E_tot"][0]).max() / abs(log["E_pot"][0]))
    print("max |dE|/|E_pot(0)| for eta_acc 0.175, 0.0875, 0.04375:", err)
    assert err[0] / err[1] > 3.5 and err[1] / err[2] > 3.5
    assert err[2] < 1e-4


def test_rho_max_stop_ends_the_run_at_the_density(tmp_path):
    """time.rho_max_stop: the cold sphere collapses; the run stops at the first step whose
    largest density reaches the stop (log.csv: every earlier row below it), well before t_end,
    with a checkpoint of that state."""
    from gdsph_cli import config as C
    from gdsph_cli import driver
    from gdsph_cli.io.checkpoint import read_checkpoint
    from gdsph_cli.io.log import read_log
    out = tmp_path / "cs"
    rho0 = 3.0 / (4.0 * 3.141592653589793)          # M = R = 1
    cfg = C.config_from_dict({"ic": {"generator": "cold-sphere", "nx": 12},
                              "sph": {"kernel": "cubic", "neighbours": 58},
                              "gravity": {"enabled": True, "G": 1.0},
                              "time": {"t_end": 1.05, "rho_max_stop": 3.0 * rho0},
                              "output": {"dir": str(out)}}, "<t>")
    assert driver.run(cfg, outdir=str(out), quiet=True) == 0
    rows = read_log(str(out / "log.csv"))
    assert rows[-1]["rho_max"] >= 3.0 * rho0
    assert all(r["rho_max"] < 3.0 * rho0 for r in rows[:-1])
    assert rows[-1]["time"] < 1.05
    ck = read_checkpoint(str(sorted(out.glob("checkpoint_*.h5"))[-1]))
    assert ck.state["step"] == rows[-1]["step"]
