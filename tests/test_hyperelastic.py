"""Homogeneous-mode stresses of every model against derivatives of its own energy, and identities."""

import numpy as np
import pytest
from conftest import HOOSIER_YEOH

from workbench.errors import InputError
from workbench.materials.hyperelastic import MODELS, MODES, get_model, youngs_modulus

PARAMS = {
    "neo_hookean": {"C10": 0.3e6},
    "mooney_rivlin": {"C10": 0.25e6, "C01": 0.05e6},
    "yeoh": HOOSIER_YEOH,
    "polynomial2": {"C10": 0.25e6, "C01": 0.04e6, "C20": 0.01e6, "C11": -0.005e6, "C02": 0.002e6},
    "arruda_boyce": {"mu": 0.4e6, "lambda_m": 4.0},
    "gent": {"mu": 0.4e6, "Jm": 60.0},
    "ogden1": {"mu1": 0.8e6, "alpha1": 1.5},
    "ogden2": {"mu1": 0.6e6, "alpha1": 1.3, "mu2": 0.002e6, "alpha2": 5.0},
    "ogden3": {"mu1": 0.63e6, "alpha1": 1.3, "mu2": 0.0012e6, "alpha2": 5.0, "mu3": -0.01e6, "alpha3": -2.0},
}
STRETCH = np.array([0.6, 0.8, 0.95, 1.05, 1.3, 1.7, 2.5])
# dw/dlambda of the mode's energy per unit reference volume equals (number of loaded faces) x T
LOADED = {"uniaxial": 1.0, "planar": 1.0, "equibiaxial": 2.0}


def test_every_model_has_test_parameters():
    assert set(PARAMS) == set(MODELS)


@pytest.mark.parametrize("name", sorted(MODELS))
@pytest.mark.parametrize("mode", MODES)
def test_stress_is_derivative_of_energy(name, mode):
    m, p = get_model(name), PARAMS[name]
    h = 1e-6
    dW = (m.strain_energy(mode, STRETCH + h, **p) - m.strain_energy(mode, STRETCH - h, **p)) / (2 * h)
    T = m.nominal_stress(mode, STRETCH, **p)
    np.testing.assert_allclose(T, dW / LOADED[mode], rtol=1e-6, atol=1e-3)


@pytest.mark.parametrize("name", sorted(MODELS))
def test_stress_free_and_initial_modulus(name):
    m, p = get_model(name), PARAMS[name]
    for mode in MODES:
        assert abs(m.nominal_stress(mode, 1.0, **p)) < 1e-6
    # small-strain uniaxial slope dT/dlambda = E0 = 3 G0
    h = 1e-6
    slope = (m.nominal_stress("uniaxial", 1 + h, **p) - m.nominal_stress("uniaxial", 1 - h, **p)) / (2 * h)
    assert slope == pytest.approx(youngs_modulus(m, **p), rel=1e-6)


def test_closed_forms_of_the_study():
    lam = np.linspace(1.01, 1.7, 20)
    C10, C20, C30 = HOOSIER_YEOH.values()
    I1 = lam**2 + 2 / lam
    # eq. 4.27
    T_yeoh = 2 * (lam - lam**-2) * (C10 + 2 * C20 * (I1 - 3) + 3 * C30 * (I1 - 3) ** 2)
    np.testing.assert_allclose(get_model("yeoh").nominal_stress("uniaxial", lam, **HOOSIER_YEOH), T_yeoh)
    # eq. 4.24
    T_mr = 2 * (lam - lam**-2) * (0.5e6 + 0.09e6 / lam)
    np.testing.assert_allclose(get_model("mooney_rivlin").nominal_stress("uniaxial", lam, C10=0.5e6, C01=0.09e6), T_mr)
    # planar and equibiaxial Mooney-Rivlin closed forms
    np.testing.assert_allclose(get_model("mooney_rivlin").nominal_stress("planar", lam, C10=0.5e6, C01=0.09e6),
                               2 * (lam - lam**-3) * (0.5e6 + 0.09e6))
    np.testing.assert_allclose(get_model("mooney_rivlin").nominal_stress("equibiaxial", lam, C10=0.5e6, C01=0.09e6),
                               2 * (lam - lam**-5) * (0.5e6 + lam**2 * 0.09e6))


@pytest.mark.parametrize("mode", MODES)
def test_neo_hookean_is_yeoh_and_mooney_rivlin_special_case(mode):
    nh = get_model("neo_hookean").nominal_stress(mode, STRETCH, C10=0.6e6)
    ye = get_model("yeoh").nominal_stress(mode, STRETCH, C10=0.6e6, C20=0.0, C30=0.0)
    mr = get_model("mooney_rivlin").nominal_stress(mode, STRETCH, C10=0.6e6, C01=0.0)
    np.testing.assert_allclose(nh, ye)
    np.testing.assert_allclose(nh, mr)


def test_E0_is_6_C10():
    """Eq. 7.1: G0 = 2 C10, E0 = 6 C10 for Yeoh."""
    m = get_model("yeoh")
    assert youngs_modulus(m, **HOOSIER_YEOH) == pytest.approx(6 * 0.566e6)
    assert m.shear_modulus(**HOOSIER_YEOH) == pytest.approx(2 * 0.566e6)


def test_ogden_published_treloar_shear_modulus():
    """Ogden (1972) Treloar parameters: initial shear modulus about 0.42 MPa."""
    assert get_model("ogden3").shear_modulus(**PARAMS["ogden3"]) == pytest.approx(0.4225e6, rel=1e-3)


def test_unknown_model_and_mode_are_one_line_errors():
    with pytest.raises(InputError, match="unknown hyperelastic model 'foo'"):
        get_model("foo")
    with pytest.raises(InputError, match="unknown deformation mode"):
        get_model("yeoh").nominal_stress("torsion", 1.1, **HOOSIER_YEOH)
    with pytest.raises(InputError, match="missing C30"):
        get_model("yeoh").check({"C10": 1, "C20": 2})


def test_polynomial2_closed_form():
    """Generalised polynomial, order 2: T = 2 (lambda - lambda^-2) (W1 + W2 / lambda) (uniaxial)
    with W1 = C10 + 2 C20 (I1 - 3) + C11 (I2 - 3), W2 = C01 + C11 (I1 - 3) + 2 C02 (I2 - 3)."""
    p = PARAMS["polynomial2"]
    lam = np.linspace(1.01, 2.0, 15)
    x1, x2 = lam**2 + 2 / lam - 3, 2 * lam + lam**-2 - 3
    W1 = p["C10"] + 2 * p["C20"] * x1 + p["C11"] * x2
    W2 = p["C01"] + p["C11"] * x1 + 2 * p["C02"] * x2
    np.testing.assert_allclose(get_model("polynomial").nominal_stress("uniaxial", lam, **p),
                               2 * (lam - lam**-2) * (W1 + W2 / lam), rtol=1e-12)
