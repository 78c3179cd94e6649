"""Records: JSON round trip, provenance hashes as cache keys, atomic writes."""

import dataclasses
import json

import numpy as np
import pytest

from workbench.io.tensile import StressStretch
from workbench.materials.fit import fit_hyperelastic
from workbench.records import Provenance, sha256_file, write_atomic


def test_stress_stretch_round_trip():
    c = StressStretch("planar", np.array([1.1, 1.2]), np.array([1e5, 2e5]), "x",
                      Provenance(inputs={"a": "00"}, parameters={"k": 1.5}, synthetic=True))
    back = StressStretch.from_json(c.to_json())
    assert back.mode == "planar" and back.label == "x"
    np.testing.assert_array_equal(back.stretch, c.stretch)
    assert back.provenance == c.provenance


def test_material_fit_round_trip(treloar_curves):
    fit = fit_hyperelastic("mooney_rivlin", [treloar_curves["uniaxial"]])
    text = fit.to_json()
    json.loads(text)  # plain JSON, no NaN
    back = type(fit).from_json(text)
    assert back.values == pytest.approx(fit.values)
    assert back.stability == fit.stability
    assert back.summary()["stable"] == fit.summary()["stable"]
    np.testing.assert_allclose(back.mooney_rivlin.reduced_stress_Pa, fit.mooney_rivlin.reduced_stress_Pa)


def test_provenance_key_changes_with_inputs(tmp_path):
    f = tmp_path / "a.csv"
    f.write_text("1,2\n")
    p1 = Provenance.of_files([f], {"model": "yeoh"})
    assert p1.inputs[str(f)] == sha256_file(f)
    assert p1.key() == Provenance.of_files([f], {"model": "yeoh"}).key()
    assert p1.key() != Provenance.of_files([f], {"model": "ogden3"}).key()
    f.write_text("1,3\n")
    assert p1.key() != Provenance.of_files([f], {"model": "yeoh"}).key()


def test_records_are_frozen():
    c = StressStretch("uniaxial", np.array([1.1]), np.array([1.0]))
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.mode = "planar"


def test_write_atomic_leaves_no_temporary(tmp_path):
    p = write_atomic(tmp_path / "out" / "r.json", "{}")
    assert p.read_text() == "{}" and sorted(x.name for x in p.parent.iterdir()) == ["r.json"]
