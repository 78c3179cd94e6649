"""Tire spring rate: the slope of a linear regression over the linear region of the loading
path of a load-deflection curve (section 5.2.1, figure 5.5).

Figure 5.5 splits the curve into a transition region at small deflection, better fitted by a
quadratic, and a linear region above it; the spring rate is the regression slope there. The
linear region is chosen automatically as the largest upper range [d_k, d_max] of the loading
path (at least ``min_points`` points and ``min_load_fraction`` of the peak load) that is
straight by two tests:

* R^2 of the line >= ``r2_min`` (0.995), and
* the quadratic-transition criterion: a quadratic F = c0 + c1 d + c2 d^2 fitted over the same
  range changes its slope by |2 c2 (d_max - d_k)| / k <= ``curvature_max`` (2 %) of the linear
  slope k across the range, or its c2 is not significant (|c2| < 2 standard errors: noise on a
  few held points); a range reaching into the transition fails it.

R^2 alone is not enough: a range with part of the transition still has R^2 > 0.995 but a slope
biased low. A fixed load range may be given instead (``load_range_N``).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import InputError
from ..io.loaddeflection import LoadDeflectionTest
from ..records import Provenance, Record


@dataclasses.dataclass(frozen=True)
class SpringRate(Record):
    """Spring rate of one run, with the region it was fitted over."""

    pressure_Pa: float
    rate_N_per_m: float
    intercept_N: float
    r2: float
    load_range_N: tuple[float, float]
    deflection_range_m: tuple[float, float]
    n_points: int
    method: str                       # "auto" (criteria above) | "fixed" (given load range)
    session: str = ""
    condition: str = ""
    provenance: Provenance = dataclasses.field(default_factory=Provenance)


def linear_fit(d: np.ndarray, f: np.ndarray) -> tuple[float, float, float]:
    """Least-squares line f = k d + c: (k, c, R^2)."""
    k, c = np.polyfit(d, f, 1)
    res = f - (k * d + c)
    ss = np.sum((f - f.mean()) ** 2)
    return float(k), float(c), float(1.0 - np.sum(res**2) / ss) if ss > 0 else float("nan")


def slope_change(d: np.ndarray, f: np.ndarray, k: float) -> tuple[float, bool]:
    """|2 c2 (d_max - d_min)| / k of a quadratic fitted over the range (relative slope change),
    and whether c2 is significant (|c2| >= 2 standard errors)."""
    coef, cov = np.polyfit(d - d.mean(), f, 2, cov=True)
    c2 = coef[0]
    return float(abs(2.0 * c2 * (d.max() - d.min()) / k)), bool(abs(c2) >= 2.0 * np.sqrt(cov[0, 0]))


def spring_rate(test: LoadDeflectionTest, r2_min: float = 0.995, curvature_max: float = 0.02,
                min_points: int = 6, min_load_fraction: float = 0.3,
                load_range_N: tuple[float, float] | None = None) -> SpringRate:
    """Spring rate of ``test`` on its loading path (see the module docstring)."""
    d, f = test.loading()
    order = np.argsort(d, kind="stable")
    d, f = d[order], f[order]
    if load_range_N is not None:
        sel = (f >= load_range_N[0]) & (f <= load_range_N[1])
        if sel.sum() < 3:
            raise InputError(f"{test.label}: fewer than 3 loading points in {load_range_N} N")
        k, c, r2 = linear_fit(d[sel], f[sel])
        return _record(test, d[sel], f[sel], k, c, r2, "fixed")
    f_peak = f.max()
    for i in range(len(d) - min_points + 1):
        dd, ff = d[i:], f[i:]
        if ff.max() - ff.min() < min_load_fraction * f_peak:
            break
        k, c, r2 = linear_fit(dd, ff)
        change, significant = slope_change(dd, ff, k)
        if k > 0 and r2 >= r2_min and (change <= curvature_max or not significant):
            return _record(test, dd, ff, k, c, r2, "auto")
    raise InputError(f"{test.label}: no linear region on the loading path (R^2 >= {r2_min}, slope "
                     f"change <= {curvature_max:.0%} over >= {min_load_fraction:.0%} of the peak load)")


def _record(test, d, f, k, c, r2, method) -> SpringRate:
    return SpringRate(pressure_Pa=test.pressure_Pa, rate_N_per_m=k, intercept_N=c, r2=r2,
                      load_range_N=(float(f.min()), float(f.max())),
                      deflection_range_m=(float(d.min()), float(d.max())), n_points=len(d),
                      method=method, session=test.session, condition=test.condition,
                      provenance=test.provenance.merged(Provenance(parameters={"method": method})))
