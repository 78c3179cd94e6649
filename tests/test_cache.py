"""Cached stages: nothing changed -> the report from the cache, the same results.json; one changed
input -> only the stages that read it re-run; an interrupted store leaves no entry.

The code-version part of the key is pinned here (other people edit the package while tests run);
:func:`test_code_version_follows_the_source` checks that part on its own.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import time
import tomllib
from pathlib import Path

import pytest
import tomli_w

import workbench.cache
from workbench.cache import StageCache, digest_json, tree_digest
from workbench.cli import main
from workbench.pipeline import stage_inputs
from workbench.stages import Context

EXAMPLE = Path(__file__).resolve().parent.parent / "lab_data" / "hoosier_lc0"


@pytest.fixture()
def study(tmp_path, monkeypatch):
    """A tmp lab-data root with part of the example's tensile and flat-track datasets (copies,
    their dataset.toml cut to those files: a fast rubber fit)."""
    monkeypatch.setattr(workbench.cache, "code_version", lambda: "test+pinned")
    for kind, keep in (("tensile", "TR-3_session4.csv"), ("flat_track", "cornering_run.dat")):
        folder = tmp_path / "lab_data" / "t" / kind
        folder.mkdir(parents=True)
        meta = tomllib.loads((EXAMPLE / kind / "dataset.toml").read_text())
        meta["files"] = [f for f in meta["files"] if f["path"] == keep]
        (folder / "dataset.toml").write_text(tomli_w.dumps(meta))
        shutil.copyfile(EXAMPLE / kind / keep, folder / keep)
    (tmp_path / "fe_models").mkdir()
    return tmp_path


def _run(root: Path, capsys, *extra) -> tuple[int, dict, str]:
    code = main(["reproduce", "t", "--lab-data", str(root / "lab_data"), "--fe-models", str(root / "fe_models"),
                 "--out", str(root / "rep"), "--stages", "rubber,flat_track", "--json", *extra])
    out, err = capsys.readouterr()
    return code, (json.loads(out) if code == 0 else {}), err


def _hashes(folder: Path) -> dict[str, str]:
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file() and ".cache" not in p.parts}


def test_unchanged_inputs_rerender_from_the_cache(study, capsys):
    code, first, err = _run(study, capsys)
    assert code == 0 and "rubber: ran" in err and "flat_track: ran" in err
    rep = study / "rep"
    results = (rep / "results.json").read_bytes()
    outputs = _hashes(rep)
    assert {"figures/materials_stress_stretch.png", "materials/tread_yeoh.toml", "flat_track/t_fit.tir"} <= set(outputs)
    shutil.rmtree(rep / "figures")           # restored from the cache entries, byte for byte
    t0 = time.perf_counter()
    code, second, err = _run(study, capsys)
    elapsed = time.perf_counter() - t0
    assert code == 0 and "rubber: from the cache" in err and "flat_track: from the cache" in err
    assert elapsed < 5.0
    assert (rep / "results.json").read_bytes() == results and second == first
    assert {k: v for k, v in _hashes(rep).items() if k != "index.html"} == \
        {k: v for k, v in outputs.items() if k != "index.html"}
    page = (rep / "index.html").read_text()
    assert "Predictions and fits against the tests" in page and "cache key " + first["inputs"]["rubber"]["key"] in page
    assert "t/tensile/TR-3_session4.csv" in page and "SYNTHETIC DATA" in page
    assert first["inputs"]["rubber"]["datasets"]["tensile"]["files"]["TR-3_session4.csv"] == \
        hashlib.sha256((study / "lab_data/t/tensile/TR-3_session4.csv").read_bytes()).hexdigest()

    code, third, err = _run(study, capsys, "--force", "flat_track")
    assert "rubber: from the cache" in err and "flat_track: ran" in err and third == first


def test_a_changed_tensile_file_reruns_rubber_only(study, capsys):
    code, first, _ = _run(study, capsys)
    assert code == 0
    ds = study / "lab_data" / "t" / "tensile"
    data = ds / "TR-3_session4.csv"
    old_hash = hashlib.sha256(data.read_bytes()).hexdigest()
    data.write_bytes(data.read_bytes() + b"\n")       # a changed file (the reader skips blank lines)
    new_hash = hashlib.sha256(data.read_bytes()).hexdigest()

    code, _, err = _run(study, capsys)               # its hash no longer matches: refused loudly
    assert code == 2 and "Traceback" not in err and err.rstrip("\n").splitlines()[-1].startswith("workbench: error:")
    assert "TR-3_session4.csv" in err and "differs from dataset.toml" in err

    toml = ds / "dataset.toml"
    toml.write_text(toml.read_text().replace(old_hash, new_hash))   # the dataset re-recorded
    code, second, err = _run(study, capsys)
    assert code == 0 and "rubber: ran" in err and "flat_track: from the cache" in err
    assert second["inputs"]["rubber"]["key"] != first["inputs"]["rubber"]["key"]
    assert second["inputs"]["flat_track"] == first["inputs"]["flat_track"]
    # the same stretch-stress data: the fit is unchanged to the last digit
    assert second["stages"]["rubber"]["fits"] == first["stages"]["rubber"]["fits"]


def test_an_interrupted_store_leaves_no_entry(study, capsys, monkeypatch):
    code, first, _ = _run(study, capsys)
    shutil.rmtree(study / "rep" / ".cache")
    results = (study / "rep" / "results.json").read_bytes()
    copies = []
    real = shutil.copyfile

    def copy_then_die(src, dst, *a, **k):
        copies.append(dst)
        if len(copies) == 2:
            raise KeyboardInterrupt
        return real(src, dst, *a, **k)

    monkeypatch.setattr(workbench.cache.shutil, "copyfile", copy_then_die)
    assert _run(study, capsys)[0] == 130
    monkeypatch.setattr(workbench.cache.shutil, "copyfile", real)
    assert not [p for p in (study / "rep" / ".cache").rglob("*") if p.is_dir() and p.parent.name == "rubber"]
    assert (study / "rep" / "results.json").read_bytes() == results     # the page of the last full run
    code, again, err = _run(study, capsys)
    assert code == 0 and "rubber: ran" in err and again == first


def test_keys_follow_the_declared_upstream(study):
    ctx = Context("t", study / "lab_data", study / "rep", study / "fe_models")
    a = stage_inputs(ctx, "coupon", {"rubber": "a" * 64})
    b = stage_inputs(ctx, "coupon", {"rubber": "b" * 64})
    assert a["upstream"] == {"rubber": "a" * 64} and digest_json(a) != digest_json(b)
    assert stage_inputs(ctx, "coupon", {})["upstream"] == {"rubber": None}        # rubber not run
    assert stage_inputs(ctx, "coupon", {"rubber": None}) is None    # rubber ran but is not keyed
    assert stage_inputs(ctx, "no_such_stage", {}) is None
    rubber = stage_inputs(ctx, "rubber", {})
    assert rubber["datasets"]["tensile"]["id"] == "t/tensile" and rubber["models"] == {}


def test_code_version_follows_the_source(tmp_path):
    (tmp_path / "pkg" / "__pycache__").mkdir(parents=True)
    (tmp_path / "pkg" / "a.py").write_text("x = 1\n")
    first = tree_digest(tmp_path / "pkg")
    (tmp_path / "pkg" / "__pycache__" / "a.cpython-311.pyc").write_bytes(b"\0")
    assert tree_digest(tmp_path / "pkg") == first
    (tmp_path / "pkg" / "a.py").write_text("x = 2\n")
    assert tree_digest(tmp_path / "pkg") != first
    assert tree_digest(tmp_path / "none") is None
    assert workbench.cache.code_version().startswith(workbench.__version__ + "+")


def test_store_refuses_what_does_not_pickle(tmp_path):
    cache = StageCache(tmp_path)
    why = cache.store("s", "k" * 64, lambda: 0, {})
    assert why and "does not pickle" in why and cache.load("s", "k" * 64) is None
