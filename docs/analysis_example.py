"""Reading a gdsph snapshot three ways: the project's yt loader, pynbody and plain h5py.

    python docs/analysis_example.py out/sod/snapshot_0004.h5 [--outdir DIR]

Prints the total mass and the density range according to each reader (in cgs, from the run's
units), and writes three PNGs to DIR (default: the current directory): a yt density slice, a
pynbody SPH density image, and the density profile along x from the particles (h5py).

Things to know (docs/design.md, gdsph_cli/io/snapshot.py):
* Snapshots are GIZMO-layout HDF5: one gas type, PartType0, datasets Coordinates, Velocities,
  Masses, Density, InternalEnergy, SmoothingLength, ... in code units; /Units gives one code unit
  in cgs (UnitLength_in_cm, UnitMass_in_g, UnitTime_in_s, UnitMagneticField_in_gauss).
* SmoothingLength is the kernel's support radius, 2h. yt and GIZMO mean the same; pynbody's
  ``smooth`` is half its kernel's support, so halve it before pynbody SPH images (below), or they
  come out smoothed over twice the distance (tests/analysis/test_pynbody_render.py). pynbody adds
  no periodic images, so its image fades within 2h of the box faces.
* Header/BoxSize is the largest side; the three sides are Header/gdsph_BoxSize. Load with
  ``gdsph_cli.io.snapshot.yt_load``, which passes yt the units and the true box: a plain
  ``yt.load`` assumes kpc, 1e10 Msun and a cube.
"""
from __future__ import annotations

import argparse
import os

import h5py
import numpy as np


def read_h5py(path: str) -> dict:
    """Particle IDs, masses [g], densities [g cm^-3] and positions [cm] with nothing but h5py."""
    with h5py.File(path, "r") as f:
        units = dict(f["Units"].attrs)
        L, M = float(units["UnitLength_in_cm"]), float(units["UnitMass_in_g"])
        gas = f["PartType0"]
        box = np.asarray(f["Header"].attrs["gdsph_BoxSize"], dtype=float)
        return {"ids": gas["ParticleIDs"][()], "mass": gas["Masses"][()] * M,
                "rho": gas["Density"][()] * M / L**3, "pos": gas["Coordinates"][()] * L,
                "h": 0.5 * gas["SmoothingLength"][()] * L,           # SmoothingLength = 2h
                "box": box * L, "time_s": float(f["Header"].attrs["Time"]) * float(units["UnitTime_in_s"])}


def read_yt(path: str) -> dict:
    """The same through yt, loaded with the run's units and true box."""
    import yt

    from gdsph_cli.io.snapshot import yt_load
    yt.set_log_level(40)                                    # errors only
    ds = yt_load(path)
    ad = ds.all_data()
    return {"ids": ad["PartType0", "ParticleIDs"].d.astype(np.int64),
            "mass": ad["PartType0", "Masses"].to("g").d,
            "rho": ad["gas", "density"].to("g/cm**3").d,
            "pos": ad["PartType0", "Coordinates"].to("cm").d, "ds": ds}


def read_pynbody(path: str) -> dict:
    """The same through pynbody (GADGET-HDF reader; units from /Units and the datasets)."""
    import pynbody
    f = pynbody.load(path)
    return {"ids": np.asarray(f.gas["iord"]).astype(np.int64),
            "mass": np.asarray(f.gas["mass"].in_units("g")),
            "rho": np.asarray(f.gas["rho"].in_units("g cm**-3")),
            "pos": np.asarray(f.gas["pos"].in_units("cm")), "sim": f}


def by_id(d: dict, key: str) -> np.ndarray:
    """Values of ``key`` in particle-ID order (each reader has its own order)."""
    return np.asarray(d[key])[np.argsort(d["ids"], kind="stable")]


def yt_slice(d: dict, png: str) -> None:
    import yt
    ds = d["ds"]
    p = yt.SlicePlot(ds, "z", ("gas", "density"), buff_size=(512, 512))   # through the box centre
    p.save(png)


def pynbody_image(d: dict, box_cm: np.ndarray, png: str) -> np.ndarray:
    """pynbody's SPH slice of rho through the box centre (z = Lz/2), as wide as the box."""
    import pynbody
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    f = d["sim"]
    f["pos"] -= pynbody.array.SimArray(0.5 * box_cm, "cm").in_units(f["pos"].units)   # centre at 0
    f.gas["smooth"] = f.gas["smooth"] / 2.0                # pynbody's h is half the support radius
    width = pynbody.units.Unit(f"{box_cm[0]:.10g} cm")
    nx = 256
    ny = max(1, round(nx * box_cm[1] / box_cm[0]))         # pixels stay square: y spans ny / nx of x
    img = pynbody.sph.render_image(f.gas, quantity="rho", width=width, nx=nx, ny=ny,
                                   out_units="g cm**-3", approximate_fast=False, denoise=False)
    img = np.asarray(img)
    fig = Figure(figsize=(7.0, 3.0))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    half_y = 0.5 * box_cm[0] * ny / nx
    im = ax.imshow(img, origin="lower", extent=(0.0, box_cm[0], 0.5 * box_cm[1] - half_y, 0.5 * box_cm[1] + half_y))
    ax.set_xlabel("x [cm]")
    ax.set_ylabel("y [cm]")
    ax.set_title("pynbody: density slice z = Lz / 2")
    fig.colorbar(im, ax=ax, label="density [g cm$^{-3}$]")
    fig.tight_layout()
    fig.savefig(png)
    return img


def x_profile(d: dict, png: str, nbins: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """Particle-mean density in slabs along x (a shock tube's 1D profile)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    x, rho = d["pos"][:, 0], d["rho"]
    edges = np.linspace(0.0, d["box"][0], nbins + 1)
    n, _ = np.histogram(x, edges)
    s, _ = np.histogram(x, edges, weights=rho)
    centres, mean = 0.5 * (edges[1:] + edges[:-1]), s / np.maximum(n, 1)
    fig = Figure(figsize=(6.4, 4.0))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(x, rho, ".", ms=1, alpha=0.3, label="particles")
    ax.plot(centres[n > 0], mean[n > 0], "-", label="slab mean")
    ax.set_xlabel("x [cm]")
    ax.set_ylabel("density [g cm$^{-3}$]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(png)
    return centres, mean


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("snapshot")
    ap.add_argument("--outdir", default=".")
    a = ap.parse_args(argv)
    os.makedirs(a.outdir, exist_ok=True)
    readers = {"h5py": read_h5py(a.snapshot), "yt": read_yt(a.snapshot), "pynbody": read_pynbody(a.snapshot)}
    base = readers["h5py"]
    print(f"{a.snapshot}: {len(base['ids'])} particles, t = {base['time_s']:.4g} s, "
          f"box {' x '.join(f'{s:.4g}' for s in base['box'])} cm")
    for name, d in readers.items():
        print(f"{name:8s} total mass {d['mass'].sum():.10g} g, density {d['rho'].min():.4g} .. "
              f"{d['rho'].max():.4g} g cm^-3")
    yt_slice(readers["yt"], os.path.join(a.outdir, "yt_density_slice.png"))
    img = pynbody_image(readers["pynbody"], base["box"], os.path.join(a.outdir, "pynbody_density.png"))
    print(f"pynbody  slice z = Lz/2: density {img.min():.4g} .. {img.max():.4g} g cm^-3")
    x_profile(base, os.path.join(a.outdir, "density_profile.png"))
    print(f"wrote yt_density_slice.png, pynbody_density.png, density_profile.png in {a.outdir}")
    return readers


if __name__ == "__main__":
    main()
