"""Virtual static load-deflection of the Hoosier LC0 (section 5.2.2, table 5.2).

Fast: the load schedule, the refusals, the displacement-control landing on the output loads (on
a closed-form stiffening curve) and the plane stiffness it steers by (two springs in series).
Heavy (3D runs, minutes each): at 10 psi the spring rate lies in the plausibility band of
hoosier_lc0.md (300-900 lbf/in), the contact centre pressure is near the inflation pressure
(section 5.2.3, fig. 5.10), displacement control traces the load-control curve (same loads, same
deflections, same regression); the 8-14 psi sweep stiffens with pressure and gives the issue's
JSON with the model mass.
"""

import json

import numpy as np
import pytest

from workbench.errors import InputError, SolverError
from workbench.tire.deflect import (LANDING_TOLERANCE_N, PRELOAD_N, SWEEP_MESH, _load_levels,
                                    _plane_stiffness_N_per_m, deflect, deflect_case, fixed_range_spring_rate,
                                    land_on_load)
from workbench.tire.model import read_tire_model
from workbench.units import parse_quantity, to_si

MODEL = "fe_models/hoosier_lc0"
PSI_PA = parse_quantity("1 psi", "pressure")
LBF_N = parse_quantity("1 lbf", "force")
BAND_N_PER_M = (to_si(300.0, "lbf/in"), to_si(900.0, "lbf/in"))


@pytest.fixture(scope="module")
def tire():
    return read_tire_model(MODEL)


def test_load_schedule_follows_table_5_2():
    levels = _load_levels(250 * LBF_N) / LBF_N
    np.testing.assert_allclose(levels, np.arange(50, 251, 50), rtol=1e-12)
    assert len(_load_levels(260 * LBF_N)) == 6
    with pytest.raises(InputError, match="must exceed 50 lbf"):
        _load_levels(40 * LBF_N)
    with pytest.raises(InputError, match="mode"):
        deflect_case(None, 10 * PSI_PA, 250 * LBF_N, mode="force")     # refused before the model is read


class StiffeningPlane:
    """A plane on the closed-form curve W = k0 d + c d^2, near the FE curve at 10 psi (tangent
    25 -> 108 N/mm from the 3 lbf preload at 0.6 mm to 16 mm; the FE: 0.66 mm, 16.5 mm at
    250 lbf, 99 N/mm over 200-250 lbf): advance only forward, save / restore, solves counted."""

    def __init__(self, k0=22e3, c=2.6e6):
        self.k0, self.c, self.d_m, self.solves, self.backward = k0, c, 0.0, 0, 0

    @property
    def load_N(self):
        return self.k0 * self.d_m + self.c * self.d_m**2

    def stiffness_N_per_m(self):
        return self.k0 + 2 * self.c * self.d_m

    def advance(self, d_m):
        self.backward += d_m < self.d_m
        self.d_m, self.solves = d_m, self.solves + 1

    def save(self):
        return self.d_m

    def restore(self, saved):
        self.d_m = saved


def test_displacement_control_lands_on_the_output_loads():
    plane = StiffeningPlane()
    land_on_load(plane, PRELOAD_N)
    plane.solves = 0
    solves = [land_on_load(plane, W) for W in _load_levels(250 * LBF_N)]
    assert abs(plane.load_N - 250 * LBF_N) <= LANDING_TOLERANCE_N
    assert plane.backward == 0 and max(solves) <= 3 and sum(solves) == plane.solves
    # a full first tangent step overshoots the stiffening curve: back to the converged state
    # below, then the secant to the overshoot
    plane = StiffeningPlane()
    assert land_on_load(plane, 250 * LBF_N, aim=1.0) >= 2
    assert abs(plane.load_N - 250 * LBF_N) <= LANDING_TOLERANCE_N and plane.backward == 0
    with pytest.raises(SolverError, match="did not land"):
        land_on_load(StiffeningPlane(), 250 * LBF_N, max_solves=1)


class SpringPath:
    """LoadPath's contract (fixed, tangent_now, linear_response: K_ff dx_f = -dr_f) on two
    springs in series: the body DOF u on a structure spring k_s, the contact k_c between u and
    the plane DOF d; the d-row is the contact force k_c (d - u), as in PlaneSystem."""

    def __init__(self, k_s, k_c, plane_fixed):
        import scipy.sparse as sp

        self.K = sp.csr_matrix([[k_s + k_c, -k_c], [-k_c, k_c]])
        self.fixed = np.array([1] if plane_fixed else [], int)

    def tangent_now(self):
        return self.K

    def linear_response(self, dr):
        free = np.setdiff1d([0, 1], self.fixed)
        dx = np.zeros(2)
        dx[free] = np.linalg.solve(self.K.toarray()[np.ix_(free, free)], -dr[free])
        return dx


