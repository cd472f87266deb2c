"""The MHD energy budget closes (issue 13): E_tot + E_psi + E_clean - W_tensile is constant up to
the time-integration error, and the error shrinks with the Courant factor.

E_tot = E_kin + E_therm + E_mag (+ E_pot); E_psi = sum m (psi/c_h)^2 / (2 rho), the energy held in
the cleaning field; E_clean what the psi damping removed; W_tensile the work of the Borve
tensile correction (log.csv columns, physics.md 10). AV, resistivity and thermal diffusion
conserve E_tot by construction.

    python scripts/validate/energy_budget.py                     # OT nx=32 to t=0.25, loop nx=48 to t=2
    python scripts/validate/energy_budget.py --courant 0.4 0.2 0.1 --json docs/validation/energy_budget/budget.json

Prints a table of max_t |S(t) - S(0)| / E_tot(0) per scene, formulation and Courant factor, and
PASS/FAIL against the bar 3e-4 (at the scene's default Courant factor 0.4) and the requirement that
the residual shrinks as the Courant factor falls.
"""
from __future__ import annotations

import argparse
import json
import os
import tempfile
import time

import numpy as np

import gdsph_cli
from gdsph_cli import config, driver
from gdsph_cli.io.log import read_log

PARAMS = os.path.join(os.path.dirname(gdsph_cli.__file__), "params")
BAR = 3e-4
SCENES = {"orszag-tang": {"ic": {"nx": 32}, "time": {"t_end": 0.25}},
          "advection-loop": {"ic": {"nx": 48}, "time": {"t_end": 2.0}}}


def budget_residual(log: dict) -> dict:
    S = log["E_tot"] + log["E_psi"] + log["E_clean"] - log["W_tensile"]
    E0 = log["E_tot"][0]
    return {"max_residual": float(np.max(np.abs(S - S[0])) / abs(E0)),
            "end_residual": float((S[-1] - S[0]) / abs(E0)),
            "dE_tot": float((log["E_tot"][-1] - E0) / abs(E0)),
            "E_psi_end": float(log["E_psi"][-1] / abs(E0)),
            "E_clean_end": float(log["E_clean"][-1] / abs(E0)),
            "W_tensile_end": float(log["W_tensile"][-1] / abs(E0)),
            "steps": int(log["step"][-1])}


def run_one(scene: str, formulation: str, courant: float, rundir: str, threads: int) -> dict:
    d = config.read_yaml(os.path.join(PARAMS, f"{scene}.yaml"))
    for sec, kv in SCENES[scene].items():
        d.setdefault(sec, {}).update(kv)
    d["sph"]["formulation"] = formulation
    d["time"]["courant"] = courant
    out = os.path.join(rundir, f"{scene}_{formulation}_C{courant:g}")
    d["output"] = {"dir": out, "snapshot_dt": None}
    d["parallel"] = {"threads": threads}
    cfg = config.config_from_dict(d, f"<{scene}>")
    t0 = time.process_time()
    kw = {"overwrite": True} if "overwrite" in driver.run.__code__.co_varnames else {}
    driver.run(cfg, outdir=out, quiet=True, **kw)
    rows = read_log(os.path.join(out, "log.csv"))
    log = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    r = budget_residual(log)
    r.update(scene=scene, formulation=formulation, courant=courant,
             cpu_s=round(time.process_time() - t0, 1))
    return r


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", nargs="+", default=list(SCENES))
    ap.add_argument("--formulations", nargs="+", default=["gdsph", "tsph"])
    ap.add_argument("--courant", nargs="+", type=float, default=[0.4, 0.2, 0.1])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--rundir", default=os.path.join(tempfile.gettempdir(), "gdsph-energy-budget"))
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    results = []
    print("| scene | formulation | Courant | steps | max residual / E_tot(0) | dE_tot / E_tot(0) "
          "| E_psi | E_clean | W_tensile | CPU s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for scene in a.scenes:
        for form in a.formulations:
            for c in a.courant:
                r = run_one(scene, form, c, a.rundir, a.threads)
                results.append(r)
                print(f"| {scene} | {form} | {c:g} | {r['steps']} | {r['max_residual']:.2e} | "
                      f"{r['dE_tot']:+.2e} | {r['E_psi_end']:.2e} | {r['E_clean_end']:.2e} | "
                      f"{r['W_tensile_end']:+.2e} | {r['cpu_s']} |", flush=True)
    ok = True
    for scene in a.scenes:
        for form in a.formulations:
            rs = sorted((r for r in results if r["scene"] == scene and r["formulation"] == form),
                        key=lambda r: -r["courant"])
            top = rs[0]
            shrinks = all(x["max_residual"] > y["max_residual"] for x, y in zip(rs, rs[1:]))
            good = top["max_residual"] <= BAR and shrinks
            ok &= good
            print(f"{'PASS' if good else 'FAIL'} {scene} {form}: residual {top['max_residual']:.2e} "
                  f"at Courant {top['courant']:g} (bar {BAR:g}), shrinks with Courant: {shrinks} "
                  "(" + ", ".join("%.2e" % x["max_residual"] for x in rs) + ")")
    if a.json:
        os.makedirs(os.path.dirname(a.json) or ".", exist_ok=True)
        with open(a.json, "w") as fh:
            json.dump(results, fh, indent=1)
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
