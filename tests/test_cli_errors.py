"""The gdsph command line: one-line errors on stderr, exit status 2 (input) / 1 (run) / 130 (Ctrl-C).

Most tests run the installed ``gdsph`` script in a subprocess. Tests that need the fake IC
generator start Python with a two-line bootstrap that registers it first.
"""
from __future__ import annotations

import os
import subprocess
import sys
import types
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "config"))
import _gdsph_fake_ic  # noqa: E402

from gdsph_cli import cli as cli_mod  # noqa: E402
from gdsph_cli.errors import InputError, SimulationError  # noqa: E402

GDSPH = Path(sys.executable).with_name("gdsph")
BOOT = ("import sys; sys.path.insert(0, {d!r}); import _gdsph_fake_ic; _gdsph_fake_ic.install(); "
        "from gdsph_cli.cli import main; main(sys.argv[1:])").format(d=str(Path(__file__).parent / "config"))


def gdsph(*args, cwd=None, fake=False) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-c", BOOT, *args] if fake else [str(GDSPH), *args]
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=120)


def assert_input_error(r: subprocess.CompletedProcess, prefix: str, *words, status: int = 2) -> str:
    assert r.returncode == status, (r.returncode, r.stdout, r.stderr)
    assert "Traceback" not in r.stderr, r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 1, r.stderr
    msg = lines[0]
    assert msg.startswith("gdsph: error: " + prefix), msg
    for w in words:
        assert w in msg, (w, msg)
    return msg


# --- help ----------------------------------------------------------------------

def test_every_option_documented_in_help():
    r = gdsph("--help")
    assert r.returncode == 0
    for name, cmd in cli_mod.cli.commands.items():
        assert name in r.stdout
        h = gdsph(name, "--help")
        assert h.returncode == 0, h.stderr
        for p in cmd.params:
            for opt in getattr(p, "opts", []):
                if p.param_type_name == "option":
                    assert opt in h.stdout, (name, opt)
                    assert p.help, (name, opt)
            if p.param_type_name == "argument":
                assert p.human_readable_name in h.stdout, (name, p.name)
    assert set(cli_mod.cli.commands) == {"ic", "run", "restart", "info", "list", "render", "plot",
                                         "profile", "params", "convert", "cloud"}


def test_bare_gdsph_shows_help():
    r = gdsph()
    assert r.returncode == 0 and "Commands:" in r.stdout


# --- parameter-file errors (caught by config.py before anything runs) -------------

PARAM_ERRORS = [
    ("ic: {generator: fake_tube}\nsph: {kernal: cubic}\n", "sph.kernal",
     ["unknown key", "did you mean 'sph.kernel'"]),
    ("ic: {generator: fake_tube}\nsph: {neighbours: fifty}\n", "sph.neighbours",
     ["expected an integer", "'fifty'"]),
    ("ic: {generator: fake_tube}\ntime: {courant: 1.2}\n", "time.courant", ["in (0, 1]", "1.2"]),
    ("ic: {generator: fake_tube}\neos: {type: barotropic, cs0: 2.0e4}\n", "eos.rho0", ["required"]),
    ("ic: {generator: fake_tube}\nsph: {formulation: ssph}\n", "sph.formulation", ["gdsph, tsph"]),
    ("ic: {file: nope.h5}\n", "ic.file", ["existing IC file", "nope.h5"]),
    ("ic: {generator: fake_tub}\n", "ic.generator", ["unknown IC generator", "did you mean 'fake_tube'"]),
    ("ic: {generator: fake_tube, nxx: 8}\n", "ic.nxx", ["unknown key", "did you mean 'ic.nx'"]),
    ("ic: {generator: fake_tube}\noutput: {files_per_snapshot: 0}\n", "output.files_per_snapshot",
     ["expected an integer >= 1", "got 0"]),
]


@pytest.mark.parametrize("text,key,words", PARAM_ERRORS, ids=[k for _, k, _ in PARAM_ERRORS])
def test_run_rejects_bad_parameter_file(tmp_path, text, key, words):
    (tmp_path / "p.yaml").write_text(text)
    r = gdsph("run", "p.yaml", cwd=tmp_path, fake=True)
    assert_input_error(r, f"p.yaml: {key}: ", *words)
    assert not (tmp_path / "out").exists()          # nothing ran


def test_more_files_per_snapshot_than_ranks(tmp_path):
    """Each file of a multi-file snapshot has one writing rank: 2 files on 1 rank is refused."""
    (tmp_path / "p.yaml").write_text("ic: {generator: fake_tube}\noutput: {files_per_snapshot: 2}\n")
    r = gdsph("run", "p.yaml", cwd=tmp_path, fake=True)
    assert_input_error(r, "output.files_per_snapshot: 2 files on 1 MPI rank(s)", "at most the number of ranks")
    assert not (tmp_path / "out").exists()


