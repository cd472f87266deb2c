"""Figures of the cloud collapse as the paper's Figs. 11-14 (Wissing & Shen 2020): for each snapshot
(one column) five slices through the centre C of analysis/cloud.py, ``extent_au`` across:
the density face-on (the z' = 0 plane), then through the rotation axis (the x'-z' plane, y' = 0) the
density, the spherical radial velocity v_r' = (v - v_C) . r' / |r'|, |B_pol| and |J|.

Slices are SPH interpolants (render_slice) in code units: the density as the plain sum
sum_b m_b W_b, the other fields Shepard-normalised (normalise=True), then converted to g/cm^3, km/s,
uG and A/m^2. A row shares one colour scale over its columns (log for the positive fields; v_r'
linear and symmetric about 0), so that runs side by side compare directly.
"""
from __future__ import annotations

import numpy as np

from ..units import AU_CM, YR_S, UnitSystem
from . import cloud as C
from .render import _save, _tex, render_slice, snapshot_kernel

ROWS = (  # (key, label of the colour bar, log scale, colour map, plane)
    ("rho_face", "density rho [g cm^-3]", True, "inferno", "face"),
    ("rho", "density rho [g cm^-3]", True, "inferno", "edge"),
    ("vr", "radial velocity v_r' [km s^-1]", False, "RdBu_r", "edge"),
    ("Bpol", r"|B_pol| [$\mu$G]", True, "viridis", "edge"),
    ("J", "|J| [A m^-2]", True, "plasma", "edge"),
)
LOG_DECADES = 5.0          # a log row shows at most this many decades below its largest pixel


def slices(snap, *, extent_au: float = 2000.0, res: int = 256, n_dense: int = 64, path: str = "snapshot"):
    """The five images (dict key -> (res, res) array in the units of ROWS) and the diagnostics'
    centre, frame and time of one cloud snapshot."""
    f = C.frame_of(snap, path, n_dense)
    us, pos, vel, m, rho, B, c, vc, d = f.us, f.pos, f.vel, f.m, f.rho, f.B, f.c, f.vc, f.d
    J = np.nan_to_num(f.J)                 # no MHD: an empty row
    n = len(m)
    a = snap.arrays
    r = np.sqrt(np.sum(d * d, axis=1))
    vr = np.divide(np.sum((vel - vc) * d, axis=1), r, out=np.zeros(n), where=r > 0.0)
    BR, _, Bz = C.cylindrical_field(d, B)
    Bpol = np.where(np.hypot(d[:, 0], d[:, 1]) > 0.0, np.hypot(BR, Bz), np.sqrt(np.sum(B * B, axis=1)))

    half = 0.5 * extent_au * AU_CM / us.length_cm
    common = dict(box=snap.box, periodic=snap.periodic, res=res, kernel=snapshot_kernel(snap))
    vol, h = m / rho, np.asarray(a["h"], dtype=np.float64)
    face = dict(normal=2, value=float(c[2]), extent=(c[0] - half, c[0] + half, c[1] - half, c[1] + half))
    edge = dict(normal=1, value=float(c[1]), extent=(c[0] - half, c[0] + half, c[2] - half, c[2] + half))
    rho_u = us.mass_g / us.length_cm ** 3
    v_kms = us.length_cm / us.time_s / C.KMS
    out = {
        "rho_face": render_slice(pos, vol, rho, h, **face, **common).data * rho_u,
        "rho": render_slice(pos, vol, rho, h, **edge, **common).data * rho_u,
        "vr": render_slice(pos, vol, vr, h, normalise=True, **edge, **common).data * v_kms,
        "Bpol": render_slice(pos, vol, Bpol, h, normalise=True, **edge, **common).data * us.gauss * 1e6,
        "J": render_slice(pos, vol, J, h, normalise=True, **edge, **common).data
        * us.gauss / us.length_cm * C.AMP_PER_M2_PER_GAUSS_PER_CM,
    }
    t_ff = C.free_fall_time_cgs(C.nominal_density_cgs(snap.cfg))
    return out, snap.time * us.time_s, snap.time * us.time_s / t_ff


def _row_range(images, log):
    vals = np.concatenate([np.ravel(im) for im in images])
    vals = vals[np.isfinite(vals)]
    if log:
        vals = vals[vals > 0.0]
        if not len(vals):
            return 1.0, 10.0
        hi = float(vals.max())
        lo = max(float(vals.min()), hi * 10.0 ** -LOG_DECADES)
        return (lo, hi) if hi > lo else (hi / 1.01, hi * 1.01)
    v = float(np.percentile(np.abs(vals), 99.5)) if len(vals) else 1.0
    return -(v or 1.0), (v or 1.0)


def cloud_figure(snaps, path: str, *, titles=None, extent_au: float = 2000.0, res: int = 256,
                 paths=None):
    """Write the 5-row figure (one column per snapshot, ``titles`` above them) to ``path``;
    returns the matplotlib Figure."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colors import LogNorm, Normalize
    from matplotlib.figure import Figure

    paths = paths or [f"snapshot {i}" for i in range(len(snaps))]
    cols = [slices(s, extent_au=extent_au, res=res, path=p) for s, p in zip(snaps, paths)]
    titles = list(titles) if titles else [str(p).rsplit("/", 1)[-1] for p in paths]
    ncol = len(cols)
    fig = Figure(figsize=(3.0 * ncol + 1.6, 2.75 * len(ROWS) + 0.4), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(ROWS), ncol, squeeze=False)
    e = 0.5 * extent_au
    ext = (-e, e, -e, e)
    for i, (key, label, log, cmap, plane) in enumerate(ROWS):
        lo, hi = _row_range([col[0][key] for col in cols], log)
        norm = LogNorm(lo, hi) if log else Normalize(lo, hi)
        for j, (images, t_s, t_tff) in enumerate(cols):
            ax = axes[i, j]
            data = np.ma.masked_invalid(images[key])
            if log:
                data = np.ma.masked_less_equal(data, 0.0)
            im = ax.imshow(data, origin="lower", extent=ext, cmap=cmap, norm=norm,
                           interpolation="nearest", aspect="equal")
            if i == 0:
                ax.set_title(f"{titles[j]}\nt = {t_s / (1e3 * YR_S):.4g} kyr = {t_tff:.3f} t_ff",
                             fontsize=9)
            if j == 0:
                ax.set_ylabel("y' [AU]" if plane == "face" else "z' [AU]")
            if i == len(ROWS) - 1 or i == 0:
                ax.set_xlabel("x' [AU]")
            ax.tick_params(labelsize=7)
        fig.colorbar(im, ax=list(axes[i, :]), label=_tex(label), shrink=0.95, pad=0.02)
    _save(fig, path)
    return fig

