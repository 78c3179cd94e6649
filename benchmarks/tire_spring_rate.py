"""Benchmark: the virtual spring-rate sweep of the Hoosier LC0 (8, 10, 12, 14 psi to 250 lbf).

Prints the 3D mesh size, DOFs, Newton iterations per load step, time per pressure and in all,
the spring rates with R^2 and the contact centre pressure. Target: the 4-pressure sweep in
under 10 minutes on 2 cores (pressures in 2 parallel processes).

    .venv/bin/python benchmarks/tire_spring_rate.py [--pressures 8,10,12,14] [--mode load] [--engine sfepy]

Measured (2026-12-13, 2 cores shared with other helpers' jobs, load average 5-6): 40.6 k DOFs
(27 ring positions), 7-12 Newton iterations per 50 lbf load step; 409 / 449 / 485 / 517 lbf/in
at 8 / 10 / 12 / 14 psi over 50-250 lbf, R^2 0.993-0.994 (12 and 14 psi refitted with the
250 lbf point, which that run's range margin dropped: 455 / 490 lbf/in without it); centre pressure 0.9 x the inflation pressure at
250 lbf; sweep 2058 s: the 10 min target is NOT met on the shared machine.
Measured again (2026-12-13, end of session, machine otherwise idle): 416 / 456 / 490 / 524 lbf/in,
R^2 0.992-0.994, 3-8 Newton iterations per step, total sweep 476.7 s: within the 10 min target.
Measured (2026-12-13, session 2, compiled FE kernel, bordered contact tangent without re-sort,
machine otherwise idle): the same 416 / 456 / 490 / 524 lbf/in and R^2 0.992-0.994; 112-140 s per
pressure, total sweep 257.5 s.
"""

import argparse
import sys
import time

import numpy as np

from workbench.commands import add_sweep_flags, sweep_options
from workbench.tire.deflect import SWEEP_MESH, deflect
from workbench.tire.model import LBF_N, PSI_PA, read_tire_model

MODEL = "fe_models/hoosier_lc0"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pressures", default="8,10,12,14", help="psi")
    ap.add_argument("--load", type=float, default=250.0, help="lbf")
    ap.add_argument("--mode", default="load", choices=("load", "displacement"))
    add_sweep_flags(ap)
    ap.add_argument("--engine", default="kernel", choices=("kernel", "sfepy"))
    args = ap.parse_args(argv)
    pressures = [float(p) * PSI_PA for p in args.pressures.split(",")]
    t0 = time.perf_counter()
    result = deflect(read_tire_model(MODEL), pressures, args.load * LBF_N, mode=args.mode,
                     mesh_overrides=SWEEP_MESH, sweep=sweep_options(args), engine=args.engine)
    total = time.perf_counter() - t0
    print(f"sweep mesh: {SWEEP_MESH}; engine {result.engine}")
    for c in result.cases:
        k_lbf_in = c.spring_rate_N_per_m * 0.0254 / LBF_N
        print(f"{c.pressure_Pa / PSI_PA:5.1f} psi: DOFs {c.n_dofs}, nodes {(c.n_dofs) // 3} approx, "
              f"time {c.time_s:6.1f} s, Newton iterations per step {list(c.iterations_per_step)}")
        print(f"           spring rate {c.spring_rate_N_per_m / 1e3:7.2f} N/mm = {k_lbf_in:6.1f} lbf/in, "
              f"R^2 {c.r2:.5f} over {c.linear_range_N[0]:.0f}-{c.linear_range_N[1]:.0f} N; "
              f"centre pressure {np.nanmean(c.centre_pressure_Pa[1:]) / PSI_PA:.2f} psi "
              f"(at max load {c.centre_pressure_Pa[-1] / PSI_PA:.2f} psi); footprint "
              f"{c.footprint_area_m2[-1] * 1e4:.1f} cm^2; sidewall max-principal strain "
              f"{c.sidewall_max_principal_strain:.3f}")
    print(f"mass {result.mass_kg:.3f} kg; total sweep time {total:.1f} s "
          f"({'within' if total < 600 else 'OVER'} the 10 min target)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
