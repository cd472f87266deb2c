"""The magnetised cloud collapse (params/cloud.yaml, paper Sect. 4): runs and the table of issue 16.

Each case is `gdsph run params/cloud.yaml` with --set sph.formulation, ic.mu, ic.nx (mu = inf
turns MHD off: the hydro run), on one thread, as a subprocess (so that --jobs 2 runs two at once
and the CPU seconds are the child's own). Every run stops at rho_max = 1e-12 g/cm^3
(time.rho_max_stop). From each run's last snapshot and log.csv (analysis/cloud.py):

  t(rho_max = 1e-12)/t_ff, outflow above/below (largest speed, momentum), the tower's
  |B_phi|/|B_pol| and |J|, eps_divB (mean over particles at the end; disc; tower), the L_z drift
  (largest |L_z(t)/L_z(0) - 1| over the log rows; about the origin, as logged), particle updates,
  CPU seconds, wall seconds.

Checks (PASS/FAIL): t/t_ff in [1.0, 1.4] for nx >= 25; |L_z drift| <= 1 %.
Writes docs/validation/cloud/: table.md, cloud.json, and figures (paper Figs. 11-14 layout) of
the mu = 10 runs side by side and of the mu series.

    python scripts/validate/cloud.py --nx 25 --mu 10 --formulations gdsph tsph --jobs 2
    python scripts/validate/cloud.py --nx 16 --mu inf 75 20 10 5 2 --jobs 2
    python scripts/validate/cloud.py ... --reuse        # analyse finished runs again
"""
from __future__ import annotations

import argparse
import math
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import _common  # noqa: F401
from _common import DOCS, REPO, Checks, write_json

import numpy as np

from gdsph_cli.analysis import cloud as ca           # noqa: E402
from gdsph_cli.io.log import read_log                # noqa: E402
from gdsph_cli.io.snapshot import read_snapshot      # noqa: E402

OUT = DOCS / "cloud"
SCENE = REPO / "gdsph_cli" / "params" / "cloud.yaml"


TAG = ""                                # --tag: a suffix naming the --set variant


def case_name(form: str, mu: float, nx: int) -> str:
    return f"{form}_mu{'inf' if math.isinf(mu) else f'{mu:g}'}_nx{nx}{TAG}"


def command(form: str, mu: float, nx: int, outdir: Path, extra=()) -> list[str]:
    sets = [f"sph.formulation={form}", f"ic.nx={nx}", "parallel.threads=1",
            f"ic.mu={'.inf' if math.isinf(mu) else mu}"]
    if math.isinf(mu):
        sets.append("mhd.enabled=false")
    cmd = [sys.executable, "-m", "gdsph_cli.cli", "run", str(SCENE), "-o", str(outdir),
           "--overwrite", "--quiet"]
    for s in [*sets, *extra]:
        cmd += ["--set", s]
    return cmd


def finished(outdir: Path) -> bool:
    """Ran to its end: the density stop (cpu_seconds.txt) or a loud failure (failed.txt)."""
    return (outdir / "cpu_seconds.txt").exists() or (outdir / "failed.txt").exists()


def run_all(cases, rundir: Path, jobs: int, reuse: bool, extra=()):
    """Run the cases, `jobs` at a time; each writes cpu_seconds.txt (user + system of the child)."""
    todo = [c for c in cases if not (reuse and finished(rundir / case_name(*c)))]
    running = []
    while todo or running:
        while todo and len(running) < jobs:
            c = todo.pop(0)
            out = rundir / case_name(*c)
            out.mkdir(parents=True, exist_ok=True)
            env = dict(os.environ, NUMBA_NUM_THREADS="1")
            print("run", case_name(*c), flush=True)
            p = subprocess.Popen(command(*c, out, extra), env=env, cwd=str(REPO))
            running.append((p, out, time.time()))
        for item in list(running):
            p, out, t0 = item
            pid, status, ru = os.wait4(p.pid, os.WNOHANG)
            if pid == 0:
                continue
            running.remove(item)
            wall = time.time() - t0
            code = os.waitstatus_to_exitcode(status)
            if code != 0:      # a loud stop (runaway div B, NaN): its last good state is analysed
                print(f"FAIL {out.name}: exit status {code}", flush=True)
                (out / "failed.txt").write_text(f"{ru.ru_utime + ru.ru_stime:.1f} {wall:.1f} {code}\n")
                continue
            (out / "cpu_seconds.txt").write_text(f"{ru.ru_utime + ru.ru_stime:.1f} {wall:.1f}\n")
            print(f"done {out.name}: {ru.ru_utime + ru.ru_stime:.0f} CPU s, {wall:.0f} s", flush=True)
        time.sleep(2.0)