def test_plane_stiffness_is_the_series_spring_in_both_controls():
    k_s, k_c = 8.0e4, 2.0e9
    series = k_s * k_c / (k_s + k_c)
    for plane_fixed in (True, False):       # displacement control, load control
        k = _plane_stiffness_N_per_m(SpringPath(k_s, k_c, plane_fixed), 1)
        assert k == pytest.approx(series, rel=1e-9)


@pytest.fixture(scope="module")
def case_10psi(tire):
    return deflect_case(tire, 10 * PSI_PA, 250 * LBF_N, mode="load", mesh_overrides=SWEEP_MESH)


@pytest.mark.heavy
def test_spring_rate_at_10psi_in_band(case_10psi):
    c = case_10psi
    assert BAND_N_PER_M[0] < c.spring_rate_N_per_m < BAND_N_PER_M[1]
    # measured R^2 0.9924 (79.85 N/mm over 50-250 lbf, regression "fixed"): the FE curve stiffens
    # from 64 to 99 N/mm over 50-250 lbf (the measured cause: workbench.tire.deflect's docstring)
    assert c.r2 > 0.99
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
def test_displacement_control_traces_the_load_control_curve(case_10psi, tire):
    lc = case_10psi
    dc = deflect_case(tire, 10 * PSI_PA, 250 * LBF_N, mode="displacement", mesh_overrides=SWEEP_MESH)
    assert len(dc.load_N) == len(lc.load_N)
    np.testing.assert_allclose(dc.load_N[2:], lc.load_N[2:], rtol=0, atol=LANDING_TOLERANCE_N)
    # one equilibrium curve: the displacement-control deflection at the load-control loads
    # (measured 1.1e-4 at most; loads within 0.7 N of the load-control ones)
    at_lc_loads = np.interp(lc.load_N[2:], dc.load_N, dc.deflection_m)
    assert np.max(np.abs(at_lc_loads / lc.deflection_m[2:] - 1)) < 2e-3
    # spring rates over one load range (measured 79.85 and 79.84 N/mm: -0.016 %; the issue's
    # limit is 3 %)
    k_lc = fixed_range_spring_rate(lc.loading_test(), 250 * LBF_N).rate_N_per_m
    k_dc = fixed_range_spring_rate(dc.loading_test(), 250 * LBF_N).rate_N_per_m
    assert k_dc == pytest.approx(k_lc, rel=5e-3)
    # the reported rates (figure 5.5's procedure on each path) agree as well
    assert dc.regression == lc.regression
    assert dc.spring_rate_N_per_m == pytest.approx(lc.spring_rate_N_per_m, rel=5e-3)


@pytest.mark.heavy
def test_pressure_sweep_stiffens_and_gives_the_issue_json(tmp_path, tire):
    result = deflect(tire, np.array([8, 10, 12, 14]) * PSI_PA, 250 * LBF_N,
                     mesh_overrides=SWEEP_MESH, out_dir=tmp_path)
    rates = [c.spring_rate_N_per_m for c in result.cases]
    assert np.all(np.diff(rates) > 0)
    assert all(c.r2 > 0.99 for c in result.cases)
    assert BAND_N_PER_M[0] < rates[1] < BAND_N_PER_M[1]
    s = json.loads(json.dumps(result.summary()))
    assert set(s) == {"cases", "mass_kg", "engine", "cards"}
    assert set(s["cases"][0]) == {"pressure_Pa", "load_N", "deflection_m", "spring_rate_N_per_m", "r2",
                                  "regression", "regression_range_N", "footprint", "loose_steps"}
    assert set(s["cases"][0]["footprint"]) == {"area_m2", "half_length_m", "half_width_m",
                                               "centre_pressure_Pa", "shoulder_pressure_Pa"}
    assert s["mass_kg"] == pytest.approx(3.19, rel=0.10)
    assert len(result.files) == 4 and all((tmp_path / f).exists() for f in result.files)


