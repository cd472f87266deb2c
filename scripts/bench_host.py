"""What the host's second core gives, independent of gdsph: two Numba loops timed on 1 and 2
threads in alternating rounds (issue 14 item 7: the two-thread goal is only meaningful on a
host whose second core delivers).

    compute: a chain of sqrt per element, no memory traffic (an ideal parallel loop);
    gather:  per element, a sum over 58 doubles read from a nearby window of a large array
             (the access pattern of a pair pass with ~58 neighbours).

    python scripts/bench_host.py [--rounds 4]

Prints one line per round and the median speed-up of each loop; a host with two real cores
gives ~2.0x on `compute`.
"""
from __future__ import annotations

import argparse
import statistics
import time

import numba
import numpy as np
from numba import njit, prange


@njit(parallel=True, cache=True)
def compute(x, reps):
    out = np.empty_like(x)
    for i in prange(x.shape[0]):
        s = x[i]
        for _ in range(reps):
            s = np.sqrt(s + 1.0)
        out[i] = s
    return out


@njit(parallel=True, cache=True)
def gather(x, idx):
    n, k = idx.shape
    out = np.empty(n)
    for i in prange(n):
        s = 0.0
        for j in range(k):
            s += x[idx[i, j]]
        out[i] = s
    return out


def best_of(fn, args, n=3):
    t = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn(*args)
        t.append(time.perf_counter() - t0)
    return min(t)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=4)
    a = ap.parse_args()
    rng = np.random.default_rng(1)
    n = 1 << 20
    x = rng.random(n) + 1.0
    # each element reads 58 values within +-2000 of itself: cache-friendly, like sorted SPH
    idx = (np.arange(n)[:, None] + rng.integers(-2000, 2000, size=(n, 58))) % n
    loops = {"compute": (compute, (x[: n // 4], 200)), "gather": (gather, (x, idx))}
    for fn, args in loops.values():
        fn(*args)                                     # compile / warm
    ratios = {k: [] for k in loops}
    for r in range(a.rounds):
        line = [f"round {r + 1}:"]
        for name, (fn, args) in loops.items():
            numba.set_num_threads(1)
            t1 = best_of(fn, args)
            numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
            t2 = best_of(fn, args)
            ratios[name].append(t1 / t2)
            line.append(f"{name} {t1:.3f} s / {t2:.3f} s = {t1 / t2:.2f}x")
        print("  ".join(line), flush=True)
    print("median speed-up on 2 threads: "
          + ", ".join(f"{k} {statistics.median(v):.2f}x" for k, v in ratios.items()))


if __name__ == "__main__":
    main()
