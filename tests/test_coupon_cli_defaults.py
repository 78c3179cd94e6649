"""Coupon commands find their data through the catalogue, not the working directory (issue 13):
the default dataset id and model folder resolve from any folder; a wrong id is one line."""

import json

from workbench.cli import main


def test_coupon_plot_defaults_resolve_from_another_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["coupon", "plot", "--out", str(tmp_path / "c.png"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["curves"] == 10 and (tmp_path / "c.png").stat().st_size > 10_000


def test_unknown_coupon_dataset_is_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["coupon", "plot", "--data", "nope/coupons", "--out", str(tmp_path / "c.png")]) == 2
    err = capsys.readouterr().err.strip()
    assert "no dataset 'nope/coupons'" in err and "\n" not in err
    assert not (tmp_path / "c.png").exists()
