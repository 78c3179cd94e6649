"""Magic Formula tire forces Fx, Fy, Mz: pure slip (Fx0, Fy0, Mz0) and combined slip, in ISO-W axes.

Equations from Pacejka, *Tire and Vehicle Dynamics*, 3rd ed. (2012), section 4.3.2, numbered
(4.E1)-(4.E78) there: pure slip (4.E9)-(4.E49), combined slip (4.E50)-(4.E78); with the
inflation-pressure terms of MF 6.1 (Besselink, Schmeitz and Pacejka, "An improved Magic
Formula/Swift tyre model that can handle inflation pressure changes", Vehicle System Dynamics 48,
2010). Variable names are the ``.tir`` keys (PCY1, PKY1, RBX1, ...). Turn slip, speed dependence
and low-speed damping are not modelled (all zeta factors = 1, LMUV = 0, V = LONGVL).

Two equation families, chosen by FITTYP (:func:`family`):
- **61**: MF 6.1 and MF 6.2 (FITTYP 61, 62): gamma* = sin(gamma), pressure terms, PKY4..PKY7,
  camber stiffness Kyg0, RBX3, RBY4, QDZ10, QDZ11, PPZ1, PPZ2. A 6.2 file is evaluated with these
  steady-state force equations; what 6.2 changed elsewhere (Mx, My, low speed) is not modelled.
- **52**: MF-Tyre 5.x and PAC2002 (FITTYP 5, 6, 21, 52; PAC2002 files without FITTYP): camber
  through gamma_x = gamma LGAX, gamma_y = gamma LGAY, gamma_z = gamma LGAZ, Kya with
  sin(2 atan(...)), SHy with PHY3; no pressure terms (a file of this family carrying non-zero
  PPX*/PPY*/QPZ* is evaluated at its nominal pressure only, see :func:`check_pressure`).

Inputs, once, with units and axes (ISO-W, as every TNO ``.tir`` file):
``fz_N`` normal load, positive in compression [N]; ``slip_angle_rad`` alpha [rad], positive when
the ISO-W lateral velocity of the contact is positive (to the left), so Fy < 0 for alpha > 0
(PKY1 < 0); ``kappa`` longitudinal slip (SAE definition, -V_sx / V_x, = omega R_e / V - 1) [-],
Fx > 0 when driving; ``gamma_rad`` inclination [rad], rotation about the x axis (top of the wheel
to the right looking forward is positive: the same rotation in ISO-W and SAE, whose x axes
coincide); ``pressure_Pa`` inflation [Pa]. Outputs in N and N m, ISO-W (y left, z up).

SAE J670 (y right, z down) relates by alpha_sae = -alpha_iso, Fy_sae = -Fy_iso, Mz_sae = -Mz_iso;
Fx, kappa, gamma and the load are the same in both. So Fy_sae(alpha_sae) = -Fy_iso(-alpha_sae)
and Mz_sae(alpha_sae) = -Mz_iso(-alpha_sae) (:func:`sae_fy`, :func:`sae_mz`, :func:`to_axes`);
in both axes Fy has the sign opposite to the slip angle and the cornering stiffness -dFy/dalpha
is positive.

Physical admissibility is written once, :func:`~workbench.validation.mf_admissibility.admissibility`,
as values c that must be <= 0, on the factors defined here; the fit adds them as penalties and
the report shows them.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Mapping

import numpy as np

from ..errors import InputError, NotBuiltError
from ..records import Provenance, Record

#: FITTYP -> equation family (61: MF 6.1/6.2 equations, 52: MF-Tyre 5.x / PAC2002 equations)
FAMILIES = {61: 61, 62: 61, 5: 52, 6: 52, 21: 52, 52: 52}
#: FITTYP -> the Magic Formula version it names
VERSIONS = {61: "6.1", 62: "6.2", 52: "5.2", 21: "5.2", 6: "5.1", 5: "5.0"}
_EPS = 1e-9  # epsilon_x, epsilon_y, epsilon_K of (4.E13), (4.E26), (4.E39)

#: coefficients each pure-slip function uses, per family (defaults: 0, scaling factors 1)
FX_KEYS = ("PCX1", "PDX1", "PDX2", "PDX3", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2", "PKX3",
           "PHX1", "PHX2", "PVX1", "PVX2")
FX_KEYS_61 = ("PPX1", "PPX2", "PPX3", "PPX4")
FY_KEYS = ("PCY1", "PDY1", "PDY2", "PDY3", "PEY1", "PEY2", "PEY3", "PEY4", "PKY1", "PKY2", "PKY3",
           "PHY1", "PHY2", "PVY1", "PVY2", "PVY3", "PVY4")
FY_KEYS_61 = ("PEY5", "PKY4", "PKY5", "PKY6", "PKY7", "PPY1", "PPY2", "PPY3", "PPY4", "PPY5")
FY_KEYS_52 = ("PHY3",)
MZ_KEYS = ("QBZ1", "QBZ2", "QBZ3", "QBZ4", "QBZ5", "QBZ9", "QBZ10", "QCZ1", "QDZ1", "QDZ2", "QDZ3",
           "QDZ4", "QDZ6", "QDZ7", "QDZ8", "QDZ9", "QEZ1", "QEZ2", "QEZ3", "QEZ4", "QEZ5", "QHZ1",
           "QHZ2", "QHZ3", "QHZ4")
MZ_KEYS_61 = ("QDZ10", "QDZ11", "PPZ1", "PPZ2")
#: combined-slip coefficients (4.E50)-(4.E78); RBX3 and RBY4 are MF 6.1 only
FX_COMBINED_KEYS = ("RBX1", "RBX2", "RCX1", "REX1", "REX2", "RHX1")
FY_COMBINED_KEYS = ("RBY1", "RBY2", "RBY3", "RCY1", "REY1", "REY2", "RHY1", "RHY2", "RVY1", "RVY2",
                    "RVY3", "RVY4", "RVY5", "RVY6")
MZ_COMBINED_KEYS = ("SSZ1", "SSZ2", "SSZ3", "SSZ4")
COMBINED_KEYS_61 = ("RBX3", "RBY4")
SCALING_KEYS = ("LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "LGAX", "LCY", "LMUY", "LEY",
                "LKY", "LHY", "LVY", "LGAY", "LTR", "LRES", "LGAZ", "LKYC", "LKZC", "LXAL", "LYKA",
                "LVYKA", "LS")
#: pressure coefficients a family-52 (PAC2002) file may carry; not modelled for that family
PRESSURE_KEYS_52 = ("PPX1", "PPX2", "PPX3", "PPX4", "PPY1", "PPY2", "PPY3", "PPY4", "QPZ1", "QPZ2")


def family(fittyp: int) -> int:
    """The equation family of ``fittyp``: 61 (MF 6.1/6.2) or 52 (MF-Tyre 5.x, PAC2002)."""
    if fittyp not in FAMILIES:
        raise InputError(f"FITTYP {fittyp} is not supported (supported: 61, 62 = MF 6.1/6.2; "
                         "5, 6, 21, 52 = MF-Tyre 5.x / PAC2002)")
    return FAMILIES[fittyp]


def coefficient_keys(fittyp: int) -> tuple[str, ...]:
    """Every coefficient key the pure-slip functions of ``fittyp`` read."""
    extra = FX_KEYS_61 + FY_KEYS_61 + MZ_KEYS_61 if family(fittyp) == 61 else FY_KEYS_52
    return FX_KEYS + FY_KEYS + MZ_KEYS + extra


def combined_keys(fittyp: int) -> tuple[str, ...]:
    """Every coefficient key the combined-slip functions read beyond :func:`coefficient_keys`."""
    extra = COMBINED_KEYS_61 if family(fittyp) == 61 else ()
    return FX_COMBINED_KEYS + FY_COMBINED_KEYS + MZ_COMBINED_KEYS + extra


@dataclasses.dataclass(frozen=True)
class MFParameters(Record):
    """A Magic Formula parameter set: reference values and coefficients by their ``.tir`` keys.

    ``coefficients`` holds the P*/Q*/R*/S* coefficients and L* scaling factors (a key absent is 0
    for a coefficient and 1 for a scaling factor); ``sections`` any other ``.tir`` content kept for
    a faithful round trip ({section: {key: value}}), SI.
    """

    fittyp: int
    fnomin_N: float
    unloaded_radius_m: float
    nompres_Pa: float
    longvl_m_per_s: float
    coefficients: dict[str, float]
    sections: dict[str, dict] = dataclasses.field(default_factory=dict)
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def __post_init__(self):
        family(self.fittyp)

    @property
    def model(self) -> dict:
        return self.sections.get("MODEL", {})

    @property
    def combined(self) -> bool:
        """True when the set describes combined slip: USE_MODE ending in 4 (Fx, Fy, Mz combined),
        or, without USE_MODE, a combined-slip coefficient present."""
        use_mode = self.model.get("USE_MODE")
        if isinstance(use_mode, (int, float)):
            return abs(int(use_mode)) % 10 == 4      # -4, 14, -14, 124: combined (sign: mirroring)
        return any(k in self.coefficients for k in combined_keys(self.fittyp))

    @property
    def friction_ellipse(self) -> bool:
        """MF-Tyre 5 files may combine slip by the friction ellipse (FE_METHOD = 'YES')."""
        return str(self.model.get("FE_METHOD", "NO")).upper() == "YES"

    def defaulted(self) -> tuple[str, ...]:
        """Coefficients the evaluation reads that the set does not carry (0, scaling factors 1)."""
        unused = ("LGAX", "LGAY", "LGAZ") if family(self.fittyp) == 61 else ("LKYC", "LKZC")
        keys = coefficient_keys(self.fittyp) + tuple(k for k in SCALING_KEYS if k not in unused)
        if self.combined:
            keys += combined_keys(self.fittyp)
        return tuple(k for k in keys if k not in self.coefficients)

    def values(self) -> dict[str, float]:
        """Flat mapping the MF functions read: references + every coefficient with defaults."""
        out = {k: 0.0 for k in coefficient_keys(self.fittyp) + combined_keys(self.fittyp)}
        out.update({k: 1.0 for k in SCALING_KEYS})
        out.update(self.coefficients)
        out.update(FNOMIN=self.fnomin_N, UNLOADED_RADIUS=self.unloaded_radius_m,
                   NOMPRES=self.nompres_Pa)
        return out

    def with_coefficients(self, **values: float) -> "MFParameters":
        return dataclasses.replace(self, coefficients={**self.coefficients, **values})


def increments(p: Mapping[str, float], fz_N, pressure_Pa):
    """(Fz0', dfz, dpi): Fz0' = FNOMIN LFZO (4.E1); dfz = (Fz - Fz0') / Fz0' (4.E2a);
    dpi = (p - NOMPRES) / NOMPRES (4.E2b), 0 without a nominal pressure."""
    fz0 = p["FNOMIN"] * p["LFZO"]
    dfz = (np.asarray(fz_N, float) - fz0) / fz0
    nompres = p["NOMPRES"]
    dpi = (np.asarray(pressure_Pa, float) - nompres) / nompres if nompres > 0 else 0.0 * dfz
    return fz0, dfz, dpi


def check_pressure(p: Mapping[str, float], fittyp: int, pressure_Pa) -> None:
    """Family 52 has no pressure model here: refuse a pressure other than the nominal one when
    the set carries a non-zero pressure coefficient (at the nominal pressure every such term,
    a polynomial in dpi, vanishes). Without a nominal pressure (NOMPRES = 0) dpi is 0 and the
    pressure plays no part."""
    if family(fittyp) != 52 or pressure_Pa is None or not p["NOMPRES"] > 0:
        return
    carried = [k for k in PRESSURE_KEYS_52 if p.get(k, 0.0) != 0.0]
    if carried and np.any(np.asarray(pressure_Pa, float) != p["NOMPRES"]):
        raise NotBuiltError(f"pressure dependence of FITTYP {fittyp} (PAC2002) files is not built "
                            f"({', '.join(carried)} non-zero): evaluate at the nominal pressure "
                            f"{p['NOMPRES']:.6g} Pa")


def fx_peak_and_stiffness(p: Mapping[str, float], fittyp: int, fz_N, dfz, dpi, gamma_rad):
    """(mu_x, Kxk): the friction coefficient mu_x = (PDX1 + PDX2 dfz)(1 + PPX3 dpi + PPX4 dpi^2)
    (1 - PDX3 gamma_x^2) LMUX (4.E13) and the slip stiffness Kxk = Fz (PKX1 + PKX2 dfz)
    exp(PKX3 dfz)(1 + PPX1 dpi + PPX2 dpi^2) LKX [N] (4.E15); gamma_x = gamma LGAX and no
    pressure terms for the 52 family."""
    fam = family(fittyp)
    gx = np.asarray(gamma_rad, float) * (p["LGAX"] if fam == 52 else 1.0)
    pres_mu = 1 + p["PPX3"] * dpi + p["PPX4"] * dpi**2 if fam == 61 else 1.0
    pres_k = 1 + p["PPX1"] * dpi + p["PPX2"] * dpi**2 if fam == 61 else 1.0
    mux = (p["PDX1"] + p["PDX2"] * dfz) * pres_mu * (1 - p["PDX3"] * gx**2) * p["LMUX"]   # (4.E13)
    kxk = fz_N * (p["PKX1"] + p["PKX2"] * dfz) * np.exp(p["PKX3"] * dfz) * pres_k * p["LKX"]  # (4.E15)
    return mux, kxk


def ex_uncapped(p: Mapping[str, float], dfz, sign):
    """Ex of (4.E14) before its cap at 1: (PEX1 + PEX2 dfz + PEX3 dfz^2)(1 - PEX4 sign(kx)) LEX."""
    return (p["PEX1"] + p["PEX2"] * dfz + p["PEX3"] * dfz**2) * (1 - p["PEX4"] * sign) * p["LEX"]


def ey_uncapped(p: Mapping[str, float], fittyp: int, dfz, gamma_rad, sign):
    """Ey of (4.E24) before its cap at 1: MF 6.1 (PEY1 + PEY2 dfz)(1 + PEY5 gamma*^2 - (PEY3 +
    PEY4 gamma*) sign(alpha_y)) LEY, gamma* = sin(gamma); MF 5.2 (PEY1 + PEY2 dfz)(1 - (PEY3 +
    PEY4 gamma_y) sign(alpha_y)) LEY, gamma_y = gamma LGAY."""
    if family(fittyp) == 61:
        gs = np.sin(gamma_rad)
        return (p["PEY1"] + p["PEY2"] * dfz) * (1 + p["PEY5"] * gs**2 - (p["PEY3"] + p["PEY4"] * gs) * sign) * p["LEY"]
    gy = gamma_rad * p["LGAY"]
    return (p["PEY1"] + p["PEY2"] * dfz) * (1 - (p["PEY3"] + p["PEY4"] * gy) * sign) * p["LEY"]


def fx0_terms(p: Mapping[str, float], fittyp: int, fz_N, kappa, gamma_rad=0.0,
              pressure_Pa=None) -> dict[str, np.ndarray]:
    """Pure longitudinal force Fx0 [N] and its factors, (4.E9)-(4.E18).

    Fx0 = Dx sin[Cx atan{Bx kx - Ex (Bx kx - atan(Bx kx))}] + SVx, kx = kappa + SHx;
    MF 6.1 adds (1 + PPX3 dpi + PPX4 dpi^2) to mu_x and (1 + PPX1 dpi + PPX2 dpi^2) to Kxk.
    """
    fz = np.asarray(fz_N, float)
    kappa = np.asarray(kappa, float)
    pressure = p["NOMPRES"] if pressure_Pa is None else pressure_Pa
    check_pressure(p, fittyp, pressure)
    fz0, dfz, dpi = increments(p, fz, pressure)
    shx = (p["PHX1"] + p["PHX2"] * dfz) * p["LHX"]                                   # (4.E17)
    svx = fz * (p["PVX1"] + p["PVX2"] * dfz) * p["LVX"] * p["LMUX"]                  # (4.E18)
    kx = kappa + shx                                                                 # (4.E10)
    cx = p["PCX1"] * p["LCX"]                                                        # (4.E11)
    mux, kxk = fx_peak_and_stiffness(p, fittyp, fz, dfz, dpi, gamma_rad)             # (4.E13, 15)
    dx = mux * fz                                                                    # (4.E12)
    ex = np.minimum(ex_uncapped(p, dfz, np.sign(kx)), 1.0)                           # (4.E14)
    bx = kxk / (cx * dx + _EPS)                                                      # (4.E16)
    fx = dx * np.sin(cx * np.arctan(bx * kx - ex * (bx * kx - np.arctan(bx * kx)))) + svx  # (4.E9)
    return {"Bx": bx, "Cx": cx, "Dx": dx, "Ex": ex, "Kxk": kxk, "SHx": shx, "SVx": svx, "Fx0": fx}


def fx0(p: Mapping[str, float], fittyp: int, fz_N, kappa, gamma_rad=0.0, pressure_Pa=None):
    """Pure longitudinal force Fx0 [N] (4.E9), ISO-W: the ``Fx0`` of :func:`fx0_terms`."""
    return fx0_terms(p, fittyp, fz_N, kappa, gamma_rad, pressure_Pa)["Fx0"]


def fy0_terms(p: Mapping[str, float], fittyp: int, fz_N, slip_angle_rad, gamma_rad=0.0,
              pressure_Pa=None) -> dict[str, np.ndarray]:
    """The factors of the pure lateral force, (4.E19)-(4.E30): By, Cy, Dy, Ey, Kya, SHy, SVy, Fy0.

    MF 6.1: gamma* = sin(gamma); Kya = PKY1 Fz0' (1 + PPY1 dpi)(1 - PKY3 |gamma*|)
    sin[PKY4 atan(Fz / ((PKY2 + PKY5 gamma*^2)(1 + PPY2 dpi) Fz0'))] LKY (4.E25);
    SHy = (PHY1 + PHY2 dfz) LHY + (Kyg0 gamma* - SVyg) / Kya (4.E27).
    MF 5.2: gamma_y = gamma LGAY; Kya = PKY1 Fz0 sin(2 atan(Fz / (PKY2 Fz0'))) (1 - PKY3 |gamma_y|)
    LFZO LKY; SHy = (PHY1 + PHY2 dfz) LHY + PHY3 gamma_y; SVy = Fz ((PVY1 + PVY2 dfz) LVY +
    (PVY3 + PVY4 dfz) gamma_y) LMUY (LVY scales the camber-free shift only).
    """
    fam = family(fittyp)
    fz = np.asarray(fz_N, float)
    a = np.tan(np.asarray(slip_angle_rad, float))                                    # (4.E3)
    pressure = p["NOMPRES"] if pressure_Pa is None else pressure_Pa
    check_pressure(p, fittyp, pressure)
    fz0, dfz, dpi = increments(p, fz, pressure)
    g = np.asarray(gamma_rad, float)
    cy = p["PCY1"] * p["LCY"]                                                        # (4.E21)
    if fam == 61:
        gs = np.sin(g)
        muy = ((p["PDY1"] + p["PDY2"] * dfz) * (1 + p["PPY3"] * dpi + p["PPY4"] * dpi**2)
               * (1 - p["PDY3"] * gs**2) * p["LMUY"])                                 # (4.E23)
        kya = (p["PKY1"] * fz0 * (1 + p["PPY1"] * dpi) * (1 - p["PKY3"] * np.abs(gs))
               * np.sin(p["PKY4"] * np.arctan(fz / ((p["PKY2"] + p["PKY5"] * gs**2)
                                                    * (1 + p["PPY2"] * dpi) * fz0))) * p["LKY"])
        svyg = fz * (p["PVY3"] + p["PVY4"] * dfz) * gs * p["LKYC"] * p["LMUY"]       # (4.E28)
        svy = fz * (p["PVY1"] + p["PVY2"] * dfz) * p["LVY"] * p["LMUY"] + svyg       # (4.E29)
        kyg0 = fz * (p["PKY6"] + p["PKY7"] * dfz) * (1 + p["PPY5"] * dpi) * p["LKYC"]  # (4.E30)
        shy = (p["PHY1"] + p["PHY2"] * dfz) * p["LHY"] + (kyg0 * gs - svyg) / (kya + _EPS)  # (4.E27)
        ay = a + shy                                                                 # (4.E20)
    else:
        gy = g * p["LGAY"]
        muy = (p["PDY1"] + p["PDY2"] * dfz) * (1 - p["PDY3"] * gy**2) * p["LMUY"]
        kya = (p["PKY1"] * p["FNOMIN"] * np.sin(2 * np.arctan(fz / (p["PKY2"] * fz0)))
               * (1 - p["PKY3"] * np.abs(gy)) * p["LFZO"] * p["LKY"])
        svy = fz * ((p["PVY1"] + p["PVY2"] * dfz) * p["LVY"] + (p["PVY3"] + p["PVY4"] * dfz) * gy) * p["LMUY"]
        shy = (p["PHY1"] + p["PHY2"] * dfz) * p["LHY"] + p["PHY3"] * gy
        ay = a + shy
    ey = np.minimum(ey_uncapped(p, fittyp, dfz, g, np.sign(ay)), 1.0)                # (4.E24)
    dy = muy * fz                                                                    # (4.E22)
    by = kya / (cy * dy + _EPS)                                                      # (4.E26)
    fy = dy * np.sin(cy * np.arctan(by * ay - ey * (by * ay - np.arctan(by * ay)))) + svy  # (4.E19)
    return {"By": by, "Cy": cy * np.ones_like(fz), "Dy": dy, "Ey": ey, "Kya": kya, "SHy": shy,
            "SVy": svy, "muy": muy, "Fy0": fy}


def fy0(p, fittyp, fz_N, slip_angle_rad, gamma_rad=0.0, pressure_Pa=None):
    """Pure lateral force Fy0 [N] (4.E19), ISO-W: the ``Fy0`` of :func:`fy0_terms`."""
    return fy0_terms(p, fittyp, fz_N, slip_angle_rad, gamma_rad, pressure_Pa)["Fy0"]


def _mz_terms(p: Mapping[str, float], fittyp: int, fz, alpha, g, pressure) -> dict:
    """Trail and residual-torque factors of (4.E32)-(4.E48), shared by pure and combined Mz:
    Bt, Ct, Dt, Et (with at = alpha* + SHt), Br, Dr, ar = alpha* + SHy + SVy / Kya', and the
    Fy0 factors at the actual inclination.

    Bt: the book's (4.E40) has (1 + QBZ5 |gamma*| + QBZ6 gamma*^2), but .tir files carry QBZ4 and
    QBZ5 and no QBZ6, so Bt takes (1 + QBZ4 gamma* + QBZ5 |gamma*|) (Besselink et al. 2010, (A58);
    MFeval does the same). Dt keeps the book's (1 + QDZ3 |gamma*| + QDZ4 gamma*^2) (4.E42) for MF
    6.1, where that paper's (A60) has QDZ3 gamma*: the two differ at non-zero camber only."""
    fam = family(fittyp)
    a = np.tan(alpha)
    fz0, dfz, dpi = increments(p, fz, pressure)
    r0 = p["UNLOADED_RADIUS"]
    gz = np.sin(g) if fam == 61 else g * p["LGAZ"]
    fy = fy0_terms(p, fittyp, fz, alpha, g, pressure)
    sht = p["QHZ1"] + p["QHZ2"] * dfz + (p["QHZ3"] + p["QHZ4"] * dfz) * gz           # (4.E35)
    at = a + sht                                                                     # (4.E34)
    ar = a + fy["SHy"] + fy["SVy"] / (fy["Kya"] + _EPS)                              # (4.E37-38)
    bt = ((p["QBZ1"] + p["QBZ2"] * dfz + p["QBZ3"] * dfz**2)
          * (1 + p["QBZ4"] * gz + p["QBZ5"] * np.abs(gz)) * p["LKY"] / p["LMUY"])     # (4.E40)
    ct = p["QCZ1"]                                                                   # (4.E41)
    trail_p = 1 - p["PPZ1"] * dpi if fam == 61 else 1.0
    dt = (fz * (r0 / fz0) * (p["QDZ1"] + p["QDZ2"] * dfz) * trail_p * p["LTR"]
          * (1 + p["QDZ3"] * (np.abs(gz) if fam == 61 else gz) + p["QDZ4"] * gz**2))  # (4.E42)
    et = np.minimum((p["QEZ1"] + p["QEZ2"] * dfz + p["QEZ3"] * dfz**2)
                    * (1 + (p["QEZ4"] + p["QEZ5"] * gz) * (2 / math.pi) * np.arctan(bt * ct * at)),
                    1.0)                                                             # (4.E44)
    br = p["QBZ9"] * p["LKY"] / p["LMUY"] + p["QBZ10"] * fy["By"] * fy["Cy"]          # (4.E45)
    if fam == 61:
        dr = fz * r0 * ((p["QDZ6"] + p["QDZ7"] * dfz) * p["LRES"]
                        + ((p["QDZ8"] + p["QDZ9"] * dfz) * (1 + p["PPZ2"] * dpi)
                           + (p["QDZ10"] + p["QDZ11"] * dfz) * np.abs(gz)) * gz * p["LKZC"]) * p["LMUY"]
    else:
        dr = fz * r0 * ((p["QDZ6"] + p["QDZ7"] * dfz) * p["LRES"] + (p["QDZ8"] + p["QDZ9"] * dfz) * gz) * p["LMUY"]
    return {"at": at, "ar": ar, "Bt": bt, "Ct": ct, "Dt": dt, "Et": et, "Br": br, "Dr": dr,
            "gz": gz, "dfz": dfz, "fz0": fz0, "fy": fy}


def _trail(m: dict, at, alpha):
    """t = Dt cos[Ct atan{Bt at - Et (Bt at - atan(Bt at))}] cos(alpha) (4.E33), (4.E73)."""
    bt, ct, et = m["Bt"], m["Ct"], m["Et"]
    return m["Dt"] * np.cos(ct * np.arctan(bt * at - et * (bt * at - np.arctan(bt * at)))) * np.cos(alpha)


def mz0(p: Mapping[str, float], fittyp: int, fz_N, slip_angle_rad, gamma_rad=0.0, pressure_Pa=None):
    """Pure aligning moment Mz0 = -t0 Fy0' + Mzr0 [N m], (4.E31)-(4.E49).

    t0 = Dt cos[Ct atan{Bt at - Et (Bt at - atan(Bt at))}] cos(alpha), at = alpha* + SHt;
    Mzr0 = Dr cos[atan(Br ar)] cos(alpha), ar = alpha* + SHy + SVy / Kya. MF 6.1 takes Fy0' at
    gamma = 0 and adds PPZ1 (trail) and PPZ2 (residual torque) pressure terms; MF 5.2 takes Fy0 at
    the actual gamma (gamma_z = gamma LGAZ).
    """
    fz = np.asarray(fz_N, float)
    alpha = np.asarray(slip_angle_rad, float)
    pressure = p["NOMPRES"] if pressure_Pa is None else pressure_Pa
    m = _mz_terms(p, fittyp, fz, alpha, np.asarray(gamma_rad, float), pressure)
    fy_prime = fy0(p, fittyp, fz, alpha, 0.0, pressure) if family(fittyp) == 61 else m["fy"]["Fy0"]
    t0 = _trail(m, m["at"], alpha)                                                   # (4.E33)
    mzr0 = m["Dr"] * np.cos(np.arctan(m["Br"] * m["ar"])) * np.cos(alpha)            # (4.E36)
    return -t0 * fy_prime + mzr0                                                     # (4.E31)


def _gxa(p, fam, kappa, alpha, g, dfz):
    """Gxa (4.E51)-(4.E57): Bxa = (RBX1 + RBX3 gamma*^2) cos[atan(RBX2 kappa)] LXAL, Cxa = RCX1,
    Exa = REX1 + REX2 dfz (<= 1), SHxa = RHX1, alpha_s = alpha* + SHxa."""
    rbx3 = p["RBX3"] * np.sin(g) ** 2 if fam == 61 else 0.0
    bxa = (p["RBX1"] + rbx3) * np.cos(np.arctan(p["RBX2"] * kappa)) * p["LXAL"]  # (4.E54)
    cxa = p["RCX1"]                                                                  # (4.E55)
    exa = np.minimum(p["REX1"] + p["REX2"] * dfz, 1.0)                              # (4.E56)
    shxa = p["RHX1"]                                                                 # (4.E57)
    as_ = np.tan(alpha) + shxa                                                       # (4.E53)
    g0 = np.cos(cxa * np.arctan(bxa * shxa - exa * (bxa * shxa - np.arctan(bxa * shxa))))  # (4.E52)
    return np.cos(cxa * np.arctan(bxa * as_ - exa * (bxa * as_ - np.arctan(bxa * as_)))) / g0  # (4.E51)


def _gyk_svyk(p, fam, kappa, alpha, g, dfz, fz, muy):
    """Gyk (4.E59)-(4.E65) and SVyk (4.E66)-(4.E67):
    Byk = (RBY1 + RBY4 gamma*^2) cos[atan{RBY2 (alpha* - RBY3)}] LYKA, Cyk = RCY1,
    Eyk = REY1 + REY2 dfz (<= 1), SHyk = RHY1 + RHY2 dfz, kappa_s = kappa + SHyk;
    DVyk = mu_y Fz (RVY1 + RVY2 dfz + RVY3 gamma*) cos[atan(RVY4 alpha*)],
    SVyk = DVyk sin[RVY5 atan(RVY6 kappa)] LVYKA (gamma* = sin gamma for MF 6.1, gamma for 5.2)."""
    a = np.tan(alpha)
    gs = np.sin(g) if fam == 61 else g
    rby4 = p["RBY4"] * gs**2 if fam == 61 else 0.0
    byk = (p["RBY1"] + rby4) * np.cos(np.arctan(p["RBY2"] * (a - p["RBY3"]))) * p["LYKA"]  # (4.E62)
    cyk = p["RCY1"]                                                                  # (4.E63)
    eyk = np.minimum(p["REY1"] + p["REY2"] * dfz, 1.0)                              # (4.E64)
    shyk = p["RHY1"] + p["RHY2"] * dfz                                               # (4.E65)
    ks = kappa + shyk                                                                # (4.E61)
    g0 = np.cos(cyk * np.arctan(byk * shyk - eyk * (byk * shyk - np.arctan(byk * shyk))))  # (4.E60)
    gyk = np.cos(cyk * np.arctan(byk * ks - eyk * (byk * ks - np.arctan(byk * ks)))) / g0  # (4.E59)
    dvyk = (muy * fz * (p["RVY1"] + p["RVY2"] * dfz + p["RVY3"] * gs)
            * np.cos(np.arctan(p["RVY4"] * a)))                                      # (4.E67)
    svyk = dvyk * np.sin(p["RVY5"] * np.arctan(p["RVY6"] * kappa)) * p["LVYKA"]      # (4.E66)
    return gyk, svyk


def combined_forces(p: Mapping[str, float], fittyp: int, fz_N, kappa, slip_angle_rad,
                    gamma_rad=0.0, pressure_Pa=None) -> dict[str, np.ndarray]:
    """Combined-slip Fx, Fy [N] and Mz [N m], ISO-W, (4.E50)-(4.E78).

    Fx = Gxa Fx0 (4.E50); Fy = Gyk Fy0 + SVyk (4.E58);
    Mz = -t Fy' + Mzr + s Fx (4.E71) with t at alpha_t,eq (4.E73), Mzr = Dr cos[atan(Br
    alpha_r,eq)] cos(alpha) (4.E75), s = R0 (SSZ1 + SSZ2 Fy / Fz0' + (SSZ3 + SSZ4 dfz) gamma*) LS
    (4.E76), alpha_t,eq = sqrt(at^2 + (Kxk / Kya')^2 kappa^2) sign(at) (4.E77), alpha_r,eq likewise
    (4.E78). Fy' is Fy at gamma = 0 without SVyk (4.E74) for MF 6.1; for MF 5.2 / PAC2002 it is
    Fy - SVyk at the actual gamma. At kappa = 0 Fy = Fy0 exactly; at alpha = 0 Fx = Fx0 exactly.
    """
    fam = family(fittyp)
    fz = np.asarray(fz_N, float)
    kappa = np.asarray(kappa, float)
    alpha = np.asarray(slip_angle_rad, float)
    g = np.asarray(gamma_rad, float)
    pressure = p["NOMPRES"] if pressure_Pa is None else pressure_Pa
    x = fx0_terms(p, fittyp, fz, kappa, g, pressure)
    m = _mz_terms(p, fittyp, fz, alpha, g, pressure)
    fy_t, dfz = m["fy"], m["dfz"]
    fx = _gxa(p, fam, kappa, alpha, g, dfz) * x["Fx0"]                               # (4.E50)
    gyk, svyk = _gyk_svyk(p, fam, kappa, alpha, g, dfz, fz, fy_t["muy"])
    fy = gyk * fy_t["Fy0"] + svyk                                                    # (4.E58)
    if fam == 61:
        fy_g0 = fy0_terms(p, fittyp, fz, alpha, 0.0, pressure)
        gyk_g0, _ = _gyk_svyk(p, fam, kappa, alpha, 0.0, dfz, fz, fy_g0["muy"])
        fy_prime = gyk_g0 * fy_g0["Fy0"]                                             # (4.E74)
    else:
        fy_prime = fy - svyk
    ratio2 = (x["Kxk"] / (fy_t["Kya"] + _EPS)) ** 2 * kappa**2
    at_eq = np.sqrt(m["at"] ** 2 + ratio2) * np.sign(m["at"])                        # (4.E77)
    ar_eq = np.sqrt(m["ar"] ** 2 + ratio2) * np.sign(m["ar"])                        # (4.E78)
    t = _trail(m, at_eq, alpha)                                                      # (4.E73)
    mzr = m["Dr"] * np.cos(np.arctan(m["Br"] * ar_eq)) * np.cos(alpha)               # (4.E75)
    gs = np.sin(g) if fam == 61 else g
    s = p["UNLOADED_RADIUS"] * (p["SSZ1"] + p["SSZ2"] * fy / m["fz0"]
                                + (p["SSZ3"] + p["SSZ4"] * dfz) * gs) * p["LS"]      # (4.E76)
    return {"fx_N": fx, "fy_N": fy, "mz_Nm": -t * fy_prime + mzr + s * fx}           # (4.E71)


def pure_forces(p: Mapping[str, float], fittyp: int, fz_N, kappa, slip_angle_rad, gamma_rad=0.0,
                pressure_Pa=None) -> dict[str, np.ndarray]:
    """Pure-slip Fx0(kappa), Fy0(alpha), Mz0(alpha), ISO-W, in the shape of :func:`combined_forces`."""
    return {"fx_N": fx0(p, fittyp, fz_N, kappa, gamma_rad, pressure_Pa),
            "fy_N": fy0(p, fittyp, fz_N, slip_angle_rad, gamma_rad, pressure_Pa),
            "mz_Nm": mz0(p, fittyp, fz_N, slip_angle_rad, gamma_rad, pressure_Pa)}


def to_axes(forces: Mapping[str, np.ndarray], axes: str) -> dict[str, np.ndarray]:
    """ISO-W forces in ``axes`` ("iso-w" or "sae"): SAE J670 flips Fy and Mz (y right, z down)."""
    if axes == "iso-w":
        return dict(forces)
    if axes != "sae":
        raise InputError(f"axes '{axes}': expected 'iso-w' or 'sae'")
    return {"fx_N": forces["fx_N"], "fy_N": -np.asarray(forces["fy_N"]),
            "mz_Nm": -np.asarray(forces["mz_Nm"])}


def sae_fy(p, fittyp, load_N, slip_angle_deg, ia_deg=0.0, pressure_Pa=None):
    """Lateral force in SAE J670 axes from SAE slip angle [deg]: -Fy0_iso(-alpha)."""
    return -fy0(p, fittyp, load_N, -np.radians(slip_angle_deg), np.radians(ia_deg), pressure_Pa)


def sae_mz(p, fittyp, load_N, slip_angle_deg, ia_deg=0.0, pressure_Pa=None):
    """Aligning moment in SAE J670 axes from SAE slip angle [deg]: -Mz0_iso(-alpha)."""
    return -mz0(p, fittyp, load_N, -np.radians(slip_angle_deg), np.radians(ia_deg), pressure_Pa)


def sae_fx(p, fittyp, load_N, slip_ratio, ia_deg=0.0, pressure_Pa=None):
    """Longitudinal force (same in SAE J670 and ISO-W) from the SAE slip ratio."""
    return fx0(p, fittyp, load_N, slip_ratio, np.radians(ia_deg), pressure_Pa)
