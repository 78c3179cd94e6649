"""Real .tir files (Project Chrono's PAC2002 HMMWV and MF-Tyre 5.0 FED-Alpha files, see
../shared/data/tir_chrono/PROVENANCE.md) and the workbench's own written file: read, evaluated
against the Pacejka 2012 section 4.3.2 equations written out by hand, unit conversion, combined
slip, and the written file's completeness.

The hand computations take the coefficients as printed in the files (copied here, not read by the
module) at the nominal load Fz = FNOMIN LFZO (dfz = 0), zero inclination and nominal pressure,
where (4.E9)-(4.E49) reduce to the lines below.
"""

import math
from pathlib import Path

import numpy as np
import pytest

from workbench import __version__
from workbench.errors import InputError, NotBuiltError
from workbench.metrics.curves import SlipSweep
from workbench.synthetic.ttc import synthetic_tire
from workbench.tire.dimensions import TireDimensions
from workbench.validation.magic_formula import combined_forces, fx0, fy0, mz0, pure_forces
from workbench.validation.tir import ValidityRanges, parse_tir, ranges_of, read_tir
from workbench.validation.tir_writer import validity_ranges, write_tir

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "tir_chrono"
HMMWV = DATA / "HMMWV_Pac02Tire.tir"
FEDA = DATA / "335_65R22_5_G275MSA_40psi.tir"
pytestmark = pytest.mark.skipif(not HMMWV.is_file(), reason="shared .tir files not present")

#: as printed in HMMWV_Pac02Tire.tir (PAC2002, no FITTYP)
HMMWV_C = dict(FNOMIN=35000.0, LFZO=0.580904846, R0=0.4699,
               PCX1=1.7204, PDX1=0.77751, PEX1=0.46659, PEX4=2.6509e-006, PKX1=14.848,
               PHX1=-0.00088873, PVX1=-5.5714e-007,
               PCY1=1.5874, PDY1=0.73957, PEY1=0.37562, PEY3=0.29168, PKY1=-10.289, PKY2=3.3343,
               PHY1=0.0056509, PVY1=0.015216,
               QBZ1=5.8978, QBZ9=10.637, QBZ10=0.0, QCZ1=1.4982, QDZ1=0.085549, QDZ6=-0.0013373,
               QEZ1=-0.0084519, QEZ4=4.3583, QHZ1=0.0085657)
#: as printed in 335_65R22_5_G275MSA_40psi.tir (MF-Tyre 5.0, FITTYP 5; no QBZ10: 0)
FEDA_C = dict(FNOMIN=16929.0, LFZO=1.0, R0=0.4987,
              PCX1=1.4, PDX1=0.98412, PEX1=-6.9271, PEX4=0.0, PKX1=8.5834, PHX1=0.0, PVX1=-0.0,
              PCY1=1.5328, PDY1=-0.70977, PEY1=0.085482, PEY3=0.83929, PKY1=-14.584, PKY2=2.1214,
              PHY1=0.0047162, PVY1=0.01392,
              QBZ1=13.04, QBZ9=0.50001, QBZ10=0.0, QCZ1=1.4, QDZ1=0.077735, QDZ6=-0.0012986,
              QEZ1=-0.28175, QEZ4=0.69676, QHZ1=0.0027781)


