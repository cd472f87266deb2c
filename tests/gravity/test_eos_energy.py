"""E_therm of an EOS without u: the compressional energy sum m int P/rho^2 drho (issue 15 item 5),
so that the ideal terms conserve E_tot with an isothermal or barotropic gas."""
import numpy as np
import pytest

from gdsph_cli.eos import EOS_IDS, EOSParams, compressional_energy, pressure_soundspeed


@pytest.mark.parametrize("kind", ["isothermal", "barotropic"])
def test_de_drho_is_P_over_rho2(kind):
    eos = EOSParams(EOS_IDS[kind], 5 / 3, 0.3, 2.0)
    rho = np.geomspace(1e-3, 1e4, 40)
    d = 1e-6
    de = (compressional_energy(eos, rho * (1 + d)) - compressional_energy(eos, rho * (1 - d))) / (
        2 * d * rho)
    P = np.array([pressure_soundspeed(eos.kind, eos.gamma, eos.cs0, eos.rho0, r, 0.0)[0]
                  for r in rho])
    assert np.allclose(de, P / rho**2, rtol=1e-7)
    assert compressional_energy(eos, np.array([2.0]))[0] == pytest.approx(0.0, abs=1e-15)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["isothermal", "barotropic"])
def test_isothermal_sphere_conserves_E_tot_without_dissipation(run_scene, read_log, kind):
    """A uniform sphere at cs0^2 = 0.1 GM/R collapses and bounces: without AV (the only heat
    source here) E_kin + E_pot + sum m e(rho) is conserved to the leapfrog error."""
    eos = {"type": kind, "cs0": 0.3}
    if kind == "barotropic":
        eos["rho0"] = 1.0       # the stiffening sets in at 4x the initial density
    d = {"ic": {"generator": "cold-sphere", "nx": 16, "neighbours": 58},
         "sph": {"kernel": "cubic", "neighbours": 58}, "eos": eos,
         "viscosity": {"enabled": False}, "diffusion": {"thermal": False},
         "gravity": {"enabled": True, "G": 1.0},
         "time": {"t_end": 0.8, "eta_acc": 0.0875, "block_steps": False},
         "output": {"snapshot_dt": 0.8}}
    log = read_log(run_scene(d, f"iso_{kind}") / "log.csv")
    E = log["E_tot"]
    dE = np.abs(E - E[0]).max() / abs(log["E_pot"][0])
    work = np.abs(log["E_therm"] - log["E_therm"][0]).max() / abs(log["E_pot"][0])
    print(kind, "max |dE|/|E_pot(0)|", dE, "compressional energy moved", work)
    assert work > 0.02          # the gas was compressed: e(rho) took part
    assert dE < 2e-3


def test_isothermal_sphere_books_the_dropped_heat(run_scene, read_log, tmp_path):
    """The same isothermal sphere with AV and block time-steps: u starts as the compressional
    energy e(rho) of the first density (E_therm(0) = sum m e(rho), independently from the
    snapshot's Density), the viscous heat leaves the gas, and E_tot + Q_lost (the heat booked
    by the trapezoid of sum m (du/dt - du/dt_ideal)) is conserved to the leapfrog error."""
    import h5py

    from gdsph_cli.eos import EOS_IDS as IDS
    d = {"ic": {"generator": "cold-sphere", "nx": 16, "neighbours": 58},
         "sph": {"kernel": "cubic", "neighbours": 58}, "eos": {"type": "isothermal", "cs0": 0.3},
         "gravity": {"enabled": True, "G": 1.0},
         "time": {"t_end": 0.8, "eta_acc": 0.044, "block_steps": True},
         "output": {"snapshot_dt": 0.8}}
    out = run_scene(d, "iso_av")
    log = read_log(out / "log.csv")
    with h5py.File(next(out.glob("snapshot_0000*")), "r") as f:
        m = f["PartType0/Masses"][:]
        rho = f["PartType0/Density"][:]
    e0 = float(np.sum(m * compressional_energy(EOSParams(IDS["isothermal"], 5 / 3, 0.3, 1.0), rho)))
    assert log["E_therm"][0] == pytest.approx(e0, rel=1e-12, abs=1e-14)
    Epot0 = abs(log["E_pot"][0])
    # rows where every particle is synchronised: only there is E_pot exact (physics.md 5.7)
    syn = log["n_active"] == log["n_active"].max()
    S = (log["E_tot"] + log["Q_lost"])[syn]
    dS = np.abs(S - S[0]).max() / Epot0
    lost = log["Q_lost"][-1] / Epot0
    print("Q_lost / |E_pot(0)|", lost, "max |d(E_tot + Q_lost)|", dS, "rows", syn.sum())
    assert dS < 2e-4             # the budget closes with the booked heat (leapfrog error) ...
    assert lost > 5 * dS         # ... and the heat is well above what it leaves open


