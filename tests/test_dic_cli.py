"""``workbench dic ...`` in-process: synth -> run -> plot, sequences, bad inputs (exit 2)."""

import json

import numpy as np
import pytest

from workbench.cli import main
from workbench.io.dicexport import read_dic_export


def _json(capsys, argv):
    code = main(argv + ["--json"])
    out = capsys.readouterr().out
    assert code == 0, out
    return json.loads(out)


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    folder = tmp_path_factory.mktemp("synth")
    assert main(["dic", "synth", str(folder), "--size", "192x160", "--translate", "0.4,-0.3",
                 "--gradient", "0.01,0,0,-0.004", "--seed", "5"]) == 0
    return folder


def test_synth_run_plot(pair, tmp_path, capsys):
    assert "synthetic = true" in (pair / "dataset.toml").read_text()
    out = tmp_path / "FIELDS.csv"
    r = _json(capsys, ["dic", "run", str(pair / "ref.png"), str(pair / "def.png"), "--out",
                       str(out), "--scale", "0.05 mm", "--strain-window", "11"])
    assert r["synthetic"] is True and r["scale_m_per_px"] == pytest.approx(5e-5)
    assert r["points"] - r["failed"] > 250
    truth = 0.01 + 0.5 * 0.01 ** 2
    assert abs(r["mean_strain"]["exx"] - truth) < 150e-6
    assert abs(r["mean_strain"]["eyy"] - (-0.004 + 0.5 * 0.004 ** 2)) < 150e-6
    field = read_dic_export(out)
    assert field.scale_m_per_px == pytest.approx(5e-5)
    assert np.isnan(field.exx[field.failed]).all() and np.isfinite(field.corr[field.failed]).any()
    again = _json(capsys, ["dic", "run", str(pair / "ref.png"), str(pair / "def.png"), "--out",
                           str(tmp_path / "F2.csv"), "--known-length", "25 mm,500"])
    assert again["scale_m_per_px"] == pytest.approx(5e-5)
    png = tmp_path / "exx.png"
    p = _json(capsys, ["dic", "plot", str(out), "--image", str(pair / "ref.png"), "--mm",
                       "--quantity", "e1", "--out", str(png)])
    assert p["out"] == str(png) and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_sequence_incremental(tmp_path, capsys):
    folder = tmp_path / "seq"
    assert main(["dic", "synth", str(folder), "--size", "160x160", "--gradient", "0.08,0,0,0",
                 "--frames", "3", "--length-per-px", "0.02 mm"]) == 0
    capsys.readouterr()
    r = _json(capsys, ["dic", "sequence", str(folder), "--reference", "incremental",
                       "--out", str(tmp_path / "fields"), "--strain-window", "9"])
    assert [f["image"] for f in r["frames"]] == ["frame_001.png", "frame_002.png"]
    # the scale came from the dataset's metadata ([test] length_per_px)
    assert read_dic_export(tmp_path / "fields" / "FIELDS_frame_002.csv").scale_m_per_px == \
        pytest.approx(2e-5)
    for k, f in enumerate(r["frames"], start=1):
        e = 0.04 * k
        assert abs(f["mean_strain"]["exx"] - (e + e * e / 2)) < 300e-6
        assert (tmp_path / "fields" / f"FIELDS_frame_00{k}.csv").is_file()


