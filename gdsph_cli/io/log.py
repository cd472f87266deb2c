"""``log.csv``: one row of global diagnostics per step.

Floats are written with ``%.17g`` (repr-exact: ``float(text)`` gives the value back bit for bit).
Each row is flushed, so a killed run loses at most the row being written; a restart reopens the
file with ``append=True``, which drops such a partial last line, and calls ``truncate_after(step)``
so that rows past the restart step are not repeated.
"""
from __future__ import annotations

import os
from typing import IO

from ..errors import InputError
from .atomic import atomic_path

COLUMNS: tuple[str, ...] = (
    "time", "step", "dt", "n_active", "E_kin", "E_therm", "E_mag", "E_pot", "E_tot",
    "px", "py", "pz", "Lx", "Ly", "Lz", "divB_mean", "divB_max", "wall_s", "updates_per_s",
    "E_clean",          # energy the psi damping has removed so far (physics.md 10)
    "W_tensile",        # work done by the (non-conservative) tensile correction so far
    "E_psi",            # energy held in the cleaning field, sum m (psi/c_h)^2 / (2 rho)
    "rho_max",          # the largest density (collapse: time.rho_max_stop ends the run on it)
    "Q_lost",           # dissipative heat dropped so far by an EOS without u (physics.md 10)
)
INT_COLUMNS = frozenset({"step", "n_active"})
HEADER = ",".join(COLUMNS) + "\n"
_STEP = COLUMNS.index("step")


def format_row(row: dict) -> str:
    unknown = set(row) - set(COLUMNS)
    if unknown:
        raise ValueError(f"log.csv: unknown column(s) {sorted(unknown)}; columns are {', '.join(COLUMNS)}")
    cells = []
    for c in COLUMNS:
        v = row.get(c, 0)
        cells.append("%d" % int(v) if c in INT_COLUMNS else "%.17g" % float(v))
    return ",".join(cells) + "\n"


def read_log(path: str) -> list[dict]:
    """Rows of a log.csv as dicts of float / int (for tests and analysis)."""
    with open(path, encoding="utf-8") as fh:
        lines = fh.read().splitlines()
    cols = tuple(lines[0].split(",")) if lines else ()
    # an older gdsph's log.csv has the first columns of today's: the rest read as 0
    if not cols or len(cols) > len(COLUMNS) or cols != COLUMNS[:len(cols)]:
        raise InputError(f"{path}: not a gdsph log.csv; expected the header line {HEADER.strip()}")
    rows = []
    for line in lines[1:]:
        cells = line.split(",")
        if len(cells) != len(cols):
            continue
        r = dict.fromkeys(COLUMNS[len(cols):], 0.0)
        r.update({c: int(v) if c in INT_COLUMNS else float(v) for c, v in zip(cols, cells)})
        rows.append(r)
    return rows


class LogWriter:
    def __init__(self, path: str, append: bool = False):
        self.path = os.fspath(path)
        os.makedirs(os.path.dirname(os.path.abspath(self.path)), exist_ok=True)
        if append and os.path.exists(self.path) and os.path.getsize(self.path) > 0:
            self._check_header()
            self._drop_partial_line()
            self._fh: IO[str] = open(self.path, "a", encoding="utf-8")
        else:
            self._fh = open(self.path, "w", encoding="utf-8")
            self._fh.write(HEADER)
            self._fh.flush()

    # -- restart support ----------------------------------------------------
    def _check_header(self) -> None:
        with open(self.path, encoding="utf-8") as fh:
            first = fh.readline()
        if first == HEADER:
            return
        old = first.rstrip("\n").split(",")
        if len(old) < len(COLUMNS) and tuple(old) == COLUMNS[:len(old)]:
            self._add_columns(len(old))
            return
        raise InputError(f"{self.path}: cannot append, the header is not {HEADER.strip()!r}")

    def _add_columns(self, n_old: int) -> None:
        """A log.csv of an older gdsph, whose columns are the first n_old of today's: append
        the new columns as 0 (the quantities they count were not booked then); atomic."""
        with open(self.path, encoding="utf-8") as fh:
            lines = fh.readlines()
        pad = ",0" * (len(COLUMNS) - n_old)
        out = [HEADER] + [ln.rstrip("\n") + pad + "\n" for ln in lines[1:] if ln.endswith("\n")]
        with atomic_path(self.path) as tmp:
            with open(tmp, "w", encoding="utf-8") as fh:
                fh.writelines(out)

    def _drop_partial_line(self) -> None:
        with open(self.path, "rb+") as fh:
            data = fh.read()
            if data.endswith(b"\n"):
                return
            fh.truncate(data.rfind(b"\n") + 1)

    def truncate_after(self, step: int) -> None:
        """Drop the rows with ``step > step`` (restart from an older checkpoint); atomic rewrite."""
        self._fh.close()
        with open(self.path, encoding="utf-8") as fh:
            lines = fh.readlines()
        keep = [HEADER]
        for line in lines[1:]:
            cells = line.rstrip("\n").split(",")
            if line.endswith("\n") and len(cells) == len(COLUMNS) and int(cells[_STEP]) <= step:
                keep.append(line)
        with atomic_path(self.path) as tmp:
            with open(tmp, "w", encoding="utf-8") as fh:
                fh.writelines(keep)
        self._fh = open(self.path, "a", encoding="utf-8")

    # -- rows -----------------------------------------------------------------
    def write(self, row: dict) -> None:
        self._fh.write(format_row(row))
        self._fh.flush()

    def close(self) -> None:
        if not self._fh.closed:
            self._fh.close()

    def __enter__(self) -> "LogWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
