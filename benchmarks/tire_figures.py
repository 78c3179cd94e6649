"""Every figure the FE tire predicts, in one run, for before/after comparisons of the FE layer.

Runs the workbench's own commands (the code on ``PYTHONPATH`` first, so a worktree of an older
commit measures that commit) with the specimen stages' cards, as ``reproduce`` does:

* ``reproduce --stages rubber,coupon,tire_model,static_tire``: the mass, the 4-pressure
  load-deflection test, table 5.3 against the static tests (each test's own linear range and
  the fixed 50-250 lbf range), the footprint at 250 lbf;
* ``tire roll`` at 150 and 200 lbf, 10 psi, mu from the flat-track peaks: free rolling (R_e,
  R_L, axle torque), the static and free-rolling footprints, and a small sweep (SA -2..2 deg,
  S_X -0.03..0.03) for C_alpha, C_x and the pneumatic trail.

Prints one ``name=value`` line per figure (SI), the DOFs and wall times, and writes all of it
as JSON to ``--out`` (default ``tire_figures.json``). About 20-30 min on 2 cores.

    PYTHONPATH=. python benchmarks/tire_figures.py --out before.json
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from workbench.units import from_si

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "fe_models" / "hoosier_lc0"


def workbench(*argv: str) -> dict:
    """The JSON a workbench command prints (its progress bars go to stderr)."""
    done = subprocess.run([sys.executable, "-m", "workbench.cli", *argv, "--json"], cwd=ROOT,
                          capture_output=True, text=True, env=dict(os.environ))
    if done.returncode != 0:
        raise SystemExit(f"workbench {' '.join(argv)} failed: {done.stderr.strip().splitlines()[-1]}")
    return json.loads(done.stdout)


def static_figures(report: Path) -> dict:
    t0 = time.perf_counter()
    workbench("reproduce", "hoosier_lc0", "--stages", "rubber,coupon,tire_model,static_tire", "--no-cache",
              "--out", str(report), "--serial")
    wall = time.perf_counter() - t0
    stages = json.loads((report / "results.json").read_text())["stages"]
    deflect = stages["tire_model"]["deflect"]
    figures = {"mass_kg": deflect["mass_kg"], "cord_modulus_Pa": stages["coupon"]["cord_modulus_Pa"]["value"]}
    for case in deflect["cases"]:
        psi = f"{from_si(case['pressure_Pa'], 'psi'):.0f}psi"
        figures[f"spring_rate_{psi}_N_per_m"] = case["spring_rate_N_per_m"]
        for q in ("centre_pressure_Pa", "area_m2", "half_length_m", "half_width_m"):
            figures[f"footprint_{psi}_{q}"] = case["footprint"][q][-1]
    for row in stages["static_tire"].get("model_vs_static_test", ()):
        psi = f"{from_si(row['pressure_Pa'], 'psi'):.0f}psi"
        figures[f"table_5_3_{psi}_own_range_error_percent"] = row["error_percent"]
        figures[f"table_5_3_{psi}_fixed_range_error_percent"] = row["fixed_range"]["error_percent"]
    figures["static_stages_wall_s"] = wall
    return figures


def rolling_figures(load: str) -> dict:
    r = workbench("tire", "roll", str(MODEL), "--rubber-card", "hoosier_lc0/tensile", "--cord-card",
                  "hoosier_lc0/coupons", "--pressure", "10psi", "--load", load, "--mu-from",
                  "hoosier_lc0/flat_track", "--slip-angle", "-2:2:1", "--slip-ratio", "-0.03:0.03:0.01",
                  "--definition", "sae")
    free = r["free_rolling"]
    out = {"effective_radius_m": free["effective_radius_m"], "loaded_radius_m": free["loaded_radius_m"],
           "free_rolling_torque_Nm": free["torque_Nm"],
           "cornering_stiffness_N_per_deg": r["cornering_stiffness_N_per_deg"],
           "longitudinal_stiffness_N": r["longitudinal_stiffness_N"],
           "pneumatic_trail_m": r["pneumatic_trail_m"], "n_dofs": r["n_dofs"], "time_s": r["time_s"],
           "mu": r["mu"]["value"]}
    for m in r["contact_maps"]:
        if m["label"] in ("static", "free rolling"):
            key = m["label"].replace(" ", "_")
            for q in ("length_m", "width_m", "area_m2", "centre_pressure_Pa"):
                if q in m:
                    out[f"{key}_{q}"] = m[q]
    return {f"{k}_{load}": v for k, v in out.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="tire_figures.json")
    ap.add_argument("--skip-rolling", action="store_true")
    args = ap.parse_args()
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        figures = static_figures(Path(tmp) / "report")
    for load in () if args.skip_rolling else ("150lbf", "200lbf"):
        figures.update(rolling_figures(load))
    figures["wall_s"] = time.perf_counter() - t0
    Path(args.out).write_text(json.dumps(figures, indent=1))
    for k, v in figures.items():
        print(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}")


if __name__ == "__main__":
    main()
