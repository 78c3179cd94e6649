"""``workbench ttc`` in-process: JSON shapes, filters, fit/.tir, plot, compare, errors."""

import json
from pathlib import Path

import numpy as np
import pytest

from workbench.cli import main
from workbench.synthetic.ttc import SyntheticRunSpec, generate_run, write_dat, write_mat
from workbench.units import parse_quantity
from workbench.validation.magic_formula import sae_fy
from workbench.validation.tir import ranges_of, read_tir
from workbench.validation.tir_writer import write_tir

MODEL_DIR = Path(__file__).resolve().parents[1] / "fe_models" / "hoosier_lc0"
HMMWV = Path(__file__).resolve().parents[2] / "shared" / "data" / "tir_chrono" / "HMMWV_Pac02Tire.tir"

PSI = parse_quantity("1 psi", "pressure")
LBF = parse_quantity("1 lbf", "force")


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    corner = generate_run(SyntheticRunSpec(pressures_Pa=(10 * PSI, 12 * PSI), loads_N=(150 * LBF, 200 * LBF),
                                           ia_deg=(0.0, 2.0), seed=31))
    drive = generate_run(SyntheticRunSpec.drive_brake(seed=32))
    return corner, write_dat(corner, d / "corner.dat", "USCS"), write_mat(drive, d / "drive.mat", "SI"), d


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)   # stdout is pure JSON


def test_inspect(files, capsys):
    _, corner, drive, _ = files
    r = _json(capsys, ["ttc", "inspect", str(corner), "--json"])
    assert r["test"] == "cornering" and r["unit_system"] == "USCS" and r["synthetic"] is True
    assert len(r["conditions"]) == 8 and r["samples"] > 1000
    assert {c["channel"] for c in r["channels"]} >= {"ET", "SA", "FY", "FZ", "SR", "SL"}
    r = _json(capsys, ["ttc", "inspect", str(drive), "--json"])
    assert r["test"] == "drive-brake" and r["unit_system"] == "SI" and len(r["conditions"]) == 2


def test_curves_json_shape_cornering(files, capsys):
    gen, corner, _, _ = files
    r = _json(capsys, ["ttc", "curves", str(corner), "--pressure", "10psi", "--fz", "150lbf",
                       "--ia", "0 deg", "--json"])
    assert list(r) == ["curves"]
    assert [c["direction"] for c in r["curves"]] == ["up", "down", "mean"]
    keys = ["pressure_Pa", "load_N", "ia_deg", "direction", "slip_angle_deg", "fy_N",
            "cornering_stiffness_N_per_deg", "peak_mu"]
    for c in r["curves"]:
        assert sorted(c) == sorted(keys)
        assert c["pressure_Pa"] == pytest.approx(10 * PSI, rel=1e-3)
        assert c["load_N"] == pytest.approx(150 * LBF, rel=0.02) and abs(c["ia_deg"]) < 0.1
        sa, fy = np.array(c["slip_angle_deg"]), np.array(c["fy_N"])
        assert np.all(fy[sa > 3] < 0) and np.all(fy[sa < -3] > 0)      # SAE J670
        assert c["cornering_stiffness_N_per_deg"] > 0
    p = gen.tire.values()
    truth = -(sae_fy(p, 61, 150 * LBF, 1e-3, 0, 10 * PSI) - sae_fy(p, 61, 150 * LBF, -1e-3, 0, 10 * PSI)) / 2e-3
    assert r["curves"][2]["cornering_stiffness_N_per_deg"] == pytest.approx(truth, rel=0.02)
    everything = _json(capsys, ["ttc", "curves", str(corner), "--direction", "mean", "--json"])
    assert len(everything["curves"]) == 8


def test_curves_json_shape_drive_brake(files, capsys):
    _, _, drive, _ = files
    r = _json(capsys, ["ttc", "curves", str(drive), "--fz", "200 lbf", "--json"])
    keys = ["pressure_Pa", "load_N", "ia_deg", "direction", "slip_ratio", "fx_N",
            "longitudinal_stiffness_N", "peak_mu"]
    assert len(r["curves"]) == 3
    for c in r["curves"]:
        assert sorted(c) == sorted(keys)
        sr, fx = np.array(c["slip_ratio"]), np.array(c["fx_N"])
        assert np.all(fx[sr > 0.05] > 0) and np.all(fx[sr < -0.05] < 0)   # drive positive
        assert 2.2 < c["peak_mu"] < 2.8 and c["longitudinal_stiffness_N"] > 0


@pytest.fixture(scope="module")
def fitted(files):
    _, corner, drive, d = files
    out = d / "fit.tir"
    argv = ["ttc", "fit", str(corner), str(drive), "--tir", str(out), "--fnomin", "180 lbf",
            "--nompres", "10 psi", "--tire-model", str(MODEL_DIR), "--json"]
    return argv, out


