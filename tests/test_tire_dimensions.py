"""The tire's nominal dimensions ([DIMENSION] of a .tir) from tire.toml, read once into the
TireModel record."""

from pathlib import Path

import pytest

from workbench.errors import InputError
from workbench.tire.dimensions import dimensions_from_toml, read_dimensions
from workbench.tire.model import read_tire_model
from workbench.units import to_si

MODEL_DIR = Path(__file__).resolve().parents[1] / "fe_models" / "hoosier_lc0"


def test_dimensions_from_the_tire_model():
    """18.0 x 8.5 - 10 on a 7 in rim: aspect ratio (18 - 10) / 2 / 8.5; the model record
    carries the same."""
    d = read_dimensions(MODEL_DIR)
    assert d.width_m == pytest.approx(to_si(8.5, "in"), rel=1e-12)
    assert d.aspect_ratio == pytest.approx(4.0 / 8.5, rel=1e-12)
    assert d.rim_radius_m == pytest.approx(to_si(5.0, "in"), rel=1e-12)
    assert d.rim_width_m == pytest.approx(to_si(7.0, "in"), rel=1e-12)
    assert read_tire_model(MODEL_DIR).dimensions == d


def test_missing_or_bad_dimensions_name_the_file_and_key():
    where = Path("tire.toml")
    with pytest.raises(InputError, match="no \\[dimensions\\] table"):
        dimensions_from_toml({}, where)
    with pytest.raises(InputError, match="rim_width missing"):
        dimensions_from_toml({"dimensions": {"overall_diameter": "18 in", "section_width": "8.5 in",
                                             "rim_diameter": "10 in"}}, where)
    with pytest.raises(InputError, match="section_width"):
        dimensions_from_toml({"dimensions": {"overall_diameter": "18 in", "section_width": "8.5 lbf",
                                             "rim_diameter": "10 in", "rim_width": "7 in"}}, where)
