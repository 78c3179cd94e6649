"""Honest labels (issue 13): the Magic Formula against its own data is a goodness of fit, not a
validation; coupon predictions on synthetic coupons show identifiability, not model truth; Newton
steps accepted above the tolerance are listed in the coupon report."""

import dataclasses

import numpy as np
from conftest import ROOT

from workbench.coupon.inverse import CouponCurve, CurveFit, InverseResult
from workbench.coupon.virtual import CouponResult
from workbench.io.ttc import read_ttc
from workbench.materials.card import read_published
from workbench.report.coupon import PUBLISHED_CORD, coupon_section
from workbench.report.ttc import is_goodness_of_fit, ttc_section
from workbench.stages.coupon import PUBLISHED_CORD_CARD
from workbench.synthetic.ttc import SyntheticRunSpec, generate_run, write_dat
from workbench.validation.compare import compare
from workbench.validation.mf_fit import fit_magic_formula, model_curve
from workbench.validation.segment import all_curves, segment_run


def test_mf_against_its_own_data_is_titled_a_fit(tmp_path):
    run = read_ttc(write_dat(generate_run(SyntheticRunSpec(seed=41)), tmp_path / "r.dat", "SI"))
    seg = segment_run(run)
    curves = all_curves(run, seg)
    fit = fit_magic_formula([d["mean"] for _, d in curves])
    own = [compare(model_curve(fit.parameters, d["study"]), d["study"]) for _, d in curves]
    assert all(is_goodness_of_fit(c, fit) for c in own)
    sec = ttc_section(tmp_path / "rep", runs=[(run, seg, curves, own)], fit=fit)
    assert "goodness of fit" in sec.title and "validation" not in sec.title.lower()
    assert "Goodness of fit: the Magic Formula against the curves it was fitted to" in sec.body_html
    # a second run the fit never saw: a comparison, not a goodness of fit
    other = read_ttc(write_dat(generate_run(SyntheticRunSpec(seed=42)), tmp_path / "o.dat", "SI"))
    oc = all_curves(other, segment_run(other))
    unseen = [compare(model_curve(fit.parameters, d["study"]), d["study"]) for _, d in oc]
    assert not any(is_goodness_of_fit(c, fit) for c in unseen)
    sec2 = ttc_section(tmp_path / "rep2", comparisons=unseen, fit=fit)
    assert sec2.title.endswith("Flat-track comparison (TTC / Calspan)")
    assert "Goodness of fit" not in sec2.body_html


def _result(name, test, scale, loose=()):
    d = np.linspace(0, 8e-3, 9)
    # fields another stage adds (the DIC surface field) are filled when present
    extra = {f.name: np.zeros((2, 3)) for f in dataclasses.fields(CouponResult)
             if f.name in ("surface_green", "surface_displacement_m")}
    return CouponResult(coupon=name, test=test, cord_modulus_Pa=3.4e9, displacement_m=d,
                        force_N=scale * d * 1e3, dforce_dmodulus_N_per_Pa=d,
                        sensor_x_m=(0.0,), sensor_strain={"x=0mm": d * 10},
                        surface_x_m=np.zeros(2), surface_y_m=np.zeros(2),
                        surface_strain=np.zeros(2), n_dofs=10, wall_s=1.0,
                        solver={"loose_steps": list(loose)}, **extra)


def _section(tmp_path, synthetic, loose=()):
    fitted = {"TC0D": _result("TC0D", "uniaxial", 20.0), "TC90D": _result("TC90D", "uniaxial", 1.5)}
    fit = InverseResult(cord_modulus_Pa=3.40e9, cord_modulus_stderr_Pa=0.05e9,
                        ply_thickness_m=0.65e-3, ply_thickness_stderr_m=float("nan"),
                        correlation={}, objective_N2=12.5,
                        curve_fits=(CurveFit("TC0D", "TC0D-1", 0.12, 0.5, 100),),
                        fitted=fitted, n_simulations=8, wall_s=60.0, synthetic=synthetic,
                        cord_area_m2=2.826e-7, cord_spacing_m=8.38e-4,
                        between_curve_stderr_Pa=0.04e9)
    curves = [CouponCurve("TC45D", "TC45D-1", np.linspace(0, 8e-3, 5), np.linspace(0, 120, 5),
                          synthetic)]
    preds = {"TC45D": _result("TC45D", "uniaxial", 15.0, loose)}
    return coupon_section(fit, preds, curves, tmp_path,
                          read_published(ROOT / "fe_models" / PUBLISHED_CORD_CARD, PUBLISHED_CORD),
                          prediction_fits=(CurveFit("TC45D", "TC45D-1", -12.5, 10.3, 161),))


def test_coupon_predictions_on_synthetic_data_say_identifiability(tmp_path):
    step = {"step": 3, "load_factor": 0.375, "residual_rel": 2.1e-5, "rtol": 1e-6, "ratio": 21.0}
    body = _section(tmp_path / "s", synthetic=True, loose=[step]).body_html
    assert "identifiability of the fit" in body and "not that the FE model describes" in body
    assert "not a validation" in body
    assert "TC45D step 3 at load factor 0.375, residual 2.1e-05 (21 x rtol)" in body
    measured = _section(tmp_path / "m", synthetic=False).body_html
    assert "identifiability" not in measured and "SYNTHETIC" not in measured
    assert "Newton steps accepted above the tolerance (a fresh tangent no longer halved the " \
           "residual; module workbench.fe.solver): none." in measured