def test_yaml_syntax_error_line_number(tmp_path):
    (tmp_path / "p.yaml").write_text("ic:\n  generator: sod\ntime:\n  t_end: 1.0\n   courant: 0.3\n")
    r = gdsph("run", "p.yaml", cwd=tmp_path)
    # the offending mapping value is on line 5 of the file written above
    assert_input_error(r, "p.yaml: line 5, ", "YAML syntax error")


def test_set_unknown_key(tmp_path):
    (tmp_path / "p.yaml").write_text("ic: {generator: fake_tube}\n")
    r = gdsph("run", "p.yaml", "--set", "time.t_edn=2", cwd=tmp_path, fake=True)
    assert_input_error(r, "--set: time.t_edn: ", "unknown key", "did you mean 'time.t_end'")
    r = gdsph("run", "p.yaml", "--set", "time.t_end", cwd=tmp_path, fake=True)
    assert_input_error(r, "--set: ", "expected dotted.key=value")
    r = gdsph("run", "p.yaml", "--set", "time.t_end=-1", cwd=tmp_path, fake=True)
    assert_input_error(r, "--set: time.t_end: ", "> 0")


def test_missing_files(tmp_path):
    assert_input_error(gdsph("run", "nope.yaml", cwd=tmp_path), "nope.yaml: ", "not found")
    assert_input_error(gdsph("info", "nope.h5", cwd=tmp_path), "nope.h5: ", "not found")
    assert_input_error(gdsph("restart", "nope.h5", cwd=tmp_path), "nope.h5: ", "not found")


# --- usage errors: click's own, still one line and exit 2 --------------------------

@pytest.mark.parametrize("args", [["run"], ["run", "p.yaml", "--bogus"], ["rnu"], ["ic"],
                                  ["ic", "sod", "--nx", "many"], ["info"], ["list", "extra"]])
def test_usage_errors_one_line(tmp_path, args):
    r = gdsph(*args, cwd=tmp_path)
    assert_input_error(r, "")


# --- gdsph ic ------------------------------------------------------------------------

def test_ic_unknown_generator(tmp_path):
    r = gdsph("ic", "fake_tub", cwd=tmp_path, fake=True)
    assert_input_error(r, "fake_tub: ", "unknown IC generator", "did you mean 'fake_tube'")
    assert not list(tmp_path.iterdir())


def test_ic_bad_generator_parameter(tmp_path):
    r = gdsph("ic", "fake_tube", "--set", "rho_lef=2", cwd=tmp_path, fake=True)
    assert_input_error(r, "--set: ic.rho_lef: ", "did you mean 'ic.rho_left'")
    r = gdsph("ic", "fake_tube", "--set", "rho_left=dense", cwd=tmp_path, fake=True)
    assert_input_error(r, "--set: ic.rho_left: ", "expected a number")
    r = gdsph("ic", "fake_tube", "--nx", "0", cwd=tmp_path, fake=True)
    assert_input_error(r, "--nx: ic.nx: ", ">= 1")
    r = gdsph("ic", "fake_tube", "--set", "sph.kernal=cubic", cwd=tmp_path, fake=True)
    assert_input_error(r, "--set: sph.kernal: ", "did you mean 'sph.kernel'")


def test_ic_writes_default_file_name(tmp_path):
    snapshot = pytest.importorskip("gdsph_cli.io.snapshot")
    r = gdsph("ic", "fake_tube", "--nx", "3", "--set", "gamma=1.4", cwd=tmp_path, fake=True)
    assert r.returncode == 0, r.stderr
    path = tmp_path / "fake_tube.h5"
    snap = snapshot.read_snapshot(str(path))
    assert len(snap.arrays["pos"]) == 3 ** 3                  # nx^3 cells of the fake generator
    r = gdsph("ic", "fake_tube", "-o", "sub.h5", cwd=tmp_path, fake=True)
    assert r.returncode == 0 and (tmp_path / "sub.h5").exists()


def test_list_one_line_per_generator():
    r = gdsph("list", fake=True)
    assert r.returncode == 0, r.stderr
    lines = [ln for ln in r.stdout.splitlines() if ln.startswith("generator")]
    import gdsph_cli.ics as ics
    names = set(getattr(ics, "GENERATORS", {})) | {"fake_tube"}
    assert sorted(ln.split()[1] for ln in lines) == sorted(names)
    assert any("stand-in generator used by the tests" in ln for ln in lines)


