"""Physical admissibility of a Magic Formula parameter set, written once as c(params) <= 0.

The constraints are the signs and bounds the pure-slip factors of
:mod:`workbench.validation.magic_formula` must keep over the operating range of the data a set
was fitted to (the MFeval practice): the shape factors C between 1 and 2 (Fy and Fx keep the
sign of the slip), the friction coefficients positive, the curvature factors E at most 1 before
their cap ((4.E14), (4.E24)), the slip stiffnesses of the right sign (ISO-W), and a positive
pneumatic trail. The same values serve the fit (:mod:`workbench.validation.mf_fit`, as
penalties) and the report (as pass/fail).
"""

from __future__ import annotations

import dataclasses
from typing import Mapping

import numpy as np

from ..records import Record
from .magic_formula import ex_uncapped, ey_uncapped, fx_peak_and_stiffness, fy0_terms, increments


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
    """
    fz = np.linspace(*rng.load_N, 3)
    ia = np.radians(np.linspace(*rng.ia_deg, 3))
    pr = np.linspace(*rng.pressure_Pa, 3) if rng.pressure_Pa else np.array([p["NOMPRES"]])
    FZ, IA, PR = (x.ravel() for x in np.meshgrid(fz, ia, pr, indexing="ij"))
    fz0, dfz, dpi = increments(p, FZ, PR)
    c: dict[str, float] = {}
    if "fy" in which:
        t = {s: fy0_terms(p, fittyp, FZ, s * np.radians(1.0), IA, PR) for s in (-1.0, 1.0)}
        cy = p["PCY1"] * p["LCY"]
        c["fy: 1 - Cy"] = 1 - cy
        c["fy: Cy - 2"] = cy - 2
        c["fy: -mu_y"] = float(np.max(-t[1.0]["muy"]))
        c["fy: Ey - 1"] = float(max(np.max(ey_uncapped(p, fittyp, dfz, IA, s)) for s in (-1, 1)) - 1)
        c["fy: Kya"] = float(np.max(t[1.0]["Kya"]))
    if "fx" in which:
        cx = p["PCX1"] * p["LCX"]
        mux, kxk = fx_peak_and_stiffness(p, fittyp, FZ, dfz, dpi, IA)
        ex = max(np.max(ex_uncapped(p, dfz, s)) for s in (-1, 1))
        c.update({"fx: 1 - Cx": 1 - cx, "fx: Cx - 2": cx - 2, "fx: -mu_x": float(np.max(-mux)),
                  "fx: Ex - 1": float(ex - 1), "fx: -Kxk": float(np.max(-kxk))})
    if "mz" in which:
        c["mz: -Dt"] = -float(np.min(p["QDZ1"] + p["QDZ2"] * dfz) * np.sign(p["LTR"]))
        c["mz: -Bt"] = -float(np.min(p["QBZ1"] + p["QBZ2"] * dfz + p["QBZ3"] * dfz**2))
        c["mz: -Ct"] = -float(p["QCZ1"])
    return c


def violations(constraints: Mapping[str, float], tol: float = 1e-9) -> dict[str, float]:
    """The constraints that are violated (c > tol)."""
    return {k: v for k, v in constraints.items() if v > tol}
