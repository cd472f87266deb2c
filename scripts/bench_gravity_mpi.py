"""Parallel efficiency of the self-gravity pass on MPI ranks (issue 15: >= 80 % on 2 ranks at
N = 1e5), one thread per rank.

    python scripts/bench_gravity_mpi.py --nx 58              # 1 rank (the reference)
    mpiexec -n 2 python scripts/bench_gravity_mpi.py --nx 58

The Evrard sphere (nx = 58: 102,208 particles), every particle active, `--repeat` full force
evaluations after a warm-up one; prints the wall seconds of the gravity pass (tree build on the
gathered sources + walk + grad-h term, the slowest rank) and of the whole evaluation.
Efficiency = t(1 rank) / (2 t(2 ranks)): run both and divide, on an otherwise idle machine.
"""
from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from gdsph_cli import config as C                      # noqa: E402
from gdsph_cli.driver import distribute, init_particles, load_initial_conditions  # noqa: E402
from gdsph_cli.parallel.comm import get_comm           # noqa: E402
from gdsph_cli.scheme import Scheme                    # noqa: E402
from gdsph_cli.solver import Solver                    # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--nx", type=int, default=58)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--scene", default="evrard")
    a = ap.parse_args()
    comm = get_comm()
    here = os.path.dirname(os.path.abspath(__file__))
    cfg = C.load_config(os.path.join(here, "..", "gdsph_cli", "params", f"{a.scene}.yaml"),
                        [f"ic.nx={a.nx}", "parallel.threads=1"])
    sch = Scheme.from_config(cfg)
    parts = box = periodic = None
    if comm.rank == 0:
        arrays, box, periodic, t0 = load_initial_conditions(cfg)
        parts = init_particles(cfg, arrays, sch)
    box, periodic = comm.bcast((box, periodic) if comm.rank == 0 else None)
    parts = distribute(comm, parts, sch.features)
    s = Solver(cfg, parts, box, periodic, comm=comm, scheme=sch)
    s.compute_rates(0.0)                                  # compile / warm up, decompose
    s.stats.seconds.clear()
    comm.barrier()
    w0 = time.perf_counter()
    for _ in range(a.repeat):
        s.compute_rates(0.0)
    comm.barrier()
    wall = (time.perf_counter() - w0) / a.repeat
    grav = comm.allreduce_max(s.stats.seconds["gravity"] / a.repeat)
    n = comm.allreduce_sum(s.parts.n_local)
    if comm.rank == 0:
        print(f"ranks {comm.size}  N {n}  gravity pass {grav:.3f} s  whole evaluation {wall:.3f} s "
              f"(per force evaluation, slowest rank)")


if __name__ == "__main__":
    main()
