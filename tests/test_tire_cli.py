"""``workbench tire ...`` in-process: JSON of mesh and mass, VTU output, the solver-gated tests."""

import json
from pathlib import Path

import pytest

from workbench.cli import main

MODEL = str(Path(__file__).resolve().parents[1] / "fe_models" / "hoosier_lc0")


def test_tire_mass_json(capsys):
    assert main(["tire", "mass", MODEL, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["parts"]) == {"tread", "sidewall_top", "sidewall_middle", "sidewall_root",
                                 "bead_filler", "bead_coil"}
    assert out["mass_kg"] == pytest.approx(sum(out["parts"].values()))
    assert abs(out["mass_kg"] / 3.1888 - 1) < 0.10


def test_tire_mesh_json_and_vtu(capsys, tmp_path):
    assert main(["tire", "mesh", MODEL, "--out", str(tmp_path / "m.vtu"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["mesh3d"]["positive"] and out["wedge"]["positive"] and out["section"]["positive"]
    assert out["mesh3d"]["dofs"] == 3 * out["mesh3d"]["nodes"]
    assert {"bead_tie", "inner_surface", "tread_surface", "centre_plane"} <= set(out["node_sets"])
    for f in out["files"]:
        assert Path(f).stat().st_size > 1000


@pytest.mark.parametrize("action", ["inflate", "deflect"])
def test_virtual_tests_say_they_need_the_solver(action, capsys):
    assert main(["tire", action, MODEL]) == 2
    err = capsys.readouterr().err
    assert "needs the FE solver (issue 4)" in err and len(err.strip().splitlines()) == 1


def test_bad_model_folder_is_one_line(tmp_path, capsys):
    assert main(["tire", "mass", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "no tire.toml" in err and len(err.splitlines()) == 1
