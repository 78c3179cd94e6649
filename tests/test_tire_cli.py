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
    # the meshes inflate and deflect solve: the builder's FE model has these DOFs
    from workbench.tire.deflect import SWEEP_MESH
    from workbench.tire.model import build_tire, read_tire_model

    tire = read_tire_model(MODEL)
    assert out["wedge"]["fe_dofs"] == build_tire(tire, "wedge").model.n_dofs
    assert out["mesh3d"]["fe_dofs"] == build_tire(tire, "3d", SWEEP_MESH).model.n_dofs
    assert out["ring"] == "sweep" and out["mesh3d"]["ring_positions"] == 27
    for f in out["files"]:
        assert Path(f).stat().st_size > 1000


def test_inflate_json_shape(tmp_path, capsys):
    assert main(["tire", "inflate", MODEL, "--pressure", "10psi", "--json", "--out", str(tmp_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["pressure_Pa"] == pytest.approx(68947.57, rel=1e-6)
    assert len(out["midsurface"]["r_m"]) == len(out["midsurface"]["z_m"]) > 5
    assert 0 <= out["phb_max_rel_diff"] < 0.02
    assert all(Path(f).stat().st_size > 1000 for f in out["files"])


@pytest.mark.parametrize("argv, msg", [(["--pressure", "10"], "has no unit"),
                                       (["--pressure", "10 lbf"], "expected a pressure")])
def test_inflate_bad_pressure_is_one_line(argv, msg, capsys):
    assert main(["tire", "inflate", MODEL, *argv]) == 2
    err = capsys.readouterr().err
    assert msg in err and len(err.strip().splitlines()) == 1


def test_bad_model_folder_is_one_line(tmp_path, capsys):
    assert main(["tire", "mass", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "no tire.toml" in err and len(err.splitlines()) == 1
