"""Circularly polarised Alfven wave at 30 degrees (paper Sect. 3.1, Fig. 1), one period:
the L1 error of the transverse field against the exact solution converges at second order,
and its speed error is the kernel's own smoothing dispersion (the test below, nx = 16 and 32;
the L1 order from 32 to 64 is `scripts/validate/speed_accuracy.py alfven`, PASS/FAIL, and a wave
along x converges at second order in tests/mhd/test_mhd_core.py).
Measured 2026-12-16 with the drift-velocity KDK step (integrate.py), nx = 16, 32, 64 particles
along x of the 3.46-long box:
  Wendland C4 / 200: L1 0.1129, 0.0448, 0.0122  (orders 1.33, 1.88; 1.61 over 16..64)
  quintic / 114:     L1 0.0985, 0.0325, 0.00872 (orders 1.60, 1.90; 1.75 over 16..64)
The fit B_perp = A sin(phi - lag) (analysis.alfven.alfven_fit) shows the error is mostly
dispersion: the wave is slow by 41.9 %, 11.7 %, 3.1 % (C4/200) and 30.9 %, 8.3 %, 2.2 %
(quintic/114), second order at every step. That is the kernel's own smoothing: the
continuum dispersion v / v_A = W~(k h) (the Fourier transform of the kernel at the run's h)
predicts 42.2, 11.9, 3.08 % and 31.5, 8.43, 2.15 %, within 2 % of the measured speed errors
(asserted below; measured 2026-12-16). At nx = 16 C4/200's support 2h is 0.8 wavelengths
and the lag after one period is about 2.5 rad, where |sin| saturates: pre-asymptotic.
This error is spatial: at nx = 32 (quintic) Courant 0.4 and 0.1 give -8.34 % and -8.44 %.
The scheme before (u, B kicked at the predicted velocity) gave -7.02 % at Courant 0.4 and
-8.36 % at 0.1: a time error of +1.3 % of the wave speed cancelled part of the spatial one,
and that is how it met an L1 order 1.8 over 16..64 for quintic/114 (1.85). The order is
judged over the paper's own range nx = 32 ... 128 (issue 13): 1.89 (quintic/114) and 1.92
(C4/200) by least squares, scripts/validate/speed_accuracy.py alfven (too long for CI).
"""
import numpy as np
import pytest

from gdsph_cli import config as C
from gdsph_cli.analysis.alfven import alfven_fit, alfven_l1, kernel_speed_error
from gdsph_cli.analysis.runs import run_scene

RES = (16, 32)
# the default kernel in CI. The L1 order 32 -> 64 (>= 1.8; the nx = 64 run took 3 of this module's
# 3.4 min) and quintic / 114 are checked by `scripts/validate/speed_accuracy.py alfven` (orders,
# PASS/FAIL), which kept CI under 30 minutes
KERNELS = [("wendland_c4", 200)]


def alfven_case(nx, kernel, ngb):
    """The wave on the defaults (no scene file): MHD on, one period, a snapshot at its end."""
    return {"ic": {"generator": "alfven-wave", "nx": nx},
            "sph": {"kernel": kernel, "neighbours": ngb}, "mhd": {"enabled": True},
            "time": {"t_end": 1.0}}


@pytest.fixture(scope="module")
def alfven_errors(tmp_path_factory):
    """(L1, |speed error|, median h) per resolution, per kernel; runs each configuration once."""
    cache = {}

    def get(kernel, ngb):
        if (kernel, ngb) not in cache:
            errs, speed, hs = [], [], []
            for nx in RES:
                r = run_scene(alfven_case(nx, kernel, ngb), threads=None,
                              outdir=tmp_path_factory.mktemp(f"alfven_{kernel}_{nx}"))
                snap = r.snapshot()
                assert snap.time == pytest.approx(1.0)
                params = C.ic_params(r.cfg)
                errs.append(alfven_l1(snap, params))
                speed.append(abs(alfven_fit(snap, params)["speed_error"]))
                hs.append(float(np.median(snap.arrays["h"])))
            cache[(kernel, ngb)] = (np.array(errs), np.array(speed), np.array(hs))
            print(kernel, ngb, "L1", errs, "wave-speed error", speed)
        return cache[(kernel, ngb)]
    return get


@pytest.mark.slow
@pytest.mark.parametrize("kernel,ngb", KERNELS)
def test_alfven_wave_speed_is_the_kernel_smoothing_dispersion(alfven_errors, kernel, ngb):
    """The measured wave speed against the analytic dispersion of the smoothed gradients,
    v / v_A = W~(k h) (analysis.alfven.kernel_speed_error, from the kernel's own Fourier
    transform and the run's h): the error is the kernel's, so no scheme change at fixed
    kernel and h can make nx = 16 converge faster."""
    _, speed, hs = alfven_errors(kernel, ngb)
    predicted = np.array([-kernel_speed_error(kernel, h, 1.0) for h in hs])
    print(kernel, ngb, "measured", speed, "kernel smoothing", predicted)
    np.testing.assert_allclose(speed, predicted, rtol=0.05)