def stiffening_case(pressure_Pa, k0=22e3, c=2.6e6):
    """A LoadDeflectionCase on W = k0 d + c d^2 at the FE output loads (0, 3 lbf, 50 ... 250 lbf)."""
    from workbench.tire.deflect import LoadDeflectionCase

    W = np.concatenate([[0.0, PRELOAD_N], _load_levels(250 * LBF_N)])
    d = (-k0 + np.sqrt(k0**2 + 4 * c * W)) / (2 * c)
    nan = np.full(len(W), np.nan)
    return LoadDeflectionCase(pressure_Pa=pressure_Pa, control="load", load_N=W, deflection_m=d,
                              spring_rate_N_per_m=0.0, r2=1.0, linear_range_N=(0.0, 0.0), regression="fixed",
                              centre_pressure_Pa=nan, footprint_area_m2=nan, footprint_half_length_m=nan,
                              footprint_half_width_m=nan, shoulder_pressure_Pa=nan, contact_x_m=nan, contact_y_m=nan,
                              contact_pressure_Pa=nan, sidewall_max_principal_strain=0.0,
                              sidewall_strain_by_angle=nan, ring_theta_rad=nan, n_dofs=0,
                              iterations_per_step=(), time_s=0.0)


def test_table_5_3_compares_like_for_like():
    """The FE path over the static test's own linear region (25-250 lbf here: the FE points
    50-250 lbf in it) and both over the fixed 50-250 lbf range; the regressions are the closed
    form least-squares slopes of the points inside each range."""
    from workbench.io.loaddeflection import LoadDeflectionTest
    from workbench.metrics.spring_rate import linear_fit, spring_rate
    from workbench.report.tire import table_5_3
    from workbench.tire.deflect import compare_rates

    case = stiffening_case(10 * PSI_PA)
    W = np.arange(0, 251, 25) * LBF_N                    # a static test: held points every 25 lbf
    test = LoadDeflectionTest(session="1_manual", pressure_Pa=10 * PSI_PA, control="load", condition="static",
                              speed_m_per_s=float("nan"), deflection_m=np.maximum(W - 10.0, 0) / 9.0e4,
                              load_N=W, peak_index=len(W) - 1)
    rate = spring_rate(test)
    assert rate.method == "auto" and rate.load_range_N[0] <= 25 * LBF_N
    x = compare_rates(case, [test], [rate])
    on = case.load_N >= 50 * LBF_N * 0.99
    assert x.model_N_per_m == pytest.approx(linear_fit(case.deflection_m[on], case.load_N[on])[0], rel=1e-12)
    assert x.model_fixed_N_per_m == pytest.approx(x.model_N_per_m, rel=1e-12)   # no FE point at 25 lbf
    held = W >= 50 * LBF_N
    assert x.test_fixed_N_per_m == pytest.approx(linear_fit(test.deflection_m[held], W[held])[0], rel=1e-12)
    assert x.test_N_per_m == rate.rate_N_per_m
    s = x.summary()
    assert s["tests_own_range"]["load_ranges_N"] == [list(rate.load_range_N)]
    assert s["fixed_range"]["load_range_N"] == pytest.approx([50 * LBF_N, 250 * LBF_N])
    assert s["fixed_range"]["error_percent"] == pytest.approx(100 * (x.model_fixed_N_per_m / x.test_fixed_N_per_m - 1))
    html = table_5_3([rate], [x])
    assert "own linear regions" in html and "50-250 lbf" in html and "error % (fixed range)" in html


@pytest.mark.heavy
def test_dask_sweep_equals_serial(tire):
    """Issue 14: the pressures of the static sweep on a 2-worker Dask LocalCluster give the
    spring rates of --serial (to round-off: the workers and this process may load different
    OpenMP runtimes); a coarse ring keeps it to a few minutes."""
    from workbench.parallel import SweepOptions

    coarse = {"contact_half_angle_rad": np.radians(20.0), "contact_element_angle_rad": np.radians(10.0),
              "coarse_element_angle_rad": np.radians(45.0)}
    pressures, load = np.array([10, 12]) * PSI_PA, 150 * LBF_N
    dask = deflect(tire, pressures, load, mesh_overrides=coarse, sweep=SweepOptions(workers=2))
    serial = deflect(tire, pressures, load, mesh_overrides=coarse, sweep=SweepOptions(serial=True))
    np.testing.assert_allclose([c.spring_rate_N_per_m for c in dask.cases],
                               [c.spring_rate_N_per_m for c in serial.cases], rtol=1e-10)
    assert dask.cases[1].spring_rate_N_per_m > dask.cases[0].spring_rate_N_per_m
