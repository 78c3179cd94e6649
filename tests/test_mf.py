"""Magic Formula evaluation against values computed by hand from the equations, for a published
parameter set, and the admissibility constraints.

Parameters: the MF 6.1 example property file ``MagicFormula61_Parameters.tir`` shipped with
MFeval (Marco Furlan, MATLAB File Exchange / github.com/marcofurlan/MFeval), as copied in
github.com/girish-radhakrishnan-250894/slip_angle_control (MagicFormula61_Parameters.tir):
FNOMIN = 6752 N, UNLOADED_RADIUS = 0.3943 m, NOMPRES = 260000 Pa, and the pure-slip
coefficients below (only those the pure-slip equations read). At Fz = FNOMIN, p = NOMPRES and
gamma = 0 the equations reduce to a few lines (dfz = dpi = 0), written out here independently of
the module (Pacejka 2012, (4.E9)-(4.E49)).
"""

import math

import numpy as np
import pytest

from workbench.errors import InputError
from workbench.validation.magic_formula import MFParameters, fx0, fy0, fy0_terms, mz0, sae_fy
from workbench.validation.mf_admissibility import OperatingRange, admissibility, violations

MF61 = dict(
    PCX1=1.5482, PDX1=1.1632, PDX2=-0.11154, PDX3=0.94173, PEX1=0.27, PEX2=0.011693,
    PEX3=0.053303, PEX4=0.59223, PKX1=32.9102, PKX2=12.7911, PKX3=-0.11254, PHX1=-0.0017527,
    PHX2=0.00068824, PVX1=0.068079, PVX2=0.0023429, PPX1=-0.8733, PPX2=0.7035, PPX3=-0.0080216,
    PPX4=-0.47776,
    PCY1=1.4759, PDY1=1.0085, PDY2=-0.1323, PDY3=2.4957, PEY1=-0.34653, PEY2=-0.60297,
    PEY3=-0.084051, PEY4=-20.7741, PEY5=57.615, PKY1=-28.3155, PKY2=3.313, PKY3=-0.21509,
    PKY4=2.7364, PKY5=49.8685, PKY6=-1.001, PKY7=0.17458, PHY1=0.0016662, PHY2=0.00081921,
    PVY1=0.022144, PVY2=0.0073185, PVY3=-0.47424, PVY4=-0.2317, PPY1=0.34039, PPY2=1.1056,
    PPY3=0.098508, PPY4=-0.10018, PPY5=-0.81071,
    QBZ1=12.5909, QBZ2=-0.90176, QBZ3=-0.60231, QBZ4=-1.2812, QBZ5=3.1497, QBZ9=176.0292,
    QBZ10=17.3439, QCZ1=1.1676, QDZ1=0.084112, QDZ2=0.0024576, QDZ3=-1.0046, QDZ4=9.1761,
    QDZ6=0.0020533, QDZ7=0.0020396, QDZ8=-0.34545, QDZ9=0.52144, QDZ10=1.0329, QDZ11=-4.3212,
    QEZ1=-3.4668, QEZ2=-1.6919, QEZ3=1.4023, QEZ4=0.37768, QEZ5=-8.9305, QHZ1=0.0023613,
    QHZ2=0.0019525, QHZ3=0.28223, QHZ4=-0.22141, PPZ1=0.94372, PPZ2=0.5053)
PUBLISHED = MFParameters(fittyp=61, fnomin_N=6752.0, unloaded_radius_m=0.3943, nompres_Pa=260000.0,
                         longvl_m_per_s=16.6, coefficients=MF61)
P = PUBLISHED.values()
FZ0 = 6752.0


def _fy_hand(alpha):
    """(4.E19)-(4.E30) at Fz = Fz0, gamma = 0, p = p0."""
    c = MF61
    kya = c["PKY1"] * FZ0 * math.sin(c["PKY4"] * math.atan(1.0 / c["PKY2"]))
    shy, svy = c["PHY1"], FZ0 * c["PVY1"]
    ay = math.tan(alpha) + shy
    cy, dy = c["PCY1"], c["PDY1"] * FZ0
    ey = c["PEY1"] * (1 - c["PEY3"] * math.copysign(1, ay))
    by = kya / (cy * dy)
    return dy * math.sin(cy * math.atan(by * ay - ey * (by * ay - math.atan(by * ay)))) + svy, by, cy, kya, shy, svy


def _fx_hand(kappa):
    c = MF61
    kx = kappa + c["PHX1"]
    cx, dx = c["PCX1"], c["PDX1"] * FZ0
    ex = c["PEX1"] * (1 - c["PEX4"] * math.copysign(1, kx))
    bx = FZ0 * c["PKX1"] / (cx * dx)
    return dx * math.sin(cx * math.atan(bx * kx - ex * (bx * kx - math.atan(bx * kx)))) + FZ0 * c["PVX1"]


def _mz_hand(alpha):
    c, r0 = MF61, 0.3943
    fy, by, cy, kya, shy, svy = _fy_hand(alpha)
    at = math.tan(alpha) + c["QHZ1"]
    bt, ct, dt = c["QBZ1"], c["QCZ1"], FZ0 * (r0 / FZ0) * c["QDZ1"]
    et = c["QEZ1"] * (1 + c["QEZ4"] * (2 / math.pi) * math.atan(bt * ct * at))
    t0 = dt * math.cos(ct * math.atan(bt * at - et * (bt * at - math.atan(bt * at)))) * math.cos(alpha)
    ar = math.tan(alpha) + shy + svy / kya
    br, dr = c["QBZ9"] + c["QBZ10"] * by * cy, FZ0 * r0 * c["QDZ6"]
    return -t0 * fy + dr * math.cos(math.atan(br * ar)) * math.cos(alpha)


