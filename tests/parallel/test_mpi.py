"""Domain-decomposed runs reproduce the serial run (issue 3).

The same scene is run for 20 steps on 1, 2 and 3 ranks (`mpiexec -n N gdsph run`); the final
checkpoints, sorted by ParticleIDs, agree to 1e-10 relative (max |a - b| / max |a| per array).
Not bit for bit: each rank sums a particle's neighbours in its own (spatially sorted) order, so
results differ by round-off, ~1e-14 here. A checkpoint written on 2 ranks restarts on 1 and on
3 ranks and matches the uninterrupted run to the same tolerance.
"""
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
import yaml

from gdsph_cli.io.checkpoint import read_checkpoint

BIN = os.path.dirname(sys.executable)
MPIEXEC = shutil.which("mpiexec", path=BIN) or shutil.which("mpiexec")
GDSPH = os.path.join(BIN, "gdsph")
pytestmark = [pytest.mark.mpi,
              pytest.mark.skipif(MPIEXEC is None, reason="mpiexec (mpich wheel) not installed")]

SCENES = {
    "sod": {"generator": "sod", "nx": 32, "ny_left": 8, "nz_left": 8},
    "kh": {"generator": "kh", "nx": 24, "nz_layers": 6},
}
TOL = 1e-10


def _params(tmp_path, scene, steps):
    d = {"ic": SCENES[scene], "sph": {"kernel": "cubic", "neighbours": 58},
         "time": {"t_end": 10.0, "max_steps": steps}, "parallel": {"threads": 1}}
    f = tmp_path / f"{scene}.yaml"
    f.write_text(yaml.safe_dump(d))
    return f