def test_checkpoint_without_carried_u_restarts_with_u_from_rho(tmp_path):
    """A checkpoint of an isothermal run written before u was carried (no dQlost, u = the IC's
    value): the restart sets u = e(rho) at its first EOS pass, so E_therm goes on from the
    checkpoint's sum m e(rho) (what that gdsph logged, to one step's p dV work), and from there
    E_tot changes as in the straight run of the same 20 steps."""
    import h5py

    from gdsph_cli import config as config_mod, driver
    from gdsph_cli.analysis.runs import log_columns

    def cfg(out, steps):
        return config_mod.config_from_dict({
            "ic": {"generator": "cold-sphere", "nx": 12, "neighbours": 58},
            "sph": {"kernel": "cubic", "neighbours": 58},
            "eos": {"type": "isothermal", "cs0": 0.3},
            "viscosity": {"enabled": False}, "diffusion": {"thermal": False},
            "gravity": {"enabled": True, "G": 1.0},
            "time": {"t_end": 5.0, "max_steps": steps, "block_steps": False},
            "output": {"dir": str(out)}}, "<test>")
    straight, split = tmp_path / "straight", tmp_path / "split"
    assert driver.run(cfg(straight, 20), outdir=str(straight), quiet=True) == 0
    assert driver.run(cfg(split, 10), outdir=str(split), quiet=True) == 0
    ck = split / "checkpoint_0000.h5"
    with h5py.File(ck, "r+") as f:             # as an older gdsph wrote it
        del f["Particles/dQlost"]
        f["Particles/u"][...] = 0.0
        m, rho = f["Particles/mass"][:], f["Particles/rho"][:]
    # what that gdsph logged as E_therm at the checkpoint: sum m e(rho)
    e_ck = float(np.sum(m * compressional_energy(EOSParams(EOS_IDS["isothermal"], 5 / 3, 0.3, 1.0), rho)))
    assert driver.restart(str(ck), ["time.max_steps=20"], quiet=True) == 0
    a, b = log_columns(straight), log_columns(split)
    assert np.array_equal(a["step"], b["step"])
    E0 = abs(a["E_pot"][0])
    k = int(np.flatnonzero(b["step"] == 11)[0])
    one = abs(a["E_therm"][k - 1] - a["E_therm"][k - 2])     # one step's change of E_therm
    assert abs(b["E_therm"][k] - e_ck) < 3 * one
    # from there E_tot moves as in the straight run (the leapfrog's error of this collapse)
    dE_a = a["E_tot"][k:] - a["E_tot"][k]
    dE_b = b["E_tot"][k:] - b["E_tot"][k]
    assert np.abs(dE_b - dE_a).max() < 2e-4 * E0
    # u does not enter an isothermal gas's dynamics: the restart is exact in them
    assert np.array_equal(b["E_pot"], a["E_pot"]) and np.array_equal(b["E_kin"], a["E_kin"])
