"""The study's metrics on curves whose answers are known in closed form."""

import numpy as np
import pytest

from workbench.errors import InputError
from workbench.metrics.curves import SlipSweep
from workbench.metrics.slip import (area_error_percent, cornering_stiffness_N_per_deg, enclosed_area,
                                    longitudinal_stiffness_N, peak_mu, pull_forces, residual_stats,
                                    slope_at_zero)
from workbench.metrics.vertical import loaded_radius_line
from workbench.validation.compare import compare, pair_curves

SA = np.linspace(-12, 12, 97)


def _curve(force, slip=SA, test="cornering", load=667.0, **kw):
    q = "slip_angle_deg" if test == "cornering" else "sx_sae"
    return SlipSweep(test=test, pressure_Pa=68948.0, load_N=load, ia_deg=0.0, direction="mean",
                     slip_quantity=q, slip=slip, force_N=force, **kw)


def test_area_and_eq_6_1():
    assert enclosed_area(np.array([-1.0, 0.0, 1.0]), np.array([1.0, 0.0, -1.0])) == pytest.approx(1.0)
    f = -1500 * np.tanh(SA / 4)
    assert area_error_percent(_curve(1.1 * f), _curve(f)) == pytest.approx(10.0, rel=1e-9)
    assert area_error_percent(_curve(f), _curve(f)) == 0.0
    # over the common range only: a simulation on [-6, 6] is compared there
    half = SA[np.abs(SA) <= 6]
    assert area_error_percent(_curve(-1500 * np.tanh(half / 4), half), _curve(f)) == pytest.approx(0.0, abs=1e-2)


def test_residuals_stiffness_peak_and_pull():
    f = -100.0 * SA + 0.2 * SA**3 - 0.001 * SA**5
    mean, sd = residual_stats(_curve(f + 5.0), _curve(f))
    assert mean == pytest.approx(5.0) and sd == pytest.approx(0.0, abs=1e-9)
    slope, f0 = slope_at_zero(SA, f + 30.0, 2.0)
    assert slope == pytest.approx(-100.0, rel=1e-3) and f0 == pytest.approx(30.0, rel=1e-3)
    assert cornering_stiffness_N_per_deg(_curve(f)) == pytest.approx(100.0, rel=1e-3)
    g = -1600 * np.tanh(SA / 3) + 40.0
    assert peak_mu(_curve(g)) == pytest.approx((1600 * np.tanh(4) + 40) / 667.0, rel=1e-12)
    pull = pull_forces(_curve(g))
    assert pull["force_at_zero_slip_N"] == pytest.approx(40.0, rel=1e-6)
    assert pull["slip_at_zero_force"] == pytest.approx(3 * np.arctanh(40 / 1600), rel=5e-3)  # 0.25 deg spacing
    # Fy +40 N lifts the negative-slip side: max |F| at SA < 0 larger, so asymmetry > 0
    assert pull["peak_asymmetry"] == pytest.approx(40 / (1600 * np.tanh(4)), rel=1e-6)
    assert pull["area_asymmetry"] < 0       # +40 N shrinks |F| at SA > 0 (where F < 0)
    sx = np.linspace(-0.15, 0.15, 61)
    assert longitudinal_stiffness_N(_curve(25000 * sx - 1e5 * sx**3, sx, "drive-brake")) == pytest.approx(25000, rel=1e-3)


def test_slope_at_zero_is_the_central_difference_of_three_symmetric_points():
    """-h, 0, h: the straight line through them has the central difference's slope, the mean
    of the three values at zero; two points, one each side: their chord."""
    f = lambda a: -300.0 * a + 5.0 * a**2 - 0.4 * a**3 + 12.0       # noqa: E731
    for h in (0.5, 1.0, 2.0):
        x = np.array([-h, 0.0, h])
        slope, f0 = slope_at_zero(x, f(x), 2.0)
        assert slope == pytest.approx((f(h) - f(-h)) / (2 * h), rel=1e-12)
        assert f0 == pytest.approx(np.mean(f(x)), rel=1e-12)
    x = np.array([-4.0, -1.0, 0.5, 4.0])           # the window holds -1 and 0.5
    assert slope_at_zero(x, f(x), 2.0)[0] == pytest.approx((f(0.5) - f(-1.0)) / 1.5, rel=1e-12)
    for one_sided in (np.array([-4.0, 0.0, 4.0]), np.array([0.5, 1.0, 2.0])):
        with pytest.raises(ValueError, match="both sides of zero"):
            slope_at_zero(one_sided, f(one_sided), 2.0)


def test_slope_at_zero_of_a_dense_curve_is_the_cubic_fit():
    """Five points or more reaching half the window on each side: the cubic least-squares
    slope over the window, unbiased for a Magic Formula curve (the flat-track curves' case)."""
    B, C, D, E = 0.25, 1.3, -1600.0, -0.5              # Fy(SA): dFy/dSA at 0 = B C D
    fy = D * np.sin(C * np.arctan(B * SA - E * (B * SA - np.arctan(B * SA))))
    sel = np.abs(SA) <= 2.0
    slope, f0 = slope_at_zero(SA, fy, 2.0)
    assert slope == pytest.approx(np.polyfit(SA[sel], fy[sel], 3)[2], rel=1e-12)
    line = np.polyfit(SA[sel], fy[sel], 1)[0]       # 7 % low: the curvature a line cannot take up
    assert abs(slope - B * C * D) < 0.05 * abs(line - B * C * D) and f0 == pytest.approx(0.0, abs=1e-6)


def test_compare_needs_the_same_condition():
    f = -1500 * np.tanh(SA / 4)
    c = compare(_curve(f * 1.02, source="simulated"), _curve(f))
    assert c.area_error_percent == pytest.approx(2.0) and c.stiffness_unit == "N/deg"
    assert c.stiffness_model / c.stiffness_test == pytest.approx(1.02)
    with pytest.raises(InputError, match="not on the same condition"):
        compare(_curve(f, load=890.0), _curve(f))
    a, b = _curve(f, load=890.0), _curve(f)
    assert pair_curves([a, b], [b]) == [(b, b)]


def test_curve_and_comparison_records_round_trip_json():
    from workbench.validation.compare import Comparison
    f = -1500 * np.tanh(SA / 4)
    c = _curve(f, mz_Nm=0.01 * f, source="simulated", label="FE rolling")
    back = SlipSweep.from_json(c.to_json())
    assert np.array_equal(back.slip, c.slip) and np.array_equal(back.mz_Nm, c.mz_Nm)
    assert (back.source, back.direction, back.test) == ("simulated", "mean", "cornering")
    cmp = compare(_curve(1.05 * f), _curve(f))
    again = Comparison.from_json(cmp.to_json())
    assert again.area_error_percent == cmp.area_error_percent
    assert np.array_equal(again.residual_N, cmp.residual_N)
    with pytest.raises(ValueError, match="direction"):
        SlipSweep(test="cornering", pressure_Pa=1.0, load_N=1.0, ia_deg=0.0, direction="sideways",
                  slip_quantity="slip_angle_deg", slip=SA, force_N=f)


def test_loaded_radius_line_gives_r0_and_kz():
    load = np.array([400.0, 700.0, 1000.0, 1300.0])
    r0, kz = loaded_radius_line(load, 0.2286 - load / 1.2e5)
    assert r0 == pytest.approx(0.2286, rel=1e-12) and kz == pytest.approx(1.2e5, rel=1e-9)
    assert all(np.isnan(loaded_radius_line([667.0, 667.0], [0.22, 0.221])))     # one load: unknown
