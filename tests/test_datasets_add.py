"""`workbench datasets new-tire` and `datasets add`: a second tire through `reproduce` without code.

The data are copies of the example tire's files; the Yeoh fit of the copied tensile file must
recover the generator's parameters times that file's scale factor (both in the example's
dataset.toml), which proves the copy was read as the original.
"""

from __future__ import annotations

import json
import shutil
import tomllib
from pathlib import Path

import pytest

from workbench.catalogue.datasets import find_dataset
from workbench.catalogue.ingest import check_dataset
from workbench.cli import main
from workbench.records import sha256_file

REPO = Path(__file__).resolve().parent.parent
EXAMPLE = REPO / "lab_data" / "hoosier_lc0"


def _truth(name: str) -> tuple[dict, float]:
    meta = tomllib.loads((EXAMPLE / "tensile" / "dataset.toml").read_text())
    entry = next(f for f in meta["files"] if f["path"] == name)
    return {k.removesuffix("_Pa"): v for k, v in meta["truth"].items() if k.endswith("_Pa")}, entry["scale_factor"]


@pytest.fixture()
def root(tmp_path):
    """A tmp root with lab_data/ and fe_models/ holding a tire made by new-tire."""
    lab, models = tmp_path / "lab_data", tmp_path / "fe_models"
    assert main(["datasets", "new-tire", "tire2", "--lab-data", str(lab), "--fe-models", str(models)]) == 0
    return tmp_path


def _listing(folder: Path) -> list[str]:
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*"))


def test_new_tire_marks_every_value_and_keeps_the_template_values(root):
    text = (root / "fe_models" / "tire2" / "tire.toml").read_text()
    new = tomllib.loads(text)
    template = tomllib.loads((REPO / "fe_models" / "hoosier_lc0" / "tire.toml").read_text())
    assert new["tire"] == {"name": "tire2"}
    # the template's own weighed mass and the study's published results for it are not copied
    assert "weighed" in template["tire"] and "published" in template and "published" not in new
    assert {k: v for k, v in new.items() if k != "tire"} == {
        k: v for k, v in template.items() if k not in ("tire", "published")}
    for table in ("dimensions", "carcass", "thickness", "bead"):
        lines = [line for line in text.split(f"[{table}]")[1].split("\n[")[0].splitlines()
                 if "=" in line and not line.lstrip().startswith("#") and not line.rstrip().endswith('.toml"')]
        assert lines and all("ESTIMATE" in line for line in lines), table
    cards = sorted(p.name for p in (root / "fe_models" / "tire2" / "materials").glob("*.toml"))
    assert cards == sorted(p.name for p in (REPO / "fe_models" / "hoosier_lc0" / "materials").glob("*.toml"))
    assert sorted(p.name for p in (root / "lab_data" / "tire2").iterdir()) == \
        ["coupons", "flat_track", "load_deflection", "tensile"]
    assert main(["datasets", "new-tire", "tire2", "--lab-data", str(root / "lab_data"),
                 "--fe-models", str(root / "fe_models")]) == 2


