"""`workbench reproduce` on the bundled data: report, results.json, synthetic labels."""

import json

import pytest
from conftest import HOOSIER_YEOH, ROOT

from workbench.cli import main


def yeoh_values(fit_summary):
    return {k: v["value"] for k, v in fit_summary["parameters"].items()}


def scaled_dataset(tmp_path, kind: str, factor: float):
    """A copy of lab_data/hoosier_lc0/<kind> in tmp_path/lab with every load (so every stress)
    x ``factor`` and its dataset.toml rewritten with the new files' SHA-256."""
    import tomllib

    from workbench.catalogue.datasets import write_dataset_toml

    src, dst = ROOT / "lab_data" / "hoosier_lc0" / kind, tmp_path / "lab" / "hoosier_lc0" / kind
    dst.mkdir(parents=True)
    meta = tomllib.loads((src / "dataset.toml").read_text())
    for f in meta["files"]:
        lines = (src / f["path"]).read_text().splitlines()
        first = lines.index("Time,Extension,Load") + 2             # after the units row
        rows = [r.split(",") for r in lines[first:] if r]
        (dst / f["path"]).write_text("\n".join(lines[:first] + [f"{t},{e},{float(w) * factor:.6g}"
                                                                for t, e, w in rows]) + "\n")
    write_dataset_toml(dst, meta)
    return tmp_path / "lab"


def cheap_fe_models(tmp_path):
    """fe_models copied with a cheap [reproduce] plan for hoosier_lc0: 10 psi to 150 lbf on a
    coarse mesh (14 k DOFs: 10 deg ring over +/-20 deg, 45 deg elsewhere, fewer columns)."""
    import shutil

    dst = tmp_path / "fe_models"
    shutil.copytree(ROOT / "fe_models", dst)
    toml = dst / "hoosier_lc0" / "tire.toml"
    text = toml.read_text()
    for old, new in (('pressures = "8, 10, 12, 14 psi"', 'pressures = "10 psi"'),
                     ('max_load = "250 lbf"', 'max_load = "150 lbf"'), ('ring = "sweep"', 'ring = "model"'),
                     ("tread = 10, sidewall_top = 6, sidewall_middle = 4, sidewall_root = 3, bead = 2",
                      "tread = 6, sidewall_top = 4, sidewall_middle = 3, sidewall_root = 2, bead = 2"),
                     ("cover = 2 }", "cover = 1 }"), ('contact_half_angle = "25 deg"', 'contact_half_angle = "20 deg"'),
                     ('contact_element_angle = "1.25 deg"', 'contact_element_angle = "10 deg"'),
                     ('coarse_element_angle = "12 deg"', 'coarse_element_angle = "45 deg"')):
        assert old in text
        text = text.replace(old, new)
    toml.write_text(text)
    return dst


def run_tire_stage(tmp_path, capsys, lab, stages):
    out = tmp_path / "rep"
    assert main(["reproduce", "hoosier_lc0", "--out", str(out), "--lab-data", str(lab), "--fe-models",
                 str(cheap_fe_models(tmp_path)), "--stages", stages, "--json"]) == 0
    capsys.readouterr()
    return json.loads((out / "results.json").read_text())["stages"], (out / "index.html").read_text()


def fitted_vs_published(tire):
    (rate,) = tire["spring_rates"]
    return rate["fitted_cards_N_per_m"] / rate["published_cards_N_per_m"] - 1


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
    # the FE card goes on by the stated rule, named by its dataset and the dataset's digest
    rubber = results["stages"]["rubber"]
    assert rubber["card_refused"] is None and "Drucker-stable" in rubber["card_rule"]
    from workbench.catalogue.datasets import dataset_digest, find_dataset
    from workbench.report import escape

    digest = dataset_digest(find_dataset("hoosier_lc0/tensile", ROOT / "lab_data"))
    assert rubber["dataset_sha256"] == digest and escape(rubber["card_rule"]) in page
    # ... and a user runs the tire on it: the card file keeps its origin
    assert main(["tire", "mass", str(ROOT / "fe_models" / "hoosier_lc0"), "--rubber-card",
                 str(out / "materials" / "tread_yeoh.toml"), "--json"]) == 0
    cards = json.loads(capsys.readouterr().out)["cards"]
    assert "fitted from hoosier_lc0/tensile" in cards["tread"]["origin"]["source"]
    assert cards["tread"]["parameters"] == yeoh_values(yeoh)
    assert cards["bead_filler"]["origin"]["how"] == "model file"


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


