#!/usr/bin/env bash
# PHANTOM's Orszag-Tang step time on this machine, the reference of docs/bench.md (issue 14 item 7).
#
#   scripts/bench_phantom.sh [WORKDIR]        # default WORKDIR: ./phantom-bench (outside git's view)
#
# Builds PHANTOM from its public source with gfortran (Debian: apt-get install gfortran), SETUP=orstang,
# MHD and periodic, one global step (no IND_TIMESTEPS), OpenMP compiled in and OMP_NUM_THREADS=1 (and 2)
# at run time; sets up nx = 64 (64 x 74 x 24 close-packed = 113,664 particles, cubic kernel, hfact 1.2),
# runs 30 steps and prints PHANTOM's own "step" timer per dump interval as microseconds per
# particle-step. Compare with, in the same session, interleaved:
#   python scripts/bench.py --scene orszag-tang --n 64 --set ic.nz_layers=24 --threads 1 2
set -euo pipefail
WORK=${1:-phantom-bench}
mkdir -p "$WORK" && cd "$WORK"
[ -d phantom ] || git clone -q --depth 1 https://github.com/danieljprice/phantom.git phantom
mkdir -p run && cd run
../phantom/scripts/writemake.sh orstang > Makefile
[ -x phantom ] || make SYSTEM=gfortran OPENMP=yes > build.log 2>&1
[ -x phantomsetup ] || make setup SYSTEM=gfortran OPENMP=yes >> build.log 2>&1
rm -f orstang.setup orstang.in orstang_0*
# interactive set-up: nx = 64, the rest at the defaults; then the .setup file is re-read
printf '64\n\n\n\n\n\n\n\n\n\n\n\n' | ./phantomsetup orstang > setup1.log 2>&1 || true
./phantomsetup orstang > setup2.log 2>&1
N=$(grep -o "np = *[0-9]*" setup2.log | grep -o "[0-9]*$" | tail -1)
sed -i 's/^\( *nmax =\) *-1/\1          30/' orstang.in
for th in 1 2; do
  rm -f orstang_0[0-9][0-9][0-9][1-9]*
  OMP_NUM_THREADS=$th ./phantom orstang.in > "run_omp$th.log" 2>&1
  # "Since last dump : K timesteps" then "step : WALL s ..."
  awk -v n="$N" -v th="$th" '
    /Since last dump/ {k = $5}
    /step +:/ && k > 0 {w = $3; sub("s", "", w); printf "PHANTOM OMP_NUM_THREADS=%d: %d steps, %.2f s, %.2f us per particle-step (N = %d)\n", th, k, w, 1e6 * w / (k * n), n; k = 0}
  ' "run_omp$th.log"
done
