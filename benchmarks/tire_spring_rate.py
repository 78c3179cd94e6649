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

*Why the FE curve stiffens over 50-250 lbf* (measured 2026-12-13 with this script's deflect call
at 10 psi, load control, and the variants the first column names; slopes of the 50-100 /
100-150 / 150-200 / 200-250 lbf intervals in N/mm, deflection at 250 lbf; the figures predate
the 2026-12-18 section fixes, heel and root cover: ``workbench tire crown-study`` measures the
mechanism on the current profile, README.md):

| run | DOFs | slopes | d(250 lbf) |
|---|---|---|---|
| SWEEP_MESH (5 deg ring, 10 tread columns) | 40.6 k | 63.7, 77.3, 88.8, 98.6 | 16.54 mm |
| same, 25 lbf load steps | 40.6 k | the same deflections to 0.1 um | 16.54 mm |
| ring 2.5 deg over the contact sector | 63.2 k | 63.9, 76.2, 87.5, 95.7 | 16.77 mm |
| 20 tread columns | 57.3 k | 63.7, 77.3, 88.2, 99.5 | 16.56 mm |
| penalty 1e10 Pa/m (5x) | 40.6 k | 63.7, 77.5, 88.6, 98.8 | 16.50 mm |
| SWEEP_MESH on to 400 lbf | 40.6 k | 250-300 / -350 / -400: 97.2, 108.2, 101.3 | |
| flatter crown (shoulder 16 mm, not 7.5) | 40.6 k | 94.3, 111.8, 135.5, 146.2 | 11.40 mm |
| the same on to 400 lbf | 40.6 k | 250-300 / -350 / -400: 140.7, 154.3, 142.5 | |

Neither the footprint discretisation (ring or tread columns), the contact penalty and smoothing
(its 35-80 um penetration shifts the curve, not its slope) nor the load steps change the slopes
by more than 3 %: the stiffening is the model's, not a discretisation or contact artefact. The load
is carried by the air through the footprint (centre pressure 0.9 x the inflation pressure; the
inflation pressure x the footprint's nodal area is 1.02-1.04 x the load at 250 lbf), so the
curve's shape is the footprint's growth. The generated profile's tread is rounded (the inflated
tread surface drops 11.5 mm from the centre to the tread edge at 69 mm: a transverse radius of
about 207 mm, near the 230 mm rolling radius), so the footprint widens with the load (half width
38, 45, 52, 59, 67 mm at 50 ... 250 lbf, column by column) while it lengthens; the curve stiffens
as long as it widens and is straight (102 N/mm over 250-400 lbf) from 250 lbf on, where the
footprint spans the tread (half width 66-68 mm, the last tread node at 68.8 mm). With a flatter
crown (a thicker shoulder: the unloaded tread surface drops 4.4 mm at 68 mm instead of 11 mm; a
test of the mechanism, not a model: 4.1 kg) the footprint spans its tread (half width 73.5 mm)
from 200 lbf, and the curve is straight from there (the automatic test finds its linear region,
144 N/mm, R^2 0.9997, over 150-400 lbf). The transition region of figure 5.5 so lasts as long as
the footprint widens over the rounded crown: here over the study's whole 50-250 lbf range, so
the automatic linear-region test finds no straight range (``regression = "fixed"``; to 400 lbf it
still finds none in the six-point ranges). A slick's nearly flat tread would reach its full width
at a small load and end its transition early. Not a bug: the crown shape is the generated
profile's estimate (the study gives the section only as a figure); a measured cross-section
(``[profile]`` csv or photo in tire.toml) is the input to change, not the code.
"""

import argparse
import sys
import time

import numpy as np

from workbench.commands import add_sweep_flags, sweep_options
from workbench.tire.deflect import SWEEP_MESH, deflect
from workbench.tire.model import read_tire_model
from workbench.units import from_si, to_si

MODEL = "fe_models/hoosier_lc0"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pressures", default="8,10,12,14", help="psi")
    ap.add_argument("--load", type=float, default=250.0, help="lbf")
    ap.add_argument("--mode", default="load", choices=("load", "displacement"))
    add_sweep_flags(ap)
    ap.add_argument("--engine", default="kernel", choices=("kernel", "sfepy"))
    args = ap.parse_args(argv)
    pressures = [to_si(float(p), "psi") for p in args.pressures.split(",")]
    t0 = time.perf_counter()
    result = deflect(read_tire_model(MODEL), pressures, to_si(args.load, "lbf"), mode=args.mode,
                     mesh_overrides=SWEEP_MESH, sweep=sweep_options(args), engine=args.engine)
    total = time.perf_counter() - t0
    print(f"sweep mesh: {SWEEP_MESH}; engine {result.engine}")
    for c in result.cases:
        k_lbf_in = from_si(c.spring_rate_N_per_m, "lbf/in")
        print(f"{from_si(c.pressure_Pa, 'psi'):5.1f} psi: DOFs {c.n_dofs}, nodes {(c.n_dofs) // 3} approx, "
              f"time {c.time_s:6.1f} s, Newton iterations per step {list(c.iterations_per_step)}")
        print(f"           spring rate {c.spring_rate_N_per_m / 1e3:7.2f} N/mm = {k_lbf_in:6.1f} lbf/in, "
              f"R^2 {c.r2:.5f} over {c.linear_range_N[0]:.0f}-{c.linear_range_N[1]:.0f} N; "
              f"centre pressure {from_si(np.nanmean(c.centre_pressure_Pa[1:]), 'psi'):.2f} psi "
              f"(at max load {from_si(c.centre_pressure_Pa[-1], 'psi'):.2f} psi); footprint "
              f"{c.footprint_area_m2[-1] * 1e4:.1f} cm^2; sidewall max-principal strain "
              f"{c.sidewall_max_principal_strain:.3f}")
    print(f"mass {result.mass_kg:.3f} kg; total sweep time {total:.1f} s "
          f"({'within' if total < 600 else 'OVER'} the 10 min target)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
