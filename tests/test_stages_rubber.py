"""The rubber stage's card rule: a Drucker-unstable Yeoh fit hands on no card."""

import numpy as np
import pytest
from conftest import HOOSIER_YEOH

from workbench.io.tensile import StressStretch
from workbench.materials.fit import fit_hyperelastic
from workbench.materials.hyperelastic import get_model
from workbench.stages.rubber import CARD_RULE, fe_card


def test_an_unstable_yeoh_fit_hands_on_no_card():
    """A saturating stress-stretch curve (T = 0.5 MPa tanh(5 (lambda - 1))) drives the Yeoh fit
    to C20 = -0.20 MPa, Drucker-unstable in equibiaxial tension at stretch 1.25, inside its check
    range: the rubber stage's rule hands on no card and says why; the fit of the study's Yeoh
    curve itself gets one."""
    lam = np.linspace(1.01, 1.8, 60)
    flat = fit_hyperelastic("yeoh", [StressStretch("uniaxial", lam, 0.5e6 * np.tanh(5 * (lam - 1)))])
    assert not flat.stable
    card, why = fe_card(flat, "x", "a/tensile", "d" * 64)
    assert card is None and "Drucker-unstable (or undefined) in equibiaxial tension at stretch 1.25" in why
    T = get_model("yeoh").nominal_stress("uniaxial", lam, **HOOSIER_YEOH)
    good = fit_hyperelastic("yeoh", [StressStretch("uniaxial", lam, T)])
    card, why = fe_card(good, "x", "a/tensile", "d" * 64)
    assert why is None and card.parameters == pytest.approx(HOOSIER_YEOH, rel=1e-6)
    assert card.provenance.parameters["dataset_sha256"] == "d" * 64
    assert "Drucker-stable" in card.provenance.parameters["rule"] and "Drucker-stable" in CARD_RULE
