"""`workbench reproduce` on the bundled data: report, results.json, synthetic labels."""

import json

import pytest

from workbench.cli import main

from conftest import HOOSIER_YEOH, ROOT


def test_reproduce_rubber_stage(tmp_path, capsys):
    out = tmp_path / "rep"
    code = main(["reproduce", "hoosier_lc0", "--out", str(out), "--lab-data", str(ROOT / "lab_data"),
                 "--stages", "rubber", "--json"])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    assert (out / "index.html").is_file()
    results = json.loads((out / "results.json").read_text())
    assert results == summary
    yeoh = results["stages"]["rubber"]["fits"]["yeoh"]
    for k, v in HOOSIER_YEOH.items():
        assert yeoh["parameters"][k]["value"] == pytest.approx(v, rel=0.04)
    assert yeoh["stable"] and results["stages"]["rubber"]["synthetic"]
    page = (out / "index.html").read_text()
    assert "SYNTHETIC DATA" in page and "table 4.1" in page.lower()
    for fig in ("materials_stress_stretch.png", "materials_mooney_rivlin.png", "materials_small_range_lesson.png"):
        assert (out / "figures" / fig).stat().st_size > 10_000
    assert (out / "materials" / "tread_yeoh.toml").is_file()


def test_unknown_stage_and_study(capsys, tmp_path):
    assert main(["reproduce", "hoosier_lc0", "--stages", "warp", "--out", str(tmp_path)]) == 2
    assert "unknown stage(s) warp" in capsys.readouterr().err
    assert main(["reproduce", "no_such_tire", "--out", str(tmp_path)]) == 2
    assert "no study 'no_such_tire'" in capsys.readouterr().err


def test_materials_plot(tmp_path, capsys):
    code = main(["materials", "plot", "--uniaxial", "hoosier_lc0/tensile", "--lab-data", str(ROOT / "lab_data"),
                 "--out", str(tmp_path), "--json"])
    assert code == 0
    figs = json.loads(capsys.readouterr().out)["figures"]
    assert len(figs) == 3 and all((tmp_path / f.split("/")[-1]).stat().st_size > 10_000 for f in figs)


def test_reproduce_flat_track_stage(tmp_path, capsys):
    out = tmp_path / "rep"
    code = main(["reproduce", "hoosier_lc0", "--out", str(out), "--lab-data", str(ROOT / "lab_data"),
                 "--stages", "flat_track", "--json"])
    assert code == 0
    s = json.loads(capsys.readouterr().out)["stages"]["flat_track"]
    assert s["synthetic"] and s["mf_admissible"]
    assert max(e["rms_relative"] for e in s["mf_curve_errors"]) < 0.02
    assert {c["test"] for c in s["comparisons"]} == {"cornering", "drive-brake"}
    assert "[LATERAL_COEFFICIENTS]" in (out / s["tir"]).read_text()
    page = (out / "index.html").read_text()
    assert "SYNTHETIC DATA" in page
    for img in ("cornering_run_raw_sweeps.png", "drive_brake_run_comparison_0.png"):
        assert f"figures/{img}" in page and (out / "figures" / img).is_file()


def test_reproduce_static_tire_stage(tmp_path, capsys):
    import tomllib

    out = tmp_path / "rep"
    assert main(["reproduce", "hoosier_lc0", "--out", str(out), "--lab-data", str(ROOT / "lab_data"),
                 "--stages", "static_tire", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)["stages"]["static_tire"]
    meta = tomllib.loads((ROOT / "lab_data/hoosier_lc0/load_deflection/dataset.toml").read_text())
    truth = meta["generator"]["static_rates_lbf_per_in"]
    static = {round(r["pressure_Pa"] / 6894.757): r for r in s["test_spring_rates"] if r["condition"] == "static"}
    for psi, rate in static.items():
        assert rate["spring_rate_N_per_m"] / 175.12684 == pytest.approx(truth[f"{psi}psi"], rel=0.02)
    page = (out / "index.html").read_text()
    assert "table 5.3 layout" in page and (out / "figures" / "load_deflection_model_vs_test.png").is_file()


@pytest.mark.heavy
def test_reproduce_coupon_stage_takes_the_rubber_card(tmp_path, capsys):
    """Rubber fit -> card -> coupon inverse: the cord modulus of the synthetic coupons (3415 MPa)
    comes back within 2 % with the workbench's own rubber card (about 6 minutes on 2 cores)."""
    out = tmp_path / "rep"
    assert main(["reproduce", "hoosier_lc0", "--out", str(out), "--lab-data", str(ROOT / "lab_data"),
                 "--stages", "rubber,coupon", "--json"]) == 0
    c = json.loads(capsys.readouterr().out)["stages"]["coupon"]
    assert c["rubber_card"] == "rubber stage fit" and c["synthetic"]
    assert c["cord_modulus_Pa"]["value"] == pytest.approx(3415e6, rel=0.02)
    assert set(c["predictions"]) == {"TC45D", "planar"}
    assert (out / "figures" / "coupon_predictions.png").is_file()
