"""The uncertainty stage's plumbing without the FE (issue 15): a cheap stand-in for the spring
rate and a crown study record built from two made-up load-deflection paths; the stage must
screen every declared input, band the prediction, put the band beside the static test's rate in
the summary table, and draw the tornado and crown figures. ``reproduce`` runs it only when
asked."""

from pathlib import Path

import numpy as np
import pytest

from workbench import pipeline
from workbench.parallel import SweepOptions
from workbench.report import Section
from workbench.stages import Context, Stage
from workbench.stages import uncertainty as uncertainty_stage
from workbench.stages.static_tire import StaticTireOutput
from workbench.tire.deflect import RateComparison
from workbench.tire.model import read_tire_model
from workbench.uncertainty import crown as uc
from workbench.uncertainty import tire as ut
from workbench.uncertainty.sensitivity import UncertainInput
from workbench.units import parse_quantity

ROOT = Path(__file__).resolve().parents[1]
PSI = parse_quantity("1 psi", "pressure")
LBF = parse_quantity("1 lbf", "force")


class Cheap:
    """k = 80 N/mm (crown / 4.7 mm)^2 (E / 3.415 GPa)^0.2: crown thickness and cord modulus
    matter, nothing else does."""

    def __init__(self, tire, pressure_Pa, max_load_N, mesh_overrides=None, rubber_factor=None):
        self.pressure_Pa = pressure_Pa

    def __call__(self, v):
        return (80e3 * (v.get("thickness.crown", 4.7e-3) / 4.7e-3) ** 2
                * (v.get("cord_modulus", 3.415e9) / 3.415e9) ** 0.2)


def always(tire, mesh=None, factor=None):
    return lambda values: True


def case(crown, k_N_per_m, drop_m):
    W = np.arange(1, 6) * 50 * LBF
    return uc.CrownCase(crown=crown, tread_drop_m=drop_m, mass_kg=3.1, load_N=W,
                        deflection_m=W / k_N_per_m, half_width_m=np.linspace(0.04, 0.068, 5),
                        half_length_m=np.linspace(0.05, 0.1, 5),
                        centre_pressure_Pa=np.full(5, 62e3), shoulder_pressure_Pa=np.full(5, 75e3),
                        air_share=np.full(5, 0.9), spring_rate_N_per_m=k_N_per_m,
                        interval_slopes_N_per_m=np.full(4, k_N_per_m), linear_region_N=None,
                        linear_rate_N_per_m=None)


def fake_crown_study(tire, pressure_Pa, max_load_N, mesh_overrides=None, executor=None):
    return uc.CrownStudy(pressure_Pa, max_load_N, (222.4, max_load_N),
                         (case("generated", 80e3, 14.4e-3), case("slick", 120e3, 3e-3)), 1.0)


@pytest.fixture
def stage(monkeypatch, tmp_path):
    cord = UncertainInput("cord_modulus", "student_t", (3.445e9, 16e6, 2.0), "Pa", "coupons",
                          key="cord.E")
    asked = []

    def measured(model, progress=False, given=None):
        asked.append(given)
        return [cord], None, {}

    monkeypatch.setattr(uncertainty_stage, "measured_inputs", measured)
    monkeypatch.setattr(uncertainty_stage, "SpringRateEvaluator", Cheap)
    monkeypatch.setattr(uncertainty_stage, "SectionBuilds", always)
    monkeypatch.setattr(uncertainty_stage, "crown_study", fake_crown_study)
    ctx = Context("hoosier_lc0", ROOT / "lab_data", tmp_path, ROOT / "fe_models",
                           SweepOptions(serial=True))
    at_10 = RateComparison(pressure_Pa=10 * PSI, sessions=("S1",), test_ranges_N=((300.0, 1100.0),),
                           test_N_per_m=95e3, model_N_per_m=79e3, fixed_range_N=(222.4, 1112.1),
                           test_fixed_N_per_m=83e3, model_fixed_N_per_m=80e3)
    static = StaticTireOutput(Section("static", "", synthetic=True), {}, comparisons=(at_10,))
    return ctx, static, asked


def test_uncertainty_stage_bands_the_spring_rate_beside_the_test(stage):
    ctx, static, asked = stage
    r = uncertainty_stage.run(ctx, None, None, static)
    # no specimen stage ran here: the measured inputs' fits run from uncertainty.toml's sources
    assert asked == [{"cord_modulus": None, "rubber": None}]
    s = r.summary["spring_rate"]
    k = len(ut.estimate_inputs(read_tire_model(ROOT / "fe_models" / "hoosier_lc0"))) + 1
    assert s["runs"] == uncertainty_stage.TRAJECTORIES * (k + 1) + 1 + uncertainty_stage.BAND_RUNS
    assert [x["input"] for x in s["ranking"][:2]] == ["thickness.crown", "cord_modulus"]
    assert all(x["mu_star"] == 0 for x in s["ranking"][2:])
    b = s["band"]
    assert 80e3 * (4.4 / 4.7) ** 2 < b["p05"] < b["p50"] < b["p95"] < 80e3 * (5.0 / 4.7) ** 2 * 1.01
    assert r.summary["test_N_per_m"] == 83e3        # the test over the band's fixed range
    row, = r.summary["predictions_vs_tests"]
    assert row["model"] == b["p50"] and row["test"] == 83e3 and "90 % band" in row["basis"]
    assert r.summary["crown_study"]["spring_rate_change"] == pytest.approx(0.5)
    assert r.section.synthetic and r.section.title.startswith("SYNTHETIC")
    for f in r.section.figures:
        assert (ctx.outdir / f.path).is_file()
    assert "test inside the 90 % band" in r.section.body_html


def test_reproduce_runs_the_uncertainty_stage_only_when_asked(stage, monkeypatch):
    ctx, _, _ = stage
    ran = []

    def runner(name):
        return lambda ctx, **upstream: ran.append(name)

    inputs = {s.name: s.inputs for s in pipeline.STAGES}
    monkeypatch.setattr(pipeline, "STAGES", (
        Stage("flat_track", runner("flat_track"), inputs["flat_track"]),
        Stage("uncertainty", runner("uncertainty"), inputs["uncertainty"], on_request=True)))
    pipeline.reproduce("hoosier_lc0", ctx.outdir, ROOT / "lab_data", ROOT / "fe_models",
                       progress=False, cache=False)
    assert ran == ["flat_track"]
    ran.clear()
    pipeline.reproduce("hoosier_lc0", ctx.outdir, ROOT / "lab_data", ROOT / "fe_models",
                       progress=False, cache=False, uncertainty=True)
    assert ran == ["flat_track", "uncertainty"]
    ran.clear()
    pipeline.reproduce("hoosier_lc0", ctx.outdir, ROOT / "lab_data", ROOT / "fe_models",
                       progress=False, cache=False, stages=["uncertainty"])
    assert ran == ["uncertainty"]
