"""FE rolling sweeps against flat-track curves (table 6.4), without running the FE: the rolling
results are built from known curves (a straight line, the synthetic Magic Formula) and every
number checked against its hand-computed value."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from workbench.errors import InputError
from workbench.metrics.curves import SlipSweep
from workbench.synthetic.ttc import synthetic_tire
from workbench.units import parse_quantity
from workbench.validation.fe_validation import (FE_TIR_LABEL, apparent_mu, fe_magic_formula, fe_sweeps,
                                                is_rolling_json, read_rolling_json, validate, write_fe_tir)
from workbench.validation.magic_formula import sae_fx, sae_fy, sae_mz

MODEL_DIR = Path(__file__).resolve().parents[1] / "fe_models" / "hoosier_lc0"
PSI = parse_quantity("1 psi", "pressure")
LBF = parse_quantity("1 lbf", "force")
V = parse_quantity("25 mph", "velocity")
R_L, R_E = 0.2200, 0.2250          # loaded and effective radius of the made-up rolling tire
SA = np.array([-12, -9, -6, -4, -2, -1, -0.5, 0.5, 1, 2, 4, 6, 9, 12.0])
#: loaded SR (eq. 6.4); S_X = (1 + SR) R_e / R_L - 1 lies 0.023 higher, so the brake side
#: needs SR to -0.05 for five S_X points within |S_X| <= 0.03 (the stiffness's window)
SR = np.array([-0.15, -0.1, -0.07, -0.05, -0.04, -0.03, -0.02, -0.01, 0.0, 0.01, 0.02, 0.03, 0.06, 0.1, 0.15])


def rolling_summary(load_N, fy, mz, fx, pressure_Pa=10 * PSI, mu=2.5, source="command line (--mu)",
                    radii=(R_L, R_E)):
    """A `workbench tire roll --json` document at SA, then SR (loaded definition), with forces
    given as functions of the slip angle (deg) and of S_X; the free-rolling point at SA = 0;
    ``radii``: (R_L, R_e)."""
    r_l, r_e = radii
    omega0 = -V / r_e

    def point(sa, omega):
        sr, sx = abs(omega) * r_l / V - 1, abs(omega) * r_e / V - 1
        return {"slip_angle_deg": sa, "slip_ratio": sr, "sr_loaded": sr, "sx_sae": sx, "omega_rad_s": omega,
                "fx_N": fx(sx) if sa == 0 else 0.0, "fy_N": fy(sa), "fz_N": -load_N, "mx_Nm": 0.0,
                "my_Nm": 0.0, "mz_Nm": mz(sa), "sticking_fraction": 0.5, "newton_iterations": 4}

    free = point(0.0, omega0)
    corner = sorted([point(float(a), omega0) for a in SA] + [free], key=lambda p: p["slip_angle_deg"])
    drive = sorted([point(0.0, -(1 + float(s)) * V / r_l) for s in SR] + [free],
                   key=lambda p: p["sr_loaded"])
    return {"pressure_Pa": pressure_Pa, "load_N": load_N, "speed_m_per_s": V,
            "free_rolling": {"omega_rad_s": omega0, "effective_radius_m": r_e, "loaded_radius_m": r_l,
                             "torque_Nm": 0.0, "newton_iterations": 5},
            "sweep": corner + drive, "cornering_stiffness_N_per_deg": None,
            "longitudinal_stiffness_N": None, "slip_ratio_definition": "loaded",
            "mu": {"value": mu, "source": source}}


def mf_summary(load_N, scale=1.0, tire=None, **kw):
    """A rolling summary whose forces are ``scale`` x the Magic Formula ``tire`` (default the
    synthetic flat-track tire) at 10 psi, IA 0."""
    p = (tire or synthetic_tire()).values()
    return rolling_summary(load_N, lambda a: scale * float(sae_fy(p, 61, load_N, a, 0.0, 10 * PSI)),
                           lambda a: scale * float(sae_mz(p, 61, load_N, a, 0.0, 10 * PSI)),
                           lambda k: scale * float(sae_fx(p, 61, load_N, k, 0.0, 10 * PSI)), **kw)


def as_test(s: SlipSweep, scale=1.0, **changes) -> SlipSweep:
    """A 'flat-track' curve made from an FE sweep (same points), forces scaled."""
    return dataclasses.replace(s, direction="study", source="synthetic", force_N=s.force_N * scale,
                               mz_Nm=s.mz_Nm * scale, **changes)


def test_sweeps_of_a_rolling_summary():
    s = mf_summary(150 * LBF)
    corner, by_sr, by_sx = fe_sweeps(s)
    assert (corner.test, corner.slip_quantity, by_sr.slip_quantity, by_sx.slip_quantity) == \
        ("cornering", "slip_angle_deg", "sr_loaded", "sx_sae")
    assert all(c.direction == "steady" and c.source == "simulated" and c.ia_deg == 0.0 for c in (corner, by_sr, by_sx))
    # the free-rolling point once in each curve: SA = 0 in cornering, S_X = 0 in drive/brake
    assert np.array_equal(corner.slip, np.sort(np.r_[SA, 0.0]))
    assert by_sr.slip.size == by_sx.slip.size == SR.size + 1 and np.all(np.diff(by_sx.slip) > 0)
    assert np.count_nonzero(by_sx.slip == 0.0) == 1
    # eqs. 6.3 / 6.4 at the same spin: (1 + S_X) / (1 + SR) = R_e / R_L
    assert np.allclose((1 + by_sx.slip) / (1 + by_sr.slip), R_E / R_L, rtol=1e-12)
    assert by_sr.slip[by_sx.slip == 0.0][0] == pytest.approx(R_L / R_E - 1, rel=1e-12)
    assert len(corner.mz_Nm) == corner.slip.size and len(by_sr.mz_Nm) == 0
    assert corner.provenance.parameters["mu"] == 2.5 and "--mu" in corner.provenance.parameters["mu_source"]
    assert corner.speed_m_per_s == V and corner.load_N == 150 * LBF
    only_corner = dict(s, sweep=[p for p in s["sweep"] if p["slip_angle_deg"] != 0 or p["sx_sae"] == 0])
    assert [c.test for c in fe_sweeps(only_corner)] == ["cornering"]


def test_linear_curves_hand_computed():
    """Fy = -100 SA (test) and -110 SA (FE) over +/-12 deg: eq. 6.1 gives exactly +10 %, the
    stiffnesses 100 and 110 N/deg, the residual mean 0 (odd) and SD 10 x SD(SA)."""
    s = rolling_summary(150 * LBF, fy=lambda a: -110.0 * a, mz=lambda a: 2.0 * a, fx=lambda k: 4000.0 * k)
    corner = fe_sweeps(s)[0]
    test = as_test(corner, scale=100.0 / 110.0)
    r = validate([corner], [test])
    assert r.missing == () and len(r.comparisons) == 1
    row = r.comparisons[0].summary()
    assert row["area_error_percent"] == pytest.approx(10.0, abs=1e-9)
    assert row["stiffness_model"] == pytest.approx(110.0, rel=1e-9)
    assert row["stiffness_test"] == pytest.approx(100.0, rel=1e-9)
    assert row["stiffness_ratio"] == pytest.approx(1.1, rel=1e-9)
    assert row["residual_mean_N"] == pytest.approx(0.0, abs=1e-9)
    assert row["residual_sd_N"] == pytest.approx(10.0 * np.std(test.slip, ddof=1), rel=1e-9)
    assert row["peak_force_model_N"] == pytest.approx(1320.0) and row["peak_force_test_N"] == pytest.approx(1200.0)
    assert row["peak_mu_model"] == pytest.approx(1320.0 / (150 * LBF))
    assert row["slip_range_model"] == row["slip_range_test"] == [-12.0, 12.0]
    a = row["aligning"]      # Mz = 2 SA (FE) against 2 SA / 1.1 (test)
    assert a["area_error_percent"] == pytest.approx(10.0, abs=1e-9)
    assert a["aligning_stiffness_model_Nm_per_deg"] == pytest.approx(2.0, rel=1e-9)
    assert a["aligning_stiffness_test_Nm_per_deg"] == pytest.approx(2.0 / 1.1, rel=1e-9)
    assert r.summary()["mu"] == {"value": 2.5, "source": "command line (--mu)"}
    assert r.test_synthetic is True
    json.dumps(r.summary(), allow_nan=False)


@pytest.mark.parametrize("scale", [1.0, 1.1])
def test_magic_formula_sweeps_scaled(scale):
    """FE = scale x test on the same points: area error 100 (scale - 1) %, stiffness and peak mu
    ratios = scale, residual mean and SD (scale - 1) x the test's mean and SD, for every curve."""
    fe = fe_sweeps(mf_summary(150 * LBF, scale=scale))
    tests = [as_test(s, scale=1.0 / scale) for s in fe]
    r = validate(fe, tests)
    assert r.missing == () and [c.comparison.test.slip_quantity for c in r.comparisons] == \
        ["slip_angle_deg", "sr_loaded", "sx_sae"]
    for c in r.comparisons:
        row, ref = c.summary(), c.comparison.test.force_N
        assert row["area_error_percent"] == pytest.approx(100 * (scale - 1), abs=1e-9)
        assert row["stiffness_ratio"] == pytest.approx(scale, rel=1e-9)
        assert row["peak_mu_model"] / row["peak_mu_test"] == pytest.approx(scale, rel=1e-12)
        assert row["residual_mean_N"] == pytest.approx((scale - 1) * np.mean(ref), abs=1e-9)
        assert row["residual_sd_N"] == pytest.approx((scale - 1) * np.std(ref, ddof=1), abs=1e-9)
    k = r.comparisons[0].summary()["stiffness_test"]      # the MF's own C_alpha at SA = 0
    p = synthetic_tire().values()
    truth = -(sae_fy(p, 61, 150 * LBF, 1e-4, 0, 10 * PSI) - sae_fy(p, 61, 150 * LBF, -1e-4, 0, 10 * PSI)) / 2e-4
    assert k == pytest.approx(truth, rel=0.01)