def _hand(c, alpha, kappa, kya):
    """Fx0(kappa), Fy0(alpha), Mz0(alpha) at dfz = 0, gamma = 0, dpi = 0, all scaling factors 1
    except LFZO; ``kya`` the version's cornering stiffness (4.E25) at that point."""
    fz0 = c["FNOMIN"] * c["LFZO"]                            # (4.E1), Fz = Fz0'
    fz = fz0
    # Fx0 (4.E9)-(4.E18)
    kx = kappa + c["PHX1"]                                   # SHx = PHX1
    cx = c["PCX1"]
    dx = c["PDX1"] * fz
    ex = min(c["PEX1"] * (1 - c["PEX4"] * math.copysign(1.0, kx)), 1.0)
    kxk = fz * c["PKX1"]
    bx = kxk / (cx * dx)
    fx = dx * math.sin(cx * math.atan(bx * kx - ex * (bx * kx - math.atan(bx * kx)))) + fz * c["PVX1"]
    # Fy0 (4.E19)-(4.E30)
    shy, svy = c["PHY1"], fz * c["PVY1"]
    ay = math.tan(alpha) + shy
    cy = c["PCY1"]
    dy = c["PDY1"] * fz
    ey = min(c["PEY1"] * (1 - c["PEY3"] * math.copysign(1.0, ay)), 1.0)
    by = kya / (cy * dy)
    fy = dy * math.sin(cy * math.atan(by * ay - ey * (by * ay - math.atan(by * ay)))) + svy
    # Mz0 (4.E31)-(4.E49): trail and residual torque
    at = math.tan(alpha) + c["QHZ1"]
    bt, ct = c["QBZ1"], c["QCZ1"]
    dt = fz * (c["R0"] / fz0) * c["QDZ1"]
    et = min(c["QEZ1"] * (1 + c["QEZ4"] * (2 / math.pi) * math.atan(bt * ct * at)), 1.0)
    t0 = dt * math.cos(ct * math.atan(bt * at - et * (bt * at - math.atan(bt * at)))) * math.cos(alpha)
    ar = math.tan(alpha) + shy + svy / kya
    br = c["QBZ9"] + c["QBZ10"] * by * cy
    dr = fz * c["R0"] * c["QDZ6"]
    mz = -t0 * fy + dr * math.cos(math.atan(br * ar)) * math.cos(alpha)
    return fx, fy, mz


def _kya_52(c):
    """MF 5.2 / PAC2002: Kya = PKY1 FNOMIN sin(2 atan(Fz / (PKY2 Fz0'))) LFZO, Fz = Fz0'."""
    return c["PKY1"] * c["FNOMIN"] * math.sin(2 * math.atan(1 / c["PKY2"])) * c["LFZO"]


POINTS = [(-8.0, -0.3), (-1.0, -0.02), (0.0, 0.0), (0.5, 0.01), (4.0, 0.1), (12.0, 0.5)]


@pytest.mark.parametrize("path, coeffs", [(HMMWV, HMMWV_C), (FEDA, FEDA_C)], ids=["pac2002", "mf50"])
@pytest.mark.parametrize("alpha_deg, kappa", POINTS)
def test_shared_files_pure_slip_match_hand_computation(path, coeffs, alpha_deg, kappa):
    p = read_tir(path)
    assert p.fittyp in (5, 52) and p.fnomin_N == coeffs["FNOMIN"]
    alpha = math.radians(alpha_deg)
    fz = coeffs["FNOMIN"] * coeffs["LFZO"]
    fx, fy, mz = _hand(coeffs, alpha, kappa, _kya_52(coeffs))
    v = p.values()
    assert fx0(v, p.fittyp, fz, kappa) == pytest.approx(fx, rel=1e-9, abs=1e-6)
    assert fy0(v, p.fittyp, fz, alpha) == pytest.approx(fy, rel=1e-9, abs=1e-6)
    assert mz0(v, p.fittyp, fz, alpha) == pytest.approx(mz, rel=1e-9, abs=1e-6)


def _own_file(tmp_path):
    tire = synthetic_tire()
    dims = TireDimensions(width_m=0.2159, aspect_ratio=0.4706, rim_radius_m=0.127, rim_width_m=0.1778)
    rng = ValidityRanges(slip_ratio=(-0.2, 0.25), slip_angle_rad=(-0.21, 0.2), inclination_rad=(0.0, 0.07),
                         load_N=(200.0, 1200.0), pressure_Pa=(5.5e4, 9.7e4))
    return tire, write_tir(tire, tmp_path / "own.tir", ("fitted to run A.dat",), dims, rng), dims, rng