@pytest.mark.parametrize("alpha_deg", [-8.0, -1.0, 0.0, 0.5, 3.0, 12.0])
def test_fy0_mz0_match_hand_computation(alpha_deg):
    a = math.radians(alpha_deg)
    assert fy0(P, 61, FZ0, a, 0.0, 260000.0) == pytest.approx(_fy_hand(a)[0], rel=1e-9, abs=1e-6)
    assert mz0(P, 61, FZ0, a, 0.0, 260000.0) == pytest.approx(_mz_hand(a), rel=1e-9, abs=1e-6)


@pytest.mark.parametrize("kappa", [-0.3, -0.05, 0.0, 0.02, 0.1, 0.5])
def test_fx0_matches_hand_computation(kappa):
    assert fx0(P, 61, FZ0, kappa, 0.0, 260000.0) == pytest.approx(_fx_hand(kappa), rel=1e-9, abs=1e-6)


def test_published_set_magnitudes_and_signs():
    # ISO-W: Fy < 0 for alpha > 0; Kya = -28.3155 * 6752 * sin(2.7364 atan(1 / 3.313)) = -137 kN/rad
    t = fy0_terms(P, 61, FZ0, 0.0)
    assert t["Kya"] == pytest.approx(-28.3155 * 6752 * math.sin(2.7364 * math.atan(1 / 3.313)), rel=1e-12)
    assert -140e3 < t["Kya"] < -130e3
    assert fy0(P, 61, FZ0, math.radians(5)) < 0 < fy0(P, 61, FZ0, math.radians(-5))
    assert sae_fy(P, 61, FZ0, 5.0) < 0            # SAE J670 too: Fy opposite to SA
    assert fx0(P, 61, FZ0, 0.1) > 0
    # peak of Fy near mu_y Fz (plus SVy): D = 1.0085 * 6752
    a = np.radians(np.linspace(-20, 20, 4001))
    assert np.max(np.abs(fy0(P, 61, FZ0, a))) == pytest.approx(1.0085 * 6752 + 0.022144 * 6752, rel=0.02)


def test_pressure_load_and_camber_terms():
    fz, p = 1.3 * FZ0, 1.2 * 260000.0
    dfz, dpi = 0.3, 0.2
    c = MF61
    kya = fy0_terms(P, 61, fz, 0.0, 0.0, p)["Kya"]
    hand = (c["PKY1"] * FZ0 * (1 + c["PPY1"] * dpi)
            * math.sin(c["PKY4"] * math.atan(fz / (c["PKY2"] * (1 + c["PPY2"] * dpi) * FZ0))))
    assert kya == pytest.approx(hand, rel=1e-12)
    mu = fy0_terms(P, 61, fz, 0.0, 0.05, p)["muy"]
    assert mu == pytest.approx((c["PDY1"] + c["PDY2"] * dfz) * (1 + c["PPY3"] * dpi + c["PPY4"] * dpi**2)
                               * (1 - c["PDY3"] * math.sin(0.05) ** 2), rel=1e-12)
    # Kxk from the slope of Fx0 at kappa = -SHx
    shx = c["PHX1"] + c["PHX2"] * dfz
    kxk = fz * (c["PKX1"] + c["PKX2"] * dfz) * math.exp(c["PKX3"] * dfz) * (1 + c["PPX1"] * dpi + c["PPX2"] * dpi**2)
    h = 1e-7
    slope = (fx0(P, 61, fz, -shx + h, 0, p) - fx0(P, 61, fz, -shx - h, 0, p)) / (2 * h)
    assert slope == pytest.approx(kxk, rel=1e-5)


def test_mf52_lateral_by_hand():
    p52 = {k: v for k, v in MF61.items() if k in ("PCY1", "PDY1", "PEY1", "PEY3", "PKY1", "PKY2",
                                                  "PHY1", "PVY1", "PKY3")}
    prm = MFParameters(fittyp=52, fnomin_N=FZ0, unloaded_radius_m=0.3943, nompres_Pa=0.0,
                       longvl_m_per_s=16.6, coefficients={**p52, "PKY2": 1.5, "PHY3": 0.01}).values()
    kya = fy0_terms(prm, 52, FZ0, 0.0, 0.02)["Kya"]
    assert kya == pytest.approx(MF61["PKY1"] * FZ0 * math.sin(2 * math.atan(1 / 1.5)) * (1 - MF61["PKY3"] * 0.02), rel=1e-12)
    assert fy0_terms(prm, 52, FZ0, 0.0, 0.02)["SHy"] == pytest.approx(MF61["PHY1"] + 0.01 * 0.02, rel=1e-12)


def test_admissibility_written_once():
    rng = OperatingRange(load_N=(3000.0, 9000.0), ia_deg=(0.0, 3.0), pressure_Pa=(220e3, 300e3))
    c = admissibility(P, 61, rng)
    assert not violations(c) and c["fy: Kya"] < 0 and c["fx: -Kxk"] < 0
    bad = PUBLISHED.with_coefficients(PCY1=2.3, PDX1=-0.5, PEY1=1.2, PEY3=0.0).values()
    v = violations(admissibility(bad, 61, rng))
    assert v["fy: Cy - 2"] == pytest.approx(0.3) and "fx: -mu_x" in v and "fy: Ey - 1" in v
    with pytest.raises(InputError, match="FITTYP 7 "):
        MFParameters(fittyp=7, fnomin_N=1.0, unloaded_radius_m=1.0, nompres_Pa=0.0,
                     longvl_m_per_s=1.0, coefficients={})