def _coarse(sweep):
    """The sweep without its slip angles in (0, 2] deg: only SA = 0 in the stiffness's window."""
    keep = (np.abs(sweep.slip) > 2.0) | (sweep.slip == 0.0)
    return dataclasses.replace(sweep, slip=sweep.slip[keep], force_N=sweep.force_N[keep], mz_Nm=sweep.mz_Nm[keep])


def test_missing_condition_is_one_line_not_guessed():
    fe = fe_sweeps(mf_summary(150 * LBF))
    at_200 = [as_test(s, load_N=200 * LBF) for s in fe]
    at_12psi = [as_test(s, pressure_Pa=12 * PSI) for s in fe]
    r = validate(fe, at_200 + at_12psi)
    assert r.comparisons == () and len(r.missing) == 3
    assert all("\n" not in m and m.startswith("no test curve for the FE ") for m in r.missing)
    assert "cornering slip_angle_deg at 68.9 kPa, 667 N" in r.missing[0] and "890 N" in r.missing[0]
    # the FE's S_X curve has a partner only on S_X: a test on SR alone leaves it missing
    r = validate(fe, [as_test(fe[1])])
    assert len(r.comparisons) == 1 and len(r.missing) == 2
    # too coarse near zero for the stiffness (no slip angle within 2 deg but 0): said in one
    # line, not compared
    r = validate([_coarse(fe[0])], [as_test(fe[0])])
    assert r.comparisons == () and "not comparable" in r.missing[0] and "both sides of zero" in r.missing[0]


