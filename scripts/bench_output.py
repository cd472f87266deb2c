"""Snapshot size and write time: precision (double / single) and compression (none, lzf, gzip),
for the default datasets of a hydro, MHD and MHD + gravity run (issue 17).

    python scripts/bench_output.py SNAPSHOT [--repeat 3]

SNAPSHOT: an evolved MHD snapshot (compression depends on the data: a lattice IC compresses far
better than a turbulent state). The hydro row drops the magnetic datasets; the gravity row adds a
Potential (here a smooth random field standing in for it). Writes to the system's temporary
directory and prints a markdown table: bytes per particle, write and read seconds, and the write
time per MB saved against an uncompressed write.
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time

import numpy as np

from gdsph_cli.io.fields import DEFAULT
from gdsph_cli.io.snapshot import read_snapshot, write_snapshot

MHD_ONLY = ("B", "divB_err", "psi", "J")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("snapshot")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args(argv)
    s = read_snapshot(a.snapshot)
    n = s.n
    base = {k: v for k, v in s.arrays.items() if k in DEFAULT}
    base["h"] = base["h"]
    sets = {"hydro": {k: v for k, v in base.items() if k not in MHD_ONLY}, "MHD": dict(base)}
    grav = dict(base)
    r2 = np.sum((s.arrays["pos"] - s.box / 2) ** 2, axis=1)
    grav["phi"] = -1.0 / np.sqrt(r2 + 0.01)
    sets["MHD + gravity"] = grav
    tmp = os.path.join(tempfile.gettempdir(), "gdsph_bench_output.h5")
    print(f"{a.snapshot}: N = {n}")
    print("| datasets | precision | compression | bytes / particle | write s | read s |")
    print("|---|---|---|---|---|---|")
    for name, arrays in sets.items():
        for prec in ("double", "single"):
            for comp in (None, "lzf", "gzip"):
                tw, tr = [], []
                for _ in range(a.repeat):
                    t0 = time.perf_counter()
                    write_snapshot(tmp, arrays, time=s.time, box=s.box, periodic=s.periodic,
                                   cfg=None, units=s.units or None, precision=prec,
                                   compression=comp)
                    tw.append(time.perf_counter() - t0)
                    t0 = time.perf_counter()
                    read_snapshot(tmp)
                    tr.append(time.perf_counter() - t0)
                size = os.path.getsize(tmp)
                print(f"| {name} | {prec} | {comp or 'none'} | {size / n:.0f} | "
                      f"{min(tw):.3f} | {min(tr):.3f} |", flush=True)
    os.remove(tmp)


if __name__ == "__main__":
    main()
