"""Shared helpers of the validation scripts: in-process runs timed in CPU seconds, snapshot lists.

Every run is configured with `parallel.threads=1` (the driver sets Numba's thread count from
it), so the CPU seconds reported are single-core numbers. Importing this module changes no
environment variable: tests import it inside a process whose Numba threads already run.
"""
from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
DOCS = REPO / "docs" / "validation"
PARAMS = REPO / "gdsph_cli" / "params"
DPI = 80                              # keep the committed PNGs small


@dataclass
class RunResult:
    name: str
    outdir: Path
    cpu_s: float                      # process CPU time of driver.run (1 thread)
    step_wall_s: float                # sum of the per-step wall times in log.csv
    steps: int
    n_particles: int
    snapshots: list = field(default_factory=list)


def scene_config(scene: str, overrides: list[str]):
    """Config of gdsph_cli/params/<scene>.yaml with ``a.b=value`` overrides (as ``--set``)."""
    from gdsph_cli import config
    return config.load_config(str(PARAMS / f"{scene}.yaml"), list(overrides) + ["parallel.threads=1"])


def ic_meta(cfg) -> dict:
    """The scene parameters the generator reports (interfaces, counts, ...), built without running."""
    from gdsph_cli import config
    return dict(config.ic_generator(cfg).build(config.ic_params(cfg)).meta)


def run_case(cfg, name: str, outdir: Path, reuse: bool = False) -> RunResult:
    """Run ``cfg`` in-process into ``outdir``; with ``reuse`` an existing finished run is read back."""
    from gdsph_cli import driver
    from gdsph_cli.io.log import read_log
    outdir = Path(outdir)
    done = outdir / "timing.json"
    if not (reuse and done.exists()):
        cfg.output.dir = str(outdir)
        for old in outdir.glob("snapshot_*.h5"):
            old.unlink()
        c0 = time.process_time()
        driver.run(cfg, outdir=str(outdir), quiet=True, overwrite=True)
        done.write_text(json.dumps({"cpu_s": time.process_time() - c0}))
    rows = read_log(str(outdir / "log.csv"))
    return RunResult(name=name, outdir=outdir, cpu_s=json.loads(done.read_text())["cpu_s"],
                     step_wall_s=float(sum(r["wall_s"] for r in rows)), steps=int(rows[-1]["step"]),
                     n_particles=int(rows[-1]["n_active"]),
                     snapshots=sorted(str(p) for p in outdir.glob("snapshot_*.h5")))


def check_finite(snap, path: str) -> None:
    """Raise if any snapshot array holds NaN or inf (an unphysical run)."""
    for k, a in snap.arrays.items():
        if np.issubdtype(np.asarray(a).dtype, np.floating) and not np.all(np.isfinite(a)):
            raise RuntimeError(f"{path}: non-finite values in {k}")


def write_json(path: Path, data: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=1, default=float) + "\n")
