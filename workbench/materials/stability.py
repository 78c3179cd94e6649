"""Drucker stability of an incompressible hyperelastic model over a stretch range.

Drucker's postulate d sigma : d eps > 0 for incompressible isotropic solids: with principal log
strains (eps1, eps2, eps3 = -eps1 - eps2) and w(eps1, eps2) = W(e^eps1, e^eps2, e^-(eps1+eps2)),
the stress differences are sigma_a - sigma_3 = dw/deps_a, and the material is stable where the
Hessian D_ab = d^2 w / deps_a deps_b is positive definite (D11 > 0, D11 D22 - D12^2 > 0). This is
the check Abaqus applies in its hyperelastic evaluation; it is evaluated here along uniaxial,
planar and equibiaxial paths, in tension (lambda > 1) and compression (lambda < 1).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..records import Record
from .hyperelastic import MODES, Model, mode_stretches


@dataclasses.dataclass(frozen=True)
class StabilityCheck(Record):
    """Stability verdict over ``check_range`` (stretch of the loading direction, every mode).

    ``stability_range`` is the widest interval [lo, hi] around lambda = 1 in which all three
    modes are stable (scanned over [0.05, 20]); ``first_unstable`` gives, per mode and
    direction, the stretch closest to 1 where stability is lost (absent when none).
    """

    check_range: tuple[float, float]
    stable: bool
    stability_range: tuple[float, float]
    first_unstable: dict[str, float]


def _stable_along(model: Model, params: dict, mode: str, stretch: np.ndarray) -> np.ndarray:
    l1, l2, _ = mode_stretches(mode, stretch)
    D11, D12, D22 = model.log_strain_hessian(np.log(l1), np.log(l2), **params)
    scale = abs(model.shear_modulus(**params)) or 1.0
    tol = -1e-9 * scale
    with np.errstate(invalid="ignore"):
        ok = (D11 > tol) & (D22 > tol) & (D11 * D22 - D12**2 > tol * scale)
    return ok & np.isfinite(D11) & np.isfinite(D22)


def drucker_check(model: Model, params: dict, check_range=(0.5, 2.0), n: int = 400) -> StabilityCheck:
    """Drucker stability of ``model`` with ``params`` over ``check_range`` in all modes."""
    lo, hi = float(check_range[0]), float(check_range[1])
    first: dict[str, float] = {}
    lo_all, hi_all = 0.05, 20.0
    for mode in MODES:
        for direction, end in (("tension", 20.0), ("compression", 0.05)):
            lam = np.exp(np.linspace(0.0, np.log(end), n * 4))[1:]
            ok = _stable_along(model, params, mode, lam)
            if not ok.all():
                bad = float(lam[np.argmin(ok)])
                first[f"{mode}_{direction}"] = bad
                if direction == "tension":
                    hi_all = min(hi_all, bad)
                else:
                    lo_all = max(lo_all, bad)
    stable = lo_all < lo and hi_all > hi
    return StabilityCheck((lo, hi), bool(stable), (lo_all, hi_all), first)