def test_add_copies_parses_hashes_and_refuses(root, tmp_path, capsys):
    lab = root / "lab_data"
    raw = tmp_path / "incoming" / "TR-3_session4.csv"
    raw.parent.mkdir()
    shutil.copyfile(EXAMPLE / "tensile" / "TR-3_session4.csv", raw)
    before = sha256_file(raw), raw.stat().st_mtime_ns
    assert main(["datasets", "add", "tensile", str(raw), "--tire", "tire2", "--lab-data", str(lab),
                 "--meta", "operator=lab A", "--meta", "test.standard=ASTM D412"]) == 0
    assert (sha256_file(raw), raw.stat().st_mtime_ns) == before          # the original is only read
    ds = find_dataset("tire2/tensile", lab)
    (entry,) = ds.files
    assert entry.sha256 == before[0] == sha256_file(lab / "tire2" / "tensile" / raw.name)
    assert entry.attributes["operator"] == "lab A" and ds.test["standard"] == "ASTM D412"
    assert entry.attributes["parsed"]["gauge_length_m"] == pytest.approx(0.033)
    assert ds.synthetic is True          # the copied file's header says Synthetic,true: kept honest
    assert all(c.hash_ok and c.parsed for c in check_dataset(ds))
    capsys.readouterr()

    state = _listing(lab)
    twin = tmp_path / "incoming" / "twin.csv"
    shutil.copyfile(raw, twin)
    bad = tmp_path / "incoming" / "cut.csv"
    bad.write_text(raw.read_text()[:300])
    cases = [([str(raw)], "already in tire2/tensile"), ([str(twin)], "same bytes as 'TR-3_session4.csv'"),
             ([str(bad)], "row has 1 cells"), ([str(tmp_path / "none.csv")], "file not found")]
    for files, message in cases:
        assert main(["datasets", "add", "tensile", *files, "--tire", "tire2", "--lab-data", str(lab)]) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1, err
        assert _listing(lab) == state                  # no staging folder, copy or toml edit left
    # one good and one bad file in one call: neither is added
    good = tmp_path / "incoming" / "TR-4_session4.csv"
    shutil.copyfile(EXAMPLE / "tensile" / "TR-4_session4.csv", good)
    assert main(["datasets", "add", "tensile", str(good), str(bad), "--tire", "tire2", "--lab-data", str(lab)]) == 2
    assert _listing(lab) == state
    assert main(["datasets", "add", "tensile", str(good), "--tire", "nosuch", "--lab-data", str(lab)]) == 2
    assert "new-tire nosuch" in capsys.readouterr().err
    coupon = tmp_path / "incoming" / "TC0D-1.csv"
    shutil.copyfile(EXAMPLE / "coupons" / "TC0D-1.csv", coupon)
    assert main(["datasets", "add", "coupons", str(coupon), "--tire", "tire2", "--lab-data", str(lab)]) == 2
    assert "coupons files need --meta coupon=" in capsys.readouterr().err
    assert main(["datasets", "add", "coupons", str(coupon), "--tire", "tire2", "--lab-data", str(lab),
                 "--meta", "coupon=TC0D"]) == 0
    assert find_dataset("tire2/coupons", lab).files[0].attributes["coupon"] == "TC0D"


def test_new_tire_reproduces_rubber_and_flat_track(root, tmp_path, capsys):
    lab = root / "lab_data"
    for kind, name, meta in (("tensile", "TR-3_session4.csv", ["--meta", "specimen.density=1.15 g/cm^3"]),
                             ("flat_track", "cornering_run.dat", [])):
        src = tmp_path / name
        shutil.copyfile(EXAMPLE / kind / name, src)
        assert main(["datasets", "add", kind, str(src), "--tire", "tire2", "--lab-data", str(lab), *meta]) == 0
    capsys.readouterr()
    out = root / "reports" / "tire2"
    assert main(["reproduce", "tire2", "--stages", "rubber,flat_track", "--lab-data", str(lab),
                 "--fe-models", str(root / "fe_models"), "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert set(summary["stages"]) == {"rubber", "flat_track"}
    truth, scale = _truth("TR-3_session4.csv")
    fitted = summary["stages"]["rubber"]["fits"]["yeoh"]["parameters"]
    for name, value in truth.items():
        assert fitted[name]["value"] == pytest.approx(scale * value, rel=0.02), name
    assert summary["stages"]["flat_track"]["dataset"] == "tire2/flat_track"
    assert (out / "index.html").is_file() and (out / "flat_track" / "tire2_fit.tir").is_file()
    assert json.loads((out / "results.json").read_text())["stages"]["rubber"]["dataset"] == "tire2/tensile"
    assert "with density 1.15 g/cm^3 and K/G" in summary["stages"]["rubber"]["card_rule"]
    card = tomllib.loads((out / summary["stages"]["rubber"]["card"]).read_text())
    assert card["material"]["density_kg_per_m3"] == pytest.approx(1150.0)


def test_a_rubber_card_needs_the_tensile_datasets_density(root, tmp_path, capsys):
    src = tmp_path / "TR-3_session4.csv"
    shutil.copyfile(EXAMPLE / "tensile" / src.name, src)
    lab = str(root / "lab_data")
    assert main(["datasets", "add", "tensile", str(src), "--tire", "tire2", "--lab-data", lab]) == 0
    capsys.readouterr()
    assert main(["reproduce", "tire2", "--stages", "rubber", "--lab-data", lab,
                 "--fe-models", str(root / "fe_models"), "--out", str(root / "reports" / "tire2")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[-1].endswith("tire2/tensile: no [specimen] density (with its unit, e.g. density = "
                            "\"1.15 g/cm^3\"): the rubber card needs the specimens' density")
    assert "Traceback" not in "\n".join(err)
