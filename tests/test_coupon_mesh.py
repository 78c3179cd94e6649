"""Coupon force converges with the mesh (heavy): TC90D load at the maximum displacement on three
meshes refined by 2. The differences shrink; the observed order p = log2((F1 - F2) / (F2 - F3))
and the Richardson estimate of the default mesh's discretisation error are printed.

Measured (2026-12-13, default mesh = n_gauge 10, n_fillet 8, n_tab 2, n_width 8, n_tread 3):
15.52, 12.47, 11.56 N at refinement 0.25, 0.5, 1.0 -> observed order 1.75, Richardson error of
the default mesh 3.3 % (element counts are rounded, so the meshes are nearly but not exactly
nested; an earlier series at 0.4 / 0.8 / 1.6 of a coarser default gave order 0.8). The cords'
share converges much more slowly than the rubber's: at +/-60 deg they cross the 6 mm gauge
over 7 mm, far below their shear-lag length (about 30 mm), so their contribution is a
free-edge boundary layer that coarse meshes overstate. The inverse fit must use the mesh its
data were generated on (or a converged one).
"""

import numpy as np
import pytest

from workbench.coupon.model import read_coupon
from workbench.coupon.virtual import simulate

pytestmark = pytest.mark.heavy


def test_coupon_force_converges_with_mesh():
    model = read_coupon("fe_models/coupons/tc90d.toml")
    forces = [simulate(model.refined(f)).force_N[-1] for f in (0.25, 0.5, 1.0)]
    d1, d2 = forces[0] - forces[1], forces[1] - forces[2]
    order = np.log2(abs(d1 / d2))
    error = abs(d2) / (2**order - 1) / forces[2]
    print(f"TC90D load {np.round(forces, 3)} N, observed order {order:.2f}, "
          f"Richardson error of the default mesh {100 * error:.1f} %")
    assert abs(d2) < abs(d1)
    assert d1 > 0 and d2 > 0          # monotone, from above (a stiff coarse mesh)
    assert order > 0.5
