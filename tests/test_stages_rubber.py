"""The rubber stage's card rule: a Drucker-unstable Yeoh fit hands on no card; the card's density
is the tensile dataset's [specimen] density."""

import numpy as np
import pytest
from conftest import HOOSIER_YEOH

from workbench.catalogue.datasets import Dataset
from workbench.errors import InputError
from workbench.io.tensile import StressStretch
from workbench.materials.fit import fit_hyperelastic
from workbench.materials.hyperelastic import get_model
from workbench.stages.rubber import CARD_RULE, card_rule, fe_card


def tensile_dataset(**specimen) -> Dataset:
    return Dataset(id="a/tensile", root="/nowhere/a/tensile", title="t", synthetic=True, source="s",
                   format="tensile", specimen=specimen)


def test_an_unstable_yeoh_fit_hands_on_no_card():
    """A saturating stress-stretch curve (T = 0.5 MPa tanh(5 (lambda - 1))) drives the Yeoh fit
    to C20 = -0.20 MPa, Drucker-unstable in equibiaxial tension at stretch 1.25, inside its check
    range: the rubber stage's rule hands on no card and says why; the fit of the study's Yeoh
    curve itself gets one."""
    lam = np.linspace(1.01, 1.8, 60)
    flat = fit_hyperelastic("yeoh", [StressStretch("uniaxial", lam, 0.5e6 * np.tanh(5 * (lam - 1)))])
    assert not flat.stable
    card, why = fe_card(flat, "x", tensile_dataset(), "d" * 64)
    assert card is None and "Drucker-unstable (or undefined) in equibiaxial tension at stretch 1.25" in why
    T = get_model("yeoh").nominal_stress("uniaxial", lam, **HOOSIER_YEOH)
    good = fit_hyperelastic("yeoh", [StressStretch("uniaxial", lam, T)])
    card, why = fe_card(good, "x", tensile_dataset(density="1.15 g/cm^3"), "d" * 64)
    assert why is None and card.parameters == pytest.approx(HOOSIER_YEOH, rel=1e-6)
    assert card.provenance.parameters["dataset_sha256"] == "d" * 64
    assert "Drucker-stable" in card.provenance.parameters["rule"] and "Drucker-stable" in CARD_RULE
    assert card.density_kg_per_m3 == pytest.approx(1150.0)
    assert card.provenance.parameters["dataset"] == "a/tensile"
    with pytest.raises(InputError, match=r"a/tensile: no \[specimen\] density .* the rubber card needs"):
        fe_card(good, "x", tensile_dataset(), "d" * 64)


def test_the_card_rule_states_the_datasets_density():
    assert "with density 1.15 g/cm^3 (pycnometer) and K/G = 1000" in card_rule(
        tensile_dataset(density="1.15 g/cm^3", density_source="pycnometer"))
    assert "with density 1.15 g/cm^3 and K/G" in card_rule(tensile_dataset(density="1.15 g/cm^3"))
    assert "with density (none given in the tensile dataset's [specimen] table)" in \
        card_rule(tensile_dataset())
