"""Magic Formula pure-slip tire forces: Fx0, Fy0, Mz0 (MF 6.1 and MF 5.2), in ISO-W axes.

Equations from Pacejka, *Tire and Vehicle Dynamics*, 3rd ed. (2012), section 4.3.2, numbered
(4.E1)-(4.E49) there, with the inflation-pressure terms of MF 6.1 (Besselink, Schmeitz and
Pacejka, "An improved Magic Formula/Swift tyre model that can handle inflation pressure
changes", Vehicle System Dynamics 48, 2010); MF 5.2 (``FITTYP = 52``) as in the MF-Tyre 5.2
manual: no pressure terms, camber through ``gamma * LGAY`` etc. Variable names are the ``.tir``
keys (PCY1, PKY1, ...). Turn slip, speed dependence and combined slip are not modelled here
(all zeta factors = 1, LMUV = 0, V = LONGVL).

Inputs, once, with units and axes (ISO-W, as every TNO ``.tir`` file):
``fz_N`` normal load, positive in compression [N]; ``slip_angle_rad`` alpha [rad], positive when
the ISO-W lateral velocity of the contact is negative, so Fy < 0 for alpha > 0 (PKY1 < 0);
``kappa`` longitudinal slip (SAE definition, omega R_e / v - 1) [-]; ``gamma_rad`` inclination [rad];
``pressure_Pa`` inflation [Pa]. Outputs in N and N m, ISO-W.

SAE J670 curve records (y right, z down) relate by Fy_sae(alpha_sae) = -Fy_iso(-alpha_sae),
Mz_sae(alpha_sae) = -Mz_iso(-alpha_sae); Fx and kappa and gamma are the same in both
(:func:`sae_fy`, :func:`sae_mz`).

Physical admissibility is written once, :func:`admissibility`, as values c that must be <= 0;
the fit adds them as penalties and the report shows them.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Mapping

import numpy as np

from ..errors import InputError
from ..records import Provenance, Record

VERSIONS = {61: "6.1", 52: "5.2"}
_EPS = 1e-9  # epsilon_x, epsilon_y, epsilon_K of (4.E13), (4.E26), (4.E39)

#: coefficients each pure-slip function uses, per version (defaults: 0, scaling factors 1)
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
SCALING_KEYS = ("LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "LGAX", "LCY", "LMUY", "LEY",
                "LKY", "LHY", "LVY", "LGAY", "LTR", "LRES", "LGAZ", "LKYC", "LKZC")


def coefficient_keys(fittyp: int) -> tuple[str, ...]:
    """Every coefficient key the pure-slip functions of ``fittyp`` read."""
    _version(fittyp)
    extra = FX_KEYS_61 + FY_KEYS_61 + MZ_KEYS_61 if fittyp == 61 else FY_KEYS_52
    return FX_KEYS + FY_KEYS + MZ_KEYS + extra


@dataclasses.dataclass(frozen=True)
class MFParameters(Record):
    """A Magic Formula parameter set: reference values and coefficients by their ``.tir`` keys.

    ``coefficients`` holds the P*/Q*/R* coefficients and L* scaling factors (a key absent is 0 for
    a coefficient and 1 for a scaling factor); ``sections`` any other ``.tir`` content kept for a
    faithful round trip ({section: {key: value}}).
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
        _version(self.fittyp)

    def values(self) -> dict[str, float]:
        """Flat mapping the MF functions read: references + every coefficient with defaults."""
        out = {k: 0.0 for k in coefficient_keys(self.fittyp)}
        out.update({k: 1.0 for k in SCALING_KEYS})
        out.update(self.coefficients)
        out.update(FNOMIN=self.fnomin_N, UNLOADED_RADIUS=self.unloaded_radius_m,
                   NOMPRES=self.nompres_Pa)
        return out

    def with_coefficients(self, **values: float) -> "MFParameters":
        return dataclasses.replace(self, coefficients={**self.coefficients, **values})


def _version(fittyp: int) -> str:
    if fittyp not in VERSIONS:
        raise InputError(f"FITTYP {fittyp} is not supported (supported: 61 = MF 6.1, 52 = MF 5.2)")
    return VERSIONS[fittyp]


