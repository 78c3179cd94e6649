"""The coupon report section renders table 4.2, the residual statistics and the figures from
records alone (hand-made records: no FE here)."""

import numpy as np
import pytest
from conftest import ROOT

from workbench.coupon.inverse import CouponCurve, CurveFit, InverseResult
from workbench.coupon.virtual import CouponResult
from workbench.errors import InputError
from workbench.materials.card import read_published
from workbench.report.coupon import PUBLISHED_CORD, coupon_section
from workbench.stages.coupon import PUBLISHED_CORD_CARD

CORD_CARD = ROOT / "fe_models" / PUBLISHED_CORD_CARD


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
    section = coupon_section(fit, preds, curves, tmp_path, read_published(CORD_CARD, PUBLISHED_CORD),
                             prediction_fits=(CurveFit("TC45D", "TC45D-1", -12.5, 10.3, 161),))
    assert section.synthetic
    assert "3415" in section.body_html and "3400.0 (joint fit)" in section.body_html
    assert "specimens combined 3380.0 +/- 60.0" in section.body_html
    assert "residual-only SE 50.0" in section.body_html
    assert "between curves +/- 40.0" in section.body_html
    assert "<td>0.2826</td>" in section.body_html and "<td>0.8382</td><td>0.838</td>" in section.body_html
    assert "<th>study (table 4.2)</th>" in section.body_html
    assert f"[published] of {CORD_CARD}" in section.body_html
    assert "TC90D-1" in section.body_html and "0.08" in section.body_html
    assert "TC45D-1" in section.body_html and "-12.5" in section.body_html
    assert all((tmp_path / f.path).is_file() for f in section.figures)


def test_the_published_cord_values_are_table_42_in_si():
    """The cord card's [published] table: 4.38e-4 in^2, 0.033 in, 4.953e5 psi (table 4.2)."""
    published = read_published(CORD_CARD, PUBLISHED_CORD)
    assert published.source == "table 4.2"
    assert published.values_si == pytest.approx({"area": 4.38e-4 * 0.0254 ** 2, "spacing": 0.033 * 0.0254,
                                                 "E": 4.953e5 * 4.4482216152605 / 0.0254 ** 2}, rel=1e-12)


def test_a_card_without_a_published_value_is_a_one_line_error(tmp_path):
    card = tmp_path / "cord.toml"
    card.write_text(CORD_CARD.read_text().replace('spacing = "0.033 in"', 'spacing = "0.033"'))
    with pytest.raises(InputError, match=r"\[published\] spacing: quantity '0.033' has no unit"):
        read_published(card, PUBLISHED_CORD)
    card.write_text(CORD_CARD.read_text().split("[published]")[0])
    with pytest.raises(InputError, match=r"no \[published\] table"):
        read_published(card, PUBLISHED_CORD)
