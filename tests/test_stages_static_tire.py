"""The static-tire stage: table 5.3 of the FE model against the load-deflection tests."""

import pytest
from conftest import ROOT
from test_tire_deflect import stiffening_case

from workbench.report import Section
from workbench.stages import Context, static_tire
from workbench.stages.tire_model import TireModelOutput
from workbench.tire.deflect import LoadDeflectionResult


def test_static_tire_stage_compares_the_model_like_for_like(tmp_path):
    """Table 5.3 with an FE result (closed-form stiffening paths, tests/test_tire_deflect.py):
    each row names its regression method and load ranges, for test and model alike."""
    cases = tuple(stiffening_case(p * 6894.757293168) for p in (8, 10, 12, 14))
    fe = TireModelOutput(Section("t", ""), {}, deflection=LoadDeflectionResult(cases=cases, mass_kg=3.0))
    ctx = Context("hoosier_lc0", ROOT / "lab_data", tmp_path, ROOT / "fe_models")
    r = static_tire.run(ctx, fe)
    rows = r.summary["model_vs_static_test"]
    assert len(rows) == 4
    for row in rows:
        assert "own automatic linear region" in row["method"] and "fixed range" in row["fixed_range"]["method"]
        assert row["fixed_range"]["load_range_N"] == pytest.approx([50 * 4.4482216152605, 250 * 4.4482216152605])
        assert all(lo >= 20 * 4.448 for lo, _ in row["load_ranges_N"])        # the static sessions' own
        assert row["error_percent"] == pytest.approx(100 * (row["model_N_per_m"] / row["test_N_per_m"] - 1))
    assert {"method", "load_range_N"} <= set(r.summary["test_spring_rates"][0])
    assert "error % (fixed range)" in r.section.body_html and "own linear regions" in r.section.body_html
