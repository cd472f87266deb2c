"""SPH-kernel rendering of particle fields: slices and projections on regular pixel grids.

Slice through the plane x_k = x0 (the standard SPH interpolant, physics.md 1):
    A(x) = sum_b (m_b / rho_b) A_b W(|x - r_b|, h_b)            at the pixel centres x.
Projection along axis k (column integral through the whole box, every particle once):
    Sigma_A(X) = int A dx_k = sum_b (m_b / rho_b) A_b Wcol(|X - R_b|, h_b),
    Wcol(R, h) = int W(sqrt(R^2 + z^2), h) dz = F(R / 2h) / (2h)^2,
with F(s) = 2 sigma int_0^sqrt(1-s^2) f(sqrt(s^2 + t^2)) dt tabulated per kernel (support 2h,
kernels.py). The weighted projection is int w A dx_k / int w dx_k; with w = rho it is the
density-weighted mean along the line of sight, sum m_b A_b Wcol / sum m_b Wcol.

The loops run over particles and splat each onto the pixels within its support (cost
O(N x pixels per particle)); each thread fills its own image, summed at the end. Periodic axes
contribute the periodic images of particles near the edges. A projected particle smaller than a
pixel, whose support contains no pixel centre, deposits its whole column into its own pixel, so
the projected mass is kept; slices sample the interpolant at pixel centres only.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import get_num_threads, njit, prange

from .. import kernels

AXES = "xyz"
SLICE, PROJECTION = 0, 1
DEFAULT_KERNEL = "wendland_c4"
_TABLE_SIZE = 1025          # F(s) at s = k / 1024: linear interpolation error ~ 1e-7 F
_TABLE_STEPS = 2048         # Simpson intervals in t for each tabulated F(s)


@dataclass(frozen=True)
class Image:
    """A rendered field: ``data[j, i]`` at horizontal coordinate i and vertical coordinate j."""
    data: np.ndarray                              # (ny, nx)
    extent: tuple[float, float, float, float]     # (lo_h, hi_h, lo_v, hi_v), pixel edges
    axes: tuple[int, int]                         # box axes shown horizontally, vertically
    normal: int                                   # slice normal / projection axis
    kind: str                                     # "slice" or "projection"
    value: float | None = None                    # slice position x0 (None for a projection)

    @property
    def shape(self) -> tuple[int, int]:
        return self.data.shape

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Pixel-centre coordinates (horizontal (nx,), vertical (ny,))."""
        ny, nx = self.data.shape
        lo0, hi0, lo1, hi1 = self.extent
        return (lo0 + (np.arange(nx) + 0.5) * (hi0 - lo0) / nx,
                lo1 + (np.arange(ny) + 0.5) * (hi1 - lo1) / ny)


def axis_index(name: str) -> int:
    """'x', 'y', 'z' -> 0, 1, 2 (ValueError otherwise)."""
    k = AXES.find(str(name).strip().lower())
    if k < 0 or len(str(name).strip()) != 1:
        raise ValueError(f"axis {name!r}: expected x, y or z")
    return k


def plane_axes(normal: int) -> tuple[int, int]:
    """The two box axes spanning the image plane, in increasing order: z -> (x, y), y -> (x, z)."""
    i, j = (a for a in range(3) if a != normal)
    return i, j


# ---------------------------------------------------------------------------
# column kernel
@njit(cache=True)
def _column_table(kid, sigma, n, steps):
    """F(s) = int W(sqrt(s^2 + z^2), h = 1/2) dz over the support, at s = k / (n - 1)."""
    F = np.zeros(n)
    for k in range(n - 1):                       # F(1) = 0
        s = k / (n - 1)
        zmax = math.sqrt(max(1.0 - s * s, 0.0))
        dz = zmax / steps
        acc = 0.0
        for i in range(steps + 1):               # composite Simpson on [0, zmax]
            z = i * dz
            w = kernels.W(kid, sigma, math.sqrt(s * s + z * z), 0.5)
            c = 1.0 if (i == 0 or i == steps) else (4.0 if i % 2 == 1 else 2.0)
            acc += c * w
        F[k] = 2.0 * acc * dz / 3.0
    return F


