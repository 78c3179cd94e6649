"""The whole inverse fit (eqs. 4.30-4.31) on lab_data/hoosier_lc0/coupons (SYNTHETIC) at the
models' default mesh: estimate, standard error, virtual tests run, wall time and the time split
of the virtual tests. Target: < 5 min.

Measured (2026-12-13, session 2, 2 cores otherwise idle): 3476.1 +/- 2.2 MPa, 10 virtual tests,
29.0 s (8,242 DOFs each; at the optimum TC0D 64 Newton iterations, 3.4 s; TC90D 21, 2.0 s).

    .venv/bin/python benchmarks/coupon_inverse.py
"""

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from workbench.coupon.inverse import fit_cord_modulus, read_curves, read_models  # noqa: E402


def main() -> None:
    models = read_models(ROOT / "fe_models" / "coupons")
    curves = read_curves(ROOT / "lab_data" / "hoosier_lc0" / "coupons")
    t0 = time.perf_counter()
    fit = fit_cord_modulus(models, curves)
    wall = time.perf_counter() - t0
    sims = list(fit.fitted.values())
    print(f"cord modulus {fit.cord_modulus_Pa / 1e6:.1f} +/- {fit.cord_modulus_stderr_Pa / 1e6:.1f}"
          f" MPa (truth of the synthetic data 3415 MPa), objective {fit.objective_N2:.4g} N^2")
    print(f"{fit.n_simulations} virtual tests, wall {wall:.1f} s")
    for s in sims:
        v = s.solver
        print(f"  {s.coupon} at the optimum: {v['n_dofs']} DOFs, {v['newton_iterations']} Newton "
              f"iterations, assembly {v['assembly_s_per_iteration']:.3f} s/it, solve "
              f"{v['solve_s_per_iteration']:.3f} s/it, {s.wall_s:.1f} s")


if __name__ == "__main__":
    main()
