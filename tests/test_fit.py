"""Hyperelastic fits: parameter recovery from seeded noisy data, Treloar's real data, stability verdicts."""

import numpy as np
import pytest
from conftest import HOOSIER_YEOH

from workbench.errors import InputError
from workbench.io.tensile import StressStretch
from workbench.materials.fit import fit_hyperelastic
from workbench.materials.hyperelastic import MODES, get_model

OGDEN3 = {"mu1": 0.63e6, "alpha1": 1.3, "mu2": 0.0012e6, "alpha2": 5.0, "mu3": -0.01e6, "alpha3": -2.0}


def synthetic(model, params, mode, lam, rng, noise=0.01):
    T = get_model(model).nominal_stress(mode, lam, **params)
    return StressStretch(mode, lam, T * (1 + noise * rng.standard_normal(len(lam))), label=f"synthetic {mode}")


def test_yeoh_recovery_one_percent_noise(rng):
    lam = np.linspace(1.02, 1.7, 80)
    fit = fit_hyperelastic("yeoh", [synthetic("yeoh", HOOSIER_YEOH, "uniaxial", lam, rng)])
    for k, v in HOOSIER_YEOH.items():
        assert fit.values[k] == pytest.approx(v, rel=0.02), k
        assert fit.parameters[k].stderr is not None and fit.parameters[k].stderr > 0
    T_fit = get_model("yeoh").nominal_stress("uniaxial", lam, **fit.values)
    T_true = get_model("yeoh").nominal_stress("uniaxial", lam, **HOOSIER_YEOH)
    assert np.max(np.abs(T_fit / T_true - 1)) < 0.01
    assert fit.stable
    assert fit.modes["uniaxial"].mean_rel_error == pytest.approx(0.008, abs=0.003)  # ~ noise level


def test_ogden3_recovery_stresses_within_one_percent(rng):
    lam = np.linspace(1.05, 5.0, 40)
    curves = [synthetic("ogden3", OGDEN3, mode, lam if mode != "equibiaxial" else np.linspace(1.05, 3.5, 30), rng)
              for mode in MODES]
    fit = fit_hyperelastic("ogden3", curves, starts=6)
    m = get_model("ogden3")
    for c in curves:
        T_true = m.nominal_stress(c.mode, c.stretch, **OGDEN3)
        T_fit = m.nominal_stress(c.mode, c.stretch, **fit.values)
        assert np.sqrt(np.mean((T_fit / T_true - 1) ** 2)) < 0.01, c.mode
    assert m.shear_modulus(**fit.values) == pytest.approx(m.shear_modulus(**OGDEN3), rel=0.03)


def test_treloar_joint_ogden3(treloar_curves):
    """Real data: a joint three-mode Ogden-3 fit reproduces every mode below 7 % mean relative error."""
    fit = fit_hyperelastic("ogden3", list(treloar_curves.values()), error="relative")
    for mode in MODES:
        assert fit.modes[mode].mean_rel_error < 0.07, mode
    assert fit.stable
    # close to Ogden's published initial shear modulus (0.42 MPa) within the data's 2 % + fit freedom
    assert get_model("ogden3").shear_modulus(**fit.values) == pytest.approx(0.42e6, rel=0.05)


def test_treloar_yeoh_uniaxial_predicts_other_modes(treloar_curves):
    fit = fit_hyperelastic("yeoh", [treloar_curves["uniaxial"]])
    m = get_model("yeoh")
    predicted = {mode: float(np.mean(np.abs(m.nominal_stress(mode, c.stretch, **fit.values)
                                             / c.nominal_stress_Pa - 1)))
                 for mode, c in treloar_curves.items()}
    assert predicted["uniaxial"] < 0.10
    # a uniaxial-only Yeoh fit is a prediction elsewhere: worse, but the same order
    assert predicted["uniaxial"] < predicted["planar"] < 0.5
    assert predicted["equibiaxial"] < 0.5


def test_treloar_mooney_rivlin_uniaxial_is_unstable(treloar_curves):
    fit = fit_hyperelastic("mooney_rivlin", [treloar_curves["uniaxial"]])
    assert not fit.stable
    assert fit.summary()["stable"] is False
    assert any("inside the fitted data" in w for w in fit.warnings())


def test_small_range_mooney_rivlin_flagged_beyond_range():
    """Fig. 4.11: MR fitted to stretch below 1.09 is non-physical beyond its range.

    Filled rubber is stiffer at small strain than its large-strain law says (Payne effect): the
    reduced stress T / 2(lambda - lambda^-2) falls steeply over the first few percent. Once it falls
    by more than 1 - 1/1.09 = 8 % between lambda = 1 and 1.09, the MR line of the Mooney-Rivlin plot
    has C10 < 0 and the fitted law loses stability beyond the data. The data here: the study's Yeoh
    curve with a small-strain excess decaying over 3 % strain.
    """
    lam = np.linspace(1.005, 1.7, 140)
    T = get_model("yeoh").nominal_stress("uniaxial", lam, **HOOSIER_YEOH) * (1 + 0.3 * np.exp(-(lam - 1) / 0.03))
    data = StressStretch("uniaxial", lam, T)
    small = fit_hyperelastic("mooney_rivlin", [data], stretch_range=(1.0, 1.09))
    assert small.stretch_range[1] <= 1.09
    assert small.values["C10"] < 0 < small.values["C01"]
    assert not small.stable
    assert small.stability.stability_range[1] < 2.0
    assert any("uniaxial tension" in w and "beyond the fitted data" in w for w in small.warnings())


def test_small_range_mooney_rivlin_on_yeoh_like_data_is_stable():
    """Without the small-strain excess (data that follow the Yeoh law exactly, as the synthetic
    Hoosier sessions do) the small-range MR fit stays stable: the verdict follows the data."""
    lam = np.linspace(1.005, 1.09, 40)
    data = StressStretch("uniaxial", lam, get_model("yeoh").nominal_stress("uniaxial", lam, **HOOSIER_YEOH))
    fit = fit_hyperelastic("mooney_rivlin", [data])
    assert fit.stable and fit.values["C10"] > 0


def test_absolute_error_and_summary_shape(rng):
    lam = np.linspace(1.02, 1.7, 40)
    fit = fit_hyperelastic("neo_hookean", [synthetic("neo_hookean", {"C10": 0.6e6}, "uniaxial", lam, rng)],
                           error="absolute")
    s = fit.summary()
    assert s["parameters"]["C10"]["value"] == pytest.approx(0.6e6, rel=0.01)
    assert set(s) >= {"model", "parameters", "modes", "residual_mean", "residual_sd", "stable", "stability_range"}
    assert set(s["modes"]["uniaxial"]) >= {"mean_rel_error", "rms_error_Pa"}
    assert abs(s["residual_mean"]) < 3 * s["residual_sd"] / np.sqrt(40)


def test_bad_fit_requests():
    data = StressStretch("uniaxial", np.array([1.1, 1.2]), np.array([1e5, 2e5]))
    with pytest.raises(InputError, match="2 data points"):
        fit_hyperelastic("yeoh", [data])
    with pytest.raises(InputError, match="unknown error measure"):
        fit_hyperelastic("neo_hookean", [data], error="squared")
    with pytest.raises(InputError, match="non-zero test stresses"):
        fit_hyperelastic("neo_hookean", [StressStretch("uniaxial", np.array([1.1, 1.2]), np.array([0.0, 2e5]))])
