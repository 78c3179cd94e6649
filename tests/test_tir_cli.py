"""``workbench tir show|eval`` in-process: JSON shapes, sign conventions in both axes, validity
warnings on stderr only, one-line errors with exit 2."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from workbench.cli import main
from workbench.validation.magic_formula import combined_forces, fx0, fy0
from workbench.validation.tir import read_tir

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "tir_chrono"
HMMWV = DATA / "HMMWV_Pac02Tire.tir"
FEDA = DATA / "335_65R22_5_G275MSA_40psi.tir"
pytestmark = pytest.mark.skipif(not HMMWV.is_file(), reason="shared .tir files not present")


def _run(capsys, argv, code=0):
    assert main(argv) == code
    out = capsys.readouterr()
    return (json.loads(out.out) if code == 0 and "--json" in argv else out.out), out.err


def test_show_json(capsys):
    r, err = _run(capsys, ["tir", "show", str(HMMWV), "--json"])
    assert err == ""
    assert r["version"].startswith("PAC2002") and r["fittyp"] == 52 and r["combined"] is True
    assert r["dimensions"] == {"unloaded_radius_m": 0.4699, "width_m": 0.3175, "aspect_ratio": 0.7,
                               "rim_radius_m": 0.20955, "rim_width_m": 0.20955}
    assert r["fnomin_N"] == 35000.0 and r["nompres_Pa"] == 800000.0
    assert r["validity"]["load_N"] == [1750.0, 78750.0] and r["validity"]["pressure_Pa"] is None
    assert r["coefficients"]["PKY1"] == -10.289 and r["defaulted"] == []
    r, _ = _run(capsys, ["tir", "show", str(FEDA), "--json"])
    assert r["fittyp"] == 5 and r["friction_ellipse"] is True and "QBZ10" in r["defaulted"]


def test_eval_json_shape_and_values(capsys):
    r, err = _run(capsys, ["tir", "eval", str(HMMWV), "--load", "20kN", "--slip-angle", "-8:8:4", "--json"])
    assert err == "" and list(r) == ["version", "axes", "points"] and r["axes"] == "iso-w"
    assert [p["slip_angle_deg"] for p in r["points"]] == [-8.0, -4.0, 0.0, 4.0, 8.0]
    assert all(list(p) == ["slip_angle_deg", "slip_ratio", "fx_N", "fy_N", "mz_Nm"] for p in r["points"])
    p = read_tir(HMMWV)
    want = fy0(p.values(), 52, 20000.0, np.radians([-8.0, -4.0, 0.0, 4.0, 8.0]), 0.0)
    assert [q["fy_N"] for q in r["points"]] == pytest.approx(list(want), rel=1e-12)
    # combined grid, slip angle outer, with camber and pressure options
    r, _ = _run(capsys, ["tir", "eval", str(HMMWV), "--load", "20000 N", "--slip-angle", "2,4",
                         "--slip-ratio", "-0.1:0.1:0.1", "--ia", "2deg", "--pressure", "8bar", "--json"])
    pts = r["points"]
    assert [(q["slip_angle_deg"], q["slip_ratio"]) for q in pts] == [
        (2.0, -0.1), (2.0, 0.0), (2.0, 0.1), (4.0, -0.1), (4.0, 0.0), (4.0, 0.1)]
    c = combined_forces(p.values(), 52, 20000.0, 0.1, math.radians(4.0), math.radians(2.0), 8e5)
    assert pts[5]["fx_N"] == pytest.approx(float(c["fx_N"]), rel=1e-12)
    assert pts[5]["mz_Nm"] == pytest.approx(float(c["mz_Nm"]), rel=1e-12)


@pytest.mark.parametrize("path", [HMMWV, FEDA], ids=["pac2002", "mf50"])
def test_sign_conventions_in_both_axes(capsys, path):
    """ISO-W: Fy < 0 and Mz > 0 for alpha > 0 (small). SAE J670: alpha, Fy and Mz flip, so
    Fy_sae(a) = -Fy_iso(-a), Mz_sae(a) = -Mz_iso(-a): Fy < 0 and Mz > 0 for SA > 0 there too;
    Fx, the slip ratio and the inclination are the same (Fx > 0 driving)."""
    argv = ["tir", "eval", str(path), "--load", "16kN", "--slip-angle", "-4:4:2", "--ia", "1 deg", "--json"]
    iso, _ = _run(capsys, argv)
    sae, _ = _run(capsys, argv + ["--axes", "sae"])
    assert sae["axes"] == "sae"
    I, S = iso["points"], sae["points"]
    for i, s in zip(I, S[::-1]):                 # S reversed: S[k] at -alpha of I[k]
        assert s["slip_angle_deg"] == -i["slip_angle_deg"]
        assert s["fy_N"] == pytest.approx(-i["fy_N"], rel=1e-12)
        assert s["mz_Nm"] == pytest.approx(-i["mz_Nm"], rel=1e-12)
        assert s["fx_N"] == pytest.approx(i["fx_N"], rel=1e-12)
    for pts in (I, S):
        at = {p["slip_angle_deg"]: p for p in pts}
        assert at[4.0]["fy_N"] < 0 < at[-4.0]["fy_N"]
        assert at[2.0]["mz_Nm"] > 0 > at[-2.0]["mz_Nm"]
    drive, _ = _run(capsys, ["tir", "eval", str(path), "--load", "16kN", "--slip-ratio", "-0.1,0.1",
                             "--json", "--axes", "sae"])
    assert drive["points"][0]["fx_N"] < 0 < drive["points"][1]["fx_N"]


def test_validity_warning_on_stderr_only(capsys):
    r, err = _run(capsys, ["tir", "eval", str(FEDA), "--load", "4000N", "--slip-angle", "-16:16:8",
                           "--pure", "--slip-ratio", "0.1", "--json"])
    assert len(r["points"]) == 5                       # evaluated anyway, and stdout is JSON
    lines = err.strip().splitlines()
    assert any("load 4000 N outside [VERTICAL_FORCE_RANGE] 8353 .. 23809 N" in x for x in lines)
    assert any("slip angle (ISO-W) -16, 16 deg outside [SLIP_ANGLE_RANGE]" in x for x in lines)
    assert any("slip ratio 0.1  outside [LONG_SLIP_RANGE] -0.8 .. 0  (5 of 5)" in x for x in lines)
    assert all(x.startswith("workbench: warning: ") for x in lines)


def test_friction_ellipse_combined_slip_not_built(capsys):
    _, err = _run(capsys, ["tir", "eval", str(FEDA), "--load", "16kN", "--slip-angle", "4",
                           "--slip-ratio", "0.1", "--json"], code=2)
    assert err.count("\n") == 1 and "FE_METHOD = 'YES'" in err and "not built" in err


def test_pure_slip_file_warns_at_combined_points(capsys, tmp_path):
    own = tmp_path / "own.tir"
    own.write_text(HMMWV.read_text().replace("USE_MODE                   = 4", "USE_MODE = 3"))
    r, err = _run(capsys, ["tir", "eval", str(own), "--load", "20kN", "--slip-angle", "4",
                           "--slip-ratio", "0.1", "--json"])
    assert "pure slip only (USE_MODE 3)" in err
    p = read_tir(own)
    assert r["points"][0]["fy_N"] == pytest.approx(float(fy0(p.values(), 52, 2e4, math.radians(4.0))), rel=1e-12)


BAD = [("truncated", lambda t: t[:t.index("PKY1")] + "PKY1                       =", "PKY1: expected a number"),
       ("wrong units", lambda t: t.replace("'meter'", "'furlong'"), "[UNITS] LENGTH = 'furlong' is not supported"),
       ("not a number", lambda t: t.replace("= 1.5874", "= 1.58.74"), "PCY1: expected a number"),
       ("missing section", lambda t: t.replace("[VERTICAL]", "[VERTICALS]"), "section [VERTICAL] missing")]


@pytest.mark.parametrize("name, edit, fragment", BAD, ids=[b[0] for b in BAD])
def test_bad_files_one_line_exit_2(capsys, tmp_path, name, edit, fragment):
    bad = tmp_path / "bad.tir"
    bad.write_text(edit(HMMWV.read_text()))
    for action in (["show"], ["eval"]):
        argv = ["tir", *action, str(bad), "--json"] + (["--load", "20kN"] if action == ["eval"] else [])
        out, err = _run(capsys, argv, code=2)
        assert out == "" and err.count("\n") == 1 and fragment in err
        assert err.startswith(f"workbench: error: {bad}:") and err.split(":")[3].isdigit()


def test_non_finite_forces_are_an_error(capsys, tmp_path):
    bad = tmp_path / "tiny.tir"
    bad.write_text(HMMWV.read_text().replace("FNOMIN                     = 35000", "FNOMIN = 1e-320"))
    out, err = _run(capsys, ["tir", "eval", str(bad), "--load", "30kN", "--slip-angle", "4", "--json"], code=2)
    assert out == "" and err.count("\n") == 1 and "non-finite forces at 1 of 1 points" in err


def test_grids_print_the_slips_as_given(capsys):
    """-0.3:0.3:0.1 passes through exactly 0 (not 5.6e-17) and prints -0.2, not -0.19999999999999998."""
    r, _ = _run(capsys, ["tir", "eval", str(HMMWV), "--load", "16kN", "--slip-ratio", "-0.3:0.3:0.1", "--json"])
    assert [p["slip_ratio"] for p in r["points"]] == [-0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3]
    assert r["points"][3]["fx_N"] == pytest.approx(float(fx0(read_tir(HMMWV).values(), 52, 16000.0, 0.0)), rel=1e-12)
    r, _ = _run(capsys, ["tir", "eval", str(HMMWV), "--load", "16kN", "--slip-angle", "-1:1:0.1", "--json"])
    assert [p["slip_angle_deg"] for p in r["points"]] == [round(-1 + 0.1 * k, 12) for k in range(21)]


def test_bad_options(capsys):
    _, err = _run(capsys, ["tir", "eval", str(HMMWV), "--load", "20", "--json"], code=2)
    assert "--load" in err and err.count("\n") == 1
    _, err = _run(capsys, ["tir", "eval", str(HMMWV), "--load", "2kN", "--slip-angle", "8:-8:4"], code=2)
    assert "STOP >= START" in err