def test_fit_writes_tir(fitted, capsys):
    argv, out = fitted
    r = _json(capsys, argv)
    assert r["admissible"] is True and r["synthetic"] is True and r["fittyp"] == 61
    assert max(e["rms_relative"] for e in r["curve_errors"]) < 0.02
    assert {e["force"] for e in r["curve_errors"]} == {"fy", "mz", "fx"}
    p = read_tir(out)
    assert p.fnomin_N == pytest.approx(180 * LBF) and p.coefficients["PKY1"] == r["coefficients"]["PKY1"]
    # R0 and kz from RL = R0 - Fz / kz (generator: R0 = 0.2286 m, kz = 1e5 N/m)
    assert r["unloaded_radius_m"] == pytest.approx(0.2286, rel=1e-3) == p.unloaded_radius_m
    assert r["vertical_stiffness_N_per_m"] == pytest.approx(1e5, rel=0.01)
    assert p.sections["VERTICAL"]["VERTICAL_STIFFNESS"] == pytest.approx(1e5, rel=0.01)
    # the file is complete: dimensions of the tire model, validity ranges of the data fitted
    assert p.sections["DIMENSION"]["WIDTH"] == pytest.approx(8.5 * 0.0254, rel=1e-12)
    rng = ranges_of(p)
    assert rng.pressure_Pa == pytest.approx((10 * PSI, 12 * PSI), rel=0.01)
    assert rng.load_N[0] == pytest.approx(150 * LBF, rel=0.03) and rng.load_N[1] == pytest.approx(200 * LBF, rel=0.03)
    assert rng.inclination_rad[1] == pytest.approx(np.radians(2.0), abs=np.radians(0.2))
    assert rng.slip_angle_rad[0] < -np.radians(5) and rng.slip_angle_rad[1] > np.radians(5)
    assert rng.slip_ratio[0] < -0.05 < 0.05 < rng.slip_ratio[1]
    assert p.model["PROPERTY_FILE_FORMAT"] == "USER" and "ANGLE                    = 'radian'" in out.read_text()


def test_plot_and_compare(files, fitted, capsys, tmp_path):
    _, corner, drive, d = files
    _, tir = fitted
    if not tir.exists():        # test_fit_writes_tir not run first (-k selection)
        assert main(fitted[0]) == 0
        capsys.readouterr()
    r = _json(capsys, ["ttc", "plot", str(drive), "--out", str(tmp_path), "--tir", str(tir), "--json"])
    paths = [tmp_path / f["path"] for f in r["figures"]]
    assert len(paths) == 1 + 2 and all(p.stat().st_size > 10_000 for p in paths)   # raw + 2 loads
    assert all("SYNTHETIC" in f["caption"] for f in r["figures"])
    r = _json(capsys, ["ttc", "compare", str(corner), str(corner), "--json"])
    assert len(r["comparisons"]) == 8
    assert all(c["area_error_percent"] == 0 and c["residual_sd_N"] == 0 for c in r["comparisons"])


def test_compare_run_with_tir(files, capsys, tmp_path):
    """The generator's own tire against its run: small table 6.4 errors on every condition; a
    truck tire's PAC2002 file against the same run: large ones. The run is the reference."""
    gen, corner, _, _ = files
    truth = write_tir(gen.tire, tmp_path / "truth.tir")
    r = _json(capsys, ["ttc", "compare", str(corner), str(truth), "--json"])
    assert r["version"].startswith("MF 6.1") and len(r["comparisons"]) == 8
    assert all(abs(c["area_error_percent"]) < 1.0 for c in r["comparisons"])
    assert all(c["stiffness_model"] == pytest.approx(c["stiffness_test"], rel=0.05) for c in r["comparisons"])
    if HMMWV.is_file():
        r = _json(capsys, ["ttc", "compare", str(corner), str(HMMWV), "--json"])
        assert all(abs(c["area_error_percent"]) > 30 for c in r["comparisons"])
    bad = tmp_path / "bad.tir"
    bad.write_text(truth.read_text().replace("[VERTICAL]", "[VERTICALS]"))
    assert main(["ttc", "compare", str(corner), str(bad), "--json"]) == 2
    err = capsys.readouterr()
    assert err.out == "" and err.err.count("\n") == 1 and f"{bad}:" in err.err


def test_errors_are_one_line_exit_2(files, capsys, tmp_path):
    _, corner, _, _ = files
    bad = tmp_path / "bad.dat"
    lines = corner.read_text().splitlines()
    bad.write_text("\n".join(lines[:3] + [lines[3][:20]]) + "\n")
    assert main(["ttc", "inspect", str(bad), "--json"]) == 2
    err = capsys.readouterr()
    assert err.out == "" and err.err.count("\n") == 1 and f"{bad}:4" in err.err
    assert main(["ttc", "curves", str(corner), "--fz", "300 lbf"]) == 2
    assert "no condition matches" in capsys.readouterr().err
    assert main(["ttc", "curves", str(corner), "--fz", "300"]) == 2
    assert "has no unit" in capsys.readouterr().err


def test_warmup_and_test_options(files, capsys):
    _, corner, _, _ = files
    r = _json(capsys, ["ttc", "inspect", str(corner), "--warmup", "45 s", "--json"])
    # the first condition (22-40 s) is dropped, the second (41-60 s) keeps its sweeps after 45 s
    assert r["warmup_end_s"] == 45.0 and len(r["conditions"]) == 7
    assert min(c["blocks_s"][0][0] for c in r["conditions"]) >= 45.0
    assert main(["ttc", "inspect", str(corner), "--test", "drive-brake"]) == 2
    assert "no sweep" in capsys.readouterr().err