def _common(p: Mapping[str, float], fz_N, pressure_Pa):
    """Fz0' = FNOMIN LFZO (4.E1); dfz (4.E2a); dpi (4.E2b)."""
    fz0 = p["FNOMIN"] * p["LFZO"]
    dfz = (np.asarray(fz_N, float) - fz0) / fz0
    nompres = p["NOMPRES"]
    dpi = (np.asarray(pressure_Pa, float) - nompres) / nompres if nompres > 0 else 0.0 * dfz
    return fz0, dfz, dpi


def fx0(p: Mapping[str, float], fittyp: int, fz_N, kappa, gamma_rad=0.0, pressure_Pa=None):
    """Pure longitudinal force Fx0 [N], (4.E9)-(4.E18).

    Fx0 = Dx sin[Cx atan{Bx kx - Ex (Bx kx - atan(Bx kx))}] + SVx, kx = kappa + SHx;
    MF 6.1 adds (1 + PPX3 dpi + PPX4 dpi^2) to mu_x and (1 + PPX1 dpi + PPX2 dpi^2) to Kxk.
    """
    _version(fittyp)
    fz = np.asarray(fz_N, float)
    kappa = np.asarray(kappa, float)
    fz0, dfz, dpi = _common(p, fz, p["NOMPRES"] if pressure_Pa is None else pressure_Pa)
    gx = np.asarray(gamma_rad, float) * (p["LGAX"] if fittyp == 52 else 1.0)
    pres_mu = 1 + p["PPX3"] * dpi + p["PPX4"] * dpi**2 if fittyp == 61 else 1.0
    pres_k = 1 + p["PPX1"] * dpi + p["PPX2"] * dpi**2 if fittyp == 61 else 1.0
    shx = (p["PHX1"] + p["PHX2"] * dfz) * p["LHX"]                                   # (4.E17)
    svx = fz * (p["PVX1"] + p["PVX2"] * dfz) * p["LVX"] * p["LMUX"]                  # (4.E18)
    kx = kappa + shx                                                                 # (4.E10)
    cx = p["PCX1"] * p["LCX"]                                                        # (4.E11)
    mux = (p["PDX1"] + p["PDX2"] * dfz) * pres_mu * (1 - p["PDX3"] * gx**2) * p["LMUX"]  # (4.E13)
    dx = mux * fz                                                                    # (4.E12)
    ex = np.minimum((p["PEX1"] + p["PEX2"] * dfz + p["PEX3"] * dfz**2)
                    * (1 - p["PEX4"] * np.sign(kx)) * p["LEX"], 1.0)                 # (4.E14)
    kxk = fz * (p["PKX1"] + p["PKX2"] * dfz) * np.exp(p["PKX3"] * dfz) * pres_k * p["LKX"]  # (4.E15)
    bx = kxk / (cx * dx + _EPS)                                                      # (4.E16)
    return dx * np.sin(cx * np.arctan(bx * kx - ex * (bx * kx - np.arctan(bx * kx)))) + svx


