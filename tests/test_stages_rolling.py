"""The rolling stage's plumbing without the FE: the rolling function is replaced by one that
returns, at each condition the stage asks for, the rolling record of the Magic Formula tire the
bundled (synthetic) flat-track data were generated from. The stage must then take its loads and
mu from the flat-track curves, find every FE sweep's test curve, and report table 6.4 with
errors at the level of the data's noise and hysteresis."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from test_fe_validation import mf_summary, rolling_record

from workbench import pipeline
from workbench.catalogue.datasets import find_dataset
from workbench.errors import InputError
from workbench.report import Section
from workbench.stages import Context
from workbench.stages import rolling as rolling_stage
from workbench.stages.flat_track import FlatTrackOutput
from workbench.units import parse_quantity
from workbench.validation.fe_validation import flat_track_curves
from workbench.validation.flat_track import analyse_dataset
from workbench.validation.tir import read_tir

ROOT = Path(__file__).resolve().parents[1]
LBF = parse_quantity("1 lbf", "force")
PSI = parse_quantity("1 psi", "pressure")


@pytest.fixture(scope="module")
def tests_curves():
    ds = find_dataset("hoosier_lc0/flat_track", ROOT / "lab_data")
    return flat_track_curves(analyse_dataset(ds, fit=False).runs)


def fake_roll_cases(calls):
    def roll_cases(tire, conditions, mu, mu_source, sweep):
        calls.append((tire, conditions, mu, mu_source, sweep))
        # the generator's radii: R_L = R0 - Fz / kz, R_e = R0 - Fz / (3 kz) (R0 9 in, kz 1e5 N/m)
        return [rolling_record(mf_summary(w, pressure_Pa=p, mu=mu, source=mu_source,
                                          radii=(0.2286 - w / 1e5, 0.2286 - w / 3e5)))
                for p, w in conditions]
    return roll_cases


def test_rolling_stage_plumbing(tests_curves, tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(rolling_stage, "roll_cases", fake_roll_cases(calls))
    ctx = Context("hoosier_lc0", ROOT / "lab_data", tmp_path, ROOT / "fe_models")
    flat = FlatTrackOutput(Section("flat track", ""), {}, curves=tests_curves)
    r = rolling_stage.run(ctx, None, None, flat)
    (tire, conditions, mu, source, sweep), = calls
    assert sweep is ctx.sweep
    # the flat-track loads at tire.toml's 10 psi, IA 0; mu their mean apparent peak |F|/Fz
    assert [w for _, w in conditions] == pytest.approx([150 * LBF, 200 * LBF], rel=0.02)
    assert all(p == pytest.approx(10 * PSI, rel=0.01) for p, _ in conditions)
    assert 2.3 < mu < 2.7 and source.startswith("flat-track tests: mean apparent peak")
    assert tire.name and tire.card_summary()
    s = r.summary
    assert s["mu"] == {"value": mu, "source": source} and s["validation"]["mu"]["value"] == mu
    rows = s["validation"]["table_6_4"]
    assert s["validation"]["missing"] == []
    assert sorted((x["test"], x["slip_quantity"]) for x in rows) == sorted(
        [("cornering", "slip_angle_deg")] * 2 + [("drive-brake", "sr_loaded")] * 2 + [("drive-brake", "sx_sae")] * 2)
    for x in rows:   # the FE is the generator's tire: the errors are the data's noise and hysteresis
        assert abs(x["area_error_percent"]) < 5, x
        assert abs(x["peak_mu_model"] - x["peak_mu_test"]) < 0.1
    corner = [x for x in rows if x["test"] == "cornering"]
    assert all(x["stiffness_ratio"] == pytest.approx(1, abs=0.05) for x in corner)
    assert s["synthetic_tests"] is True and r.section.synthetic and "SYNTHETIC" in r.section.title
    assert "FE model vs flat-track tests" in r.section.title and f"mu = {mu:.4g}" in r.section.body_html
    assert "Table 6.4" in r.section.body_html and "SYNTHETIC" in r.section.body_html
    for f in r.section.figures:
        assert (tmp_path / f.path).stat().st_size > 10_000 and f.path.startswith("figures/")
    assert sum("lbf.png" in f.path for f in r.section.figures) == 2       # figs. 6.8-6.11, per load
    assert any(f.path.endswith("_stick.png") for f in r.section.figures)
    # the FE-derived .tir: labelled, and its MF reproduces the FE's cornering stiffness
    text = (tmp_path / s["tir"]).read_text()
    assert "NOT FITTED TO TIRE TESTS" in text and f"mu = {mu}" in text
    assert s["mf_admissible"] and max(e["rms_relative"] for e in s["mf_curve_errors"]) < 0.01
    tir = read_tir(tmp_path / s["tir"])
    assert tir.sections["DIMENSION"]["WIDTH"] == pytest.approx(8.5 * 0.0254)
    # k_z from the free-rolling R_L of the two loads (the fake's R_L = R0 - Fz / 1e5 N/m)
    assert s["vertical_stiffness_N_per_m"] == pytest.approx(1e5, rel=1e-9)
    assert tir.sections["VERTICAL"]["VERTICAL_STIFFNESS"] == pytest.approx(1e5, rel=1e-9)
    pred = [p for p in s["predictions_vs_tests"] if "slip stiffness" in p["quantity"]]
    assert len(pred) == 6 and all(np.isfinite(p["difference_percent"]) for p in pred)
    names = pipeline.stage_names()
    assert names.index("flat_track") < names.index("rolling")       # rolling takes its curves


def test_rolling_stage_needs_flat_track(tests_curves, tmp_path, monkeypatch):
    monkeypatch.setattr(rolling_stage, "roll_cases", lambda *a: pytest.fail("must not roll"))
    ctx = Context("hoosier_lc0", ROOT / "lab_data", tmp_path, ROOT / "fe_models")
    assert rolling_stage.run(ctx, None, None, None) is None
    at_14 = tuple(dataclasses.replace(c, pressure_Pa=14 * PSI) for c in tests_curves)
    flat = FlatTrackOutput(Section("flat track", ""), {}, curves=at_14)
    with pytest.raises(InputError, match="no flat-track curve at 68.9 kPa"):
        rolling_stage.run(ctx, None, None, flat)


def test_rolling_stage_keeps_the_validation_when_the_fit_refuses(tests_curves, tmp_path, monkeypatch):
    """One load and a cornering sweep of three points: too coarse for the stiffness and the MF
    fit; the stage says so (table 6.4's 'not comparable', no .tir) instead of failing after the FE."""
    def coarse(tire, conditions, mu, mu_source, sweep):
        rec = fake_roll_cases([])(tire, conditions[:1], mu, mu_source, sweep)[0]
        keep = [p for p in rec.cornering if abs(p.slip_angle_deg) in (0.0, 4.0)]
        return [dataclasses.replace(rec, cornering=tuple(keep), drive_brake=())]

    monkeypatch.setattr(rolling_stage, "roll_cases", coarse)
    ctx = Context("hoosier_lc0", ROOT / "lab_data", tmp_path, ROOT / "fe_models")
    flat = FlatTrackOutput(Section("flat track", ""), {}, curves=tests_curves)
    s = rolling_stage.run(ctx, None, None, flat).summary
    assert s["tir"] is None and "too coarse for a Magic Formula fit" in s["tir_refused"]
    assert s["validation"]["table_6_4"] == [] and len(s["validation"]["missing"]) == 1
    assert "not comparable" in s["validation"]["missing"][0] and s["vertical_stiffness_N_per_m"] is None


@pytest.mark.heavy
def test_rolling_stage_runs_the_real_fe_on_a_coarse_plan(tmp_path, monkeypatch):
    """The stage end to end with the FE (no stand-in): the flat-track and rolling stages of
    `workbench reproduce` on a copy of the model whose [reproduce] plan rolls SA -2..2 deg and
    S_X -0.02..0.02 (five points each: what the stiffness fits need) on a coarse ring (10 deg over
    the contact), in this process. Checks what
    the report and results.json carry, and that the numbers are physical: free rolling between
    the loaded and unloaded radii, Fy opposing the slip angle, Fx with the slip ratio."""
    import json
    import shutil

    from workbench.parallel import SweepOptions
    from workbench.tire import roll

    models = tmp_path / "fe_models"
    shutil.copytree(ROOT / "fe_models", models)
    toml = models / "hoosier_lc0" / "tire.toml"
    toml.write_text(toml.read_text().replace(
        '[reproduce]                        # the virtual tests of `workbench reproduce` (the study\'s)',
        '[reproduce]\nrolling_slip_angles = "-2, -1, 0, 1, 2 deg"\n'
        'rolling_slip_ratios = [-0.02, -0.01, 0.0, 0.01, 0.02]'))
    monkeypatch.setattr(roll, "ROLL_MESH", {"contact_half_angle_rad": np.radians(20.0),
                                            "contact_element_angle_rad": np.radians(10.0),
                                            "coarse_element_angle_rad": np.radians(45.0)})
    out = tmp_path / "report"
    summary = pipeline.reproduce("hoosier_lc0", outdir=out, lab_data=ROOT / "lab_data", fe_models=models,
                                 progress=False, stages=["flat_track", "rolling"], cache=False,
                                 sweep=SweepOptions(serial=True))
    r = summary["stages"]["rolling"]
    assert r["slip_angles_deg"] == [-2.0, -1.0, 0.0, 1.0, 2.0]
    assert r["slip_ratios"] == [-0.02, -0.01, 0.0, 0.01, 0.02]
    assert len(r["rolling"]) == 2 and 2.0 < r["mu"]["value"] < 3.0
    for case in r["rolling"]:
        free = case["free_rolling"]
        assert free["loaded_radius_m"] < free["effective_radius_m"] < 0.2286 * 1.05
        # cornering points roll at the free-rolling spin (drive/brake points at SA 0 do not)
        fy = {p["slip_angle_deg"]: p["fy_N"] for p in case["sweep"]
              if p["omega_rad_s"] == free["omega_rad_s"]}
        assert fy[2.0] < 0 < fy[-2.0]                             # SAE: Fy opposes the slip angle
        assert case["cornering_stiffness_N_per_deg"] > 0 and case["longitudinal_stiffness_N"] > 0
    assert {x["test"] for x in r["validation"]["table_6_4"]} == {"cornering", "drive-brake"}
    html = (out / "index.html").read_text()
    assert "FE model vs flat-track tests" in html
    assert json.loads((out / "results.json").read_text())["stages"]["rolling"]["mu"] == r["mu"]


def test_reproduce_plan_carries_the_rolling_sweeps(tmp_path):
    """tire.toml [reproduce] rolling_slip_angles (with unit) and rolling_slip_ratios set the
    stage's sweeps; a ratio outside (-1, 1) is one line naming tire.toml."""
    import shutil

    from workbench.tire.model import read_tire_model

    model = tmp_path / "hoosier_lc0"
    shutil.copytree(ROOT / "fe_models" / "hoosier_lc0", model)
    toml = model / "tire.toml"
    text = toml.read_text()
    head = "[reproduce]                        # the virtual tests of `workbench reproduce` (the study's)"
    assert head in text
    toml.write_text(text.replace(head, '[reproduce]\nrolling_slip_angles = "-0.1, 0.1 rad"\n'
                                       'rolling_slip_ratios = [-0.05, 0.05]'))
    plan = read_tire_model(model).study_tests
    assert plan.rolling_slip_angles_deg == pytest.approx((-5.729578, 5.729578))
    assert plan.rolling_slip_ratios == (-0.05, 0.05)
    toml.write_text(text.replace(head, "[reproduce]\nrolling_slip_ratios = [0.5, 1.5]"))
    with pytest.raises(InputError, match="tire.toml.*rolling_slip_ratios") as exc:
        read_tire_model(model)
    assert "\n" not in str(exc.value)
