"""Footprint-sector refinement study of the rolling FE tire (issue 12): free rolling and the
cornering stiffness (central difference over SA = +/-1 deg) at three ring densities of the
contact sector (+/-15 deg at 5, 2.5 and 1.25 deg elements; 30 deg elsewhere), Hoosier LC0 at
10 psi, 150 lbf, 25 mph, mu 2.5. Prints, per density, the DOFs, the contact length in nodes,
omega_0, R_e, R_L, C_alpha, the pneumatic trail, the change of C_alpha and R_e from the next
coarser ring, and the wall time.

    .venv/bin/python benchmarks/rolling_refinement.py [--angles 5,2.5,1.25] [--json FILE]
"""

import argparse
import json
import math
import time

from workbench.records import to_plain
from workbench.tire.model import read_tire_model
from workbench.tire.roll import ROLL_MESH, roll
from workbench.units import from_si, to_si

MODEL = "fe_models/hoosier_lc0"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--angles", default="5,2.5,1.25", help="contact element angles, deg")
    ap.add_argument("--load", type=float, default=150.0, help="lbf")
    ap.add_argument("--mu", type=float, default=2.5)
    ap.add_argument("--json", help="write the rows to this file")
    args = ap.parse_args(argv)
    tire = read_tire_model(MODEL)
    rows = []
    for angle in (float(a) for a in args.angles.split(",")):
        mesh = dict(ROLL_MESH, contact_element_angle_rad=math.radians(angle))
        t0 = time.perf_counter()
        r = roll(tire, to_si(10.0, "psi"), to_si(args.load, "lbf"), args.mu, "benchmark --mu",
                 slip_angles_deg=[-1.0, 1.0], mesh_overrides=mesh)
        free = [m for m in r.maps if m.label == "free rolling"][0]
        rows.append({"contact_element_deg": angle, "n_dofs": r.n_dofs,
                     "contact_nodes_along_x": int(round(free.summary()["length_m"] / (math.radians(angle) * r.free.loaded_radius_m))) + 1,
                     "omega0_rad_s": r.free.omega_rad_s, "effective_radius_m": r.free.effective_radius_m,
                     "loaded_radius_m": r.free.loaded_radius_m,
                     "cornering_stiffness_N_per_deg": r.cornering_stiffness_N_per_deg(),
                     "pneumatic_trail_m": r.pneumatic_trail_m(), "wall_s": time.perf_counter() - t0,
                     "newton_iterations": [p.newton_iterations for p in r.cornering]})
        prev = rows[-2] if len(rows) > 1 else None
        x = rows[-1]
        change = "" if prev is None else (
            f"; C_alpha {100 * (x['cornering_stiffness_N_per_deg'] / prev['cornering_stiffness_N_per_deg'] - 1):+.2f} %, "
            f"R_e {1e3 * (x['effective_radius_m'] - prev['effective_radius_m']):+.3f} mm from {prev['contact_element_deg']:g} deg")
        print(f"{angle:g} deg: {x['n_dofs']} DOFs, ~{x['contact_nodes_along_x']} nodes along the contact, omega_0 "
              f"{x['omega0_rad_s']:.4f} rad/s, R_e {x['effective_radius_m'] * 1e3:.2f} mm "
              f"({from_si(x['effective_radius_m'], 'in'):.3f} in), R_L {x['loaded_radius_m'] * 1e3:.2f} mm, C_alpha "
              f"{x['cornering_stiffness_N_per_deg']:.1f} N/deg ({from_si(x['cornering_stiffness_N_per_deg'], 'lbf'):.1f} "
              f"lbf/deg), trail {x['pneumatic_trail_m'] * 1e3:.1f} mm, {x['wall_s']:.0f} s{change}", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(to_plain(rows), f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