def test_bad_inputs_exit_2_with_one_line(pair, tmp_path, capsys):
    small = tmp_path / "small.png"
    assert main(["dic", "synth", str(tmp_path / "s"), "--size", "100x100"]) == 0
    (tmp_path / "s" / "ref.png").rename(small)
    text = tmp_path / "not_an_image.png"
    text.write_text("hello")
    flat = tmp_path / "flat.png"
    import cv2
    cv2.imwrite(str(flat), np.full((160, 192), 90, np.uint8))
    out = str(tmp_path / "F.csv")
    cases = [
        (["dic", "run", str(pair / "ref.png"), str(small), "--out", out], "is 100x100 px"),
        (["dic", "run", str(pair / "ref.png"), str(text), "--out", out], "not a readable image"),
        (["dic", "run", str(pair / "ref.png"), str(pair / "def.png"), "--roi", "0,0,500,50",
          "--out", out], "not inside the 192x160 image"),
        (["dic", "run", str(flat), str(flat), "--out", out],
         "no subset correlated (357 textureless)"),
        (["dic", "plot", str(pair / "truth.csv"), "--mm", "--out", str(tmp_path / "a.png")],
         "--mm needs a scale"),
        (["dic", "run", str(pair / "ref.png"), str(pair / "def.png"), "--roi", "1,2,3",
          "--out", out], "expected 4 comma-separated numbers"),
        (["dic", "run", str(pair / "ref.png"), str(pair / "def.png"), "--known-length",
          "25,500", "--out", out], "has no unit"),
    ]
    for argv, message in cases:
        capsys.readouterr()
        assert main(argv) == 2, argv
        err = capsys.readouterr().err.strip().splitlines()[-1]
        assert err.startswith("workbench: error:") and message in err, err
    assert not (tmp_path / "F.csv").exists()


def test_compare_with_fe_field_json(tmp_path, capsys):
    from workbench.dic.compare import FESurfaceField
    from workbench.io.dicexport import DICField, write_fields_csv

    yy, xx = np.meshgrid(np.arange(20, 220, 8.0), np.arange(0, 1000, 8.0), indexing="ij")
    s = 40e-6                                       # 0.04 mm per px, FE origin at pixel (500, 120)
    exx = 0.05 + 2.0 * (xx - 500) * s
    n = xx.size
    write_fields_csv(DICField(exx=exx.ravel() + 0.002, eyy=np.full(n, -0.02), exy=np.zeros(n),
                              corr=np.ones(n), x_px=xx.ravel(), y_px=yy.ravel(), u_px=np.zeros(n),
                              v_px=np.zeros(n)), tmp_path / "FIELDS.csv")
    rng = np.random.default_rng(0)
    x, y = rng.uniform(-0.03, 0.03, 3000), rng.uniform(-0.006, 0.006, 3000)
    fe = FESurfaceField(x_m=x, y_m=y, values={"exx": 0.05 + 2.0 * x, "eyy": -0.02 + 0 * x},
                        sensors_m=((-0.015, 0.0), (0.0, 0.0), (0.015, 0.0)))
    (tmp_path / "fe.json").write_text(fe.to_json())
    r = _json(capsys, ["dic", "compare", str(tmp_path / "FIELDS.csv"), str(tmp_path / "fe.json"),
                       "--scale", "0.04 mm", "--origin-mm", "20,4.8", "--plot",
                       str(tmp_path / "cmp.png")])
    assert [s["x_m"] for s in r["sensors"]] == [-0.015, 0.0, 0.015]
    for s_ in r["sensors"]:
        assert abs(s_["difference"] - 0.002) < 1e-9 and s_["dic_points"] > 4
    assert abs(r["summary"]["exx"]["mean_difference"] - 0.002) < 1e-9
    assert (tmp_path / "cmp.png").is_file()
    # the sensors are the FE field's (its coupon model's); a field without any needs --sensors
    (tmp_path / "bare.json").write_text(FESurfaceField(x_m=x, y_m=y, values=fe.values).to_json())
    argv = ["dic", "compare", str(tmp_path / "FIELDS.csv"), str(tmp_path / "bare.json"), "--scale", "0.04 mm",
            "--origin-mm", "20,4.8"]
    assert main(argv) == 2 and "names no sensor points: give --sensors" in capsys.readouterr().err
    r = _json(capsys, argv + ["--sensors", "5,0"])
    assert [s["x_m"] for s in r["sensors"]] == [0.005]
    (tmp_path / "bad.json").write_text('{"x": 1}')
    assert main(["dic", "compare", str(tmp_path / "FIELDS.csv"), str(tmp_path / "bad.json"),
                 "--scale", "0.04 mm", "--origin-mm", "0,0"]) == 2
    assert "not an FE surface field" in capsys.readouterr().err
    assert main(["dic", "compare", str(tmp_path / "FIELDS.csv"), str(tmp_path / "fe.json"),
                 "--origin-mm", "0,0"]) == 2
    assert "no physical scale" in capsys.readouterr().err
