"""One coupon virtual test at about 20 k DOFs: DOFs, Newton iterations (and how many evaluated and
factored a fresh tangent), time per iteration split into assembly (residual + tangent) and
linear solve (pardiso), wall time. Target: < 20 s. The first run in a fresh checkout also
compiles the FE kernel (numba, cached in workbench/fe/__pycache__): it is timed separately.

Measured (2026-12-13, session 2, 2 cores otherwise idle), refine 1.45 (20,283 DOFs), the
factored tangent tried after every fresh one (coupon.virtual.NEWTON): TC90D 28 Newton
iterations (8 with a fresh tangent), 5.6 s; TC0D 78 iterations (33 fresh), 15.6-15.9 s. With
the tangent kept only within 100 rtol: TC0D 44 fresh, 15.4-18.7 s (the machine's speed varies
by about 20 %). Before the compiled kernel (SfePy's terms, 0.59 s per tangent): TC90D 22.0 s,
TC0D 41.6 s.

    .venv/bin/python benchmarks/coupon_virtual_test.py [REFINE]
"""

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from workbench.coupon.model import read_coupon  # noqa: E402
from workbench.coupon.virtual import simulate  # noqa: E402


def main(refine: float = 1.45) -> None:
    t0 = time.perf_counter()
    warm = read_coupon(ROOT / "fe_models" / "coupons" / "tc90d.toml")
    simulate(warm.with_changes(n_steps=1, max_displacement_m=1e-3))
    print(f"kernel load or compile and a one-step warm-up: {time.perf_counter() - t0:.1f} s")
    for name in ("tc90d", "tc0d"):
        model = read_coupon(ROOT / "fe_models" / "coupons" / f"{name}.toml").refined(refine)
        t0 = time.perf_counter()
        result = simulate(model)
        wall = time.perf_counter() - t0
        s = result.solver
        print(f"{result.coupon}: {s['n_dofs']} DOFs, {model.n_steps} load steps, "
              f"{s['newton_iterations']} Newton iterations ({s['tangents']} with a fresh tangent, "
              f"{s['cutbacks']} cut-backs), "
              f"assembly {s['assembly_s_per_iteration']:.3f} s/it, "
              f"linear solve {s['solve_s_per_iteration']:.3f} s/it, wall {wall:.1f} s, "
              f"load at {result.displacement_m[-1] * 1e3:.1f} mm: {result.force_N[-1]:.2f} N")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 1.45)
