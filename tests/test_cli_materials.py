"""`workbench materials ...` in-process: JSON shape, cards, stability refusal, one-line errors."""

import json

import pytest
from conftest import ROOT, TRELOAR_FILES

from workbench.cli import main
from workbench.materials.card import read_card


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_fit_json_shape_and_card(capsys, tmp_path):
    card = tmp_path / "ogden.toml"
    code, out, err = run(capsys, "materials", "fit", "--uniaxial", str(TRELOAR_FILES["uniaxial"]),
                         "--planar", str(TRELOAR_FILES["planar"]), "--equibiaxial", str(TRELOAR_FILES["equibiaxial"]),
                         "--model", "ogden3", "--json", "--out", str(card), "--starts", "4",
                         "--density", "0.93 g/cm^3")
    assert code == 0, err
    s = json.loads(out)
    assert s["model"] == "ogden3"
    assert set(s["parameters"]) == {"mu1", "alpha1", "mu2", "alpha2", "mu3", "alpha3"}
    assert all(set(v) == {"value", "stderr"} for v in s["parameters"].values())
    assert set(s["modes"]) == {"uniaxial", "planar", "equibiaxial"}
    assert all(m["mean_rel_error"] < 0.07 for m in s["modes"].values())
    assert s["stable"] is True and len(s["stability_range"]) == 2
    c = read_card(card)
    assert c.model == "ogden3" and c.parameters["mu1"] == pytest.approx(s["parameters"]["mu1"]["value"])
    assert c.density_kg_per_m3 == pytest.approx(930.0)


def test_the_cards_density_comes_from_the_dataset_or_density(capsys, tmp_path):
    """A dataset's [specimen] density is the card's; a file with no dataset needs --density."""
    card = tmp_path / "yeoh.toml"
    code, out, err = run(capsys, "materials", "fit", "--uniaxial", "hoosier_lc0/tensile", "--range", "1.0:1.7",
                         "--lab-data", str(ROOT / "lab_data"), "--json", "--out", str(card))
    assert code == 0, err
    assert read_card(card).density_kg_per_m3 == 1122.0          # hoosier_lc0/tensile [specimen]
    code, out, err = run(capsys, "materials", "fit", "--uniaxial", str(TRELOAR_FILES["uniaxial"]),
                         "--model", "neo_hookean", "--out", str(tmp_path / "treloar.toml"))
    assert code == 2 and "no density for the card: give --density" in err and err.count("\n") == 1
    assert not (tmp_path / "treloar.toml").exists()


def test_unstable_fit_refuses_card(capsys, tmp_path):
    card = tmp_path / "mr.toml"
    code, out, _ = run(capsys, "materials", "fit", "--uniaxial", str(TRELOAR_FILES["uniaxial"]),
                       "--model", "mooney_rivlin", "--json", "--out", str(card))
    s = json.loads(out)
    assert code == 1 and s["stable"] is False and s["card"] is None and not card.exists()


def test_range_and_text_output(capsys):
    code, out, _ = run(capsys, "materials", "fit", "--uniaxial", str(TRELOAR_FILES["uniaxial"]),
                       "--model", "yeoh", "--range", "1.0:3.0")
    assert code == 0
    assert "yeoh fit (relative error), stretch 1.02..2.42" in out and "Drucker stable" in out


@pytest.mark.parametrize("argv, msg", [
    (["--model", "foo"], "unknown hyperelastic model 'foo'"),
    (["--range", "1.7"], "expected LO:HI"),
    (["--range", "2:1"], "need 0 < LO < HI"),
])
def test_bad_options_are_one_line_errors(capsys, argv, msg):
    code, out, err = run(capsys, "materials", "fit", "--uniaxial", str(TRELOAR_FILES["uniaxial"]), *argv)
    assert code == 2 and msg in err and err.count("\n") == 1 and "Traceback" not in err


def test_missing_file_is_one_line(capsys):
    code, _, err = run(capsys, "materials", "fit", "--uniaxial", "nope.csv")
    assert code == 2 and "nope.csv" in err and err.count("\n") == 1


def test_prony_cli(capsys, tmp_path):
    import numpy as np

    from workbench.materials.viscoelastic import prony_relaxation

    t = np.logspace(-7, -1, 50)
    y = prony_relaxation(t, (0.322, 0.125, 0.0893), (1.86e-5, 1.81e-4, 1.6e-3))
    f = tmp_path / "relax.csv"
    f.write_text("time_s,relaxation_ratio\n" + "\n".join(f"{a:.6e},{b:.8f}" for a, b in zip(t, y)))
    code, out, err = run(capsys, "materials", "prony", str(f), "--terms", "3", "--json",
                         "--out", str(tmp_path / "t71.csv"))
    assert code == 0, err
    s = json.loads(out)
    assert [round(x["g"], 3) for x in s["terms"]] == [0.322, 0.125, 0.089]
    assert (tmp_path / "t71.csv").read_text().startswith("term,g_i,tau_i_s")
    g = tmp_path / "bad.csv"
    g.write_text("time_s,relaxation_ratio\n0.1,abc\n")
    code, _, err = run(capsys, "materials", "prony", str(g))
    assert code == 2 and "bad.csv:2" in err