def column_table(kid: int, n: int = _TABLE_SIZE, steps: int = _TABLE_STEPS) -> np.ndarray:
    """F(s), s = R / 2h on n points of [0, 1]: Wcol(R, h) = F(R / 2h) / (2h)^2."""
    return _column_table(int(kid), kernels.kernel_sigma(int(kid)), int(n), int(steps))


@njit(inline="always", cache=True)
def _lookup(table, s):
    x = s * (table.shape[0] - 1)
    k = int(x)
    if k >= table.shape[0] - 1:
        return 0.0
    f = x - k
    return (1.0 - f) * table[k] + f * table[k + 1]


def column_kernel(R, h, kid: int, table: np.ndarray | None = None) -> np.ndarray:
    """Wcol(R, h) = int W(sqrt(R^2 + z^2), h) dz (vectorised; for analysis and tests)."""
    table = column_table(kid) if table is None else table
    H = 2.0 * np.asarray(h, dtype=np.float64)
    s = np.asarray(R, dtype=np.float64) / H
    return np.interp(s, np.linspace(0.0, 1.0, len(table)), table, right=0.0) / (H * H)


# ---------------------------------------------------------------------------
# the splat
@njit(inline="always", cache=True)
def _pixel_span(p, rmax, lo, dx, n):
    """(first, last, any): the pixels i in [0, n) whose centres lo + (i + 1/2) dx lie within rmax
    of p along one image axis; `any` false when the span misses the image (first > last may
    still happen inside it: a particle smaller than a pixel)."""
    f = (p - rmax - lo) / dx - 0.5
    g = (p + rmax - lo) / dx - 0.5
    if g < 0.0 or f > n - 1:
        return 0, -1, False
    return max(0, int(math.ceil(f))), min(n - 1, int(math.floor(g))), True


@njit(parallel=True, cache=True)
def _splat(nth, pos, h, q, kid, sigma, table, mode, a0, a1, an, x0, lo, dx, npix, box, kmin, kmax):
    """Per-thread images (nth, C, n1, n0) of sum_b q_b[c] K_b(pixel).

    mode SLICE: K = W(|x - r_b|, h_b) in the plane x_an = x0; mode PROJECTION: K = Wcol(R, h_b).
    lo, dx, npix: lower edge, pixel size and count along the image axes (a0, a1). Periodic image
    shifts along axis a run over kmin[a]..kmax[a] (all zero on open axes).
    """
    N, C = q.shape
    n0, n1 = npix[0], npix[1]
    out = np.zeros((nth, C, n1, n0))
    for t in prange(nth):
        img = out[t]
        for b in range(t, N, nth):               # strided: balanced when only a slab contributes
            H = 2.0 * h[b]
            H2 = H * H
            iH = 1.0 / H
            for k2 in range(kmin[an], kmax[an] + 1):
                if mode == SLICE:
                    dz = pos[b, an] + k2 * box[an] - x0
                    if abs(dz) >= H:
                        continue
                    dz2 = dz * dz
                else:
                    dz2 = 0.0
                rmax = math.sqrt(H2 - dz2)
                for k0 in range(kmin[a0], kmax[a0] + 1):
                    px = pos[b, a0] + k0 * box[a0]
                    i_lo, i_hi, seen = _pixel_span(px, rmax, lo[0], dx[0], n0)
                    if not seen:
                        continue
                    for k1 in range(kmin[a1], kmax[a1] + 1):
                        py = pos[b, a1] + k1 * box[a1]
                        j_lo, j_hi, seen = _pixel_span(py, rmax, lo[1], dx[1], n1)
                        if not seen:
                            continue
                        if i_lo > i_hi or j_lo > j_hi:
                            if mode == PROJECTION:         # under-resolved: keep its column
                                i = int(math.floor((px - lo[0]) / dx[0]))
                                j = int(math.floor((py - lo[1]) / dx[1]))
                                if 0 <= i < n0 and 0 <= j < n1:
                                    for c in range(C):
                                        img[c, j, i] += q[b, c] / (dx[0] * dx[1])
                            continue
                        for j in range(j_lo, j_hi + 1):
                            ry = lo[1] + (j + 0.5) * dx[1] - py
                            for i in range(i_lo, i_hi + 1):
                                rx = lo[0] + (i + 0.5) * dx[0] - px
                                r2 = rx * rx + ry * ry + dz2
                                if r2 >= H2:
                                    continue
                                if mode == SLICE:
                                    w = kernels.W(kid, sigma, math.sqrt(r2), h[b])
                                else:
                                    w = _lookup(table, math.sqrt(r2) * iH) * iH * iH
                                for c in range(C):
                                    img[c, j, i] += q[b, c] * w
    return out