# --- files written by other modules: corrupt, truncated, wrong version ---------------

def _valid_h5(path: Path) -> None:
    h5py = pytest.importorskip("h5py")
    import numpy as np
    with h5py.File(path, "w") as f:
        f.create_dataset("PartType0/Coordinates", data=np.random.default_rng(1).random((5000, 3)))


def _truncated_h5(path: Path) -> None:
    _valid_h5(path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 3])


def _garbage(path: Path) -> None:
    path.write_bytes(b"this is not an HDF5 file\n" * 40)


@pytest.mark.parametrize("make", [_truncated_h5, _garbage], ids=["truncated", "garbage"])
def test_info_on_corrupt_hdf5(tmp_path, make):
    pytest.importorskip("gdsph_cli.io.info")
    make(tmp_path / "bad.h5")
    r = gdsph("info", "bad.h5", cwd=tmp_path)
    assert_input_error(r, "bad.h5: ")


@pytest.mark.parametrize("make", [_truncated_h5, _garbage], ids=["truncated", "garbage"])
def test_run_on_corrupt_ic_file(tmp_path, make):
    pytest.importorskip("gdsph_cli.io.snapshot")
    pytest.importorskip("gdsph_cli.driver")
    make(tmp_path / "bad.h5")
    (tmp_path / "p.yaml").write_text("ic: {file: bad.h5}\ntime: {t_end: 0.01}\n")
    r = gdsph("run", "p.yaml", "-o", "out", cwd=tmp_path)
    assert_input_error(r, str(tmp_path / "bad.h5") + ": ")


@pytest.mark.parametrize("make", [_truncated_h5, _garbage], ids=["truncated", "garbage"])
def test_restart_on_corrupt_checkpoint(tmp_path, make):
    pytest.importorskip("gdsph_cli.io.checkpoint")
    pytest.importorskip("gdsph_cli.driver")
    make(tmp_path / "ck.h5")
    r = gdsph("restart", "ck.h5", cwd=tmp_path)
    assert_input_error(r, "ck.h5: ")


def test_restart_on_checkpoint_of_another_version(tmp_path):
    checkpoint = pytest.importorskip("gdsph_cli.io.checkpoint")
    pytest.importorskip("gdsph_cli.driver")
    h5py = pytest.importorskip("h5py")
    import numpy as np
    path = tmp_path / "ck.h5"
    n = 8
    arrays = {"pos": np.zeros((n, 3)), "vel": np.zeros((n, 3)), "mass": np.ones(n), "u": np.ones(n),
              "h": np.ones(n), "ids": np.arange(n, dtype=np.int64)}
    checkpoint.write_checkpoint(str(path), arrays, {"time": 0.0, "step": 0}, {})
    bumped = []
    with h5py.File(path, "r+") as f:    # whichever root attribute carries the format version
        for k, v in list(f.attrs.items()):
            if "version" in k.lower() and np.ndim(v) == 0 and not isinstance(v, (str, bytes)) \
                    and int(v) == checkpoint.FORMAT_VERSION:
                f.attrs[k] = np.int64(checkpoint.FORMAT_VERSION + 1)
                bumped.append(k)
    assert bumped, "no format-version attribute found in the checkpoint"
    r = gdsph("restart", "ck.h5", cwd=tmp_path)
    assert_input_error(r, "ck.h5: ", "version", str(checkpoint.FORMAT_VERSION + 1))


# --- in process: exit statuses and what reaches the driver ----------------------------

@pytest.fixture
def fake_driver(monkeypatch):
    import gdsph_cli
    calls = {}
    mod = types.ModuleType("gdsph_cli.driver")

    def run(cfg, *, source, outdir, quiet, overwrite=False):
        calls["run"] = dict(cfg=cfg, source=source, outdir=outdir, quiet=quiet, overwrite=overwrite)
        return calls.get("status", 0)

    def restart(path, overrides, quiet):
        calls["restart"] = dict(path=path, overrides=overrides, quiet=quiet)
        if "raise" in calls:
            raise calls["raise"]
        return 0

    mod.run, mod.restart = run, restart
    monkeypatch.setitem(sys.modules, "gdsph_cli.driver", mod)
    monkeypatch.setattr(gdsph_cli, "driver", mod, raising=False)
    import gdsph_cli.ics as ics
    reg = _gdsph_fake_ic.registry_with_fake()
    monkeypatch.setattr(ics, "GENERATORS", reg, raising=False)
    monkeypatch.setattr(ics, "get_generator", _gdsph_fake_ic.getter(reg), raising=False)
    return calls


