"""Benchmark: steady-state cornering of the Hoosier LC0 (10 psi, 150 lbf, 25 mph).

Prints the DOFs, the Newton iterations of every point, the wall time of each phase (static
footprint, friction ramp with the slip tolerance continued down, free rolling, the sweep) and the
time per Newton iteration split into assembly (kernel, contact, friction, pressure) and
factorisation + solve. Issue 12's target: the 13-point sweep (SA -12..12 step 2) at one load in
under 5 minutes on 2 cores (aim: 2 minutes).

    .venv/bin/python benchmarks/tire_cornering.py [--slip-angle -12:12:2] [--load 150] [--mu 2.5]
    .venv/bin/python benchmarks/tire_cornering.py --free        # free rolling alone

Measured (2026-12-18, ROLL_MESH: 2.5 deg over +/-15 deg, 30 deg elsewhere, 52.6 k DOFs; mu 2.5,
F_f 5e-4, inertia on; 2 cores shared with two other tire runs, load average 9-13), with
``--slip-angle=-4:4:2``: static footprint 428 s, friction ramp 123 s, free rolling 306 s
(39 Newton iterations: omega_0 -49.546 rad/s, R_e 225.57 mm = 8.88 in, R_L 219.66 mm), the four
slip points 775 s (32-49 Newton iterations each: every 2 deg step detours through a wider F_f),
0.79 s assembly and 4.24 s factorisation + solve per Newton iteration; Fy -1008 / +975 N at
+/-2 deg, -1458 / +1457 N at +/-4 deg (ply steer Fy(0) = -31 N), cornering stiffness 496 N/deg
(111 lbf/deg), trail 20 mm; total 1637 s. The 13-point target is NOT met: about 40 Newton
iterations per point (the F_f detour) at 2-5 s each.
"""

import argparse
import time

import numpy as np

from workbench.tire.model import LBF_N, PSI_PA, read_tire_model
from workbench.tire.roll import ROLL_MESH, roll, slip_values

MODEL = "fe_models/hoosier_lc0"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--slip-angle", default="-12:12:2", help="deg, start:stop:step")
    ap.add_argument("--free", action="store_true", help="free rolling alone")
    ap.add_argument("--load", type=float, default=150.0, help="lbf")
    ap.add_argument("--pressure", type=float, default=10.0, help="psi")
    ap.add_argument("--mu", type=float, default=2.5)
    args = ap.parse_args(argv)
    sa = np.zeros(0) if args.free else slip_values(args.slip_angle, "slip-angle")
    t0 = time.perf_counter()
    r = roll(read_tire_model(MODEL), args.pressure * PSI_PA, args.load * LBF_N, args.mu, "benchmark --mu",
             slip_angles_deg=sa)
    total = time.perf_counter() - t0
    f = r.free
    print(f"mesh: {ROLL_MESH}; DOFs {r.n_dofs}")
    print(f"free rolling: omega_0 {f.omega_rad_s:.4f} rad/s, R_e {f.effective_radius_m * 1e3:.2f} mm "
          f"({f.effective_radius_m / 0.0254:.3f} in), R_L {f.loaded_radius_m * 1e3:.2f} mm, torque "
          f"{f.torque_Nm:.3g} N m, {f.point.newton_iterations} Newton iterations")
    for p in r.cornering:
        print(f"  SA {p.slip_angle_deg:+6.2f} deg: Fy {p.fy_N:8.1f} N, Fx {p.fx_N:7.1f} N, Fz {p.fz_N:7.1f} N, "
              f"Mz {p.mz_Nm:7.2f} N m, stick {p.sticking_fraction:.2f}, {p.newton_iterations} Newton iterations")
    c = r.cornering_stiffness_N_per_deg()
    if c is not None:
        print(f"cornering stiffness {c:.1f} N/deg = {c / LBF_N:.1f} lbf/deg; pneumatic trail "
              f"{r.pneumatic_trail_m() * 1e3:.1f} mm")
    for k, v in r.time_split_s.items():
        print(f"  {k}: {v:.2f}")
    print(f"total {total:.1f} s" + ("" if args.free else
                                     f" ({'within' if total < 300 else 'OVER'} the 5 min target)"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
