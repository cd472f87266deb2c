"""log.csv: fixed columns, repr-exact floats, one flushed row per step, restart truncation."""
from __future__ import annotations

import numpy as np
import pytest

from gdsph_cli.errors import InputError
from gdsph_cli.io.log import COLUMNS, LogWriter, read_log

EXPECTED = ("time,step,dt,n_active,E_kin,E_therm,E_mag,E_pot,E_tot,px,py,pz,Lx,Ly,Lz,"
            "divB_mean,divB_max,wall_s,updates_per_s,E_clean,W_tensile,E_psi,rho_max,Q_lost")


def _row(step, rng):
    r = {c: float(rng.normal()) * 10.0 ** rng.integers(-300, 300) for c in COLUMNS}
    r["step"], r["n_active"] = step, int(rng.integers(0, 10**6))
    return r


def test_columns_exactly_as_specified(tmp_path):
    path = tmp_path / "log.csv"
    LogWriter(str(path), append=False).close()
    assert path.read_text() == EXPECTED + "\n"
    assert ",".join(COLUMNS) == EXPECTED


def test_rows_repr_exact_and_flushed(tmp_path):
    rng = np.random.default_rng(3)
    path = tmp_path / "log.csv"
    rows = [_row(s, rng) for s in range(5)]
    rows[2]["E_mag"] = float("nan")
    w = LogWriter(str(path), append=False)
    for r in rows:
        w.write(r)
    # before close: every row is already in the file (a kill loses at most the row in flight)
    back = read_log(str(path))
    assert len(back) == 5
    for r, b in zip(rows, back):
        for c in COLUMNS:
            if c == "E_mag" and np.isnan(r[c]):
                assert np.isnan(b[c])
            else:
                assert b[c] == r[c], c                     # float(text) returns the same double
    w.close()
    first = path.read_text().splitlines()[1].split(",")
    assert first[1] == "0" and "." not in first[3]           # integer columns as integers


def test_missing_zero_and_unknown_rejected(tmp_path):
    path = tmp_path / "log.csv"
    with LogWriter(str(path), append=False) as w:
        w.write({"time": 0.5, "step": 1})
        with pytest.raises(ValueError, match="Etot"):
            w.write({"time": 0.5, "step": 2, "Etot": 1.0})
    (row,) = read_log(str(path))
    assert row["time"] == 0.5 and row["step"] == 1
    assert all(row[c] == 0 for c in COLUMNS if c not in ("time", "step"))


def test_append_drops_partial_line_and_truncates(tmp_path):
    path = tmp_path / "log.csv"
    with LogWriter(str(path), append=False) as w:
        for s in range(10):
            w.write({"time": s * 0.1, "step": s})
    with open(path, "a") as fh:
        fh.write("1.0000000000000002,10,0.1")          # a row cut off by a kill
    with LogWriter(str(path), append=True) as w:
        w.truncate_after(6)                            # restart from the checkpoint at step 6
        for s in range(7, 9):
            w.write({"time": s * 0.1, "step": s})
    steps = [r["step"] for r in read_log(str(path))]
    assert steps == [0, 1, 2, 3, 4, 5, 6, 7, 8]
    assert path.read_text().count("\n") == 10 and path.read_text().startswith(EXPECTED + "\n")


def test_append_to_partial_line_only(tmp_path):
    path = tmp_path / "log.csv"
    with LogWriter(str(path), append=False) as w:
        w.write({"step": 1})
    with open(path, "a") as fh:
        fh.write("0.2,2")
    with LogWriter(str(path), append=True) as w:
        w.write({"step": 2})
    assert [r["step"] for r in read_log(str(path))] == [1, 2]


def test_append_creates_new_and_rejects_foreign(tmp_path):
    path = tmp_path / "log.csv"
    with LogWriter(str(path), append=True) as w:
        w.write({"step": 0})
    assert path.read_text().startswith(EXPECTED + "\n")
    other = tmp_path / "other.csv"
    other.write_text("a,b\n1,2\n")
    with pytest.raises(InputError, match="header"):
        LogWriter(str(other), append=True)


def test_restart_appends_to_an_older_log_with_fewer_columns(tmp_path):
    """A log.csv written before a column was added (its columns a prefix of today's) takes the
    new columns as 0 on a restart, its rows kept bit for bit."""
    rng = np.random.default_rng(5)
    path = tmp_path / "log.csv"
    old = COLUMNS[:-1]
    rows = [_row(s, rng) for s in range(3)]
    with open(path, "w") as fh:
        fh.write(",".join(old) + "\n")
        for r in rows:
            fh.write(",".join("%d" % r[c] if c in ("step", "n_active") else "%.17g" % r[c]
                              for c in old) + "\n")
    w = LogWriter(str(path), append=True)
    w.write(rows[0] | {"step": 3})
    w.close()
    back = read_log(str(path))
    assert len(back) == 4
    for r, b in zip(rows, back):
        assert all(b[c] == r[c] for c in old)
        assert b[COLUMNS[-1]] == 0.0


def test_an_older_log_reads_with_the_new_columns_as_zero(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text(",".join(COLUMNS[:-1]) + "\n" + ",".join(["1"] * (len(COLUMNS) - 1)) + "\n")
    (row,) = read_log(str(path))
    assert row[COLUMNS[0]] == 1.0 and row[COLUMNS[-1]] == 0.0
    path.write_text("time,bogus\n1,2\n")
    with pytest.raises(InputError, match="not a gdsph log.csv"):
        read_log(str(path))
