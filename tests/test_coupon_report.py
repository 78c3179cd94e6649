"""The coupon report section renders table 4.2, the residual statistics and the figures from
records alone (hand-made records: no FE here)."""

import numpy as np

from workbench.coupon.inverse import CouponCurve, CurveFit, InverseResult
from workbench.coupon.virtual import CouponResult
from workbench.report.coupon import coupon_section


def _result(name, test, scale):
    d = np.linspace(0, 8e-3, 9)
    return CouponResult(coupon=name, test=test, cord_modulus_Pa=3.4e9, displacement_m=d,
                        force_N=scale * d * 1e3, dforce_dmodulus_N_per_Pa=d,
                        sensor_x_m=(0.0,), sensor_strain={"x=0mm": d * 10},
                        surface_x_m=np.zeros(2), surface_y_m=np.zeros(2),
                        surface_strain=np.zeros(2), n_dofs=10, wall_s=1.0, solver={})


def test_coupon_section_has_table_42_and_statistics(tmp_path):
    fitted = {"TC0D": _result("TC0D", "uniaxial", 20.0), "TC90D": _result("TC90D", "uniaxial", 1.5)}
    fit = InverseResult(cord_modulus_Pa=3.40e9, cord_modulus_stderr_Pa=0.05e9,
                        ply_thickness_m=0.65e-3, ply_thickness_stderr_m=float("nan"),
                        correlation={}, objective_N2=12.5,
                        curve_fits=(CurveFit("TC0D", "TC0D-1", 0.12, 0.5, 100),
                                    CurveFit("TC90D", "TC90D-1", -0.01, 0.08, 100)),
                        fitted=fitted, n_simulations=8, wall_s=60.0, synthetic=True,
                        cord_area_m2=2.826e-7, cord_spacing_m=8.38e-4,
                        between_curve_stderr_Pa=0.04e9, specimen_modulus_Pa=3.38e9,
                        specimen_stderr_Pa=0.06e9, specimen_dof=4.0)
    curves = [CouponCurve("TC0D", "TC0D-1", np.linspace(0, 8e-3, 5), np.linspace(0, 160, 5), True)]
    preds = {"TC45D": _result("TC45D", "uniaxial", 15.0), "planar": _result("planar", "planar", 700.0)}
    section = coupon_section(fit, preds, curves, tmp_path,
                             prediction_fits=(CurveFit("TC45D", "TC45D-1", -12.5, 10.3, 161),))
    assert section.synthetic
    assert "3415" in section.body_html and "3400.0 (joint fit)" in section.body_html
    assert "specimens combined 3380.0 +/- 60.0" in section.body_html
    assert "residual-only SE 50.0" in section.body_html
    assert "between curves +/- 40.0" in section.body_html
    assert "0.2826" in section.body_html and "0.838" in section.body_html
    assert "TC90D-1" in section.body_html and "0.08" in section.body_html
    assert "TC45D-1" in section.body_html and "-12.5" in section.body_html
    assert all((tmp_path / f.path).is_file() for f in section.figures)