def _grid(box, axes, res, extent):
    """Pixel grid over ``extent`` (default: the box face): res pixels along the longer side."""
    if extent is None:
        extent = (0.0, float(box[axes[0]]), 0.0, float(box[axes[1]]))
    lo0, hi0, lo1, hi1 = (float(e) for e in extent)
    if not (hi0 > lo0 and hi1 > lo1):
        raise ValueError(f"extent {extent}: expected lo < hi on both image axes")
    res = int(res)
    if res < 1:
        raise ValueError(f"res {res}: expected a positive number of pixels")
    w0, w1 = hi0 - lo0, hi1 - lo1
    n0 = res if w0 >= w1 else max(1, round(res * w0 / w1))
    n1 = res if w1 >= w0 else max(1, round(res * w1 / w0))
    return (lo0, hi0, lo1, hi1), np.array([lo0, lo1]), np.array([w0 / n0, w1 / n1]), np.array([n0, n1], dtype=np.int64)


def _image_shifts(periodic, box, span, hmax):
    """Range of periodic shifts k (pos + k L) that can reach [lo - 2h, hi + 2h] on each axis."""
    kmin = np.zeros(3, dtype=np.int64)
    kmax = np.zeros(3, dtype=np.int64)
    for a in range(3):
        if periodic[a] and span[a] is not None:
            lo, hi = span[a]
            L = float(box[a])
            kmin[a] = math.ceil((lo - 2.0 * hmax) / L) - 1
            kmax[a] = math.floor((hi + 2.0 * hmax) / L)
    return kmin, kmax


def _prepare(pos, h, box, periodic):
    pos = np.array(pos, dtype=np.float64, copy=True).reshape(-1, 3)
    box = np.asarray(box, dtype=np.float64).reshape(3)
    periodic = np.asarray(periodic, dtype=bool).reshape(3)
    for a in range(3):
        if periodic[a]:
            pos[:, a] = np.mod(pos[:, a], box[a])            # images assume pos in [0, L)
    return pos, np.ascontiguousarray(h, dtype=np.float64), box, periodic


def _channels(*cols) -> np.ndarray:
    return np.ascontiguousarray(np.stack([np.asarray(c, dtype=np.float64) for c in cols], axis=1))


def render_slice(pos, vol, values, h, *, box, periodic, normal: int, value: float, res: int = 256,
                 kernel: str = DEFAULT_KERNEL, extent=None, normalise: bool = False) -> Image:
    """A(x) = sum_b vol_b A_b W(|x - r_b|, h_b) on the plane x_normal = value (vol_b = m_b / rho_b).

    ``normalise``: divide by sum_b vol_b W (Shepard), exact for a constant A, not conservative.
    """
    kid = kernels.KERNEL_IDS[kernel]
    pos, h, box, periodic = _prepare(pos, h, box, periodic)
    axes = plane_axes(normal)
    ext, lo, dx, npix = _grid(box, axes, res, extent)
    span = [None] * 3
    span[axes[0]], span[axes[1]], span[normal] = ext[:2], ext[2:], (float(value), float(value))
    kmin, kmax = _image_shifts(periodic, box, span, float(h.max()) if len(h) else 0.0)
    q = _channels(vol * np.asarray(values), vol) if normalise else _channels(vol * np.asarray(values))
    out = _splat(get_num_threads(), pos, h, q, kid, kernels.kernel_sigma(kid), np.zeros(2), SLICE, axes[0], axes[1],
                 normal, float(value), lo, dx, npix, box, kmin, kmax).sum(axis=0)
    data = _ratio(out[0], out[1]) if normalise else out[0]
    return Image(data, ext, axes, normal, "slice", float(value))