@pytest.mark.parametrize("alpha_deg, kappa", POINTS)
def test_written_file_pure_slip_matches_hand_computation(tmp_path, alpha_deg, kappa):
    """MF 6.1 at the nominal condition: Kya = PKY1 Fz0 sin(PKY4 atan(Fz / (PKY2 Fz0))) (4.E25)."""
    tire, path, _, _ = _own_file(tmp_path)
    p = read_tir(path)
    c = {**{k: 0.0 for k in HMMWV_C}, **tire.coefficients, "FNOMIN": tire.fnomin_N, "LFZO": 1.0,
         "R0": tire.unloaded_radius_m}
    assert all(tire.coefficients.get(k, 1.0) == 1.0 for k in ("LFZO", "LKY", "LMUY", "LTR", "LRES"))
    kya = c["PKY1"] * c["FNOMIN"] * math.sin(c["PKY4"] * math.atan(1 / c["PKY2"]))
    fx, fy, mz = _hand(c, math.radians(alpha_deg), kappa, kya)
    v = p.values()
    a = math.radians(alpha_deg)
    assert fx0(v, 61, tire.fnomin_N, kappa, 0.0, tire.nompres_Pa) == pytest.approx(fx, rel=1e-9, abs=1e-6)
    assert fy0(v, 61, tire.fnomin_N, a, 0.0, tire.nompres_Pa) == pytest.approx(fy, rel=1e-9, abs=1e-6)
    assert mz0(v, 61, tire.fnomin_N, a, 0.0, tire.nompres_Pa) == pytest.approx(mz, rel=1e-9, abs=1e-6)


def test_written_file_is_complete_and_rereads_bit_identical(tmp_path):
    tire, path, dims, rng = _own_file(tmp_path)
    text = path.read_text()
    sec = parse_tir(path)
    for section in ("MDI_HEADER", "UNITS", "MODEL", "DIMENSION", "OPERATING_CONDITIONS", "VERTICAL",
                    "LONG_SLIP_RANGE", "SLIP_ANGLE_RANGE", "INCLINATION_ANGLE_RANGE",
                    "VERTICAL_FORCE_RANGE", "INFLATION_PRESSURE_RANGE", "SCALING_COEFFICIENTS",
                    "LONGITUDINAL_COEFFICIENTS", "LATERAL_COEFFICIENTS", "ALIGNING_COEFFICIENTS"):
        assert section in sec, section
    assert sec["UNITS"]["ANGLE"] == "radian" and sec["UNITS"]["LENGTH"] == "meter"
    assert sec["MODEL"]["PROPERTY_FILE_FORMAT"] == "USER" and sec["MODEL"]["USE_MODE"] == 113
    assert sec["MODEL"]["TYRESIDE"] == "LEFT" and sec["MODEL"]["FITTYP"] == 61
    assert sec["DIMENSION"]["WIDTH"] == 0.2159 and sec["DIMENSION"]["RIM_RADIUS"] == 0.127
    assert (sec["SLIP_ANGLE_RANGE"]["ALPMIN"], sec["SLIP_ANGLE_RANGE"]["ALPMAX"]) == (-0.21, 0.2)
    assert (sec["INFLATION_PRESSURE_RANGE"]["PRESMIN"], sec["VERTICAL_FORCE_RANGE"]["FZMAX"]) == (5.5e4, 1200.0)
    assert "! : COMMENT : fitted to run A.dat" in text and f"written by workbench {__version__}" in text
    back = read_tir(path)
    assert ranges_of(back) == rng and not back.combined and back.defaulted() == ()
    grid = np.meshgrid(np.radians(np.linspace(-15, 15, 31)), np.linspace(-0.3, 0.3, 13), indexing="ij")
    for fz, g, pr in ((500.0, 0.0, 6.9e4), (900.0, 0.035, 8.3e4)):
        for f in (pure_forces, combined_forces):
            a, b = (f(x.values(), 61, fz, grid[1], grid[0], g, pr) for x in (tire, back))
            assert all(np.array_equal(a[k], b[k]) for k in a)
    again = write_tir(back, tmp_path / "again.tir")      # what it read, it writes: same sections
    assert parse_tir(again)["DIMENSION"] == sec["DIMENSION"]
    assert parse_tir(again)["SLIP_ANGLE_RANGE"] == sec["SLIP_ANGLE_RANGE"]


