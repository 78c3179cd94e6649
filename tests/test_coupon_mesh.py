"""Coupon force converges with the mesh (heavy): TC90D load at the maximum displacement on three
meshes refined by 2; the differences shrink and the observed order
p = log2((F1 - F2) / (F2 - F3)) is reported and positive."""

import numpy as np
import pytest

from workbench.coupon.model import read_coupon
from workbench.coupon.virtual import simulate

pytestmark = pytest.mark.heavy


def test_coupon_force_converges_with_mesh():
    model = read_coupon("fe_models/coupons/tc90d.toml")
    forces = [simulate(model.refined(f)).force_N[-1] for f in (0.3, 0.6, 1.2)]
    d1, d2 = forces[0] - forces[1], forces[1] - forces[2]
    order = np.log2(abs(d1 / d2))
    print(f"TC90D force {forces} N, observed order {order:.2f}")
    assert abs(d2) < abs(d1)
    assert order > 0.5
    assert abs(d2) / forces[2] < 0.05
