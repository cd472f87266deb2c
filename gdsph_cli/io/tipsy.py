"""Tipsy binaries as GASOLINE and ChaNGa read and write them, their auxiliary arrays, the run's
``.param`` file and GASOLINE's units (docs/tipsy.md).

The binary: a header (double time; int32 n, ndim, ngas, ndark, nstar; in the "standard" XDR
files an int32 pad to 32 bytes), then rows of float32: ngas gas rows (mass, x, y, z, vx, vy,
vz, rho, temp, hsmooth, metals, phi), ndark dark rows (mass, x, y, z, vx, vy, vz, eps, phi),
nstar star rows (mass, x, y, z, vx, vy, vz, metals, tform, eps, phi). Standard files are
big-endian (XDR); native ones have the writer's byte order and sometimes no pad. Neither is
marked, so the reader takes the byte order and pad whose header counts add up to the file size.

Auxiliary arrays FILE.EXT hold int32 N (all particles, gas first; some tools write ngas) and N
float32 (a scalar, FILE.smoothlength, FILE.BFieldx) or 3N (a vector, FILE.BField): ChaNGa
always packs vectors x, y, z per particle, GASOLINE writes all x, then all y, then all z unless
``bPackedVector = 1`` (``pkdOutVector``), so the .param decides. FILE.iord: N int32.

In both codes the gas column ``hsmooth`` is the gravitational softening (``p->fSoft``); the SPH
smoothing length h (kernel support 2h, as gdsph's h) is the auxiliary array FILE.smoothlength.

GASOLINE units: G = 1, length dKpcUnit kpc, mass dMsolUnit Msun, so time sqrt(L^3 / (G M)),
velocity sqrt(G M / L), density M / L^3 and B sqrt(4 pi rho_u) v_u gauss = sqrt(4 pi P_u): the
same code unit of B as gdsph's (physics.md 11.3). ``temp`` is a temperature (K),
u = k T / ((gamma - 1) mu m_H) with gamma = dConstGamma and mu = dMeanMolWeight.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np

from .. import units as U
from ..errors import InputError
from .atomic import atomic_path

GAS_COLUMNS = ("mass", "x", "y", "z", "vx", "vy", "vz", "rho", "temp", "hsmooth", "metals", "phi")
DARK_COLUMNS = ("mass", "x", "y", "z", "vx", "vy", "vz", "eps", "phi")
STAR_COLUMNS = ("mass", "x", "y", "z", "vx", "vy", "vz", "metals", "tform", "eps", "phi")
KPC_CM = 1.0e3 * U.PC_CM
HEADER_BYTES = 28                  # double + 5 int32; the standard header pads it to 32
_EXPECTED = ("a tipsy binary (header: double time, int32 n, ndim, ngas, ndark, nstar[, pad]; "
             "then 12, 9, 11 float32 per gas, dark, star particle)")


@dataclass
class Tipsy:
    """A tipsy file's contents in GASOLINE units: rows (n, 12), (n, 9), (n, 11) float32."""
    time: float
    gas: np.ndarray
    dark: np.ndarray
    star: np.ndarray
    byteorder: str = ">"           # ">" big-endian (standard, XDR) or "<"
    padded: bool = True
    path: str = ""

    @property
    def n(self) -> int:
        return len(self.gas) + len(self.dark) + len(self.star)

    def gas_column(self, name: str) -> np.ndarray:
        return self.gas[:, GAS_COLUMNS.index(name)].astype(np.float64)


def _row_bytes(ngas: int, ndark: int, nstar: int) -> int:
    return 4 * (len(GAS_COLUMNS) * ngas + len(DARK_COLUMNS) * ndark + len(STAR_COLUMNS) * nstar)


def _layout(path: str, head: bytes, size: int):
    """(byte order, padded, (ngas, ndark, nstar)) whose header is consistent with the file size."""
    seen = []
    for bo in (">", "<"):
        n, ndim, ngas, ndark, nstar = (int(v) for v in np.frombuffer(head[8:28], dtype=bo + "i4"))
        if min(n, ngas, ndark, nstar) < 0 or n != ngas + ndark + nstar or ndim not in (1, 2, 3):
            continue
        body = _row_bytes(ngas, ndark, nstar)
        seen.append((bo, n, ngas, ndark, nstar, body))
        for padded in (True, False):
            if size == HEADER_BYTES + 4 * padded + body:
                return bo, padded, (ngas, ndark, nstar)
    if not seen:
        raise InputError(f"{path}: header is not a tipsy header in either byte order (n must be "
                         f"ngas + ndark + nstar, ndim 1-3); expected {_EXPECTED}")
    bo, n, ngas, ndark, nstar, body = seen[0]
    order = "big-endian" if bo == ">" else "little-endian"
    raise InputError(f"{path}: {size} bytes, but its {order} header (n = {n}: {ngas} gas, {ndark} "
                     f"dark, {nstar} star) needs {HEADER_BYTES + 4 + body} (or {HEADER_BYTES + body} "
                     f"without the pad); expected a complete tipsy binary")