def test_validity_ranges_from_sae_curves():
    """SAE slip angles -10..12 deg are ISO-W -12..10 deg; no drive/brake curve: slip ratio 0."""
    c = [SlipSweep("cornering", p, fz, ia, "mean", "slip_angle_deg", np.array([-10.0, 0.0, 12.0]),
                   np.zeros(3)) for p, fz, ia in ((6.9e4, 500.0, 0.0), (8.3e4, 900.0, 4.0))]
    r = validity_ranges(c)
    assert r.slip_angle_rad == (math.radians(-12.0), math.radians(10.0)) and r.slip_ratio == (0.0, 0.0)
    assert r.load_N == (500.0, 900.0) and r.pressure_Pa == (6.9e4, 8.3e4)
    assert r.inclination_rad == (0.0, math.radians(4.0))


def test_shared_files_records():
    h, f = read_tir(HMMWV), read_tir(FEDA)
    assert h.model["PROPERTY_FILE_FORMAT"] == "PAC2002" and h.fittyp == 52
    assert h.nompres_Pa == 800000.0 and h.combined and not h.friction_ellipse and h.defaulted() == ()
    assert h.sections["DIMENSION"]["WIDTH"] == 0.3175 and ranges_of(h).load_N == (1750.0, 78750.0)
    assert f.fittyp == 5 and f.friction_ellipse and len(f.sections["SHAPE"]["_table"]) == 10
    assert set(f.defaulted()) == {"PDX3", "QBZ10", "LGAX", "REX1", "REX2", "REY1", "REY2", "RHY2"}
    assert ranges_of(f).slip_angle_rad == (-0.19675, 0.20054)


def test_shared_files_rewrite_to_identical_forces(tmp_path):
    for path in (HMMWV, FEDA):
        p = read_tir(path)
        back = read_tir(write_tir(p, tmp_path / path.name))
        assert back.fittyp == p.fittyp and back.combined == p.combined
        assert back.sections["SHAPE" if path == FEDA else "DIMENSION"] == p.sections["SHAPE" if path == FEDA else "DIMENSION"]
        a, b = (combined_forces(x.values(), x.fittyp, 20000.0, np.linspace(-0.2, 0.2, 9),
                                np.radians(np.linspace(-10, 10, 9)), 0.03) for x in (p, back))
        assert all(np.array_equal(a[k], b[k]) for k in a)


