"""Assembly cost of FEModel's two engines on a layered Yeoh + rebar block: our compiled kernel
(workbench.fe.kernel) against SfePy's terms (genyeoh, bulk pressure, volume; our rebar term),
residual alone and residual + tangent, best of 3 after a warm-up.

    .venv/bin/python benchmarks/fe_assembly.py [N]

Measured (2026-12-13, session 2, 2 cores otherwise idle), N = 16, 7,605 DOFs: kernel residual
0.003 s, residual + tangent 0.022 s; SfePy 0.029 s and 0.544 s.
"""

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from workbench.fe.body import Body, RebarPly  # noqa: E402
from workbench.fe.mesh import Layer, layered_box  # noqa: E402
from workbench.fe.model import FEModel  # noqa: E402
from workbench.materials.card import read_card  # noqa: E402


def main(n: int = 16) -> None:
    rubber = read_card(ROOT / "fe_models/coupons/materials/tread_yeoh.toml")
    cord = read_card(ROOT / "fe_models/coupons/materials/carcass_cord.toml")
    mesh = layered_box(0.05, 0.05, [Layer("ply", 1.3e-3, 2), Layer("tread", 3.4e-3, n // 4)], n, n)
    body = Body(mesh, {"ply": rubber, "tread": rubber},
                (RebarPly("ply", cord, 1.3e-3, np.array([0.5, 0.866, 0.0])),))
    for engine in FEModel.ENGINES:
        model = FEModel(body, engine=engine)
        x = np.zeros(model.n_dofs)
        x[: model.n_u: 3] = 0.05 * mesh.nodes_m[:, 0]
        model.residual(x)
        model.tangent(x)
        residual, both = [], []
        for _ in range(3):
            t0 = time.perf_counter()
            model.residual(x)
            t1 = time.perf_counter()
            model.tangent(x)
            t2 = time.perf_counter()
            residual.append(t1 - t0)
            both.append(t2 - t0)
        print(f"engine {engine}: {model.n_dofs} DOFs, residual {min(residual):.3f} s, "
              f"residual + tangent {min(both):.3f} s")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 16)
