"""Virtual static load-deflection of the Hoosier LC0 (section 5.2.2, table 5.2).

Fast: the load schedule and the refusals. Heavy (3D runs, minutes each): at 10 psi the spring
rate lies in the plausibility band of hoosier_lc0.md (300-900 lbf/in) with a straight linear
region, the contact centre pressure is near the inflation pressure (section 5.2.3, fig. 5.10),
load and displacement control agree; the 8-14 psi sweep stiffens with pressure and gives the
issue's JSON with the model mass.
"""

import json

import numpy as np
import pytest

from workbench.errors import InputError
from workbench.tire.virtual import (LBF_N, PSI_PA, SWEEP_MESH, _load_levels, deflect,
                                    deflect_case)

MODEL = "fe_models/hoosier_lc0"
BAND_N_PER_M = (300 * LBF_N / 0.0254, 900 * LBF_N / 0.0254)


def test_load_schedule_follows_table_5_2():
    levels = _load_levels(250 * LBF_N) / LBF_N
    np.testing.assert_allclose(levels, np.arange(50, 251, 50), rtol=1e-12)
    assert len(_load_levels(260 * LBF_N)) == 6
    with pytest.raises(InputError, match="must exceed 50 lbf"):
        _load_levels(40 * LBF_N)
    with pytest.raises(InputError, match="mode"):
        deflect_case(MODEL, 10 * PSI_PA, 250 * LBF_N, mode="force")


@pytest.fixture(scope="module")
def case_10psi():
    return deflect_case(MODEL, 10 * PSI_PA, 250 * LBF_N, mode="load", mesh_overrides=SWEEP_MESH)


@pytest.mark.heavy
def test_spring_rate_at_10psi_in_band(case_10psi):
    c = case_10psi
    assert BAND_N_PER_M[0] < c.spring_rate_N_per_m < BAND_N_PER_M[1]
    assert c.r2 > 0.99          # measured 0.9928: the FE curve stiffens slowly (78.6 N/mm fit)
    assert c.load_N[-1] == pytest.approx(250 * LBF_N, rel=1e-6)
    assert np.all(np.diff(c.deflection_m) > 0)


@pytest.mark.heavy
def test_contact_centre_pressure_near_inflation_pressure(case_10psi):
    c = case_10psi
    at_150 = int(np.argmin(np.abs(c.load_N - 150 * LBF_N)))
    assert 0.7 < c.centre_pressure_Pa[at_150] / (10 * PSI_PA) < 1.5
    # most of the load is the footprint area times the inflation pressure (section 5.2.3)
    share = c.footprint_area_m2[-1] * 10 * PSI_PA / c.load_N[-1]
    assert 0.5 < share < 1.5
    assert 0.0 < c.sidewall_max_principal_strain < 0.3


@pytest.mark.heavy
def test_displacement_control_agrees_with_load_control(case_10psi):
    dc = deflect_case(MODEL, 10 * PSI_PA, 250 * LBF_N, mode="displacement", mesh_overrides=SWEEP_MESH)
    assert dc.spring_rate_N_per_m == pytest.approx(case_10psi.spring_rate_N_per_m, rel=0.03)
    assert dc.load_N[-1] >= 250 * LBF_N


@pytest.mark.heavy
def test_pressure_sweep_stiffens_and_gives_the_issue_json(tmp_path):
    result = deflect(MODEL, np.array([8, 10, 12, 14]) * PSI_PA, 250 * LBF_N,
                     mesh_overrides=SWEEP_MESH, workers=2, out_dir=tmp_path)
    rates = [c.spring_rate_N_per_m for c in result.cases]
    assert np.all(np.diff(rates) > 0)
    assert all(c.r2 > 0.99 for c in result.cases)
    assert BAND_N_PER_M[0] < rates[1] < BAND_N_PER_M[1]
    s = json.loads(json.dumps(result.summary()))
    assert set(s) == {"cases", "mass_kg"}
    assert set(s["cases"][0]) == {"pressure_Pa", "load_N", "deflection_m", "spring_rate_N_per_m", "r2"}
    assert s["mass_kg"] == pytest.approx(3.19, rel=0.10)
    assert len(result.files) == 2 * 4 + 1 and all((tmp_path / f).exists() for f in result.files)