def test_combined_slip_by_hand_hmmwv():
    """(4.E50)-(4.E67) at the nominal load, gamma = 0: Fx = Gxa Fx0, Fy = Gyk Fy0 + SVyk."""
    p = read_tir(HMMWV)
    c = HMMWV_C
    r = dict(RBX1=11.13, RBX2=-12.494, RCX1=0.97505, RHX1=0.0045181, REX1=-0.37196, RBY1=13.271,
             RBY2=5.2405, RBY3=1.1547e-005, RCY1=1.01, RHY1=0.028005, REY1=0.010513, RVY1=0.0066878,
             RVY4=-0.019796, RVY5=1.9, RVY6=-7.8097)
    fz = c["FNOMIN"] * c["LFZO"]
    alpha, kappa = math.radians(4.0), 0.05
    fx0_, fy0_, _ = _hand(c, alpha, kappa, _kya_52(c))
    a = math.tan(alpha)
    bxa = r["RBX1"] * math.cos(math.atan(r["RBX2"] * kappa))
    cxa, exa, shxa = r["RCX1"], r["REX1"], r["RHX1"]
    as_ = a + shxa
    gxa = (math.cos(cxa * math.atan(bxa * as_ - exa * (bxa * as_ - math.atan(bxa * as_))))
           / math.cos(cxa * math.atan(bxa * shxa - exa * (bxa * shxa - math.atan(bxa * shxa)))))
    byk = r["RBY1"] * math.cos(math.atan(r["RBY2"] * (a - r["RBY3"])))
    cyk, eyk, shyk = r["RCY1"], r["REY1"], r["RHY1"]
    ks = kappa + shyk
    gyk = (math.cos(cyk * math.atan(byk * ks - eyk * (byk * ks - math.atan(byk * ks))))
           / math.cos(cyk * math.atan(byk * shyk - eyk * (byk * shyk - math.atan(byk * shyk)))))
    dvyk = c["PDY1"] * fz * r["RVY1"] * math.cos(math.atan(r["RVY4"] * a))
    svyk = dvyk * math.sin(r["RVY5"] * math.atan(r["RVY6"] * kappa))
    got = combined_forces(p.values(), p.fittyp, fz, kappa, alpha)
    assert got["fx_N"] == pytest.approx(gxa * fx0_, rel=1e-9)
    assert got["fy_N"] == pytest.approx(gyk * fy0_ + svyk, rel=1e-9)
    assert 0 < gxa < 1 and 0 < gyk < 1                      # combined slip reduces both forces


def test_combined_reduces_to_pure_on_the_axes():
    """kappa = 0: Fy = Fy0 exactly (Gyk = 1, SVyk = 0); alpha = 0: Fx = Fx0 exactly (Gxa = 1)."""
    p = read_tir(HMMWV)
    v = p.values()
    alpha = np.radians(np.linspace(-12, 12, 25))
    kappa = np.linspace(-0.3, 0.3, 25)
    assert np.array_equal(combined_forces(v, 52, 30000.0, 0.0, alpha, 0.05)["fy_N"],
                          fy0(v, 52, 30000.0, alpha, 0.05))
    assert np.array_equal(combined_forces(v, 52, 30000.0, kappa, 0.0, 0.05)["fx_N"],
                          fx0(v, 52, 30000.0, kappa, 0.05))


SI_TEXT = """[UNITS]
LENGTH = 'meter'
FORCE = 'newton'
ANGLE = 'radian'
MASS = 'kg'
TIME = 'second'
[MODEL]
FITTYP = 61
LONGVL = 16.7
[DIMENSION]
UNLOADED_RADIUS = 0.3
WIDTH = 0.205
[OPERATING_CONDITIONS]
NOMPRES = 220000
[VERTICAL]
FNOMIN = 4000
VERTICAL_STIFFNESS = 200000
[SLIP_ANGLE_RANGE]
ALPMIN = -0.2
ALPMAX = 0.2
[LATERAL_COEFFICIENTS]
PCY1 = 1.3
PDY1 = 1.1
PKY1 = -20
PKY2 = 1.5
PKY4 = 2
PPY1 = 0.3
PVY1 = 0.02
[ALIGNING_COEFFICIENTS]
QBZ1 = 10
QCZ1 = 1.2
QDZ1 = 0.1
QDZ6 = 0.002
"""


