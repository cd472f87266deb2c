"""pynbody's SPH image of a snapshot against `gdsph render` (analysis/render.py), same slice.

Both renderers evaluate sum_b m_b / rho_b A_b W(|x - r_b|, h_b) with a kernel of support 2h.
The snapshot's SmoothingLength is that support, 2h (GIZMO's and yt's meaning); pynbody reads it
into its ``smooth`` array and uses it as its own h, whose kernel reaches 2 smooth. Unless
``smooth`` is halved, pynbody therefore renders every particle with twice our h: a sine density
comes out damped by pynbody's own kernel transform W~(k 2h) instead of W~(k h). With
``smooth = SmoothingLength / 2`` the two images agree to ~1 % away from the edges (pynbody
samples its kernel table at the lower tabulated point, ~0.5 % high, and adds no periodic images).

Independent references: pynbody itself, and the 3D Fourier transform of pynbody's kernel
(its ``get_value``) integrated here with scipy.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

import pynbody
from gdsph_cli.analysis import fields as F
from gdsph_cli.analysis import render as R
from gdsph_cli.io.snapshot import read_snapshot, write_snapshot

N = 24                     # cubic lattice N^3 in the unit box
RES = 64
AMP = 0.3
KERNELS = {"cubic": "CubicSplineKernel", "wendland_c2": "WendlandC2Kernel"}


def sine_lattice(path, kernel):
    g = (np.arange(N) + 0.5) / N
    pos = np.stack([a.ravel() for a in np.meshgrid(g, g, g, indexing="ij")], axis=1)
    n = len(pos)
    rho = 1.0 + AMP * np.sin(2 * np.pi * pos[:, 0])
    cell = 1.0 / n
    h = np.full(n, 1.3 * cell ** (1 / 3))
    write_snapshot(str(path), dict(pos=pos, vel=np.zeros((n, 3)), mass=rho * cell, ids=np.arange(n) + 1,
                                   rho=rho, h=h, u=np.ones(n)),
                   time=0.0, box=(1.0, 1.0, 1.0), periodic=(True,) * 3, cfg={"sph": {"kernel": kernel}})
    return float(h[0])


def pynbody_slice(path, kernel, halve: bool) -> np.ndarray:
    """pynbody's slice z = 0.5 of rho over the box (centred on the origin for pynbody)."""
    f = pynbody.load(str(path))
    f["pos"] -= 0.5                                   # pynbody images are centred at 0, slice z = 0
    if halve:
        f.gas["smooth"] = f.gas["smooth"] / 2.0       # SmoothingLength = 2h; pynbody's h = support / 2
    img = pynbody.sph.render_image(f.gas, quantity="rho", width=1.0, resolution=RES, kernel=KERNELS[kernel],
                                   approximate_fast=False, denoise=False, threaded=False)
    return np.asarray(img, dtype=float)


def inner(a):
    k = RES // 5                                      # 0.2 of the box: more than 2 x support
    return a[k:-k, k:-k]


def amplitude(img) -> float:
    """Least-squares b of a + b sin(2 pi x) over the inner pixels of the y-mean profile."""
    x = (np.arange(RES) + 0.5) / RES
    k = RES // 5
    prof = img.mean(axis=0)[k:-k]
    A = np.column_stack([np.ones(RES - 2 * k), np.sin(2 * np.pi * x[k:-k])])
    return float(np.linalg.lstsq(A, prof, rcond=None)[0][1])


def pynbody_kernel_transform(kernel, kh: float) -> float:
    """W~(k) = 4 pi int W(r) sin(kr)/(kr) r^2 dr of pynbody's kernel, h = 1 (support 2)."""
    K = getattr(pynbody.sph.kernels, KERNELS[kernel])()
    f = lambda r: K.get_value(r) * (math.sin(kh * r) / (kh * r) if r > 0 else 1.0) * r * r
    return 4 * math.pi * integrate.quad(f, 0.0, 2.0, limit=200)[0]


@pytest.mark.parametrize("kernel", list(KERNELS))
def test_pynbody_image_matches_gdsph_render_with_the_2h_convention(tmp_path, kernel):
    path = tmp_path / "snapshot_0000.h5"
    h = sine_lattice(path, kernel)
    snap = read_snapshot(str(path))
    ours = R.render_snapshot(snap, F.evaluate("density", snap), normal=2, value=0.5, res=RES).data
    theirs = pynbody_slice(path, kernel, halve=True)
    assert theirs.shape == ours.shape == (RES, RES)
    rel = inner(theirs) / inner(ours) - 1.0
    assert np.abs(rel).max() < 0.02, np.abs(rel).max()
    # both are the sine damped by the kernel transform at the particles' h
    k = 2 * np.pi
    expected = AMP * pynbody_kernel_transform(kernel, k * h)
    assert amplitude(ours) == pytest.approx(expected, rel=0.02)
    assert amplitude(theirs) == pytest.approx(expected, rel=0.02)


@pytest.mark.parametrize("kernel", ["cubic"])
def test_pynbody_reading_smoothinglength_as_h_smooths_twice_as_far(tmp_path, kernel):
    """Without the halving pynbody's mode is damped by W~(k 2h): the convention, not the kernel,
    is the difference."""
    path = tmp_path / "snapshot_0000.h5"
    h = sine_lattice(path, kernel)
    raw = pynbody_slice(path, kernel, halve=False)
    halved = pynbody_slice(path, kernel, halve=True)
    k = 2 * np.pi
    ratio = pynbody_kernel_transform(kernel, 2 * k * h) / pynbody_kernel_transform(kernel, k * h)
    assert ratio < 0.97                                # a measurable difference at this h
    assert amplitude(raw) / amplitude(halved) == pytest.approx(ratio, rel=0.01)
