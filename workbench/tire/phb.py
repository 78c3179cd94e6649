"""The PHB netting contour of a bias carcass under inflation (section 5.1, eqs 5.1-5.2) and the
bias cord angle law.

The carcass of a bias tire under inflation as an inextensible cord network (section 5.1): cord
angle law sin(beta)/r = sin(beta_c)/r_c (beta from the meridian) and the first integral of
eq. 5.1, cos(theta) = f(r) = (r^2 - r_w^2) cos(beta(r)) / ((r_c^2 - r_w^2) cos(beta_c)), theta
the angle of the meridian tangent to the axle (ROLLING.md). Eq. 5.2's integrand is singular at
r_w, where the contour is vertical; here the contour is the solution of the regular arc-length
system dr/ds = -sin(theta), dz/ds = cos(theta), dtheta/ds = f'(r) (curvature f'(r)), integrated
from the crown (r_c, 0, 0) to the bead radius. Coordinates (r, z) as in
:mod:`workbench.tire.samples`.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ..errors import InputError
from ..records import Record


def cord_angle(r_m, r_c_m: float, beta_c_rad: float) -> np.ndarray:
    """Bias cord angle from the meridian at radius r: sin(beta)/r = sin(beta_c)/r_c (section 5.1)."""
    s = np.asarray(r_m) * np.sin(beta_c_rad) / r_c_m
    if np.any(np.abs(s) > 1):
        raise InputError("cord angle law sin(beta)/r = sin(beta_c)/r_c has no solution beyond "
                         f"r = {r_c_m / np.sin(beta_c_rad):.4g} m")
    return np.arcsin(s)


def phb_cos_theta(r_m, r_c_m: float, r_w_m: float, beta_c_rad: float) -> np.ndarray:
    """First integral of eq. 5.1: cos(theta) = (r^2 - r_w^2) cos(beta) / ((r_c^2 - r_w^2) cos(beta_c))."""
    r = np.asarray(r_m, dtype=float)
    s2 = np.sin(beta_c_rad) ** 2
    return ((r**2 - r_w_m**2) * np.sqrt(r_c_m**2 - r**2 * s2)
            / (r_c_m * (r_c_m**2 - r_w_m**2) * np.cos(beta_c_rad)))


def phb_curvature(r_m, r_c_m: float, r_w_m: float, beta_c_rad: float) -> np.ndarray:
    """d(cos theta)/dr = dtheta/ds: the meridian curvature of the PHB contour."""
    r = np.asarray(r_m, dtype=float)
    s2 = np.sin(beta_c_rad) ** 2
    q = np.sqrt(r_c_m**2 - r**2 * s2)
    return (2 * r * q - (r**2 - r_w_m**2) * r * s2 / q) / (r_c_m * (r_c_m**2 - r_w_m**2) * np.cos(beta_c_rad))


def phb_ode_residual(r_m, dz_dr, d2z_dr2, r_c_m: float, r_w_m: float, beta_c_rad: float):
    """Residual of eq. 5.1: z'' + z' (1 + z'^2) [r sin^2 b_c / (r_c^2 - r^2 sin^2 b_c) - 2 r / (r^2 - r_w^2)]."""
    r = np.asarray(r_m, dtype=float)
    s2 = np.sin(beta_c_rad) ** 2
    return d2z_dr2 + dz_dr * (1 + dz_dr**2) * (r * s2 / (r_c_m**2 - r**2 * s2) - 2 * r / (r**2 - r_w_m**2))


@dataclasses.dataclass(frozen=True)
class PHBContour(Record):
    """The PHB equilibrium contour from the crown to the bead radius, by arc length s."""

    r_c_m: float
    r_w_m: float
    beta_c_rad: float
    s_m: np.ndarray
    r_m: np.ndarray
    z_m: np.ndarray
    theta_rad: np.ndarray          # meridian tangent angle to the axle (0 at the crown)

    @property
    def max_half_width_m(self) -> float:
        return float(self.z_m.max())

    @property
    def cord_length_m(self) -> float:
        """Length of a cord from the crown to the end: integral of ds / cos(beta)."""
        beta = cord_angle(self.r_m, self.r_c_m, self.beta_c_rad)
        return float(np.trapezoid(1.0 / np.cos(beta), self.s_m))

    def z_at(self, r_m, branch: str = "upper") -> np.ndarray:
        """z(r) on the branch above (``upper``) or below (``lower``) r_w."""
        i = int(np.argmax(self.z_m))
        r, z = (self.r_m[:i + 1], self.z_m[:i + 1]) if branch == "upper" else (self.r_m[i:], self.z_m[i:])
        order = np.argsort(r)
        return np.interp(r_m, r[order], z[order])


def phb_contour(r_c_m: float, r_w_m: float, beta_c_rad: float, r_end_m: float,
                n_points: int = 400) -> PHBContour:
    """Integrate the PHB contour in arc length from the crown (r_c, 0) down to radius ``r_end``.

    Raises InputError when the contour turns back (cos(theta) reaches -1) before r_end: no PHB
    shape with these r_c, r_w, beta_c reaches the bead.
    """
    if not 0 < r_end_m < r_w_m < r_c_m:
        raise InputError(f"PHB needs 0 < r_end < r_w < r_c, got {r_end_m:.4g}, {r_w_m:.4g}, {r_c_m:.4g} m")

    def rhs(_s, y):
        return [-np.sin(y[2]), np.cos(y[2]), phb_curvature(y[0], r_c_m, r_w_m, beta_c_rad)]

    def reached(_s, y):
        return y[0] - r_end_m
    reached.terminal, reached.direction = True, -1

    def turned(_s, y):
        return y[2] - np.pi
    turned.terminal = True

    def above_crown(_s, y):          # r_w too close to r_c: the meridian bends outward
        return y[0] - r_c_m * (1 + 1e-9)
    above_crown.terminal, above_crown.direction = True, 1

    s_max = 4.0 * (r_c_m - r_end_m) + 4.0 * r_c_m
    sol = solve_ivp(rhs, (0.0, s_max), [r_c_m, 0.0, 0.0], events=(reached, turned, above_crown), rtol=1e-11,
                    atol=1e-13, dense_output=True, method="DOP853")
    if not sol.t_events[0].size:
        raise InputError(f"PHB contour with r_w = {r_w_m * 1e3:.2f} mm turns back (or rises above "
                         f"the crown) before r = {r_end_m * 1e3:.1f} mm: no netting shape reaches the bead")
    s = np.linspace(0.0, sol.t_events[0][0], n_points)
    r, z, th = sol.sol(s)
    r[-1] = r_end_m
    return PHBContour(r_c_m=r_c_m, r_w_m=r_w_m, beta_c_rad=beta_c_rad, s_m=s, r_m=r, z_m=z, theta_rad=th)


def solve_r_w(r_c_m: float, beta_c_rad: float, r_end_m: float, *, z_end_m: float | None = None,
              cord_length_m: float | None = None, half_width_m: float | None = None) -> float:
    """r_w of the PHB contour from one condition: the bead point (r_end, z_end), the cord length
    from crown to r_end, or the maximum half width of the carcass line."""
    given = [(n, v) for n, v in (("z_end", z_end_m), ("cord_length", cord_length_m),
                                 ("half_width", half_width_m)) if v is not None]
    if len(given) != 1:
        raise InputError("solve_r_w needs exactly one of z_end, cord_length, half_width")
    name, target = given[0]

    def value(r_w):
        c = phb_contour(r_c_m, r_w, beta_c_rad, r_end_m, n_points=800)
        return {"z_end": c.z_m[-1], "cord_length": c.cord_length_m,
                "half_width": c.max_half_width_m}[name] - target

    lo = r_end_m + 1e-6 * r_c_m
    grid = np.linspace(lo, r_c_m * (1 - 1e-6), 40)
    values = []
    for g in grid:
        try:
            values.append(value(g))
        except InputError:
            values.append(np.nan)
    values = np.asarray(values)
    for i in range(len(grid) - 1):
        if np.isfinite(values[i]) and np.isfinite(values[i + 1]) and values[i] * values[i + 1] <= 0:
            return float(brentq(value, grid[i], grid[i + 1], xtol=1e-12))
    raise InputError(f"no PHB contour (r_c = {r_c_m * 1e3:.1f} mm, beta_c = "
                     f"{np.degrees(beta_c_rad):.1f} deg) reaches {name} = {target:.4g} m")