def test_units_of_the_file_converted_to_si(tmp_path):
    """The same tire in mm, kN, degrees, kPa: the same SI record and forces (to rounding)."""
    si = tmp_path / "si.tir"
    si.write_text(SI_TEXT)
    other = tmp_path / "mm_kn_deg.tir"
    other.write_text(SI_TEXT.replace("'meter'", "'mm'").replace("'newton'", "'kN'")
                     .replace("'radian'", "'degree'").replace("TIME = 'second'", "TIME = 'second'\nPRESSURE = 'kPa'")
                     .replace("LONGVL = 16.7", "LONGVL = 16700").replace("UNLOADED_RADIUS = 0.3", "UNLOADED_RADIUS = 300")
                     .replace("0.205", "205").replace("220000", "220").replace("FNOMIN = 4000", "FNOMIN = 4")
                     .replace("200000", "0.2").replace("-0.2\n", f"{math.degrees(-0.2)!r}\n")
                     .replace("ALPMAX = 0.2", f"ALPMAX = {math.degrees(0.2)!r}"))
    a, b = read_tir(si), read_tir(other)
    assert b.provenance.parameters["file_units"]["LENGTH"] == "mm"
    for x, y in ((a.fnomin_N, b.fnomin_N), (a.unloaded_radius_m, b.unloaded_radius_m),
                 (a.nompres_Pa, b.nompres_Pa), (a.longvl_m_per_s, b.longvl_m_per_s),
                 (a.sections["VERTICAL"]["VERTICAL_STIFFNESS"], b.sections["VERTICAL"]["VERTICAL_STIFFNESS"]),
                 (a.sections["DIMENSION"]["WIDTH"], b.sections["DIMENSION"]["WIDTH"]),
                 *zip(ranges_of(a).slip_angle_rad, ranges_of(b).slip_angle_rad)):
        assert y == pytest.approx(x, rel=1e-14)
    alpha = np.radians(np.linspace(-10, 10, 21))
    for f in (fy0, mz0):
        np.testing.assert_allclose(f(b.values(), 61, 5000.0, alpha, 0.02, 2.4e5),
                                   f(a.values(), 61, 5000.0, alpha, 0.02, 2.4e5), rtol=1e-12)
    # no PRESSURE entry: force / length^2 (kN / mm^2 = 1e9 Pa)
    no_p = tmp_path / "no_pressure.tir"
    no_p.write_text(other.read_text().replace("PRESSURE = 'kPa'\n", "").replace("NOMPRES = 220", "NOMPRES = 0.00022"))
    assert read_tir(no_p).nompres_Pa == pytest.approx(220000.0, rel=1e-12)


def test_unknown_dimension_in_a_non_si_file_is_left_out_and_named(tmp_path):
    path = tmp_path / "mm.tir"
    path.write_text(SI_TEXT.replace("'meter'", "'mm'").replace("[VERTICAL]", "[VERTICAL]\nQ_FOO_LENGTH = 3")
                    + "[BOTTOMING_CURVE]\n{pen fz}\n0.0 0.0\n10.0 5.0\n")
    p = read_tir(path)
    assert p.provenance.parameters["unconverted"] == ["[VERTICAL] Q_FOO_LENGTH", "[BOTTOMING_CURVE] table"]
    assert "Q_FOO_LENGTH" not in p.sections["VERTICAL"] and p.sections["BOTTOMING_CURVE"] == {}
    out = write_tir(p, tmp_path / "out.tir")
    assert "not carried over from a non-SI file (dimension unknown): [VERTICAL] Q_FOO_LENGTH" in out.read_text()
    assert "Q_FOO_LENGTH" not in read_tir(out).sections["VERTICAL"]


def test_pac2002_pressure_terms_refused_off_nominal(tmp_path):
    path = tmp_path / "pac.tir"
    path.write_text(HMMWV.read_text().replace("PPY1                       = 0.0", "PPY1 = 0.3"))
    p = read_tir(path)
    fy0(p.values(), p.fittyp, 30000.0, 0.05, 0.0, 800000.0)      # at NOMPRES (IP_NOM): evaluated
    with pytest.raises(NotBuiltError, match="PPY1"):
        fy0(p.values(), p.fittyp, 30000.0, 0.05, 0.0, 700000.0)


def test_pac2002_without_fittyp_needs_its_format(tmp_path):
    path = tmp_path / "x.tir"
    path.write_text(HMMWV.read_text().replace("'PAC2002'", "'FTIRE'"))
    with pytest.raises(InputError, match=r"x.tir:15: \[MODEL\] FITTYP missing"):
        read_tir(path)