def fy0_terms(p: Mapping[str, float], fittyp: int, fz_N, slip_angle_rad, gamma_rad=0.0,
              pressure_Pa=None) -> dict[str, np.ndarray]:
    """The factors of the pure lateral force, (4.E19)-(4.E30): By, Cy, Dy, Ey, Kya, SHy, SVy, Fy0.

    MF 6.1: gamma* = sin(gamma); Kya = PKY1 Fz0' (1 + PPY1 dpi)(1 - PKY3 |gamma*|)
    sin[PKY4 atan(Fz / ((PKY2 + PKY5 gamma*^2)(1 + PPY2 dpi) Fz0'))] LKY (4.E25);
    SHy = (PHY1 + PHY2 dfz) LHY + (Kyg0 gamma* - SVyg) / Kya (4.E27).
    MF 5.2: gamma_y = gamma LGAY; Kya = PKY1 Fz0 sin(2 atan(Fz / (PKY2 Fz0'))) (1 - PKY3 |gamma_y|)
    LFZO LKY; SHy = (PHY1 + PHY2 dfz) LHY + PHY3 gamma_y.
    """
    _version(fittyp)
    fz = np.asarray(fz_N, float)
    a = np.tan(np.asarray(slip_angle_rad, float))                                    # (4.E3)
    fz0, dfz, dpi = _common(p, fz, p["NOMPRES"] if pressure_Pa is None else pressure_Pa)
    g = np.asarray(gamma_rad, float)
    cy = p["PCY1"] * p["LCY"]                                                        # (4.E21)
    if fittyp == 61:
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
        ey = ((p["PEY1"] + p["PEY2"] * dfz)
              * (1 + p["PEY5"] * gs**2 - (p["PEY3"] + p["PEY4"] * gs) * np.sign(ay)) * p["LEY"])
    else:
        gy = g * p["LGAY"]
        muy = (p["PDY1"] + p["PDY2"] * dfz) * (1 - p["PDY3"] * gy**2) * p["LMUY"]
        kya = (p["PKY1"] * p["FNOMIN"] * np.sin(2 * np.arctan(fz / (p["PKY2"] * fz0)))
               * (1 - p["PKY3"] * np.abs(gy)) * p["LFZO"] * p["LKY"])
        svy = fz * (p["PVY1"] + p["PVY2"] * dfz + (p["PVY3"] + p["PVY4"] * dfz) * gy) * p["LVY"] * p["LMUY"]
        shy = (p["PHY1"] + p["PHY2"] * dfz) * p["LHY"] + p["PHY3"] * gy
        ay = a + shy
        ey = (p["PEY1"] + p["PEY2"] * dfz) * (1 - (p["PEY3"] + p["PEY4"] * gy) * np.sign(ay)) * p["LEY"]
    ey = np.minimum(ey, 1.0)                                                         # (4.E24)
    dy = muy * fz                                                                    # (4.E22)
    by = kya / (cy * dy + _EPS)                                                      # (4.E26)
    fy = dy * np.sin(cy * np.arctan(by * ay - ey * (by * ay - np.arctan(by * ay)))) + svy  # (4.E19)
    return {"By": by, "Cy": cy * np.ones_like(fz), "Dy": dy, "Ey": ey, "Kya": kya, "SHy": shy,
            "SVy": svy, "muy": muy, "Fy0": fy}


def fy0(p, fittyp, fz_N, slip_angle_rad, gamma_rad=0.0, pressure_Pa=None):
    """Pure lateral force Fy0 [N] (4.E19), ISO-W: the ``Fy0`` of :func:`fy0_terms`."""
    return fy0_terms(p, fittyp, fz_N, slip_angle_rad, gamma_rad, pressure_Pa)["Fy0"]