def read_tipsy(path: str) -> Tipsy:
    """Read a tipsy binary (standard big-endian or native, with or without the header pad)."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise InputError(f"{path}: " + ("is a directory, expected a tipsy binary"
                                        if os.path.isdir(path) else "file not found"))
    size = os.path.getsize(path)
    if size < HEADER_BYTES:
        raise InputError(f"{path}: {size} bytes, shorter than the 28-byte tipsy header; expected {_EXPECTED}")
    with open(path, "rb") as f:
        data = f.read()
    bo, padded, (ngas, ndark, nstar) = _layout(path, data[:HEADER_BYTES], size)
    time = float(np.frombuffer(data[:8], dtype=bo + "f8")[0])
    off = HEADER_BYTES + 4 * padded
    blocks = []
    for count, cols in ((ngas, GAS_COLUMNS), (ndark, DARK_COLUMNS), (nstar, STAR_COLUMNS)):
        k = count * len(cols)
        blocks.append(np.frombuffer(data, dtype=bo + "f4", count=k, offset=off)
                      .reshape(count, len(cols)).astype(np.float32))
        off += 4 * k
    return Tipsy(time, *blocks, byteorder=bo, padded=padded, path=path)


def write_tipsy(path: str, time: float, gas: np.ndarray, dark: np.ndarray | None = None,
                star: np.ndarray | None = None, byteorder: str = ">", padded: bool = True) -> None:
    """Write a tipsy binary atomically (default: the standard, big-endian with the pad)."""
    dark = np.zeros((0, len(DARK_COLUMNS))) if dark is None else dark
    star = np.zeros((0, len(STAR_COLUMNS))) if star is None else star
    ngas, ndark, nstar = len(gas), len(dark), len(star)
    head = np.array([time], dtype=byteorder + "f8").tobytes() + np.array(
        [ngas + ndark + nstar, 3, ngas, ndark, nstar] + [0] * padded, dtype=byteorder + "i4").tobytes()
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        f.write(head)
        for a in (gas, dark, star):
            f.write(np.ascontiguousarray(a, dtype=byteorder + "f4").tobytes())


# ---------------------------------------------------------------------------
# auxiliary arrays
def aux_path(path: str, ext: str) -> str:
    return f"{path}.{ext}"


def read_aux(tipsy: Tipsy, ext: str, *, vector: bool = False, packed: bool = True,
             dtype: str = "f4") -> np.ndarray | None:
    """The gas values of FILE.EXT (None if there is no such file): (ngas,) or (ngas, 3)."""
    path = aux_path(tipsy.path, ext)
    if not os.path.isfile(path):
        return None
    ngas, k = len(tipsy.gas), 3 if vector else 1
    size = os.path.getsize(path)
    with open(path, "rb") as f:
        data = f.read()
    what = f"int32 N then {'3N' if vector else 'N'} {'float32' if dtype == 'f4' else 'int32'}"
    if size < 4:
        raise InputError(f"{path}: {size} bytes; expected an auxiliary array, {what}")
    orders = (tipsy.byteorder, "<" if tipsy.byteorder == ">" else ">")
    for bo in orders:            # ChaNGa writes XDR arrays next to native binaries
        N = int(np.frombuffer(data[:4], dtype=bo + "i4")[0])
        if N in (tipsy.n, ngas) and size == 4 + 4 * k * N:
            a = np.frombuffer(data, dtype=bo + dtype, offset=4, count=k * N)
            if vector:
                a = a.reshape(N, 3) if packed else a.reshape(3, N).T
            return a[:ngas].astype(np.float64 if dtype == "f4" else np.int64)
    N = int(np.frombuffer(data[:4], dtype=tipsy.byteorder + "i4")[0])
    raise InputError(f"{path}: N = {N} in {size} bytes; expected {tipsy.n} (all particles of "
                     f"{tipsy.path}) or {ngas} (its gas), {what}")


def write_aux(path: str, values: np.ndarray, byteorder: str = ">", dtype: str = "f4") -> None:
    """FILE.EXT: int32 N, then the values ((N,) or packed (N, 3), x y z per particle)."""
    values = np.asarray(values)
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        f.write(np.array([len(values)], dtype=byteorder + "i4").tobytes())
        f.write(np.ascontiguousarray(values, dtype=byteorder + dtype).tobytes())


def read_bfield(tipsy: Tipsy, packed: bool) -> tuple[np.ndarray | None, str]:
    """B of the gas from FILE.BField (vector) or FILE.BFieldx, y, z (scalars), and where it came
    from; (None, "") if absent."""
    b = read_aux(tipsy, "BField", vector=True, packed=packed)
    if b is not None:
        how = ("x, y, z per particle (bPackedVector = 1)" if packed
               else "all x, then all y, then all z (bPackedVector = 0, GASOLINE's default)")
        return b, f"{aux_path(tipsy.path, 'BField')} read as {how}"
    parts = [read_aux(tipsy, "BField" + c) for c in "xyz"]
    have = [c for c, p in zip("xyz", parts) if p is not None]
    if not have:
        return None, ""
    if len(have) < 3:
        missing = ", ".join(aux_path(tipsy.path, "BField" + c) for c, p in zip("xyz", parts) if p is None)
        raise InputError(f"{missing}: not found; expected all three of FILE.BFieldx, "
                         f"FILE.BFieldy, FILE.BFieldz (or FILE.BField)")
    return np.stack(parts, axis=1), f"{aux_path(tipsy.path, 'BField')}x, y, z"


# ---------------------------------------------------------------------------
# the .param file and GASOLINE's units
def read_param(path: str) -> dict[str, str]:
    """``key = value`` lines (``#`` starts a comment); values as text."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise InputError(f"{path}: " + ("is a directory, expected a GASOLINE .param file"
                                        if os.path.isdir(path) else "file not found"))
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text file; expected a GASOLINE .param file "
                         "('key = value' lines)") from None
    out = {}
    for i, line in enumerate(lines, 1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        key, eq, value = text.partition("=")
        if not eq or not key.strip():
            raise InputError(f"{path}: line {i}: {text!r}; expected 'key = value'")
        out[key.strip()] = value.strip().strip('"')
    return out


def param_float(params: dict, key: str, path: str, default: float | None = None) -> float:
    if key not in params:
        if default is None:
            raise InputError(f"{path}: no {key}; expected '{key} = <number>' ({_KEY_MEANING.get(key, key)})")
        return default
    try:
        return float(params[key])
    except ValueError:
        raise InputError(f"{path}: {key} = {params[key]!r}; expected a number "
                         f"({_KEY_MEANING.get(key, key)})") from None


_KEY_MEANING = {"dKpcUnit": "the length unit in kpc", "dMsolUnit": "the mass unit in Msun",
                "dConstGamma": "the adiabatic index", "dMeanMolWeight": "the mean molecular weight",
                "dPeriod": "the periodic box side in length units"}


@dataclass(frozen=True)
class GasolineUnits:
    """GASOLINE's code units (G = 1) in cgs, from dKpcUnit and dMsolUnit."""
    kpc: float
    msol: float

    @property
    def length_cm(self) -> float:
        return self.kpc * KPC_CM

    @property
    def mass_g(self) -> float:
        return self.msol * U.MSUN_G

    @property
    def time_s(self) -> float:
        return math.sqrt(self.length_cm ** 3 / (U.G_CGS * self.mass_g))

    @property
    def velocity_cm_s(self) -> float:
        return self.length_cm / self.time_s

    @property
    def density_g_cm3(self) -> float:
        return self.mass_g / self.length_cm ** 3

    @property
    def gauss(self) -> float:
        return math.sqrt(4.0 * math.pi * self.density_g_cm3) * self.velocity_cm_s

    def config(self) -> dict:
        """gdsph's ``units`` section for a run in these units."""
        return {"length_cm": self.length_cm, "mass_g": self.mass_g, "time_s": self.time_s}

    @classmethod
    def from_cgs(cls, length_cm: float, mass_g: float) -> "GasolineUnits":
        return cls(length_cm / KPC_CM, mass_g / U.MSUN_G)


@dataclass
class RunParams:
    """What gdsph takes from a GASOLINE/ChaNGa .param."""
    units: GasolineUnits
    gamma: float = 5.0 / 3.0
    mu: float = 1.0
    periodic: bool = False
    period: tuple = (1.0, 1.0, 1.0)
    packed_vector: bool = False
    raw: dict = field(default_factory=dict)


def run_params(path: str) -> RunParams:
    p = read_param(path)
    units = GasolineUnits(param_float(p, "dKpcUnit", path), param_float(p, "dMsolUnit", path))
    if units.kpc <= 0 or units.msol <= 0:
        raise InputError(f"{path}: dKpcUnit = {units.kpc:g}, dMsolUnit = {units.msol:g}; expected "
                         "positive units")
    if p.get("bComove", "0").strip() not in ("0", ""):
        raise InputError(f"{path}: bComove = {p['bComove']}; expected a non-comoving run "
                         "(gdsph has no cosmological integration)")
    gamma = param_float(p, "dConstGamma", path, 5.0 / 3.0)
    if gamma <= 1.0:
        raise InputError(f"{path}: dConstGamma = {gamma:g}; expected > 1")
    mu = param_float(p, "dMeanMolWeight", path, 1.0)
    side = param_float(p, "dPeriod", path, 1.0)
    period = tuple(param_float(p, k, path, side) for k in ("dxPeriod", "dyPeriod", "dzPeriod"))
    return RunParams(units=units, gamma=gamma, mu=mu,
                     periodic=p.get("bPeriodic", "0").strip() not in ("0", ""),
                     period=period, packed_vector=p.get("bPackedVector", "0").strip() not in ("0", ""),
                     raw=p)


def temperature_to_u(temp, gamma: float, mu: float, units: GasolineUnits) -> np.ndarray:
    """Specific internal energy in code units, u = k T / ((gamma - 1) mu m_H)."""
    return np.asarray(temp) * (U.K_B_CGS / ((gamma - 1.0) * mu * U.M_H_G)) / units.velocity_cm_s ** 2


def u_to_temperature(u_cgs, gamma: float, mu: float) -> np.ndarray:
    """T (K) of a specific internal energy in erg/g."""
    return np.asarray(u_cgs) * (gamma - 1.0) * mu * U.M_H_G / U.K_B_CGS


# ---------------------------------------------------------------------------
# tipsy -> gdsph IC
def default_param_path(path: str) -> str | None:
    """FILE.param, or FILE without its last suffix + .param (run.00000 -> run.param)."""
    for cand in (path + ".param", os.path.splitext(path)[0] + ".param"):
        if os.path.isfile(cand):
            return cand
    return None


def to_icdata(path: str, param_path: str, gas_only: bool = False):
    """The gas of tipsy file ``path`` as gdsph ICData, in the tipsy run's units (values as they
    are in the file, B too: its unit is gdsph's code unit of B), and gdsph's config sections
    (``units``, ``eos.gamma``) for them."""
    from ..ics.base import ICData
    rp = run_params(param_path)
    t = read_tipsy(path)
    ngas = len(t.gas)
    if ngas == 0:
        raise InputError(f"{path}: no gas particles ({len(t.dark)} dark, {len(t.star)} star); "
                         "expected gas (gdsph evolves gas only)")
    if (len(t.dark) or len(t.star)) and not gas_only:
        raise InputError(f"{path}: {len(t.dark)} dark and {len(t.star)} star particles besides "
                         f"{ngas} gas; gdsph evolves gas only: pass --gas-only to drop them")
    pos = t.gas[:, 1:4].astype(np.float64)
    h = read_aux(t, "smoothlength")
    if h is None:                   # a set-up file: hsmooth as the first guess of h
        h = t.gas_column("hsmooth")
    if not np.all(np.isfinite(h)) or np.any(h <= 0):
        raise InputError(f"{path}: smoothing lengths must be positive (from "
                         f"{aux_path(path, 'smoothlength')} or else the hsmooth column)")
    if rp.periodic:                 # GASOLINE's periodic box is centred on the origin
        box = np.asarray(rp.period, dtype=np.float64)
        pos = np.mod(pos + 0.5 * box, box)
        periodic = np.ones(3, dtype=bool)
    else:                           # isolated: a box around the particles, 2h clear of them
        margin = 2.0 * float(h.max())
        lo = pos.min(axis=0) - margin
        box = pos.max(axis=0) + margin - lo
        pos = pos - lo
        periodic = np.zeros(3, dtype=bool)
    arrays = {
        "pos": pos, "vel": t.gas[:, 4:7].astype(np.float64), "mass": t.gas_column("mass"),
        "u": temperature_to_u(t.gas_column("temp"), rp.gamma, rp.mu, rp.units), "h": h,
        "rho": t.gas_column("rho"),
    }
    iord = read_aux(t, "iord", dtype="i4")
    arrays["ids"] = iord.astype(np.int64) if iord is not None else np.arange(1, ngas + 1, dtype=np.int64)
    B, B_from = read_bfield(t, rp.packed_vector)
    if B is not None:
        arrays["B"] = B
    meta = {"source": "tipsy", "tipsy_file": os.path.abspath(path),
            "tipsy_param": os.path.abspath(param_path), "dKpcUnit": rp.units.kpc,
            "dMsolUnit": rp.units.msol, "dMeanMolWeight": rp.mu,
            "byteorder": "big-endian" if t.byteorder == ">" else "little-endian",
            "dropped_dark": len(t.dark), "dropped_star": len(t.star), "B_from": B_from}
    ic = ICData(arrays=arrays, box=box, periodic=periodic, time=t.time, meta=meta)
    return ic, {"units": rp.units.config(), "eos": {"gamma": rp.gamma}}


# ---------------------------------------------------------------------------
# gdsph snapshot -> tipsy
def write_from_snapshot(snap, out: str, mu: float = 1.0) -> list[str]:
    """Write ``out`` (standard tipsy, gas only), out.smoothlength, out.iord, out.BField (if B)
    and out.param, in GASOLINE units chosen as the snapshot's length and mass units; physical
    values are preserved. Returns the paths written."""
    su = U.UnitSystem.from_attrs(snap.units)
    gu = GasolineUnits.from_cgs(su.length_cm, su.mass_g)
    tv = su.time_s / gu.time_s                  # one gdsph time unit in GASOLINE time units
    cfg = snap.cfg or {}
    gamma = float(((cfg.get("eos") or {}).get("gamma")) or 5.0 / 3.0)
    a = snap.arrays
    n = snap.n
    pos = np.asarray(a["pos"], dtype=np.float64)
    periodic = bool(np.all(snap.periodic))
    if periodic:                                # centred on the origin, as GASOLINE's box
        pos = pos - 0.5 * snap.box
    h = np.asarray(a["h"], dtype=np.float64)
    grav = cfg.get("gravity") or {}
    eps = grav.get("epsilon") if grav.get("softening") == "fixed" else None
    zeros = np.zeros(n)
    gas = np.empty((n, len(GAS_COLUMNS)))
    gas[:, 0] = a["mass"]
    gas[:, 1:4] = pos
    gas[:, 4:7] = np.asarray(a["vel"]) / tv
    gas[:, 7] = a.get("rho", zeros)
    u = np.asarray(a["u"])
    if (cfg.get("eos") or {}).get("type", "adiabatic") != "adiabatic" and "P" in a and "rho" in a:
        # an EOS without u: u holds the compressional energy, the temperature is P/rho's
        u = np.asarray(a["P"]) / ((gamma - 1.0) * np.asarray(a["rho"]))
    u_cgs = u * (su.length_cm / su.time_s) ** 2
    gas[:, 8] = u_to_temperature(u_cgs, gamma, mu)
    gas[:, 9] = h if eps is None else float(eps)   # GASOLINE reads hsmooth as the softening
    gas[:, 10] = 0.0
    gas[:, 11] = np.asarray(a.get("phi", zeros)) / tv ** 2
    time = float(snap.time) * tv
    write_tipsy(out, time, gas)
    written = [out]
    write_aux(aux_path(out, "smoothlength"), h)
    written.append(aux_path(out, "smoothlength"))
    if "ids" in a and np.all(np.abs(a["ids"]) < 2 ** 31):
        write_aux(aux_path(out, "iord"), a["ids"], dtype="i4")
        written.append(aux_path(out, "iord"))
    if "B" in a:
        B = np.asarray(a["B"], dtype=np.float64) * (su.gauss / gu.gauss)
        write_aux(aux_path(out, "BField"), B)    # packed: x, y, z per particle
        written.append(aux_path(out, "BField"))
    lines = [f"# written by gdsph convert --to tipsy: GASOLINE units (G = 1) for {out}",
             f"dKpcUnit = {gu.kpc!r}", f"dMsolUnit = {gu.msol!r}",
             f"dConstGamma = {gamma!r}", f"dMeanMolWeight = {mu!r}",
             f"bPeriodic = {int(periodic)}",
             f"dxPeriod = {float(snap.box[0])!r}", f"dyPeriod = {float(snap.box[1])!r}",
             f"dzPeriod = {float(snap.box[2])!r}",
             "bPackedVector = 1    # FILE.BField: x, y, z per particle (as ChaNGa)",
             "bStandard = 1", f"achInFile = {os.path.basename(out)}"]
    from .atomic import atomic_write_text
    atomic_write_text(out + ".param", "\n".join(lines) + "\n")
    written.append(out + ".param")
    return written