def test_mf61_combined_reduces_to_pure_plus_scrub_moment():
    """MF 6.1 at kappa = 0 (representative combined-slip coefficients on the synthetic tire):
    Fy = Fy0 exactly, and Mz = Mz0 + s Fx with s = R0 (SSZ1 + SSZ2 Fy / Fz0' + (SSZ3 + SSZ4 dfz)
    sin(gamma)) LS (4.E71), (4.E76): the trail and residual torque reduce to their pure forms."""
    r = dict(RBX1=13.0, RBX2=9.7, RBX3=0.5, RCX1=1.0, REX1=-0.44, REX2=-0.47, RHX1=-1e-4,
             RBY1=10.6, RBY2=7.8, RBY3=0.002, RBY4=1.5, RCY1=1.06, REY1=0.31, REY2=0.005, RHY1=0.0095,
             RHY2=0.0098, RVY1=0.052, RVY2=0.0005, RVY3=0.1, RVY4=94.6, RVY5=1.89, RVY6=23.8,
             SSZ1=0.0092, SSZ2=0.039, SSZ3=0.02, SSZ4=0.01)
    tire = synthetic_tire().with_coefficients(**r)
    v = tire.values()
    fz, g, pr = 900.0, 0.03, 7.5e4
    alpha = np.radians(np.linspace(-12, 12, 25))
    c = combined_forces(v, 61, fz, 0.0, alpha, g, pr)
    assert np.array_equal(c["fy_N"], fy0(v, 61, fz, alpha, g, pr))
    dfz = (fz - tire.fnomin_N) / tire.fnomin_N
    s = tire.unloaded_radius_m * (r["SSZ1"] + r["SSZ2"] * c["fy_N"] / tire.fnomin_N
                                  + (r["SSZ3"] + r["SSZ4"] * dfz) * math.sin(g))
    np.testing.assert_allclose(c["mz_Nm"] - s * c["fx_N"], mz0(v, 61, fz, alpha, g, pr), rtol=1e-12, atol=1e-9)
    kappa = np.linspace(-0.2, 0.2, 21)
    assert np.array_equal(combined_forces(v, 61, fz, kappa, 0.0, g, pr)["fx_N"], fx0(v, 61, fz, kappa, g, pr))
    both = combined_forces(v, 61, fz, 0.1, np.radians(6.0), g, pr)
    pure = pure_forces(v, 61, fz, 0.1, np.radians(6.0), g, pr)
    assert abs(both["fx_N"]) < abs(pure["fx_N"]) and abs(both["fy_N"]) < abs(pure["fy_N"])


@pytest.mark.parametrize("use_mode, combined", [(4, True), (-4, True), (14, True), (-14, True), (124, True),
                                                (3, False), (-13, False), (113, False), (2, False)])
def test_use_mode_last_digit_says_combined(use_mode, combined):
    """USE_MODE: last digit 4 = combined; +10 relaxation, a minus sign mirroring (PAC2002)."""
    p = read_tir(HMMWV)
    p2 = type(p)(**{**p.__dict__, "sections": {**p.sections, "MODEL": {**p.model, "USE_MODE": use_mode}}})
    assert p2.combined is combined


def test_mf52_vertical_shift_scaling():
    """MF 5.2 / PAC2002: SVy = Fz ((PVY1 + PVY2 dfz) LVY + (PVY3 + PVY4 dfz) gamma_y) LMUY."""
    from workbench.validation.magic_formula import fy0_terms

    p = read_tir(HMMWV).with_coefficients(LVY=0.5, LGAY=0.8)
    fz, g = HMMWV_C["FNOMIN"] * HMMWV_C["LFZO"], 0.05
    want = fz * (HMMWV_C["PVY1"] * 0.5 + (-0.31373) * g * 0.8)      # PVY3 of the file, dfz = 0
    assert fy0_terms(p.values(), 52, fz, 0.0, g)["SVy"] == pytest.approx(want, rel=1e-12)