def _run(args, ranks, timeout=300):
    cmd = ([MPIEXEC, "-n", str(ranks)] if ranks > 1 else []) + [GDSPH, *args, "--quiet"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, r.stderr
    return r


def _last_checkpoint(out):
    return read_checkpoint(str(sorted(out.glob("checkpoint_*.h5"))[-1]))


def _compare(a, b):
    ia, ib = np.argsort(a.arrays["ids"]), np.argsort(b.arrays["ids"])
    assert a.state["step"] == b.state["step"]
    assert a.state["time"] == pytest.approx(b.state["time"], rel=TOL)
    worst = {}
    for k in a.arrays:
        x, y = a.arrays[k][ia], b.arrays[k][ib]
        if x.dtype.kind != "f":
            assert np.array_equal(x, y), k
            continue
        scale = np.abs(x).max() or 1.0
        worst[k] = float(np.abs(x - y).max() / scale)
    bad = {k: v for k, v in worst.items() if v > TOL}
    assert not bad, bad
    return max(worst.values())


@pytest.mark.parametrize("scene", [pytest.param("sod", marks=pytest.mark.slow), "kh"])
def test_ranks_reproduce_serial(tmp_path, scene):
    pf = _params(tmp_path, scene, 20)
    ref = None
    for ranks in (1, 2, 3):
        out = tmp_path / f"n{ranks}"
        _run(["run", str(pf), "-o", str(out)], ranks)
        ck = _last_checkpoint(out)
        assert ck.state["step"] == 20
        if ref is None:
            ref = ck
        else:
            print(scene, ranks, "ranks: worst relative difference", _compare(ref, ck))


def test_checkpoint_from_two_ranks_restarts_on_one_and_three(tmp_path):
    straight = tmp_path / "straight"
    _run(["run", str(_params(tmp_path, "kh", 20)), "-o", str(straight)], 1)
    ref = _last_checkpoint(straight)
    half = tmp_path / "half"
    _run(["run", str(_params(tmp_path, "kh", 10)), "-o", str(half)], 2)
    ck10 = sorted(half.glob("checkpoint_*.h5"))[-1]
    assert read_checkpoint(str(ck10)).state["ranks"] == 2
    for ranks in (1, 3):
        d = tmp_path / f"restart{ranks}"
        d.mkdir()
        shutil.copy(ck10, d / ck10.name)
        _run(["restart", str(d / ck10.name), "--set", "time.max_steps=20"], ranks)
        print("restart on", ranks, "worst", _compare(ref, _last_checkpoint(d)))


def test_kill_one_rank_ends_job_and_checkpoint_restarts(tmp_path):
    """kill -9 of one rank mid-run: the job ends within 30 s with a message, and the last
    checkpoint (written atomically before the kill) restarts."""
    import signal
    import time
    d = {"ic": SCENES["sod"], "sph": {"kernel": "cubic", "neighbours": 58},
         "time": {"t_end": 1000.0}, "parallel": {"threads": 1},
         "output": {"checkpoint_dt": 0.01}}
    pf = tmp_path / "long.yaml"
    pf.write_text(yaml.safe_dump(d))
    out = tmp_path / "long"
    proc = subprocess.Popen([MPIEXEC, "-n", "2", GDSPH, "run", str(pf), "-o", str(out), "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while time.time() - t0 < 120 and len(list(out.glob("checkpoint_*.h5"))) < 2:
        time.sleep(0.2)
    assert len(list(out.glob("checkpoint_*.h5"))) >= 2, "no checkpoints appeared"
    ps = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True).stdout.split()
    kids = [int(x) for x in ps]
    # mpiexec (hydra) forks a proxy, which forks the ranks
    ranks = []
    for k in kids:
        ranks += [int(x) for x in subprocess.run(["pgrep", "-P", str(k)], capture_output=True,
                                                 text=True).stdout.split()]
    victims = ranks or kids
    assert victims
    t_kill = time.time()
    os.kill(victims[-1], signal.SIGKILL)
    try:
        rc = proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("the job did not end within 30 s of kill -9")
    took = time.time() - t_kill
    err = proc.stderr.read() + proc.stdout.read()
    print(f"job ended {took:.1f} s after kill -9, exit {rc}; stderr: {err.strip()[-300:]}")
    assert rc != 0
    assert "killed" in err.lower() or "signal 9" in err.lower(), err   # the launcher says why
    cks = sorted(out.glob("checkpoint_*.h5"))
    last = cks[-1]
    ck = read_checkpoint(str(last))                  # intact
    step = ck.state["step"]
    _run(["restart", str(last), "--set", f"time.max_steps={step + 3}"], 1)
    assert _last_checkpoint(out).state["step"] == step + 3


def test_exception_on_one_rank_ends_job_with_its_message(tmp_path):
    """An exception on rank 1 only (injected through sitecustomize, so no test hook lives in
    the code): every rank stops within seconds, stderr names the rank and the error, and the
    checkpoint written before stays readable."""
    import time
    hook = tmp_path / "hook"
    hook.mkdir()
    (hook / "sitecustomize.py").write_text(
        "import os\n"
        "if os.environ.get('PMI_RANK') == '1':\n"
        "    import gdsph_cli.solver as S\n"
        "    _orig = S.Solver.forces\n"
        "    calls = [0]\n"
        "    def forces(self, active):\n"
        "        calls[0] += 1\n"
        "        if calls[0] == 6:\n"
        "            raise MemoryError('injected failure on one rank')\n"
        "        return _orig(self, active)\n"
        "    S.Solver.forces = forces\n")
    d = {"ic": SCENES["sod"], "sph": {"kernel": "cubic", "neighbours": 58},
         "time": {"t_end": 1000.0}, "parallel": {"threads": 1},
         "output": {"checkpoint_dt": 0.001}}
    pf = tmp_path / "p.yaml"
    pf.write_text(yaml.safe_dump(d))
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONPATH=str(hook))
    t0 = time.time()
    r = subprocess.run([MPIEXEC, "-n", "2", GDSPH, "run", str(pf), "-o", str(out), "--quiet"],
                       capture_output=True, text=True, timeout=120, env=env)
    took = time.time() - t0
    assert r.returncode != 0
    assert "rank 1 of 2: MemoryError: injected failure on one rank" in r.stderr
    assert "Traceback" not in r.stderr
    assert took < 60
    cks = sorted(out.glob("checkpoint_*.h5"))
    assert cks and read_checkpoint(str(cks[-1])).state["step"] >= 1
