"""``gdsph info FILE``: a short human-readable summary of a snapshot, IC file or checkpoint."""
from __future__ import annotations

import os

import h5py
import numpy as np

from ..errors import InputError
from . import fileset, h5util
from .checkpoint import (FILE_INDEX_ATTR, FORMAT_VERSION, N_TOTAL_ATTR, NUM_FILES_ATTR, PARTICLES,
                         SET_VERSION, STATE, VERSION_ATTR)
from .snapshot import IC_GROUP, PART, n_total

_EXPECTED = "a gdsph snapshot, IC file or checkpoint"


def _fmt(x) -> str:
    a = np.asarray(x)
    if a.ndim == 0:
        return "%.10g" % a if a.dtype.kind == "f" else str(a.item())
    return "[" + ", ".join(_fmt(v) for v in a) + "]"


# magnetic datasets: powers of (gauss, cm/s, cm) of one code unit (mu0 = 1, physics.md 1)
_MAGNETIC = {"MagneticField": (1, 0, 0), "Psi": (1, 1, 0), "CurrentDensity": (1, 0, -1),
             "DivergenceOfMagneticField": (1, 0, -1)}


def _unit(name: str, d: h5py.Dataset, units) -> str:
    """'x FACTOR [cgs unit]': what one code unit of the dataset is, from its attributes (or,
    for magnetic fields, which GADGET readers do not convert, from /Units)."""
    if "CGSConversionFactor" in d.attrs:
        desc = h5util.decode_attr(d.attrs.get("VarDescription", ""))
        cgs = desc[desc.rfind("[") + 1:desc.rfind("]")] if "[" in desc else ""
        return f"x {float(d.attrs['CGSConversionFactor']):.6g} [{cgs}]" if cgs else "dimensionless"
    if name in _MAGNETIC and units is not None and "UnitMagneticField_in_gauss" in units:
        g, v, l = _MAGNETIC[name]
        f = (float(units["UnitMagneticField_in_gauss"]) ** g
             * float(units.get("UnitVelocity_in_cm_per_s", 1.0)) ** v
             * float(units.get("UnitLength_in_cm", 1.0)) ** l)
        parts = [s if p == 1 else f"{s}^{p}" for s, p in (("G", g), ("cm s^-1", v), ("cm", l)) if p]
        return f"x {f:.6g} [{' '.join(parts)}]"
    return ""


def _fields(group: h5py.Group, units=None) -> list[str]:
    out = []
    for name, d in group.items():
        if isinstance(d, h5py.Dataset):
            u = _unit(name, d, units) if units is not None else ""
            out.append(f"  {name:<26s} {str(d.shape):<14s} {str(d.dtype):<8s} {u}".rstrip())
    return out


def _config(f: h5py.File) -> list[str]:
    text = h5util.config_text(f)
    if text is None:
        return ["config: none"]
    return ["config:"] + ["  " + line for line in text.rstrip("\n").splitlines()]


def _checkpoint(f: h5py.File, path: str) -> list[str]:
    version = int(f.attrs[VERSION_ATTR])
    lines = [f"{path}: checkpoint (format version {version}"
             + ("" if version in (FORMAT_VERSION, SET_VERSION)
                else f"; this gdsph reads versions {FORMAT_VERSION} and {SET_VERSION}") + ")"]
    state = h5util.read_attrs(f[STATE]) if STATE in f else {}
    parts = f[PARTICLES] if PARTICLES in f else {}
    n = len(parts["pos"]) if "pos" in parts else "?"
    if NUM_FILES_ATTR in f.attrs and int(f.attrs[NUM_FILES_ATTR]) > 1:
        n = _in_set(int(f.attrs[N_TOTAL_ATTR]), int(f.attrs.get(FILE_INDEX_ATTR, 0)),
                    int(f.attrs[NUM_FILES_ATTR]), n)
    lines.append(f"time: {_fmt(state['time']) if 'time' in state else '?'}   step: {state.get('step', '?')}   N: {n}")
    scalars = {k: v for k, v in state.items() if k not in ("time", "step")}
    if scalars:
        lines.append("state: " + ", ".join(f"{k}={_short(v)}" for k, v in scalars.items()))
    if PARTICLES in f:
        lines += ["fields:"] + _fields(f[PARTICLES])
    return lines + _config(f)


def _short(v) -> str:
    s = _fmt(v) if isinstance(v, (int, float, np.ndarray)) else repr(v)
    return s if len(s) <= 40 else s[:37] + "..."


def _snapshot(f: h5py.File, path: str) -> list[str]:
    hdr = f["Header"].attrs
    kind = "IC file" if IC_GROUP in f else "snapshot"
    lines = [f"{path}: {kind} (GIZMO HDF5 layout)"]
    n = int(np.asarray(hdr["NumPart_ThisFile"])[0]) if "NumPart_ThisFile" in hdr else "?"
    n_files = int(hdr.get("NumFilesPerSnapshot", 1))
    if n_files > 1:
        k = fileset.index_of(path)
        n = _in_set(n_total(dict(hdr)), k, n_files, n)
    lines.append(f"time: {_fmt(hdr['Time']) if 'Time' in hdr else '?'}   N: {n}")
    box = hdr["gdsph_BoxSize"] if "gdsph_BoxSize" in hdr else ([hdr["BoxSize"]] * 3 if "BoxSize" in hdr else None)
    periodic = hdr["gdsph_Periodic"] if "gdsph_Periodic" in hdr else None
    lines.append(f"box: {_fmt(box) if box is not None else '?'}   periodic: "
                 f"{_fmt(periodic) if periodic is not None else '?'}")
    if "Units" in f:
        u = f["Units"].attrs
        lines.append("units: " + ", ".join(f"{k}={_fmt(u[k])}" for k in
                                           ("UnitLength_in_cm", "UnitMass_in_g", "UnitVelocity_in_cm_per_s") if k in u))
    if PART in f:
        u = dict(f["Units"].attrs) if "Units" in f else {}
        lines += ["fields (one code unit in cgs):"] + _fields(f[PART], u)
    if IC_GROUP in f and len(f[IC_GROUP].attrs):
        lines.append("meta: " + ", ".join(f"{k}={_short(v)}" for k, v in h5util.read_attrs(f[IC_GROUP]).items()))
    return lines + _config(f)


def _in_set(total: int, k, n_files: int, here) -> str:
    """N of a multi-file output: the set's total and this file's part (io/fileset.py)."""
    return f"{total} in {n_files} files (file {k if k is not None else '?'}: {here})"


def summary(path: str) -> str:
    """A few lines: kind, time, N, fields with shapes, box, config. InputError for anything else.
    For one file of a multi-file set, N is the set's total; fields and shapes are this file's."""
    path = fileset.resolve(os.fspath(path))
    with h5util.open_for_reading(path, _EXPECTED) as f:
        try:
            if VERSION_ATTR in f.attrs:
                lines = _checkpoint(f, path)
            elif "Header" in f:
                lines = _snapshot(f, path)
            else:
                raise InputError(f"{path}: neither a checkpoint nor a snapshot (no Header group); expected {_EXPECTED}")
        except (OSError, KeyError) as e:
            raise InputError(f"{path}: unreadable ({h5util.first_line(e)}); expected {_EXPECTED}") from None
        scene = ((h5util.read_config(f, path) or {}).get("ic") or {}).get("generator") \
            if "Header" in f and VERSION_ATTR not in f.attrs else None
    if scene == "cloud":              # a cloud run's snapshot: its collapse diagnostics
        from ..analysis.cloud import info_lines
        lines += info_lines(path)
    return "\n".join(lines)