def render_projection(pos, vol, values, h, *, box, periodic, normal: int, res: int = 256,
                      kernel: str = DEFAULT_KERNEL, extent=None, weights=None) -> Image:
    """int A dx_normal = sum_b vol_b A_b Wcol(R, h_b) through the whole box.

    ``weights`` w_b: the weighted mean along the line of sight int w A / int w instead
    (w = rho gives the density-weighted projection); pixels with no weight are NaN.
    """
    kid = kernels.KERNEL_IDS[kernel]
    pos, h, box, periodic = _prepare(pos, h, box, periodic)
    axes = plane_axes(normal)
    ext, lo, dx, npix = _grid(box, axes, res, extent)
    span = [None] * 3
    span[axes[0]], span[axes[1]] = ext[:2], ext[2:]              # no images along the column
    kmin, kmax = _image_shifts(periodic, box, span, float(h.max()) if len(h) else 0.0)
    A = np.asarray(values, dtype=np.float64)
    if weights is None:
        q = _channels(vol * A)
    else:
        w = np.asarray(weights, dtype=np.float64)
        q = _channels(vol * w * A, vol * w)
    out = _splat(get_num_threads(), pos, h, q, kid, kernels.kernel_sigma(kid), column_table(kid), PROJECTION,
                 axes[0], axes[1], normal, 0.0, lo, dx, npix, box, kmin, kmax).sum(axis=0)
    data = out[0] if weights is None else _ratio(out[0], out[1])
    return Image(data, ext, axes, normal, "projection", None)


def snapshot_kernel(snap) -> str:
    """The kernel named in the snapshot's stored config (sph.kernel), default wendland_c4."""
    name = ((getattr(snap, "cfg", None) or {}).get("sph") or {}).get("kernel") or DEFAULT_KERNEL
    if name not in kernels.KERNEL_IDS:
        raise ValueError(f"sph.kernel {name!r} of the snapshot: expected one of {', '.join(kernels.KERNEL_IDS)}")
    return name


def render_snapshot(snap, values, *, normal: int, value: float | None = None, res: int = 256,
                    weighted: bool = False, extent=None) -> Image:
    """Slice (``value`` given) or projection (``value`` None) of per-particle ``values`` of a
    SnapshotData, with its kernel, box and periodicity; ``weighted``: density-weighted projection."""
    from .fields import density

    rho = density(snap)
    vol = np.asarray(snap.arrays["mass"], dtype=np.float64) / rho
    common = {"box": snap.box, "periodic": snap.periodic, "normal": normal, "res": res,
              "kernel": snapshot_kernel(snap), "extent": extent}
    if value is not None:
        return render_slice(snap.arrays["pos"], vol, values, snap.arrays["h"], value=value, **common)
    return render_projection(snap.arrays["pos"], vol, values, snap.arrays["h"],
                             weights=rho if weighted else None, **common)


def _ratio(num, den):
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0.0, num / np.where(den > 0.0, den, 1.0), np.nan)


# ---------------------------------------------------------------------------
# figures (matplotlib, Agg canvas; no pyplot state)
def _save(fig, path: str) -> None:
    import os

    from ..io.atomic import atomic_path
    fmt = os.path.splitext(path)[1].lstrip(".").lower() or "png"
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=fig.dpi)


def _tex(text: str) -> str:
    """Exponents as superscripts for matplotlib: 'g cm^-3' -> 'g cm$^{-3}$'."""
    import re
    return re.sub(r"\^(-?[0-9.]+)", r"$^{\1}$", text)


def _colorbar_layout(aspect: float) -> tuple[tuple[float, float], bool]:
    """Figure size (inches) and whether the colour bar goes below the image (a wide image)
    rather than at its right, for an image of width / height ``aspect``."""
    if aspect > 2.0:                                    # wide: e.g. a thin slab seen edge-on
        return (7.0, min(max(2.3, 5.8 / aspect + 2.0), 5.6)), True
    if aspect >= 1.0:
        return (6.4, max(3.2, 4.6 / aspect + 1.2)), False
    return (max(3.4, 5.0 * aspect + 2.2), 6.0), False     # tall


