"""Failures are loud: a NaN stops the run naming the field and the particle, after writing the
last good state; SIGTERM and a STOP file make a run checkpoint and stop cleanly."""
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from gdsph_cli import config as config_mod, driver
from gdsph_cli.errors import SimulationError
from gdsph_cli.io.checkpoint import read_checkpoint
from gdsph_cli.io.snapshot import read_snapshot
from gdsph_cli.solver import Solver

SMALL = {"ic": {"generator": "sod", "nx": 24, "ny_left": 8, "nz_left": 8},
         "sph": {"kernel": "cubic", "neighbours": 58}, "time": {"t_end": 0.2}}


def test_nan_stops_run_with_last_good_state(tmp_path, monkeypatch):
    orig = Solver.forces
    calls = {"n": 0}

    def poisoned(self, active):
        orig(self, active)
        calls["n"] += 1
        if calls["n"] == 4:                    # the 3rd step's force pass
            self.parts.udot[7] = np.nan
    monkeypatch.setattr(Solver, "forces", poisoned)
    out = tmp_path / "nan"
    cfg = config_mod.config_from_dict(dict(SMALL, output={"dir": str(out)}), "<nan>")
    with pytest.raises(SimulationError) as e:
        driver.run(cfg, outdir=str(out), quiet=True)
    msg = str(e.value)
    assert "non-finite u" in msg and "ParticleID" in msg and "\n" not in msg
    assert "last good state" in msg
    snaps = sorted(out.glob("snapshot_*.h5"))
    last = read_snapshot(str(snaps[-1]))
    assert all(np.isfinite(a).all() for a in last.arrays.values() if a.dtype.kind == "f")
    ck = read_checkpoint(str(sorted(out.glob("checkpoint_*.h5"))[-1]))
    assert ck.state["step"] == 2 and np.isfinite(ck.arrays["u"]).all()
    # the last good checkpoint restarts (and fails again only because forces are still poisoned)
    monkeypatch.setattr(Solver, "forces", orig)
    assert driver.restart(str(sorted(out.glob("checkpoint_*.h5"))[-1]),
                          ["time.max_steps=4"], quiet=True) == 0


def _start(tmp_path, extra=()):
    import yaml
    out = tmp_path / "run"
    d = dict(SMALL, time={"t_end": 100.0}, output={"dir": str(out)})
    pf = tmp_path / "p.yaml"
    pf.write_text(yaml.safe_dump(d))
    exe = os.path.join(os.path.dirname(sys.executable), "gdsph")
    proc = subprocess.Popen([exe, "run", str(pf), "--quiet", *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    log = out / "log.csv"
    t0 = time.time()
    while time.time() - t0 < 120:
        if log.exists() and len(log.read_text().splitlines()) > 3:
            break
        time.sleep(0.2)
    else:
        proc.kill()
        pytest.fail("run did not start")
    return proc, out


@pytest.mark.parametrize("how", ["SIGTERM", "STOP"])
def test_signal_or_stop_file_checkpoints_and_stops(tmp_path, how):
    proc, out = _start(tmp_path)
    if how == "SIGTERM":
        proc.send_signal(signal.SIGTERM)
    else:
        (out / "STOP").write_text("")
    rc = proc.wait(timeout=120)
    err = proc.stderr.read()
    assert rc == (143 if how == "SIGTERM" else 3), err     # stopped early: README "Using it"
    assert "Traceback" not in err
    cks = sorted(out.glob("checkpoint_*.h5"))
    ck = read_checkpoint(str(cks[-1]))
    assert 0 < ck.state["time"] < 100.0
    assert ck.state["step"] >= 3


def _monopole_run(tmp_path, monkeypatch, limit):
    """A uniform hcp lattice with B_x = B0 (1 + sin(k x) / 2): div B = B0 k cos(k x) / 2, so
    eps = h |div B| / |B| is known exactly, and nothing in the scheme can make it zero."""
    orig = driver.load_initial_conditions

    def with_monopoles(cfg, meta=None):
        arrays, box, periodic, t0 = orig(cfg, meta)
        k = 2.0 * np.pi / box[0]
        arrays["B"][:, 0] = 1.0 + 0.5 * np.sin(k * arrays["pos"][:, 0])
        return arrays, box, periodic, t0
    monkeypatch.setattr(driver, "load_initial_conditions", with_monopoles)
    out = tmp_path / f"mono{limit}"
    d = {"ic": {"generator": "uniform", "nx": 24, "box": [1.0, 1.0, 0.25], "P": 1.0,
                "B": [1.0, 0.0, 0.0], "neighbours": 58},
         "sph": {"kernel": "cubic", "neighbours": 58}, "mhd": {"enabled": True,
                                                             "divB_error_limit": limit},
         "time": {"t_end": 1.0, "max_steps": 3}, "output": {"dir": str(out)}}
    return out, config_mod.config_from_dict(d, "<monopoles>")


def _expected_eps(h):
    """sum h |div B| / sum |B| = h (k/2) <|cos|> / <1 + sin/2> = h (k/2)(2/pi) = 2 h (L = 1)."""
    return 2.0 * h


def test_runaway_divergence_stops_run_with_last_good_state(tmp_path, monkeypatch):
    # the guard's |B|-weighted eps matches the exact divergence of the field (so it reads the
    # right quantity); a limit below it stops the first step loudly, one above lets it run
    out, cfg = _monopole_run(tmp_path, monkeypatch, 0.05)
    with pytest.raises(SimulationError) as e:
        driver.run(cfg, outdir=str(out), quiet=True)
    msg = str(e.value)
    assert "runaway divergence" in msg and "mhd.divB_error_limit" in msg and "\n" not in msg
    assert "last good state at t = 0" in msg
    mean = float(msg.split("= ")[1].split(" ")[0])
    ck = read_checkpoint(str(sorted(out.glob("checkpoint_*.h5"))[-1]))
    assert ck.state["step"] == 0
    h = float(np.median(ck.arrays["h"]))
    print("|B|-weighted eps_divB", mean, "exact", _expected_eps(h))
    assert mean == pytest.approx(_expected_eps(h), rel=0.05)
    out2, cfg2 = _monopole_run(tmp_path, monkeypatch, 2.0 * mean)
    assert driver.run(cfg2, outdir=str(out2), quiet=True) == 0
