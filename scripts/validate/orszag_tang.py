"""Orszag-Tang vortex (Wissing & Shen 2020 Sect. 3.4, Fig. 6; Price et al. 2018), GDSPH and TSPH.

params/orszag-tang.yaml (thin periodic box, 12 hcp layers, Wendland C4 / 200, alpha_B = 0.5);
the runs differ only in sph.formulation. Measured from log.csv: E_mag(t)/E_mag(0) (paper
Fig. 6), the mean eps_divB = h|div B|/|B| history (paper: 10^-3.5 - 10^-2.5, decreasing with
resolution; |B| is non-zero almost everywhere here so the all-particle mean of log.csv is the
paper's <eps_divB>), and the energy bookkeeping E_tot(t) - E_tot(0) = -E_clean(t) (see
advection_loop.py: cleaning is the only term that removes energy from E_tot).

Writes docs/validation/orszag_tang/: emag.png, eps.png, density_<formulation>_t<t>.png
(gdsph render, mid-plane slice at t = 0.5 and 1) and orszag_tang.json (histories, CPU seconds).

    python scripts/validate/orszag_tang.py --nx 64
    python scripts/validate/orszag_tang.py --nx 128 --max-steps 20 --time-only   # s/step at 128
"""
from __future__ import annotations

import argparse
from pathlib import Path

import _common  # noqa: F401
from _common import DOCS, run_case, scene_config, write_json
from advection_loop import bookkeeping, eps_history, log_columns, plot_history, render

import numpy as np

FORMULATIONS = ("gdsph", "tsph")
EPS_BAR = 10.0 ** -2.5           # issue: mean eps_divB at or below 10^-2.5


def run_ot(nx, t_end, formulation, rundir: Path, max_steps=None, reuse=False, extra=()) -> dict:
    o = [f"ic.nx={nx}", f"sph.formulation={formulation}", f"time.t_end={t_end}",
         "output.snapshot_dt=0.1", *extra]
    if max_steps:
        o.append(f"time.max_steps={max_steps}")
    cfg = scene_config("orszag-tang", o)
    tag = f"ot_{formulation}_nx{nx}" + (f"_steps{max_steps}" if max_steps else "")
    tag += "".join("_" + e.split(".")[-1].replace("=", "-") for e in extra)
    res = run_case(cfg, tag, rundir / tag, reuse=reuse)
    log = log_columns(res.outdir)
    emag = log["E_mag"] / log["E_mag"][0]
    return dict(formulation=formulation, nx=nx, t_end=float(log["time"][-1]), cpu_s=res.cpu_s,
                steps=res.steps, n_particles=res.n_particles, cpu_per_step=res.cpu_s / res.steps,
                t=log["time"].tolist(), E_mag_rel=emag.tolist(),
                divB_mean=log["divB_mean"].tolist(), divB_max_end=float(log["divB_max"][-1]),
                divB_mean_max=float(log["divB_mean"].max()),
                divB_mean_time_avg=float(np.mean(log["divB_mean"])),
                bookkeeping=bookkeeping(log), eps=eps_history(res.snapshots), snapshots=res.snapshots)


def snapshot_at(run, t):
    from gdsph_cli.io.snapshot import read_snapshot
    for path in run["snapshots"]:
        s = read_snapshot(path)
        if abs(s.time - t) < 1e-6:
            return path, s
    return None, None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--nx", type=int, default=64)
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("--max-steps", type=int, default=None)
    ap.add_argument("--time-only", action="store_true", help="print CPU s per step, write no docs")
    ap.add_argument("--formulations", default=",".join(FORMULATIONS))
    ap.add_argument("--rundir", type=Path, default=Path("out/validate"))
    ap.add_argument("--docs", type=Path, default=DOCS / "orszag_tang")
    ap.add_argument("--reuse", action="store_true", help="analyse finished runs in --rundir again")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="extra parameter override, e.g. mhd.induction=energy_conserving")
    a = ap.parse_args(argv)

    runs = {}
    for f in a.formulations.split(","):
        r = run_ot(a.nx, a.t_end, f, a.rundir, a.max_steps, a.reuse, a.set)
        runs[f] = r
        b = r["bookkeeping"]
        print(f"{f:5s} nx={a.nx} N={r['n_particles']} steps={r['steps']} t={r['t_end']:.3g} "
              f"cpu={r['cpu_s']:.0f}s ({r['cpu_per_step']:.2f} s/step) "
              f"E_mag/E_mag0(end)={r['E_mag_rel'][-1]:.4f} <eps>max={r['divB_mean_max']:.3g} "
              f"(10^{np.log10(r['divB_mean_max']):.2f}) dE_tot={b['dE_tot']:.4e} "
              f"-E_clean={b['minus_E_clean']:.4e} W_tensile={b['W_tensile']:.4e} "
              f"mismatch={b['rel_mismatch']:.3f} (with W_tensile {b['rel_mismatch_with_tensile']:.3f})",
              flush=True)
    if a.time_only:
        return
    a.docs.mkdir(parents=True, exist_ok=True)
    label = f"nx={a.nx}"
    plot_history({f"{f.upper()} {label}": (r["t"], r["E_mag_rel"]) for f, r in runs.items()},
                 a.docs / "emag.png", y="E_mag", ylabel=r"$E_{mag}(t) / E_{mag}(0)$",
                 title="Orszag-Tang: magnetic energy (paper Fig. 6)")
    plot_history({f"{f.upper()} {label}": (r["t"], r["divB_mean"]) for f, r in runs.items()},
                 a.docs / "eps.png", y="eps", ylabel=r"mean $\epsilon_{divB}$ (log.csv)",
                 title=r"Orszag-Tang: mean $h|\nabla\cdot B|/|B|$", logy=True, hline=EPS_BAR)
    for f, r in runs.items():
        from gdsph_cli.io.snapshot import read_snapshot
        last = read_snapshot(r["snapshots"][-1]).time      # a run stopped early: its last snapshot
        for t in sorted({0.5, 1.0} | ({last} if last < 1.0 - 1e-6 else set())):
            path, s = snapshot_at(r, t)
            if path:
                render(path, "density", f"z={0.5 * s.box[2]:.6g}", a.docs / f"density_{f}_t{t:g}.png",
                       vrange=(0.05, 0.5))
    write_json(a.docs / "orszag_tang.json",
               {"scene": "orszag-tang", "nx": a.nx, "eps_bar": EPS_BAR,
                "runs": {f: {k: v for k, v in r.items() if k != "snapshots"} for f, r in runs.items()}})


if __name__ == "__main__":
    main()
