"""DIC against FE from the CLI (issue 13): a coupon virtual test writes its surface field,
``dic run`` correlates the bundled synthetic planar pair, ``dic compare`` reads both; the
``dic`` stage of ``workbench reproduce`` does the same. The images were rendered through the FE
displacement field (workbench.synthetic.dic_planar), so the checks have a known answer."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from workbench.catalogue.datasets import find_dataset
from workbench.cli import main
from workbench.dic.images import dataset_pair
from workbench.dic.speckle import AffineMotion, FieldMotion
from workbench.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
LAB = ROOT / "lab_data"


def test_field_motion_reproduces_an_affine_motion():
    """Linear interpolation is exact for an affine field: FieldMotion from scattered samples of
    an AffineMotion gives its displacement and its inverse (fixed point) to 1e-6 px."""
    affine = AffineMotion(translation_px=(1.5, -0.7), gradient=((0.08, 0.01), (-0.02, -0.03)),
                          centre_px=(50.0, 40.0))
    rng = np.random.default_rng(3)
    X, Y = rng.uniform(-20, 120, 400), rng.uniform(-20, 100, 400)
    u, v = affine.displacement(X, Y)
    field = FieldMotion(X, Y, u, v)
    x, y = np.meshgrid(np.linspace(10, 90, 9), np.linspace(10, 70, 7))
    np.testing.assert_allclose(field.displacement(x, y), affine.displacement(x, y), atol=1e-9)
    np.testing.assert_allclose(field.inverse(x, y), affine.inverse(x, y), atol=1e-6)


def test_bundled_pair_reads_and_its_truth_is_the_fe_field(tmp_path, capsys):
    """truth.csv holds the FE field (mesh x2, the generator's) on the DIC grid: compared with the
    FE surface field that `coupon simulate --surface-field` writes, it differs only by
    interpolation (< 1e-5 rms): the image frame in dataset.toml is the one the images use."""
    ds = find_dataset("hoosier_lc0/dic", LAB)
    assert ds.synthetic
    pair = dataset_pair(ds)
    assert pair.coupon == "planar" and pair.scale_m_per_px == pytest.approx(1e-4)
    fe = tmp_path / "fe.json"
    assert main(["coupon", "simulate", str(ROOT / "fe_models/coupons/planar.toml"), "--refine", "2",
                 "--surface-field", str(fe), "--json"]) == 0
    capsys.readouterr()
    ox, oy = (1e3 * o for o in pair.frame.origin_m)
    assert main(["dic", "compare", str(Path(ds.root) / "truth.csv"), str(fe),
                 f"--origin-mm={ox},{oy}", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)["summary"]
    for q in ("exx", "eyy", "exy"):
        assert summary[q]["points"] > 1000
        assert summary[q]["rms_difference"] < 1e-5


def test_dic_run_and_compare_on_the_bundled_pair(tmp_path, capsys):
    """The chain a user runs: the DIC of the pair recovers the FE strain (default FE mesh) at the
    gauge centre within 0.002 and over the window within 0.006 rms (the strain plane fits
    smooth the FE's peaks near the grips); E_yy and E_xy within 3e-4 rms."""
    ds = find_dataset("hoosier_lc0/dic", LAB)
    pair = dataset_pair(ds)
    fields, fe = tmp_path / "fields.csv", tmp_path / "fe.json"
    assert main(["coupon", "simulate", str(ROOT / "fe_models/coupons/planar.toml"),
                 "--surface-field", str(fe)]) == 0
    capsys.readouterr()
    assert main(["dic", "run", str(pair.reference), str(pair.deformed), "--scale", "0.1 mm",
                 "--strain-window", str(pair.strain_window), "--out", str(fields), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["synthetic"] is True     # from the pair's dataset
    ox, oy = (1e3 * o for o in pair.frame.origin_m)
    assert main(["dic", "compare", str(fields), str(fe), f"--origin-mm={ox},{oy}",
                 "--sensors=0,0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    centre = out["sensors"][0]
    assert 0.07 < centre["fe"] < 0.09 and abs(centre["difference"]) < 2e-3
    assert out["summary"]["exx"]["rms_difference"] < 6e-3
    assert out["summary"]["eyy"]["rms_difference"] < 3e-4
    assert out["summary"]["exy"]["rms_difference"] < 3e-4


def test_reproduce_runs_the_dic_stage(tmp_path):
    from workbench.pipeline import reproduce

    summary = reproduce("hoosier_lc0", outdir=tmp_path / "report", lab_data=LAB,
                        fe_models=ROOT / "fe_models", progress=False, stages=["dic"])
    dic = summary["stages"]["dic"]
    assert dic["synthetic"] is True and "coupon model card" in dic["fe_source"]
    assert dic["strain_error"]["exx"]["rms_difference"] < 6e-3
    assert abs(dic["sensors"][0]["difference"]) < 2e-3
    html = (tmp_path / "report" / "index.html").read_text()
    assert "DIC of the planar coupon" in html and "synthetic" in html.lower()
    assert "FE engine" in html and "--engine sfepy" in html and "engine kernel" in html
    assert (tmp_path / "report" / "figures" / "dic_planar_along_pull.png").is_file()


def _copy(tmp_path):
    dst = tmp_path / "hoosier_lc0" / "dic"
    shutil.copytree(LAB / "hoosier_lc0" / "dic", dst)
    return dst


def test_a_changed_image_is_refused_naming_it(tmp_path):
    dst = _copy(tmp_path)
    (dst / "planar_def.png").write_bytes((dst / "planar_def.png").read_bytes()[:-10])
    with pytest.raises(InputError, match="planar_def.png.*sha256 differs"):
        dataset_pair(find_dataset("hoosier_lc0/dic", tmp_path))


@pytest.mark.parametrize("old, new, message", [
    ('length_per_px = "0.1 mm"', 'length_per_px = "-0.1 mm"', "length_per_px"),
    ("flip_y = true", 'flip_y = "yes"', "flip_y must be true or false"),
    ("subset_px = 31", "subset_px = 30", "subset size must be an odd"),
    ("strain_window = 7", "strain_window = 2.5", "strain_window must be an integer"),
    ('coupon = "planar"', "coupon = 3", "coupon must name"),
])
def test_bad_pair_metadata_is_one_line_naming_dataset_toml(tmp_path, old, new, message):
    dst = _copy(tmp_path)
    toml = dst / "dataset.toml"
    text = toml.read_text()
    assert old in text
    toml.write_text(text.replace(old, new))
    with pytest.raises(InputError, match=message) as exc:
        dataset_pair(find_dataset("hoosier_lc0/dic", tmp_path))
    assert "dataset.toml" in str(exc.value) and "\n" not in str(exc.value)
