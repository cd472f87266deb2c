"""Conservation laws of the pair loop, both formulations: linear momentum to round-off in a
periodic box (pair forces are antisymmetric), total energy over a Sod run."""
import numpy as np
import pytest



@pytest.mark.parametrize("formulation", ["gdsph", "tsph"])
def test_momentum_conserved_to_roundoff_kh(run_scene, read_log, formulation):
    d = {"ic": {"generator": "kh", "nx": 24, "nz_layers": 6, "interface": "sharp"},
         "sph": {"formulation": formulation, "kernel": "cubic", "neighbours": 58},
         # one global dt: every pair's equal and opposite forces act in the same kick
         "time": {"t_end": 10.0, "max_steps": 20, "block_steps": False}}
    out = run_scene(d, f"kh_{formulation}")
    log = read_log(out / "log.csv")
    from gdsph_cli.io.snapshot import read_snapshot
    s = read_snapshot(str(out / "snapshot_0000.h5"))
    scale = np.sum(s.arrays["mass"] * np.linalg.norm(s.arrays["vel"], axis=1))
    dp = np.sqrt((log["px"] - log["px"][0]) ** 2 + (log["py"] - log["py"][0]) ** 2
                 + (log["pz"] - log["pz"][0]) ** 2)
    assert len(log["px"]) == 21
    assert dp.max() / scale < 1e-12
    # the flow did something: the KH perturbation changed v_y
    assert log["E_kin"][-1] != log["E_kin"][0]


@pytest.mark.parametrize("shock", [False, pytest.param(True, marks=pytest.mark.slow)],
                         ids=["", "shock_conduction"])
@pytest.mark.parametrize("formulation", ["gdsph", "tsph"])
def test_energy_conserved_sod(run_scene, read_log, formulation, shock):
    """Also with the thermal shock conduction (physics.md 8.3): its pair flux is antisymmetric
    in a and b, so it moves thermal energy between particles and conserves the total."""
    d = {"ic": {"generator": "sod", "nx": 48, "ny_left": 8, "nz_left": 8},
         "sph": {"formulation": formulation}, "diffusion": {"shock": shock},
         "time": {"t_end": 0.2}}
    out = run_scene(d, f"sod_{formulation}_{'shock' if shock else 'default'}")
    log = read_log(out / "log.csv")
    E = log["E_tot"]
    assert log["time"][-1] == pytest.approx(0.2)
    assert np.abs(E - E[0]).max() / E[0] < 1e-3
    assert log["E_kin"][-1] > 0.01 * E[0]      # the shock tube did run
