"""Inflation of the Hoosier LC0 model against netting (PHB) theory (section 5.1).

The axisymmetric wedge at 10 psi: the inflated carcass mid-surface lies within 2 % of the PHB
contour on the tread and sidewall (the study: 1.4 %), the crown grows outward by a fraction of a
millimetre to a few millimetres, and the result gives the issue's JSON. Heavy: the 3D ring's
inflation equals the wedge's, and the shape hardly depends on the pressure (section 5.1).
"""

import json

import numpy as np
import pytest

from workbench.errors import SolverError
from workbench.fe.solver import NewtonOptions
from workbench.tire.inflate import inflate
from workbench.tire.model import read_tire_model
from workbench.units import parse_quantity

PSI_PA = parse_quantity("1 psi", "pressure")


@pytest.fixture(scope="module")
def tire():
    return read_tire_model("fe_models/hoosier_lc0")


@pytest.fixture(scope="module")
def wedge_10psi(tmp_path_factory, tire):
    return inflate(tire, 10 * PSI_PA, kind="wedge", out_dir=tmp_path_factory.mktemp("inflate"))


def test_wedge_midsurface_matches_phb(wedge_10psi):
    r = wedge_10psi
    assert r.phb_max_rel_diff < 0.02
    assert r.compared.sum() >= 15 and not r.compared[-1]        # bead excluded
    growth = r.r_m[0] - r.r0_m[0]
    assert 1e-4 < growth < 5e-3
    assert r.r_w_m < r.r_c_m
    assert len(r.files) == 1 and r.files[0].endswith(".vtu")


def test_inflate_summary_is_the_issue_json(wedge_10psi):
    s = json.loads(json.dumps(wedge_10psi.summary()))
    assert set(s) == {"pressure_Pa", "midsurface", "phb_max_rel_diff", "engine", "cards", "loose_steps"}
    assert s["engine"] == "kernel" and s["cards"]["tread"]["origin"]["how"] == "model file"
    assert set(s["midsurface"]) == {"r_m", "z_m"}
    assert s["pressure_Pa"] == pytest.approx(68947.57, rel=1e-6)
    assert len(s["midsurface"]["r_m"]) == len(s["midsurface"]["z_m"]) > 20
    assert s["midsurface"]["z_m"][0] == pytest.approx(0.0, abs=1e-12)


def test_unconverged_inflation_raises_and_writes_nothing(tmp_path, tire):
    with pytest.raises(SolverError, match=r"inflate: .*pressure .* Pa.*residual"):
        inflate(tire, 10 * PSI_PA, kind="wedge", steps=1, out_dir=tmp_path,
                options=NewtonOptions(max_iterations=1, min_increment=0.5))
    assert list(tmp_path.iterdir()) == []


@pytest.mark.heavy
def test_3d_inflation_equals_wedge(wedge_10psi, tire):
    ring = inflate(tire, 10 * PSI_PA, kind="3d", mesh_overrides={
        "contact_half_angle_rad": np.radians(20), "contact_element_angle_rad": np.radians(5),
        "coarse_element_angle_rad": np.radians(30)})
    # measured: 0.09 mm apart for a 1.8 mm crown growth (the ring's 30 deg facets at the top)
    growth = np.abs(wedge_10psi.r_m - wedge_10psi.r0_m).max()
    assert np.abs(ring.r_m - wedge_10psi.r_m).max() < 0.1 * growth
    assert np.abs(ring.z_m - wedge_10psi.z_m).max() < 0.1 * growth
    assert ring.phb_max_rel_diff < 0.02


@pytest.mark.heavy
def test_shape_hardly_depends_on_pressure(wedge_10psi, tire):
    low = inflate(tire, 8 * PSI_PA, kind="wedge")
    high = inflate(tire, 12 * PSI_PA, kind="wedge")
    span = wedge_10psi.r_m[0] - wedge_10psi.r_m[-1]
    assert np.abs(high.r_m - low.r_m).max() < 0.02 * span
    assert max(low.phb_max_rel_diff, high.phb_max_rel_diff) < 0.02
