"""Tire mass from region volumes and card densities against the weighed 7.03 lbf (table 4.5)."""

from pathlib import Path

import numpy as np
import pytest

from workbench.tire.mass import tire_mass
from workbench.tire.mesh import SectionMesh
from workbench.tire.model import read_tire_model

MODEL = Path(__file__).resolve().parents[1] / "fe_models" / "hoosier_lc0"


def test_revolved_volume_of_a_ring_is_exact():
    # a 10 mm x 5 mm rectangle (r 0.20..0.21 m) and the same cell sheared: both an annulus
    for nodes in (np.array([[0.20, 0.0], [0.21, 0.0], [0.21, 0.005], [0.20, 0.005]]),
                  np.array([[0.20, 0.0], [0.21, 0.001], [0.21, 0.006], [0.20, 0.005]])):
        m = SectionMesh(nodes, np.array([[0, 1, 2, 3]]), np.array([0]), np.array([0]), np.array([0]),
                        {}, {}, {}, ())
        assert m.revolved_volumes_m3()[0] == pytest.approx(np.pi * (0.21**2 - 0.20**2) * 0.005, rel=1e-12)


def test_hoosier_mass_within_10_percent_with_the_rubber_bead_split():
    tire = read_tire_model(MODEL)
    mass = tire_mass(tire)
    assert tire.weighed_mass_kg == pytest.approx(3.1888, abs=1e-4)            # [tire] weighed 7.03 lbf
    assert mass.weighed_kg == tire.weighed_mass_kg
    assert abs(mass.relative_difference) < 0.10
    assert mass.mass_kg == pytest.approx(sum(mass.parts.values()))
    assert mass.bead_steel_kg == mass.parts["bead_coil"]
    assert mass.densities_kg_per_m3["bead_coil"] == 7898.0 and mass.densities_kg_per_m3["tread"] == 1122.0
    # two steel coils of about 6 x 6 mm at r ~ 130 mm: 0.3 to 0.6 kg
    assert 0.3 < mass.bead_steel_kg < 0.6
    assert mass.rubber_kg > 4 * mass.bead_steel_kg


def test_the_weighed_tire_and_the_published_results_come_from_the_model_file(tmp_path):
    """[tire] weighed as a mass or a weight; without it the mass check says there is nothing to
    check against; a bad value or an unknown [published] key is one line naming tire.toml."""
    import shutil

    from workbench.errors import InputError

    model = tmp_path / "m"
    shutil.copytree(MODEL, model)
    toml = model / "tire.toml"
    text = toml.read_text()
    assert read_tire_model(MODEL).published == {"phb_max_difference": pytest.approx(0.014)}
    toml.write_text(text.replace('weighed = "7.03 lbf"', 'weighed = "3.19 kg"'))
    assert read_tire_model(model).weighed_mass_kg == 3.19
    toml.write_text(text.replace('weighed = "7.03 lbf"', ''))
    mass = tire_mass(read_tire_model(model))
    assert mass.weighed_kg is None and mass.relative_difference is None
    for old, new, message in (('weighed = "7.03 lbf"', 'weighed = "7 psi"', "expected a mass"),
                              ('phb_max_difference', 'phb_max', r"unknown key\(s\) phb_max ")):
        toml.write_text(text.replace(old, new))
        with pytest.raises(InputError, match=message) as exc:
            read_tire_model(model)
        assert "tire.toml" in str(exc.value) and "\n" not in str(exc.value)