def mz0(p: Mapping[str, float], fittyp: int, fz_N, slip_angle_rad, gamma_rad=0.0, pressure_Pa=None):
    """Pure aligning moment Mz0 = -t0 Fy0' + Mzr0 [N m], (4.E31)-(4.E49).

    t0 = Dt cos[Ct atan{Bt at - Et (Bt at - atan(Bt at))}] cos(alpha), at = alpha* + SHt;
    Mzr0 = Dr cos[atan(Br ar)] cos(alpha), ar = alpha* + SHy + SVy / Kya. MF 6.1 takes Fy0' at
    gamma = 0 and adds PPZ1 (trail) and PPZ2 (residual torque) pressure terms; MF 5.2 takes Fy0 at
    the actual gamma (gamma_z = gamma LGAZ).
    """
    _version(fittyp)
    fz = np.asarray(fz_N, float)
    alpha = np.asarray(slip_angle_rad, float)
    a = np.tan(alpha)
    pressure = p["NOMPRES"] if pressure_Pa is None else pressure_Pa
    fz0, dfz, dpi = _common(p, fz, pressure)
    r0 = p["UNLOADED_RADIUS"]
    g = np.asarray(gamma_rad, float)
    gz = np.sin(g) if fittyp == 61 else g * p["LGAZ"]
    fy = fy0_terms(p, fittyp, fz, alpha, g, pressure)
    fy_prime = fy0(p, fittyp, fz, alpha, 0.0, pressure) if fittyp == 61 else fy["Fy0"]
    sht = p["QHZ1"] + p["QHZ2"] * dfz + (p["QHZ3"] + p["QHZ4"] * dfz) * gz           # (4.E35)
    at = a + sht                                                                     # (4.E34)
    ar = a + fy["SHy"] + fy["SVy"] / (fy["Kya"] + _EPS)                              # (4.E37-38)
    bt = ((p["QBZ1"] + p["QBZ2"] * dfz + p["QBZ3"] * dfz**2)
          * (1 + p["QBZ4"] * gz + p["QBZ5"] * np.abs(gz)) * p["LKY"] / p["LMUY"])     # (4.E40)
    ct = p["QCZ1"]                                                                   # (4.E41)
    trail_p = 1 - p["PPZ1"] * dpi if fittyp == 61 else 1.0
    dt = (fz * (r0 / fz0) * (p["QDZ1"] + p["QDZ2"] * dfz) * trail_p * p["LTR"]
          * (1 + p["QDZ3"] * (np.abs(gz) if fittyp == 61 else gz) + p["QDZ4"] * gz**2))  # (4.E42)
    et = np.minimum((p["QEZ1"] + p["QEZ2"] * dfz + p["QEZ3"] * dfz**2)
                    * (1 + (p["QEZ4"] + p["QEZ5"] * gz) * (2 / math.pi) * np.arctan(bt * ct * at)),
                    1.0)                                                             # (4.E44)
    t0 = dt * np.cos(ct * np.arctan(bt * at - et * (bt * at - np.arctan(bt * at)))) * np.cos(alpha)  # (4.E33)
    br = p["QBZ9"] * p["LKY"] / p["LMUY"] + p["QBZ10"] * fy["By"] * fy["Cy"]          # (4.E45)
    if fittyp == 61:
        dr = fz * r0 * ((p["QDZ6"] + p["QDZ7"] * dfz) * p["LRES"]
                        + ((p["QDZ8"] + p["QDZ9"] * dfz) * (1 + p["PPZ2"] * dpi)
                           + (p["QDZ10"] + p["QDZ11"] * dfz) * np.abs(gz)) * gz * p["LKZC"]) * p["LMUY"]
    else:
        dr = fz * r0 * ((p["QDZ6"] + p["QDZ7"] * dfz) * p["LRES"] + (p["QDZ8"] + p["QDZ9"] * dfz) * gz) * p["LMUY"]
    mzr0 = dr * np.cos(np.arctan(br * ar)) * np.cos(alpha)                            # (4.E36)
    return -t0 * fy_prime + mzr0                                                     # (4.E31)


def sae_fy(p, fittyp, load_N, slip_angle_deg, ia_deg=0.0, pressure_Pa=None):
    """Lateral force in SAE J670 axes from SAE slip angle [deg]: -Fy0_iso(-alpha)."""
    return -fy0(p, fittyp, load_N, -np.radians(slip_angle_deg), np.radians(ia_deg), pressure_Pa)


def sae_mz(p, fittyp, load_N, slip_angle_deg, ia_deg=0.0, pressure_Pa=None):
    """Aligning moment in SAE J670 axes from SAE slip angle [deg]: -Mz0_iso(-alpha)."""
    return -mz0(p, fittyp, load_N, -np.radians(slip_angle_deg), np.radians(ia_deg), pressure_Pa)


def sae_fx(p, fittyp, load_N, slip_ratio, ia_deg=0.0, pressure_Pa=None):
    """Longitudinal force (same in SAE J670 and ISO-W) from the SAE slip ratio."""
    return fx0(p, fittyp, load_N, slip_ratio, np.radians(ia_deg), pressure_Pa)


@dataclasses.dataclass(frozen=True)
class OperatingRange(Record):
    """The ranges a parameter set must be admissible over (those of the data it was fitted to)."""

    load_N: tuple[float, float]
    ia_deg: tuple[float, float] = (0.0, 0.0)
    pressure_Pa: tuple[float, float] | None = None