def image_figure(image: Image, path: str, *, title: str, label: str, log: bool = False,
                 vrange: tuple[float, float] | None = None, cmap: str = "viridis",
                 dims=None, units=None):
    """Write ``image`` with a colour bar of the image's own height (or, for a wide image, width).

    ``units`` (gdsph_cli.units.UnitSystem, default code units) labels the axes, "x [cm]" or
    "x [code units]", and scales the extent to cm when physical; ``dims``: the image's dimension,
    which converts the data (code units) to cgs when physical and appends its unit to ``label``.
    ``vrange`` is in the units shown. Returns the matplotlib Figure (for tests).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colors import LogNorm, Normalize
    from matplotlib.figure import Figure
    from mpl_toolkits.axes_grid1 import make_axes_locatable

    from ..units import UnitSystem
    units = units if units is not None else UnitSystem()
    scale = units.factor(dims) if dims is not None else 1.0
    if dims is not None:
        label = units.label(label, dims)
    data = np.ma.masked_invalid(np.asarray(image.data) * scale)
    if log:
        data = np.ma.masked_less_equal(data, 0.0)
    lo, hi = vrange if vrange is not None else (data.min(), data.max())
    if np.ma.is_masked(lo) or np.ma.is_masked(hi):
        lo, hi = (1.0, 10.0) if log else (0.0, 1.0)        # nothing to show: an empty frame
    lo, hi = float(lo), float(hi)
    if hi <= lo:                                            # a uniform field: widen symmetrically
        d = abs(lo) * 1e-3 or 1e-3
        lo, hi = (lo / 1.01, hi * 1.01) if log else (lo - d, hi + d)
    norm = LogNorm(lo, hi) if log else Normalize(lo, hi)

    L = units.length_cm if units.physical else 1.0
    extent = tuple(float(e) * L for e in image.extent)
    aspect = (extent[1] - extent[0]) / (extent[3] - extent[2])
    figsize, below = _colorbar_layout(aspect)
    fig = Figure(figsize=figsize, dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    im = ax.imshow(data, origin="lower", extent=extent, cmap=cmap, norm=norm,
                   interpolation="nearest", aspect="equal")
    ax.set_xlabel(units.axis_label(AXES[image.axes[0]]))
    ax.set_ylabel(units.axis_label(AXES[image.axes[1]]))
    ax.set_title(_tex(title))
    # the bar shares the image's height (or width): a thin slab gets no bar taller than itself
    divider = make_axes_locatable(ax)
    if below:
        cax = divider.append_axes("bottom", size=0.18, pad=0.55)
        fig.colorbar(im, cax=cax, orientation="horizontal", label=_tex(label))
    else:
        cax = divider.append_axes("right", size="4%", pad=0.12)
        fig.colorbar(im, cax=cax, label=_tex(label))
    fig.tight_layout()
    _save(fig, path)
    return fig


def log_figure(rows: list[dict], path: str, *, x: str, ys: list[str], logy: bool = False,
               title: str = ""):
    """Columns ``ys`` of log.csv rows against column ``x``, one line each; the axes name the
    columns and their units (log.csv is in code units: gdsph_cli.units.LOG_COLUMNS)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from ..units import log_unit

    fig = Figure(figsize=(6.4, 4.4), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    xv = np.array([r[x] for r in rows], dtype=np.float64)
    ylabel = _ylabel(ys, log_unit)
    for y in ys:
        yv = np.array([r[y] for r in rows], dtype=np.float64)
        if logy:
            yv = np.where(yv > 0.0, yv, np.nan)
        ax.plot(xv, yv, label=_tex(f"{y} [{log_unit(y)}]") if ylabel == _MIXED else y)
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(_tex(f"{x} [{log_unit(x)}]"))
    ax.set_ylabel(_tex(ylabel))
    ax.set_title(title)
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    _save(fig, path)
    return fig


_MIXED = "value (units in the legend)"


def _ylabel(ys: list[str], unit_of) -> str:
    """'E_kin, E_therm [code energy]' when the columns share a unit, else one 'name [unit]' each."""
    units = [unit_of(y) for y in ys]
    if len(set(units)) == 1:
        text = ", ".join(ys) + f" [{units[0]}]"
    else:
        text = "; ".join(f"{y} [{u}]" for y, u in zip(ys, units))
    return text if len(text) <= 60 else _MIXED