@pytest.mark.heavy
def test_tire_stage_takes_the_rubber_fit_of_a_stiffer_dataset(tmp_path, capsys):
    """Tensile stresses x 1.2: the rubber stage's Yeoh card is 1.2 x the study's and the tire
    stage's spring rate follows it. Measured on this coarse mesh with the study's card x 1.2:
    81.90 -> 84.00 N/mm (+2.6 %); the fit of the unscaled data is the study's card x 1.009
    (the synthetic specimens' mean scale factor), so the published-card rate of the same run is
    the unscaled one within about 0.1 %. About 4 minutes on 2 cores."""
    from workbench.catalogue.datasets import dataset_digest, find_dataset

    lab = scaled_dataset(tmp_path, "tensile", 1.2)
    stages, page = run_tire_stage(tmp_path, capsys, lab, "rubber,tire_model")
    fit = yeoh_values(stages["rubber"]["fits"]["yeoh"])
    for k, v in HOOSIER_YEOH.items():
        assert fit[k] == pytest.approx(1.2 * v, rel=0.04)
    digest = dataset_digest(find_dataset("hoosier_lc0/tensile", lab))
    assert digest != dataset_digest(find_dataset("hoosier_lc0/tensile", ROOT / "lab_data"))
    tire = stages["tire_model"]
    for region in ("tread", "sidewall_top", "sidewall_middle"):
        card = tire["cards"][region]
        assert card["parameters"] == fit and card["card"] == "hoosier_lc0_tread"
        assert card["origin"] | {"rule": ""} == {"how": "fitted", "source": "hoosier_lc0/tensile",
                                                 "sha256": digest, "card": "hoosier_lc0_tread", "rule": ""}
    assert tire["cards"]["sidewall_root"]["origin"]["how"] == "model file"
    assert tire["deflect"]["cards"] == tire["cards"]
    assert 0.015 < fitted_vs_published(tire) < 0.05
    assert "fitted from dataset hoosier_lc0/tensile" in page and digest[:12] in page
    assert "published cards" in page


@pytest.mark.heavy
def test_tire_stage_takes_the_cord_modulus_of_a_stiffer_coupon_dataset(tmp_path, capsys):
    """Coupon forces x 1.2 (the coupon models' own rubber card): the inverse fit's cord modulus
    rises above 1.2 x 3415 MPa (the rubber's share of the force stays) and enters the tire's
    cord card with the model's cord area and spacing; the spring rate follows (measured on this
    mesh with E x 1.2: 81.90 -> 84.77 N/mm, +3.5 %). About 5 minutes on 2 cores."""
    from workbench.catalogue.datasets import dataset_digest, find_dataset

    lab = scaled_dataset(tmp_path, "coupons", 1.2)
    stages, page = run_tire_stage(tmp_path, capsys, lab, "coupon,tire_model")
    E = stages["coupon"]["cord_modulus_Pa"]["value"]
    assert E > 1.15 * 3415e6
    cord = stages["tire_model"]["cards"]["carcass_cord"]
    assert cord["parameters"] == {"E": E, "area_m2": 0.2826e-6, "spacing_m": 0.838e-3}
    digest = dataset_digest(find_dataset("hoosier_lc0/coupons", lab))
    assert (cord["origin"]["how"], cord["origin"]["source"], cord["origin"]["sha256"]) == (
        "fitted", "hoosier_lc0/coupons", digest)
    assert stages["tire_model"]["cards"]["tread"]["origin"]["how"] == "model file"
    assert 0.02 < fitted_vs_published(stages["tire_model"]) < 0.08
    assert "fitted from dataset hoosier_lc0/coupons" in page
