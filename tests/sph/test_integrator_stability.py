"""Time-integration stability: an undamped lattice keeps its energy.

A periodic hcp lattice with random velocity noise, no viscosity and no diffusion, is a set
of undamped linear oscillators. The KDK step with u, B and h's drifted guess moving with the
drift velocity v^{n+1/2} (integrate.py, sph/ideal.py) is neutral for them: the total energy
error stays at its first-step size. Kicking u with rates at the predicted velocity and
drifting h with the predicted velocity's div v (the scheme before) amplified every mode by about
(omega dt)^4/10 per step; in this test its energy error reached 0.215 E_kin(0) by t = 2
(0.0044 now).
"""
import numpy as np
import pytest


@pytest.mark.slow
@pytest.mark.parametrize("formulation", ["gdsph", "tsph"])
def test_undamped_lattice_keeps_its_energy(run_scene, read_log, formulation):
    d = {"ic": {"generator": "uniform", "nx": 12, "lattice": "hcp", "v_noise": 1.0e-4,
                "seed": 3},
         "sph": {"formulation": formulation},
         "viscosity": {"enabled": False}, "diffusion": {"thermal": False},
         "time": {"t_end": 2.0}}
    out = run_scene(d, f"lattice_{formulation}")
    log = read_log(out / "log.csv")
    assert log["time"][-1] == pytest.approx(2.0)
    dE = np.abs(log["E_tot"] - log["E_tot"][0]) / log["E_kin"][0]
    half = len(dE) // 2
    # bounded, and not growing: the second half of the run is no worse than the first
    assert dE.max() < 0.02
    assert dE[half:].max() < 1.5 * dE[:half].max() + 1e-3


@pytest.mark.slow
def test_undamped_low_beta_lattice_stays_quiet(run_scene, read_log):
    """The same through the v-B coupling: beta = 0.2, so the lattice modes are magnetosonic
    and B carries most of their restoring force. Tensile correction on (beta < 1), no
    cleaning or resistivity, nothing else damps. With B kicked at the predicted velocity,
    E_kin grew 2.5 times by t = 6 and 23 times by t = 9."""
    d = {"ic": {"generator": "uniform", "nx": 12, "lattice": "hcp", "v_noise": 1.0e-4,
                "seed": 3, "P": 0.1, "B": [1.0, 0.0, 0.0]},
         "mhd": {"enabled": True, "resistivity": False, "cleaning": False,
                 "tensile_correction": True},
         "viscosity": {"enabled": False}, "diffusion": {"thermal": False},
         "time": {"t_end": 9.0}}
    out = run_scene(d, "lattice_mhd")
    log = read_log(out / "log.csv")
    assert log["time"][-1] == pytest.approx(9.0)
    assert log["E_kin"].max() < 1.5 * log["E_kin"][0]
