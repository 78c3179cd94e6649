"""Drucker stability: known stable and unstable parameter sets."""

import numpy as np
from conftest import HOOSIER_YEOH

from workbench.materials.hyperelastic import get_model
from workbench.materials.stability import drucker_check


def test_hoosier_yeoh_is_stable():
    c = drucker_check(get_model("yeoh"), HOOSIER_YEOH, (0.5, 2.0))
    assert c.stable and c.first_unstable == {}


def test_neo_hookean_positive_is_stable_everywhere():
    c = drucker_check(get_model("neo_hookean"), {"C10": 1e5}, (0.1, 10.0))
    assert c.stable and c.stability_range == (0.05, 20.0)


def test_negative_modulus_is_unstable_at_once():
    c = drucker_check(get_model("neo_hookean"), {"C10": -1e5}, (0.9, 1.1))
    assert not c.stable
    assert c.stability_range[1] < 1.01 and c.stability_range[0] > 0.99


def test_mooney_rivlin_negative_C10_loses_stability_in_uniaxial_tension():
    """With C10 < 0 the Cauchy stress sigma = T lambda eventually falls with log strain along the
    uniaxial path; the 2x2 Drucker test must fail no later than that point, and not at once."""
    C10, C01 = -0.1e6, 0.5e6
    m = get_model("mooney_rivlin")
    lam = np.exp(np.linspace(0.0, np.log(6.0), 20001))
    sigma = lam * m.nominal_stress("uniaxial", lam, C10=C10, C01=C01)
    falls = lam[1:][np.diff(sigma) < 0][0]
    c = drucker_check(m, {"C10": C10, "C01": C01}, (0.5, 2.0))
    assert not c.stable
    assert 1.2 < c.first_unstable["uniaxial_tension"] <= falls * 1.001
