"""Benchmark: the static spring-rate sweep (8, 10, 12, 14 psi to 250 lbf, sweep mesh) on a
2-worker Dask LocalCluster (or an existing cluster) and serially; wall times and spring rates.

Each pressure is one task: ``workbench.tire.deflect.deflect_case`` on the tire record, through
``workbench.parallel``. The serial run uses the workers' thread budget (one thread each by
default), so both give the same spring rates; the parallel wall time is the slowest worker's
pressures plus the cluster's start.

    .venv/bin/python benchmarks/parallel_sweep.py                    # the full sweep (~10 min of 2 cores)
    .venv/bin/python benchmarks/parallel_sweep.py --pressures 10,12 --load 150 --coarse
    .venv/bin/python benchmarks/parallel_sweep.py --scheduler tcp://HOST:8786

``--coarse`` uses a 10 deg contact ring and 45 deg elsewhere (a smoke test of the path, not the
study's mesh).

Measured 2026-12-18 on an idle 2-core machine, the full sweep (defaults: 8, 10, 12, 14 psi to
250 lbf, sweep mesh, 40,609 DOFs, the model's own cards, one thread per worker): 2-worker
LocalCluster 149.2 s wall, serial 227.0 s, speed-up 1.52; spring rates 72.780525 / 79.849658 /
85.889273 / 91.842412 N/mm from both, relative differences below 1e-13 (cases 70-74 s on the
cluster against 53-60 s serially: the two workers share the memory bandwidth). The LDL^T of the
static footprint (fe/pressure.py: the rim closes the inflated surface) is in these times.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from workbench.parallel import executor  # noqa: E402
from workbench.tire.deflect import SWEEP_MESH, deflect_case  # noqa: E402
from workbench.tire.model import read_tire_model  # noqa: E402
from workbench.units import from_si, to_si  # noqa: E402

COARSE_MESH = {"contact_half_angle_rad": np.radians(20.0), "contact_element_angle_rad": np.radians(10.0),
               "coarse_element_angle_rad": np.radians(45.0)}


def sweep(kind: str, tire, pressures_Pa, load_N, mesh, workers: int, threads: int,
          scheduler: str | None) -> tuple[float, list]:
    """(wall time, cases) of the sweep on one executor; the cluster's start is in the time."""
    n = len(pressures_Pa)
    t0 = time.perf_counter()
    with executor(kind, workers=min(workers, n), threads_per_worker=threads, scheduler=scheduler) as ex:
        cases = ex.map(deflect_case, [tire] * n, pressures_Pa, [load_N] * n, ["load"] * n, [mesh] * n,
                       [3] * n, [False] * n, [False] * n)
    return time.perf_counter() - t0, cases


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pressures", default="8,10,12,14", help="psi, comma-separated")
    ap.add_argument("--load", type=float, default=250.0, help="maximum load, lbf")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--threads", type=int, default=1, help="numerical threads per worker (and serial)")
    ap.add_argument("--scheduler", default=None, help="tcp://HOST:PORT of an existing Dask cluster")
    ap.add_argument("--coarse", action="store_true", help="a coarse ring: a quick check of the path")
    args = ap.parse_args(argv)
    tire = read_tire_model(ROOT / "fe_models" / "hoosier_lc0")
    pressures = [to_si(float(p), "psi") for p in args.pressures.split(",")]
    mesh = COARSE_MESH if args.coarse else SWEEP_MESH
    load = to_si(args.load, "lbf")
    t_dask, dask = sweep("dask", tire, pressures, load, mesh, args.workers, args.threads, args.scheduler)
    t_serial, serial = sweep("serial", tire, pressures, load, mesh, 1, args.threads, None)
    where = args.scheduler or f"LocalCluster, {min(args.workers, len(pressures))} workers"
    ring = ", ".join(f"{k.removesuffix('_rad')} {np.degrees(v):.3g} deg" for k, v in mesh.items())
    print(f"mesh: {'coarse' if args.coarse else 'sweep'} ({ring}); {args.threads} thread(s) per worker")
    print(f"dask ({where}): {t_dask:.1f} s wall; serial: {t_serial:.1f} s wall; "
          f"speed-up {t_serial / t_dask:.2f}")
    for d, s in zip(dask, serial):
        rel = d.spring_rate_N_per_m / s.spring_rate_N_per_m - 1.0
        print(f"{from_si(d.pressure_Pa, 'psi'):5.1f} psi: spring rate dask {d.spring_rate_N_per_m / 1e3:.6f} N/mm, "
              f"serial {s.spring_rate_N_per_m / 1e3:.6f} N/mm (relative difference {rel:.1e}), "
              f"{d.n_dofs} DOFs, case time dask {d.time_s:.1f} s / serial {s.time_s:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
