"""Circularly polarised Alfven wave at 30 degrees (paper Sect. 3.1, Fig. 1), one period:
the L1 error of the transverse field against the exact solution converges at second order.

Measured (nx = 16, 32, 64 particles along x of the 3.46-long box):
  Wendland C4 / 200: 0.111, 0.0387, 0.00996  (orders 1.52, 1.96)
  quintic / 114:     0.0938, 0.0275, 0.00717 (orders 1.77, 1.94)
At nx = 16 there are 4.6 particles per wavelength along k and C4/200's support 2h is 0.8
wavelengths, so its first step is pre-asymptotic (the paper's Fig. 1 notes the same outlier).

The fit B_perp = A sin(phi - lag) (analysis.alfven.alfven_fit) shows why: the error is mostly
dispersion. The wave is slow by 39.8 %, 10.0 %, 2.5 % (C4/200) and 28.5 %, 7.0 %, 1.8 %
(quintic/114) at nx = 16, 32, 64, second order at every step; at nx = 16 the lag after one
period is 2.5 rad (C4/200), where |sin| saturates and L1 no longer grows in proportion to it.
The amplitude is 0.84, 0.96, 0.987 (C4/200) of the initial one.
"""
import numpy as np
import pytest

from gdsph_cli import config as C
from gdsph_cli.analysis.alfven import alfven_fit, alfven_l1
from gdsph_cli.io.snapshot import read_snapshot

RES = (16, 32, 64)


@pytest.mark.slow
@pytest.mark.parametrize("kernel,ngb", [("quintic", 114), ("wendland_c4", 200)])
def test_alfven_wave_second_order(run_scene, kernel, ngb):
    errs, speed = [], []
    for nx in RES:
        d = {"ic": {"generator": "alfven-wave", "nx": nx},
             "sph": {"kernel": kernel, "neighbours": ngb}, "mhd": {"enabled": True},
             "time": {"t_end": 1.0}}
        out = run_scene(d, f"alfven_{kernel}_{nx}")
        snap = read_snapshot(str(sorted(out.glob("snapshot_*.h5"))[-1]))
        assert snap.time == pytest.approx(1.0)
        params = C.ic_params(C.config_from_dict(d, "<a>"))
        errs.append(alfven_l1(snap, params))
        speed.append(abs(alfven_fit(snap, params)["speed_error"]))
    e = np.array(errs)
    speed_orders = np.log2(np.array(speed[:-1]) / np.array(speed[1:]))
    print(kernel, ngb, "wave-speed error", speed, "orders", speed_orders)
    assert np.all(speed_orders >= 1.8)       # the dispersion error is second order throughout
    orders = np.log2(e[:-1] / e[1:])
    overall = np.log2(e[0] / e[-1]) / 2
    print(kernel, ngb, "L1", e, "orders", orders, "overall", overall)
    assert orders[-1] >= 1.8                 # the asymptotic order, 32 -> 64
    if kernel == "quintic":
        assert overall >= 1.8                # the bar over 16..64
    else:
        assert overall >= 1.7                # C4/200 at nx = 16 is pre-asymptotic (docstring)