def analyse(outdir: Path) -> dict:
    snaps = sorted(outdir.glob("snapshot_*.h5"))
    first, last = read_snapshot(str(snaps[0])), read_snapshot(str(snaps[-1]))
    d = ca.diagnose(last)
    d0 = ca.diagnose(first)
    log = read_log(str(outdir / "log.csv"))
    Lz = np.array([r["Lz"] for r in log])
    done = outdir / "cpu_seconds.txt"
    status = "rho_max 1e-12"
    if done.exists():
        cpu, wall = (float(x) for x in done.read_text().split()[:2])
        stop = (last.cfg or {}).get("time", {}).get("rho_max_stop")
        if stop is not None and log[-1]["rho_max"] < stop:
            status = "t_end"               # not dense enough by the end (magnetic support)
    else:
        cpu, wall, code = (float(x) for x in (outdir / "failed.txt").read_text().split()[:3])
        status = f"stopped, exit {int(code)} (last good state)"
    cfg = last.cfg or {}
    row = {
        "case": outdir.name, "status": status, "formulation": cfg["sph"]["formulation"], "mu": cfg["ic"]["mu"],
        "kernel": cfg["sph"]["kernel"], "neighbours": cfg["sph"]["neighbours"],
        "theta": cfg["gravity"]["theta"], "block_steps": cfg["time"]["block_steps"],
        "nx": cfg["ic"]["nx"], "n": int(len(last.arrays["mass"])),
        "t_over_tff": d.t_over_tff, "rho_max_cgs": d.rho_max_cgs,
        "v_up_kms": d.outflow_up.v_max_kms, "v_down_kms": d.outflow_down.v_max_kms,
        "p_up": d.outflow_up.momentum_msun_kms, "p_down": d.outflow_down.momentum_msun_kms,
        "m_up": d.outflow_up.mass_msun, "m_down": d.outflow_down.mass_msun,
        "tower_ratio": d.tower_bphi_over_bpol_of_means, "tower_J": d.tower_J_A_m2,
        "eps_divB_mean": log[-1]["divB_mean"], "eps_divB_disc": d.eps_divB_disc,
        "eps_divB_jet": d.eps_divB_jet,
        "Lz_drift_log": float(np.max(np.abs(Lz / Lz[0] - 1.0))),
        "Lz_drift_centre": d.Lz_code / d0.Lz_code - 1.0,
        "updates": int(sum(r["n_active"] for r in log[1:])), "steps": len(log) - 1,
        "cpu_s": cpu, "wall_s": wall,
    }
    return row


def _f(x, fmt=".3g"):
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, fmt)


def table(rows) -> str:
    head = ("| run | N | end | t/t_ff at the end | v_out up / down (km/s) | p_out up / down (Msun km/s) | "
            "tower B_phi/B_pol | tower J (A/m^2) | eps_divB mean / disc / tower | L_z drift (log, max) | "
            "updates | CPU s |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    lines = []
    for r in rows:
        lines.append(
            f"| {r['case']} | {r['n']} | {r['status']} | {_f(r['t_over_tff'], '.3f')} | {_f(r['v_up_kms'], '.2f')} / "
            f"{_f(r['v_down_kms'], '.2f')} | {_f(r['p_up'])} / {_f(r['p_down'])} | "
            f"{_f(r['tower_ratio'])} | {_f(r['tower_J'])} | {_f(r['eps_divB_mean'], '.3f')} / "
            f"{_f(r['eps_divB_disc'], '.3f')} / {_f(r['eps_divB_jet'], '.3f')} | "
            f"{_f(100 * r['Lz_drift_log'], '.2f')} % | {r['updates']:.3g} | {r['cpu_s']:.0f} |")
    return head + "\n".join(lines) + "\n"


def figures(rundir: Path, cases, name: str) -> None:
    from gdsph_cli.analysis.cloud_figure import cloud_figure
    snaps, titles = [], []
    for c in cases:
        out = rundir / case_name(*c)
        s = sorted(out.glob("snapshot_*.h5"))
        if s:
            snaps.append(read_snapshot(str(s[-1])))
            form, mu, nx = c
            titles.append(f"{form.upper()} nx={nx} mu={'inf' if math.isinf(mu) else f'{mu:g}'}")
    if snaps:
        OUT.mkdir(parents=True, exist_ok=True)
        cloud_figure(snaps, str(OUT / name), titles=titles, res=200)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--nx", type=int, nargs="+", default=[25])
    ap.add_argument("--mu", type=float, nargs="+", default=[10.0])
    ap.add_argument("--formulations", nargs="+", default=["gdsph", "tsph"])
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--rundir", type=Path, default=REPO / "out" / "validate" / "cloud")
    ap.add_argument("--reuse", action="store_true", help="keep finished runs, analyse them")
    ap.add_argument("--figure", default=None, help="PNG name in docs/validation/cloud/")
    ap.add_argument("--summary", type=Path, default=None, help="also write the rows here (JSON)")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="an extra --set for every run (a speed/accuracy variant); name it with --tag")
    ap.add_argument("--tag", default="", help="suffix of the run directories, e.g. _theta0.6")
    a = ap.parse_args(argv)
    global TAG
    TAG = a.tag
    cases = [(f, mu, nx) for nx in a.nx for mu in a.mu for f in a.formulations]
    run_all(cases, a.rundir, a.jobs, a.reuse, a.sets)
    rows = [analyse(a.rundir / case_name(*c)) for c in cases if finished(a.rundir / case_name(*c))]
    text = table(rows)
    print(text)
    ck = Checks()
    for r in rows:
        if r["nx"] >= 25 and r["status"].startswith("rho_max"):
            ck(f"{r['case']} t/t_ff at rho_max 1e-12 in [1.0, 1.4]", 1.0 <= r["t_over_tff"] <= 1.4,
               f"{r['t_over_tff']:.3f}")
        ck.at_most(f"{r['case']} |L_z drift|", r["Lz_drift_log"], 0.01)
    if a.summary:
        write_json(a.summary, {"rows": rows})
    if a.figure:
        figures(a.rundir, cases, a.figure)
    return 1 if ck.failed else 0


if __name__ == "__main__":
    sys.exit(main())
