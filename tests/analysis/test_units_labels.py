"""Units on the axes and colour bars of `gdsph render` and `gdsph plot` (gdsph_cli/units.py).

References: one code unit in cgs from the run's units by hand (density M / L^3, column M / L^2,
B in Gauss sqrt(4 pi M / (L T^2)) = sqrt(4 pi) G for cgs code units, physics.md 11.3); the field
values of the lattice (rho = 1 + 0.5 sin(2 pi x), B_y = cos(2 pi x)) smoothed by at most a few
per cent; the colour bar measured in pixels against the image it belongs to.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from gdsph_cli import units as U
from gdsph_cli.analysis import render as R
from gdsph_cli.io.snapshot import write_snapshot

PC, MSUN, MYR = 3.0857e18, 1.989e33, 3.15576e13


def run_cli(*args) -> int:
    from gdsph_cli.cli import main
    with pytest.raises(SystemExit) as e:
        main([str(a) for a in args])
    return e.value.code


def lattice_snapshot(path, box=(1.0, 1.0, 1.0), n=16, units=None):
    box = np.asarray(box, dtype=float)
    counts = np.maximum(np.rint(box / (box[0] / n)).astype(int), 1)
    axes = [(np.arange(c) + 0.5) * (L / c) for c, L in zip(counts, box)]
    pos = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)
    N = len(pos)
    cell = box.prod() / N
    rho = 1.0 + 0.5 * np.sin(2 * np.pi * pos[:, 0] / box[0])
    B = np.column_stack([np.zeros(N), np.cos(2 * np.pi * pos[:, 0] / box[0]), np.zeros(N)])
    write_snapshot(str(path), dict(pos=pos, vel=np.zeros((N, 3)), mass=rho * cell, ids=np.arange(N),
                                   rho=rho, h=np.full(N, 1.3 * cell ** (1 / 3)), u=np.ones(N), P=rho, B=B),
                   time=0.5, box=box, periodic=(True,) * 3, cfg={"sph": {"kernel": "cubic"}}, units=units)
    return path


@pytest.fixture
def figures(monkeypatch):
    """The matplotlib Figures the commands draw (image_figure / log_figure return them)."""
    got = []
    for name in ("image_figure", "log_figure"):
        orig = getattr(R, name)

        def wrap(*a, _orig=orig, **k):
            fig = _orig(*a, **k)
            got.append(fig)
            return fig
        monkeypatch.setattr(R, name, wrap)
    return got


def _cbar(fig):
    image_ax, cax = fig.axes[0], fig.axes[1]
    return image_ax, cax, (cax.get_ylabel() or cax.get_xlabel())


def test_unit_text():
    assert U.code_unit(U.DENSITY) == "code mass / code length^3"
    assert U.cgs_unit(U.DENSITY) == "g cm^-3"
    assert U.code_unit(U.ENERGY) == "code energy" and U.cgs_unit(U.ENERGY) == "erg"
    assert U.cgs_unit(U.MAGNETIC) == "G" and U.cgs_unit(U.CURRENT) == "cm^-1 G"
    assert U.code_unit(U.MOMENTUM) == "code mass code length / code time"
    assert U.code_unit(U.DIMENSIONLESS) == U.cgs_unit(U.DIMENSIONLESS) == "dimensionless"
    assert U.cgs_unit(U.add(U.DENSITY, U.LENGTH)) == "g cm^-2"
    assert U.UnitSystem().gauss == pytest.approx(math.sqrt(4 * math.pi))     # 3.545 G
    s = U.UnitSystem(PC, MSUN, MYR)
    assert s.physical and not U.UnitSystem().physical
    assert s.factor(U.DENSITY) == pytest.approx(MSUN / PC ** 3)
    assert s.factor(U.MAGNETIC) == pytest.approx(math.sqrt(4 * math.pi * MSUN / (PC * MYR ** 2)))


def test_render_physical_units(tmp_path, figures):
    """pc / Msun / Myr: axes in cm, density in g cm^-3, B in G, the column in g cm^-2."""
    snap = lattice_snapshot(tmp_path / "s.h5", units={"length_cm": PC, "mass_g": MSUN, "time_s": MYR})
    rho_unit = MSUN / PC ** 3
    assert run_cli("render", snap, "--field", "density", "--slice", "z=0.5", "--res", 64,
                   "-o", tmp_path / "rho.png") == 0
    ax, cax, label = _cbar(figures[-1])
    assert ax.get_xlabel() == "x [cm]" and ax.get_ylabel() == "y [cm]"
    assert label == "density rho [g cm$^{-3}$]"
    assert ax.get_xlim() == pytest.approx((0.0, PC))
    lo, hi = ax.images[0].get_clim()
    assert hi == pytest.approx(1.5 * rho_unit, rel=0.05) and lo == pytest.approx(0.5 * rho_unit, rel=0.05)
    assert "t = 1.578e+13 s" in ax.get_title()                 # 0.5 Myr

    assert run_cli("render", snap, "--field", "By", "--slice", "z=0.5", "--res", 64,
                   "-o", tmp_path / "B.png") == 0
    ax, cax, label = _cbar(figures[-1])
    gauss = math.sqrt(4 * math.pi * MSUN / (PC * MYR ** 2))
    assert label == "B_y [G]"
    assert ax.images[0].get_clim()[1] == pytest.approx(gauss, rel=0.05)

    assert run_cli("render", snap, "--field", "density", "--project", "z", "--res", 64,
                   "-o", tmp_path / "col.png") == 0
    ax, cax, label = _cbar(figures[-1])
    assert label == "int density rho dz [g cm$^{-2}$]"
    data = ax.images[0].get_array()
    assert float(data.mean()) == pytest.approx(MSUN / PC ** 2, rel=0.02)    # mean rho = 1 times depth 1
    # --range is in the units shown
    assert run_cli("render", snap, "--field", "density", "--slice", "z=0.5", "--res", 32,
                   "--range", 0.0, 2 * rho_unit, "-o", tmp_path / "r.png") == 0
    assert figures[-1].axes[0].images[0].get_clim() == pytest.approx((0.0, 2 * rho_unit))


def test_render_code_units_and_dimensionless(tmp_path, figures):
    snap = lattice_snapshot(tmp_path / "s.h5")
    assert run_cli("render", snap, "--field", "density", "--slice", "z=0.5", "--res", 32,
                   "-o", tmp_path / "rho.png") == 0
    ax, cax, label = _cbar(figures[-1])
    assert ax.get_xlabel() == "x [code units]" and ax.get_ylabel() == "y [code units]"
    assert label == "density rho [code mass / code length$^{3}$]"
    assert ax.images[0].get_clim()[1] == pytest.approx(1.5, rel=0.05)     # values stay in code units
    assert run_cli("render", snap, "--field", "Bmag", "--project", "x", "--weighted", "--res", 32,
                   "-o", tmp_path / "b.png") == 0
    assert _cbar(figures[-1])[2] == "<|B|>_rho [code B]"
    # a dimensionless field says so (alpha written as a dataset of its own)
    import h5py
    with h5py.File(snap, "a") as f:
        f["PartType0/ArtificialViscosity"] = np.full(len(f["PartType0/Masses"]), 0.5)
    assert run_cli("render", snap, "--field", "alpha", "--slice", "z=0.5", "--res", 32,
                   "-o", tmp_path / "a.png") == 0
    assert _cbar(figures[-1])[2] == "viscosity alpha [dimensionless]"


@pytest.mark.parametrize("box, spec, shape", [
    ((1.0, 1.0, 0.0625), ["--slice", "y=0.5"], "wide"),    # an Orszag-Tang slab seen edge-on
    ((1.0, 1.0, 0.0625), ["--project", "z"], "square"),
    ((0.25, 1.0, 0.25), ["--slice", "z=0.125"], "tall"),
])
def test_colour_bar_no_larger_than_the_image(tmp_path, figures, box, spec, shape):
    snap = lattice_snapshot(tmp_path / "s.h5", box=box, n=32 if shape == "wide" else 16)
    png = tmp_path / "img.png"
    assert run_cli("render", snap, "--field", "density", *spec, "--res", 256, "-o", png) == 0
    fig = figures[-1]
    renderer = fig.canvas.get_renderer()
    ax, cax, _ = _cbar(fig)
    im = ax.get_window_extent(renderer)                     # the image box (aspect = equal)
    cb = cax.get_window_extent(renderer)
    if shape == "wide":                                     # a bar below, as wide as the image
        assert cb.height < cb.width and cb.y1 < im.y0
        assert cb.width == pytest.approx(im.width, abs=2.0), (cb, im)
        assert im.width / im.height > 10                   # the slab is shown at its true aspect
    else:                                                   # a bar at the right, as tall as the image
        assert cb.height > cb.width and cb.x0 > im.x1
        assert cb.height == pytest.approx(im.height, abs=2.0), (cb, im)
    # the whole picture is on the canvas
    W, H = fig.canvas.get_width_height()
    for bb in (im, cb):
        assert bb.x0 >= 0 and bb.y0 >= 0 and bb.x1 <= W and bb.y1 <= H
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def logfile(tmp_path):
    from gdsph_cli.io.log import LogWriter
    path = tmp_path / "log.csv"
    with LogWriter(str(path)) as w:
        for i in range(10):
            w.write(dict(time=0.1 * i, step=i, E_kin=1.0 + i, E_therm=2.0, px=0.1 * i, divB_mean=1e-3))
    return path


def test_plot_labels_name_columns_and_units(logfile, tmp_path, figures):
    assert run_cli("plot", logfile, "--y", "E_kin", "--y", "E_therm", "-o", tmp_path / "e.png") == 0
    ax = figures[-1].axes[0]
    assert ax.get_ylabel() == "E_kin, E_therm [code energy]"
    assert ax.get_xlabel() == "time [code time]"
    assert run_cli("plot", logfile, "--y", "px", "--x", "step", "-o", tmp_path / "p.png") == 0
    ax = figures[-1].axes[0]
    assert ax.get_ylabel() == "px [code mass code length / code time]" and ax.get_xlabel() == "step [count]"
    assert run_cli("plot", logfile, "--y", "E_kin", "--y", "divB_mean", "-o", tmp_path / "m.png") == 0
    ax = figures[-1].axes[0]
    assert ax.get_ylabel() == "E_kin [code energy]; divB_mean [dimensionless]"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["E_kin", "divB_mean"]
