"""Self-gravity on 2 MPI ranks against 1 (issue 15): the figure of the acceptance.

Evrard (nx = 20, block time-steps) run for 20 steps on 1 and on 2 ranks (`mpiexec -n 2`). Plotted:
the per-particle difference of the gravitational acceleration (the t = 0 snapshot's acc, all
forces) between the two runs, beside the tree's own error at t = 0 (the tree against the direct
sum, the same softened pair law), and |rho_1 - rho_2| / rho after 20 steps. PASS if the 2-rank
difference stays inside the tree's error (median and 99th percentile below the tree's).
Writes docs/validation/evrard/mpi_2ranks.png.

    python scripts/validate/gravity_mpi.py [--nx 20] [--rundir out/validate/gravity_mpi]
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

import _common  # noqa: F401
from _common import DOCS, REPO, Checks, save_figure

import numpy as np
import yaml

from gdsph_cli.gravity import tree as T              # noqa: E402
from gdsph_cli.io.checkpoint import read_checkpoint  # noqa: E402
from gdsph_cli.io.snapshot import read_snapshot      # noqa: E402


def run(f: Path, out: Path, ranks: int) -> None:
    mpi = shutil.which("mpiexec", path=os.path.dirname(sys.executable)) or "mpiexec"
    cmd = ([mpi, "-n", str(ranks)] if ranks > 1 else []) + [
        sys.executable, "-m", "gdsph_cli.cli", "run", str(f), "-o", str(out), "--overwrite", "--quiet"]
    subprocess.run(cmd, check=True, cwd=str(REPO), env=dict(os.environ, NUMBA_NUM_THREADS="1"))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--nx", type=int, default=20)
    ap.add_argument("--rundir", type=Path, default=REPO / "out" / "validate" / "gravity_mpi")
    a = ap.parse_args(argv)
    a.rundir.mkdir(parents=True, exist_ok=True)
    d = {"ic": {"generator": "evrard", "nx": a.nx}, "gravity": {"enabled": True, "G": 1.0},
         "sph": {"kernel": "cubic", "neighbours": 58},
         "time": {"block_steps": True, "max_steps": 20}, "parallel": {"threads": 1},
         "output": {"fields": "all"}}
    f = a.rundir / "evrard.yaml"
    f.write_text(yaml.safe_dump(d))
    for r in (1, 2):
        run(f, a.rundir / f"ranks{r}", r)
    s1, s2 = (read_snapshot(str(a.rundir / f"ranks{r}" / "snapshot_0000.h5")) for r in (1, 2))
    i1, i2 = np.argsort(s1.arrays["ids"]), np.argsort(s2.arrays["ids"])
    acc1, acc2 = s1.arrays["acc"][i1], s2.arrays["acc"][i2]
    da_ranks = np.linalg.norm(acc1 - acc2, axis=1) / np.linalg.norm(acc1, axis=1)
    # the tree's own error at t = 0: gravity alone, tree (theta 0.5, quadrupole) against direct
    pos = s1.arrays["pos"][i1]
    m = s1.arrays["mass"][i1]
    eps = 0.5 * s1.arrays["h"][i1]                    # snapshots hold 2h
    from gdsph_cli import kernels
    kid = kernels.KERNEL_IDS["cubic"]
    g_tree, _, _ = T.accelerations(T.build_tree(pos, m, eps), G=1.0, theta=0.5, kid=kid)
    g_dir, _ = T.direct_sum(pos, m, eps, G=1.0, kid=kid)
    da_tree = np.linalg.norm(g_tree - g_dir, axis=1) / np.linalg.norm(g_dir, axis=1)
    c1, c2 = (read_checkpoint(str(sorted((a.rundir / f"ranks{r}").glob("checkpoint_*.h5"))[-1]))
              for r in (1, 2))
    j1, j2 = np.argsort(c1.arrays["ids"]), np.argsort(c2.arrays["ids"])
    drho = np.abs(c1.arrays["rho"][j1] - c2.arrays["rho"][j2]) / c1.arrays["rho"][j1]

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
    bins = np.logspace(-17, -1, 65)
    ax[0].hist(np.maximum(da_tree, 1e-17), bins=bins, histtype="step", label="tree vs direct sum (t = 0)")
    ax[0].hist(np.maximum(da_ranks, 1e-17), bins=bins, histtype="step", label="2 ranks vs 1 (t = 0)")
    ax[0].set_xscale("log")
    ax[0].set_xlabel("|da| / |a| per particle")
    ax[0].set_ylabel("particles")
    ax[0].legend(fontsize=8)
    ax[1].hist(np.maximum(drho, 1e-17), bins=bins, histtype="step", color="C1")
    ax[1].set_xscale("log")
    ax[1].set_xlabel("|rho_1 - rho_2| / rho after 20 block steps")
    fig.suptitle(f"Evrard, N = {len(m)}: self-gravity on 2 MPI ranks against 1")
    fig.tight_layout()
    save_figure(fig, DOCS / "evrard" / "mpi_2ranks.png")
    ck = Checks()
    print(f"tree error: median {np.median(da_tree):.2e}, 99% {np.percentile(da_tree, 99):.2e}; "
          f"2 ranks vs 1: median {np.median(da_ranks):.2e}, 99% {np.percentile(da_ranks, 99):.2e}; "
          f"drho after 20 steps: median {np.median(drho):.2e}, max {drho.max():.2e}")
    ck.below("2 ranks vs 1, median |da|/|a| below the tree's", float(np.median(da_ranks)),
             float(np.median(da_tree)))
    ck.below("2 ranks vs 1, 99th percentile below the tree's", float(np.percentile(da_ranks, 99)),
             float(np.percentile(da_tree, 99)))
    return 1 if ck.failed else 0


if __name__ == "__main__":
    sys.exit(main())
