"""lab_data catalogue: list/show/check, hash mismatches, unparsable files, resolve_input, CLI --json."""

import json
import shutil
from pathlib import Path

import pytest
from conftest import ROOT, TRELOAR_FILES

from workbench.catalogue.datasets import (find_dataset, list_datasets, load_dataset, resolve_input,
                                          write_dataset_toml)
from workbench.catalogue.ingest import check_dataset
from workbench.cli import main

MALFORMED = Path(__file__).parent / "data" / "malformed"
SOURCE = ROOT / "lab_data" / "hoosier_lc0" / "tensile" / "TR-1_session2.csv"


def _meta(files, **extra):
    return {"dataset": {"title": "test data", "synthetic": False, "source": "tests", "format": "tensile"},
            **extra, "files": files}


@pytest.fixture
def lab(tmp_path):
    """A lab_data folder with a raw-frame dataset and a plain stress-stretch one."""
    frame = tmp_path / "rubber" / "frame"
    frame.mkdir(parents=True)
    shutil.copy(SOURCE, frame / "run.csv")
    write_dataset_toml(frame, _meta([{"path": "run.csv", "specimen": "TR-1", "session": "2"}]))
    plain = tmp_path / "rubber" / "treloar"
    plain.mkdir()
    shutil.copy(TRELOAR_FILES["planar"], plain / "ps.csv")
    write_dataset_toml(plain, _meta([{"path": "ps.csv"}], test={"mode": "pure shear"}))
    return tmp_path


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_list_show_check(lab):
    ds = list_datasets(lab)
    assert [d.id for d in ds] == ["rubber/frame", "rubber/treloar"]
    d = find_dataset("rubber/treloar", lab)
    assert d.test["mode"] == "pure shear" and d.files[0].path == "ps.csv" and len(d.files[0].sha256) == 64
    assert all(c.hash_ok and c.parsed for x in ds for c in check_dataset(x))


def test_hash_mismatch_is_detected(lab, capsys):
    p = lab / "rubber" / "frame" / "run.csv"
    p.write_bytes(p.read_bytes().replace(b"Date,2026-12-13", b"Date,2026-12-14", 1))
    (c,) = check_dataset(find_dataset("rubber/frame", lab))
    assert not c.hash_ok and c.parsed and "differs from dataset.toml" in c.message
    code, out, err = run(capsys, "datasets", "--lab-data", str(lab), "check", "--json")
    report = json.loads(out)
    assert code == 1 and report["ok"] is False and err == ""
    assert report["datasets"]["rubber/frame"][0]["hash_ok"] is False
    assert report["datasets"]["rubber/treloar"][0]["hash_ok"] is True


def test_missing_file_reported(lab):
    (lab / "rubber" / "frame" / "run.csv").unlink()
    (c,) = check_dataset(find_dataset("rubber/frame", lab))
    assert (c.hash_ok, c.parsed, c.message) == (False, False, "file missing")


def test_malformed_corpus_through_datasets_check(tmp_path, capsys):
    folder = tmp_path / "bad" / "corpus"
    shutil.copytree(MALFORMED, folder)
    names = sorted(p.name for p in folder.glob("*.csv"))
    write_dataset_toml(folder, _meta([{"path": n} for n in names]))
    code, out, err = run(capsys, "datasets", "--lab-data", str(tmp_path), "check", "bad/corpus", "--json")
    checks = json.loads(out)["datasets"]["bad/corpus"]
    assert code == 1 and err == "" and len(checks) == len(names) == 10
    for c in checks:
        assert c["hash_ok"] and not c["parsed"], c
        assert c["message"].startswith(str(folder / c["path"])) and "\n" not in c["message"]
    faults = {c["path"]: c["message"] for c in checks}
    assert "unknown unit 'furlong'" in faults["unknown_unit.csv"]
    assert "unloading-only" in faults["unloading_only.csv"]
    code, out, _ = run(capsys, "datasets", "--lab-data", str(tmp_path), "check")
    assert code == 1 and "problems found" in out and "FAILED" in out


def test_cli_list_and_show_json(lab, capsys):
    code, out, _ = run(capsys, "datasets", "--lab-data", str(lab), "list", "--json")
    rows = json.loads(out)["datasets"]
    assert code == 0 and [r["id"] for r in rows] == ["rubber/frame", "rubber/treloar"]
    assert rows[0]["files"] == 1 and rows[0]["synthetic"] is False
    code, out, _ = run(capsys, "datasets", "--lab-data", str(lab), "show", "rubber/frame", "--json")
    shown = json.loads(out)
    assert code == 0 and shown["files"][0]["attributes"] == {"specimen": "TR-1", "session": "2"}
    code, out, _ = run(capsys, "datasets", "--lab-data", str(lab), "show", "rubber/frame")
    assert "rubber/frame: test data" in out and "synthetic: no" in out


def test_bad_catalogue_input_is_one_line_exit_2(lab, capsys):
    code, out, err = run(capsys, "datasets", "--lab-data", str(lab), "show", "rubber/none")
    assert code == 2 and out == "" and err.count("\n") == 1 and "no dataset 'rubber/none'" in err
    (lab / "rubber" / "treloar" / "dataset.toml").write_text('[dataset]\ntitle = "x"\n')
    code, _, err = run(capsys, "datasets", "--lab-data", str(lab), "list")
    assert code == 2 and "[dataset] lacks 'synthetic'" in err and "Traceback" not in err


def test_resolve_input_file_folder_and_id(lab):
    f = lab / "rubber" / "treloar" / "ps.csv"
    ((path, ds),) = resolve_input(str(f), lab)
    assert path == f and ds.id == "rubber/treloar"
    assert [p.name for p, _ in resolve_input(str(lab / "rubber" / "frame"), lab)] == ["run.csv"]
    assert [p.name for p, _ in resolve_input("rubber/frame", lab)] == ["run.csv"]
    with pytest.raises(Exception, match="neither a file nor a dataset id"):
        resolve_input("rubber/nothing", lab)


def test_repository_lab_data_checks(capsys):
    code, out, _ = run(capsys, "datasets", "--lab-data", str(ROOT / "lab_data"), "check",
                       "hoosier_lc0/tensile", "--json")
    report = json.loads(out)
    assert code == 0 and report["ok"] and len(report["datasets"]["hoosier_lc0/tensile"]) == 6
    assert load_dataset(ROOT / "lab_data/hoosier_lc0/tensile/dataset.toml").synthetic
