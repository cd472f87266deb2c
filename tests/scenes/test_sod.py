"""Sod shock tube at t = 0.2 (gamma = 5/3) against the exact Riemann solution: the L1 errors
of rho, v_x and P fall with resolution, for both formulations."""
import json

import pytest

from gdsph_cli.analysis.shocktube import sod_errors
from gdsph_cli.io.snapshot import read_snapshot

RES = (32, 64, 128)


@pytest.mark.slow
@pytest.mark.parametrize("formulation", ["gdsph", "tsph"])
def test_sod_converges(run_scene, formulation):
    errs = []
    for nx in RES:
        d = {"ic": {"generator": "sod", "nx": nx, "ny_left": 8, "nz_left": 8},
             "sph": {"formulation": formulation}, "time": {"t_end": 0.2}}
        out = run_scene(d, f"sod_{formulation}_{nx}")
        snaps = sorted(out.glob("snapshot_*.h5"))
        s = read_snapshot(str(snaps[-1]))
        assert s.time == pytest.approx(0.2)
        errs.append(sod_errors(s, 5.0 / 3.0))
    print(formulation, json.dumps(dict(zip(RES, errs))))
    for q in ("rho", "vx", "P"):
        e = [x[q] for x in errs]
        assert e[0] > e[1] > e[2], (q, e)
    # and they are small at the finest resolution (the exact profile's jump is 0.875 in rho)
    assert errs[-1]["rho"] < 0.02


@pytest.mark.slow
@pytest.mark.parametrize("formulation", ["gdsph", "tsph"])
def test_shock_conduction_removes_wall_heating(run_scene, formulation):
    """The thermal shock conduction (paper eqs. 31-33, physics.md 8.3) is there to smooth the
    thermal energy at shocks and contacts (paper Sect. 3.3: "wall heating"). Without it the
    peak of u overshoots the exact Riemann solution's (the post-shock u between the contact
    and the shock); with it the peak stays at or below the exact one."""
    import numpy as np

    from gdsph_cli.analysis import riemann
    from gdsph_cli.analysis.shocktube import sod_states
    gamma = 5.0 / 3.0
    peaks = {}
    for shock in (False, True):
        d = {"ic": {"generator": "sod", "nx": 48, "ny_left": 8, "nz_left": 8},
             "sph": {"formulation": formulation}, "diffusion": {"shock": shock},
             "time": {"t_end": 0.2}, "output": {"snapshot_dt": 0.2}}
        out = run_scene(d, f"sod_u_{formulation}_{shock}")
        s = read_snapshot(str(max(out.glob("snapshot_*.h5"))))
        x = s.arrays["pos"][:, 0]
        rho_e, _, P_e = riemann.sod_periodic_profile(x, s.time, s.box[0], gamma, *sod_states())
        peaks[shock] = float(s.arrays["u"].max()), float(np.max(P_e / ((gamma - 1.0) * rho_e)))
    print(formulation, peaks)
    (u_off, u_exact), (u_on, _) = peaks[False], peaks[True]
    assert u_off > 1.03 * u_exact        # the overshoot the term is for (measured 5-10 %)
    assert u_on <= u_exact
