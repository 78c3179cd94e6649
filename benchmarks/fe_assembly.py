"""Assembly cost of the rubber terms: the fused Yeoh + pressure + rebar term against SfePy's
separate terms (genyeoh, bulk pressure, rebar), residual + tangent on a layered block.

    .venv/bin/python benchmarks/fe_assembly.py [N]
"""

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from workbench.fe.mesh import Layer, layered_box  # noqa: E402
from workbench.fe.model import Body, FEModel, RebarPly  # noqa: E402
from workbench.materials.card import read_card  # noqa: E402


def main(n: int = 16) -> None:
    rubber = read_card(ROOT / "fe_models/coupons/materials/tread_yeoh.toml")
    cord = read_card(ROOT / "fe_models/coupons/materials/carcass_cord.toml")
    mesh = layered_box(0.05, 0.05, [Layer("ply", 1.3e-3, 2), Layer("tread", 3.4e-3, n // 4)], n, n)
    body = Body(mesh, {"ply": rubber, "tread": rubber},
                (RebarPly("ply", cord, 1.3e-3, np.array([0.5, 0.866, 0.0])),))
    for fused in (True, False):
        model = FEModel(body, fused=fused)
        x = np.zeros(model.n_dofs)
        x[: model.n_u: 3] = 0.05 * mesh.nodes_m[:, 0]
        model.residual(x)
        model.tangent(x)
        t0 = time.perf_counter()
        for _ in range(3):
            model.residual(x)
        t1 = time.perf_counter()
        for _ in range(3):
            model.residual(x)
            model.tangent(x)
        t2 = time.perf_counter()
        print(f"{'fused' if fused else 'separate'} terms: {model.n_dofs} DOFs, residual "
              f"{(t1 - t0) / 3:.3f} s, residual + tangent {(t2 - t1) / 3:.3f} s")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 16)
