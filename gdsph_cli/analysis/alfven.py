"""Circularly polarised Alfven wave: L1 error of the transverse field against the exact
solution (Toth 2000), the measure of the paper's Fig. 1."""
from __future__ import annotations

import numpy as np


def _b_perp(snap, params) -> np.ndarray:
    """B along e_perp = (-sin theta, cos theta, 0), per particle."""
    theta = np.deg2rad(params.theta_deg)
    e_perp = np.array([-np.sin(theta), np.cos(theta), 0.0])
    return np.asarray(snap.arrays["B"], dtype=np.float64) @ e_perp


def alfven_l1(snap, params) -> float:
    """Mean |B_perp - B_perp,exact| over the particles of a SnapshotData at its time;
    `params` is the scene's AlfvenParams."""
    from ..ics.alfven import alfven_exact
    bperp_exact, _ = alfven_exact(snap.arrays["pos"], snap.time, params)
    return float(np.mean(np.abs(_b_perp(snap, params) - bperp_exact)))


def alfven_fit(snap, params) -> dict:
    """Split the error into dispersion and dissipation: least-squares fit of
    B_perp = a sin(phi) + c cos(phi), phi = 2 pi x_par / lambda, against the particles.

    Returns the amplitude ratio sqrt(a^2 + c^2) / amplitude, the phase lag (radians, the exact
    phase minus the fitted one, wrapped to (-pi, pi]; > 0: the wave is slow), the relative
    wave-speed error -lag / (2 pi v_A t / lambda) and the rms residual of the fit."""
    from ..ics.alfven import alfven_geometry, alfven_speed
    pos = np.asarray(snap.arrays["pos"], dtype=np.float64)
    phi = 2.0 * np.pi * (pos @ alfven_geometry(params).k_hat) / params.wavelength
    b = _b_perp(snap, params)
    A = np.column_stack([np.sin(phi), np.cos(phi)])
    (a, c), *_ = np.linalg.lstsq(A, b, rcond=None)
    travelled = 2.0 * np.pi * alfven_speed(params) * snap.time / params.wavelength
    lag = float(np.angle(np.exp(1j * (travelled - np.arctan2(c, a)))))
    return {"amplitude_ratio": float(np.hypot(a, c) / params.amplitude), "phase_lag": lag,
            "speed_error": -lag / travelled if travelled > 0 else 0.0,
            "residual_rms": float(np.sqrt(np.mean((b - A @ np.array([a, c])) ** 2)))}


def kernel_speed_error(kernel: str, h: float, wavelength: float) -> float:
    """The wave-speed error that kernel smoothing alone gives: v / v_A - 1 = W~(k h) - 1.

    In the continuum limit every SPH first derivative of a plane wave is the kernel-smoothed
    one, i k W~(k) (kernels.fourier_transform). The induction equation (dB/dt from grad v)
    and the tension force (div(B B) / rho) each carry one such factor, so
    omega^2 = k^2 v_A^2 W~(k)^2 and the wave travels at W~(k) v_A: slow, with an error
    (k h)^2 at long wavelengths (second order) and independent of the time step."""
    from .. import kernels
    k = 2.0 * np.pi / wavelength
    return kernels.fourier_transform(kernels.kernel_id(kernel), k, h) - 1.0