def admissibility(p: Mapping[str, float], fittyp: int, rng: OperatingRange,
                  which: tuple[str, ...] = ("fx", "fy", "mz")) -> dict[str, float]:
    """Physical-admissibility constraints c(params) <= 0, worst case over ``rng`` (checked at
    its ends and middle in load, inclination and pressure).

    fy: 1 - Cy <= 0 and Cy - 2 <= 0 (shape factor keeps the sign of Fy with alpha), -mu_y <= 0,
    Ey - 1 <= 0 (4.E24), Kya <= 0 (ISO-W: Fy opposes alpha, positive cornering stiffness);
    fx: 1 - Cx <= 0, Cx - 2 <= 0, -mu_x <= 0, Ex - 1 <= 0 (4.E14), -Kxk <= 0;
    mz: -Dt <= 0 (positive pneumatic trail), -Bt <= 0, -Ct <= 0.
    The same values serve the fit (as penalties) and the report (as pass/fail).
    """
    fz = np.linspace(*rng.load_N, 3)
    ia = np.radians(np.linspace(*rng.ia_deg, 3))
    pr = np.linspace(*rng.pressure_Pa, 3) if rng.pressure_Pa else np.array([p["NOMPRES"]])
    FZ, IA, PR = (x.ravel() for x in np.meshgrid(fz, ia, pr, indexing="ij"))
    fz0, dfz, dpi = _common(p, FZ, PR)
    c: dict[str, float] = {}
    if "fy" in which:
        t = {s: fy0_terms(p, fittyp, FZ, s * np.radians(1.0), IA, PR) for s in (-1.0, 1.0)}
        cy = p["PCY1"] * p["LCY"]
        c["fy: 1 - Cy"] = 1 - cy
        c["fy: Cy - 2"] = cy - 2
        c["fy: -mu_y"] = float(np.max(-t[1.0]["muy"]))
        c["fy: Ey - 1"] = float(max(np.max(_raw_ey(p, fittyp, dfz, IA, s)) for s in (-1, 1)) - 1)
        c["fy: Kya"] = float(np.max(t[1.0]["Kya"]))
    if "fx" in which:
        cx = p["PCX1"] * p["LCX"]
        pres_mu = 1 + p["PPX3"] * dpi + p["PPX4"] * dpi**2 if fittyp == 61 else 1.0
        pres_k = 1 + p["PPX1"] * dpi + p["PPX2"] * dpi**2 if fittyp == 61 else 1.0
        mux = (p["PDX1"] + p["PDX2"] * dfz) * pres_mu * (1 - p["PDX3"] * IA**2) * p["LMUX"]
        kxk = FZ * (p["PKX1"] + p["PKX2"] * dfz) * np.exp(p["PKX3"] * dfz) * pres_k * p["LKX"]
        ex = max(np.max((p["PEX1"] + p["PEX2"] * dfz + p["PEX3"] * dfz**2) * (1 - p["PEX4"] * s))
                 for s in (-1, 1)) * p["LEX"]
        c.update({"fx: 1 - Cx": 1 - cx, "fx: Cx - 2": cx - 2, "fx: -mu_x": float(np.max(-mux)),
                  "fx: Ex - 1": float(ex - 1), "fx: -Kxk": float(np.max(-kxk))})
    if "mz" in which:
        c["mz: -Dt"] = -float(np.min(p["QDZ1"] + p["QDZ2"] * dfz) * np.sign(p["LTR"]))
        c["mz: -Bt"] = -float(np.min(p["QBZ1"] + p["QBZ2"] * dfz + p["QBZ3"] * dfz**2))
        c["mz: -Ct"] = -float(p["QCZ1"])
    return c


def _raw_ey(p, fittyp, dfz, g, sign):
    """Ey before the cap at 1 of (4.E24), for the admissibility check."""
    if fittyp == 61:
        gs = np.sin(g)
        return (p["PEY1"] + p["PEY2"] * dfz) * (1 + p["PEY5"] * gs**2 - (p["PEY3"] + p["PEY4"] * gs) * sign) * p["LEY"]
    gy = g * p["LGAY"]
    return (p["PEY1"] + p["PEY2"] * dfz) * (1 - (p["PEY3"] + p["PEY4"] * gy) * sign) * p["LEY"]


def violations(constraints: Mapping[str, float], tol: float = 1e-9) -> dict[str, float]:
    """The constraints that are violated (c > tol)."""
    return {k: v for k, v in constraints.items() if v > tol}