def test_different_mu_refused_and_empty():
    fe = fe_sweeps(mf_summary(150 * LBF)) + fe_sweeps(mf_summary(200 * LBF, mu=2.4))
    with pytest.raises(InputError, match="different friction"):
        validate(fe, [])
    with pytest.raises(InputError, match="no FE sweep"):
        validate([], [])


def test_apparent_mu():
    fe = fe_sweeps(mf_summary(150 * LBF)) + fe_sweeps(mf_summary(200 * LBF))
    tests = [as_test(s) for s in fe] + [as_test(fe[0], scale=9.0, ia_deg=2.0)]
    mu, source = apparent_mu(tests, 10 * PSI)
    # IA 2 deg left out; the drive/brake curves once (on SR; on S_X the same forces)
    peaks = [np.max(np.abs(s.force_N)) / s.load_N for s in fe if s.slip_quantity != "sx_sae"]
    assert len(peaks) == 4 and mu == pytest.approx(np.mean(peaks), rel=1e-12) and 2.2 < mu < 2.8
    assert "4 cornering and drive-brake curves" in source and "667 N, 890 N" in source
    with pytest.raises(InputError, match="friction coefficient is unknown"):
        apparent_mu(tests, 14 * PSI)


def test_rolling_json_files(tmp_path):
    doc = [mf_summary(150 * LBF), mf_summary(200 * LBF)]
    path = tmp_path / "roll.json"
    path.write_text(json.dumps(doc))
    got = read_rolling_json(path)
    assert [(c.test, round(c.load_N)) for c in got] == [(t, L) for L in (667, 890) for t in ("cornering",) + ("drive-brake",) * 2]
    assert str(path) in got[0].provenance.inputs and is_rolling_json(doc) and is_rolling_json(doc[0])
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"curves": []}))
    with pytest.raises(InputError) as e:
        read_rolling_json(bad)
    assert str(e.value).startswith(f"{bad}: not a rolling result") and "\n" not in str(e.value)
    bad.write_text("{")
    with pytest.raises(InputError, match="not JSON"):
        read_rolling_json(bad)
    broken = mf_summary(150 * LBF)
    del broken["sweep"][3]["sx_sae"]
    bad.write_text(json.dumps(broken))
    with pytest.raises(InputError, match="without 'sx_sae'"):
        read_rolling_json(bad)