def test_fit_from_a_start_file(files, fitted, capsys, tmp_path):
    _, corner, _, _ = files
    argv, tir = fitted
    if not tir.exists():
        assert main(argv) == 0
        capsys.readouterr()
    out = tmp_path / "refit.tir"
    r = _json(capsys, ["ttc", "fit", str(corner), "--start", str(tir), "--tir", str(out), "--json"])
    p = read_tir(out)
    assert p.fnomin_N == pytest.approx(180 * LBF)          # the start's reference values
    assert max(e["rms_relative"] for e in r["curve_errors"]) < 0.02
    assert r["vertical_stiffness_N_per_m"] == pytest.approx(1e5, rel=0.01)
    assert main(["ttc", "fit", str(corner), "--start", str(tir), "--fittyp", "52", "--tir", str(out)]) == 2
    assert "FITTYP 61" in capsys.readouterr().err


def test_compare_run_with_fe_rolling_json(files, capsys, tmp_path):
    """`ttc compare RUN ROLL.json`: FE sweeps made from the run's own Magic Formula (generator
    radii R_L = R0 - Fz/kz, R_e = R0 - Fz/(3 kz)) match it to noise; scaled by 1.1 they give
    table 6.4's +10 % area error and stiffness ratio 1.1; the run is the reference."""
    from test_fe_validation import mf_summary

    gen, corner, drive, _ = files
    radii = {L: (0.2286 - L / 1e5, 0.2286 - L / 3e5) for L in (150 * LBF, 200 * LBF)}

    def write(name, scale, loads=(150 * LBF, 200 * LBF)):
        path = tmp_path / name
        path.write_text(json.dumps([mf_summary(L, scale, tire=gen.tire, radii=radii[L]) for L in loads]))
        return path

    same, scaled = write("same.json", 1.0), write("scaled.json", 1.1)
    r = _json(capsys, ["ttc", "compare", str(corner), str(same), "--json"])
    rows = r["table_6_4"]
    assert [x["test"] for x in rows] == ["cornering"] * 2
    assert [x["load_N"] for x in rows] == pytest.approx([150 * LBF, 200 * LBF], rel=0.01)
    assert r["skipped"] == [f"drive-brake sweeps: {corner} is a cornering run"] and r["missing"] == []
    assert r["test_synthetic"] is True and r["mu"] == {"value": 2.5, "source": "command line (--mu)"}
    assert all(abs(x["area_error_percent"]) < 1.5 and x["stiffness_ratio"] == pytest.approx(1, abs=0.03)
               and abs(x["aligning"]["area_error_percent"]) < 5 for x in rows)
    r = _json(capsys, ["ttc", "compare", str(corner), str(scaled), "--json"])
    assert all(x["area_error_percent"] == pytest.approx(10, abs=1.5)
               and x["stiffness_ratio"] == pytest.approx(1.1, abs=0.03) for x in r["table_6_4"])
    r = _json(capsys, ["ttc", "compare", str(drive), str(same), "--json"])
    assert [x["slip_quantity"] for x in r["table_6_4"]] == ["sr_loaded", "sx_sae"] * 2
    assert [x["load_N"] for x in r["table_6_4"]] == pytest.approx([150 * LBF] * 2 + [200 * LBF] * 2, rel=0.01)
    # the study's single drive/brake curve joins the up sweep (SR < 0) to the down sweep: the
    # generator's hysteresis (0.004 in SR) takes 3 % of its area and, on SR, steepens it at the
    # join; on S_X the join lies off zero (SR = 0 there is S_X = R_e / R_L - 1)
    assert all(-5 < x["area_error_percent"] < -2 for x in r["table_6_4"])
    assert all(x["stiffness_ratio"] == pytest.approx(1, abs=0.05) for x in r["table_6_4"][1::2])
    renamed = tmp_path / "same.out"                                   # recognised by its content
    renamed.write_text(same.read_text())
    assert _json(capsys, ["ttc", "compare", str(corner), str(renamed), "--json"])["table_6_4"] == rows
    assert main(["ttc", "compare", str(corner), str(same)]) == 0      # text: the table and mu
    out = capsys.readouterr().out
    assert "SYNTHETIC test data" in out and "mu 2.5 (command line (--mu))" in out and "error %" in out
    # a load the run does not hold: one line, exit 2, nothing on stdout
    off = tmp_path / "off.json"
    off.write_text(json.dumps(mf_summary(300 * LBF, tire=gen.tire)))
    assert main(["ttc", "compare", str(corner), str(off), "--json"]) == 2
    err = capsys.readouterr()
    assert err.out == "" and err.err.count("\n") == 1 and "no test curve for the FE cornering" in err.err
    off.write_text(json.dumps({"comparisons": []}))
    assert main(["ttc", "compare", str(corner), str(off)]) == 2
    assert "not a rolling result" in capsys.readouterr().err