def status_of(argv) -> int:
    with pytest.raises(SystemExit) as ei:
        cli_mod.main(argv)
    return ei.value.code


def test_run_passes_config_outdir_and_overrides(tmp_path, monkeypatch, fake_driver):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "p.yaml").write_text("ic: {generator: fake_tube}\noutput: {dir: from_file}\n")
    assert status_of(["run", "p.yaml", "--set", "time.t_end=2", "--set", "sph.kernel=cubic", "-q"]) == 0
    call = fake_driver["run"]
    assert call["source"] == "p.yaml" and call["outdir"] is None and call["quiet"] is True
    assert call["cfg"].time.t_end == 2.0 and call["cfg"].sph.kernel == "cubic"
    assert call["cfg"].output.dir == "from_file"
    assert status_of(["run", "p.yaml", "-o", "elsewhere"]) == 0
    assert fake_driver["run"]["outdir"] == "elsewhere" and fake_driver["run"]["cfg"].output.dir == "elsewhere"
    assert fake_driver["run"]["quiet"] is False


def test_run_exit_status_is_the_drivers(tmp_path, monkeypatch, fake_driver):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "p.yaml").write_text("ic: {generator: fake_tube}\n")
    fake_driver["status"] = 3
    assert status_of(["run", "p.yaml"]) == 3


def test_restart_passes_overrides(tmp_path, monkeypatch, fake_driver):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "ck.h5").write_bytes(b"")
    assert status_of(["restart", "ck.h5", "--set", "time.t_end=4", "--quiet"]) == 0
    assert fake_driver["restart"] == {"path": "ck.h5", "overrides": ["time.t_end=4"], "quiet": True}


@pytest.mark.parametrize("exc,status", [(SimulationError("step 12: NaN in u of particle 7"), 1),
                                        (InputError("ck.h5: checkpoint format version 9"), 2),
                                        (KeyboardInterrupt(), 130)])
def test_exit_statuses(tmp_path, monkeypatch, capsys, fake_driver, exc, status):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "ck.h5").write_bytes(b"")
    fake_driver["raise"] = exc
    assert status_of(["restart", "ck.h5"]) == status
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln]   # click ends a ^C line first
    assert len(err) == 1
    if status != 130:
        assert err[0] == f"gdsph: error: {exc}"


def test_main_is_fast_without_physics_modules():
    # `gdsph --help` must not import numba or the solver (lazy imports in the commands)
    code = ("import sys; from gdsph_cli.cli import main\n"
            "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "bad = [m for m in ('numba', 'gdsph_cli.driver', 'gdsph_cli.config', 'h5py') if m in sys.modules]\n"
            "print('IMPORTED', bad)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                       env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1"})
    assert "IMPORTED []" in r.stdout, r.stdout + r.stderr


def test_used_params_reproduces_the_run_config(tmp_path):
    """A real (two-step) run: used_params.yaml and the checkpoint's config load back to the same Config."""
    pytest.importorskip("gdsph_cli.driver")
    checkpoint = pytest.importorskip("gdsph_cli.io.checkpoint")
    from gdsph_cli import config as C
    (tmp_path / "u.yaml").write_text("ic: {generator: uniform, nx: 4}\nsph: {neighbours: 32, kernel: cubic}\n"
                                     "time: {t_end: 0.01, max_steps: 2}\noutput: {dir: out}\n")
    import gdsph_cli.ics as ics
    if "uniform" not in getattr(ics, "GENERATORS", {}):
        pytest.skip("uniform generator not available")
    r = gdsph("run", "u.yaml", "-q", "--set", "eos.gamma=1.4", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    want = C.load_config(str(tmp_path / "u.yaml"), ["eos.gamma=1.4"])
    used = C.load_config(str(tmp_path / "out" / "used_params.yaml"))
    assert used == want
    cks = sorted((tmp_path / "out").glob("checkpoint_*.h5"))
    if cks:
        ck = checkpoint.read_checkpoint(str(cks[-1]))
        assert C.config_from_dict(ck.cfg, str(cks[-1]), check_files=False) == want


def test_restart_refuses_to_move_the_output(tmp_path):
    """A restart continues (and truncates log.csv) in the checkpoint's directory, so an
    output.dir override would be silently ignored: it is refused instead."""
    (tmp_path / "ck.h5").write_bytes(b"")
    r = gdsph("restart", "ck.h5", "--set", "output.dir=elsewhere", cwd=tmp_path)
    assert_input_error(r, "--set output.dir=elsewhere: ", "checkpoint's directory")