def rolling_record(s: dict):
    """The RollingResult whose summary is the document ``s`` (cornering points: at omega_0)."""
    from workbench.tire.roll import FreeRolling, RollingPoint, RollingResult

    keys = ("slip_angle_deg", "sr_loaded", "sx_sae", "omega_rad_s", "fx_N", "fy_N", "fz_N", "mx_Nm", "my_Nm",
            "mz_Nm", "sticking_fraction", "newton_iterations")
    pts = [RollingPoint(**{k: p[k] for k in keys}, axle_torque_Nm=0.0) for p in s["sweep"]]
    f = s["free_rolling"]
    free = next(p for p in pts if p.slip_angle_deg == 0 and p.omega_rad_s == f["omega_rad_s"])
    # the sweep lists the cornering points (at omega_0), then the drive/brake ones, free rolling in both
    corner = tuple(pts[:sum(p.omega_rad_s == f["omega_rad_s"] for p in pts) - 1])
    return RollingResult(pressure_Pa=s["pressure_Pa"], load_N=s["load_N"], speed_m_per_s=s["speed_m_per_s"],
                         mu=s["mu"]["value"], mu_source=s["mu"]["source"], slip_tolerance=5e-4, inertia=True,
                         free=FreeRolling(f["omega_rad_s"], f["effective_radius_m"], f["loaded_radius_m"], 0.0, free),
                         cornering=corner, drive_brake=tuple(pts[len(corner):]), definition="loaded", n_dofs=10,
                         time_s=1.0, time_split_s={})


def test_rolling_record_json_round_trip(tmp_path):
    """The rolling record's own JSON (roll.json) gives the same sweeps as its summary."""
    s = mf_summary(150 * LBF)
    rec = rolling_record(s)
    assert len(rec.cornering) == SA.size + 1 and len(rec.drive_brake) == SR.size + 1
    path = tmp_path / "roll.json"
    path.write_text(rec.to_json())
    from_file, direct = read_rolling_json(path), fe_sweeps(rec)
    for a, b, c in zip(from_file, direct, fe_sweeps(s), strict=True):
        assert np.array_equal(a.slip, c.slip) and np.array_equal(a.force_N, c.force_N)
        assert np.array_equal(b.slip, c.slip) and np.array_equal(b.force_N, c.force_N)


def test_fe_tir_from_magic_formula_sweeps(tmp_path):
    """The MF fit of FE sweeps made from a known MF recovers it, and its .tir says it is FE-derived."""
    from workbench.tire.dimensions import read_dimensions
    from workbench.validation.tir import read_tir

    fe = fe_sweeps(mf_summary(150 * LBF)) + fe_sweeps(mf_summary(200 * LBF))
    dims = read_dimensions(MODEL_DIR)
    fit = fe_magic_formula(fe, dims)
    assert fit.admissible and fit.worst_rms_relative() < 0.01
    assert {e.force for e in fit.curve_errors} == {"fy", "mz", "fx"}
    out = write_fe_tir(fit, fe, tmp_path / "fe.tir", "hoosier_lc0", dims)
    text = out.read_text()
    assert FE_TIR_LABEL in text and "mu = 2.5 (command line (--mu))" in text
    p = read_tir(out)
    assert p.unloaded_radius_m == pytest.approx(dims.rim_radius_m + dims.aspect_ratio * dims.width_m, rel=1e-12)
    assert p.sections["DIMENSION"]["WIDTH"] == pytest.approx(dims.width_m, rel=1e-12)
    truth = synthetic_tire().values()
    for load in (150 * LBF, 200 * LBF):   # the file's cornering stiffness is the MF's
        k = lambda v: -(sae_fy(v, 61, load, 1e-4, 0, 10 * PSI) - sae_fy(v, 61, load, -1e-4, 0, 10 * PSI)) / 2e-4  # noqa: E731
        assert k(p.values()) == pytest.approx(k(truth), rel=0.01)


def test_fe_fit_of_a_coarse_sweep_is_refused_in_one_line():
    fe = fe_sweeps(mf_summary(150 * LBF))[:1]
    with pytest.raises(InputError, match="too coarse for a Magic Formula fit: no points on both sides"):
        fe_magic_formula([_coarse(fe[0])])
