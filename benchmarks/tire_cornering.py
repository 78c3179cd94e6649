"""Benchmark: steady-state cornering of the Hoosier LC0 (10 psi, 150 lbf, 25 mph).

Prints the DOFs, the Newton iterations of every point, the wall time of each phase (static
footprint, friction ramp with the slip tolerance continued down, free rolling, the sweep) and the
time per Newton iteration split into assembly (kernel, contact, friction, pressure, line
search), factorisation (condensation included) and back-substitution. Issue 12's target: the 13-point sweep (SA -12..12 step 2) at one load in
under 5 minutes on 2 cores (aim: 2 minutes).

    .venv/bin/python benchmarks/tire_cornering.py [--slip-angle -12:12:2] [--load 150] [--mu 2.5]
    .venv/bin/python benchmarks/tire_cornering.py --free        # free rolling alone

Measured 2026-12-18 on an idle 2-core machine (ROLL_MESH: 2.5 deg elements over +/-15 deg, 30
deg elsewhere, 52,641 DOFs; mu 2.5, F_f 5e-4, inertia on), the default 13-point sweep
SA -12..12 step 2: static footprint 64.2 s (45 Newton iterations), friction ramp with F_f
continued to 5e-3 12.7 s, free rolling 16.7 s (20 iterations: omega_0 -49.5461 rad/s, R_e
225.57 mm = 8.881 in, R_L 219.66 mm), the 12 slip points 199.5 s: 31 / 53 iterations for the
first two steps on each side (the stick region shrinks from 78 % to 3 % of the contact and the
direct step gives up, then detours through a wider F_f), 3-7 for every step beyond 4 deg; 0.23 s
assembly and 0.63 s factorisation + solve per Newton iteration; cornering stiffness 495.8 N/deg
(111.5 lbf/deg), pneumatic trail 20.2 mm; total 294.4 s, inside the 5 min target (the sweep
itself 3.3 min). Before this session's solver changes (a new pardiso analysis at every
iteration, no load predictor, every step detoured) the same mesh took 1637 s for 4 points on a
loaded machine, with about 40 iterations per point. Those timings predate the symmetric LDL^T of
the static footprint (fe/pressure.py), which cuts its time per iteration by about a third.
"""

import argparse
import time

import numpy as np

from workbench.tire.model import read_tire_model
from workbench.tire.roll import ROLL_MESH, roll, slip_values
from workbench.units import from_si, to_si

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
    r = roll(read_tire_model(MODEL), to_si(args.pressure, "psi"), to_si(args.load, "lbf"), args.mu, "benchmark --mu",
             slip_angles_deg=sa)
    total = time.perf_counter() - t0
    f = r.free
    print(f"mesh: {ROLL_MESH}; DOFs {r.n_dofs}")
    print(f"free rolling: omega_0 {f.omega_rad_s:.4f} rad/s, R_e {f.effective_radius_m * 1e3:.2f} mm "
          f"({from_si(f.effective_radius_m, 'in'):.3f} in), R_L {f.loaded_radius_m * 1e3:.2f} mm, torque "
          f"{f.torque_Nm:.3g} N m, {f.point.newton_iterations} Newton iterations")
    for p in r.cornering:
        print(f"  SA {p.slip_angle_deg:+6.2f} deg: Fy {p.fy_N:8.1f} N, Fx {p.fx_N:7.1f} N, Fz {p.fz_N:7.1f} N, "
              f"Mz {p.mz_Nm:7.2f} N m, stick {p.sticking_fraction:.2f}, {p.newton_iterations} Newton iterations")
    c = r.cornering_stiffness_N_per_deg()
    if c is not None:
        print(f"cornering stiffness {c:.1f} N/deg = {from_si(c, 'lbf'):.1f} lbf/deg; pneumatic trail "
              f"{r.pneumatic_trail_m() * 1e3:.1f} mm")
    for k, v in r.time_split_s.items():
        print(f"  {k}: {v:.2f}")
    print(f"total {total:.1f} s" + ("" if args.free else
                                     f" ({'within' if total < 300 else 'OVER'} the 5 min target)"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
