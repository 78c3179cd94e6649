"""Validation metrics of the study (sections 6.4-6.6): small pure functions of curves.

Each takes arrays (slip, force) or :class:`~workbench.metrics.curves.SlipSweep` records, so a
measured curve and a simulated one are treated alike. SAE J670 signs: a cornering curve has Fy
opposite to the slip angle, so the cornering stiffness C_alpha = -dFy/dalpha is positive.
"""

from __future__ import annotations

import numpy as np

from .curves import SlipSweep

#: the windows of the slip stiffnesses at zero slip (table 6.4): slip angle (deg), slip ratio
SLIP_ANGLE_WINDOW_DEG = 2.0
SLIP_RATIO_WINDOW = 0.03


def common_grid(x_a: np.ndarray, x_b: np.ndarray, n: int = 401) -> np.ndarray:
    """``n`` points over the overlap of two slip ranges."""
    lo, hi = max(np.min(x_a), np.min(x_b)), min(np.max(x_a), np.max(x_b))
    if hi <= lo:
        raise ValueError("the two curves' slip ranges do not overlap")
    return np.linspace(lo, hi, n)


def enclosed_area(x: np.ndarray, y: np.ndarray) -> float:
    """A = integral of |y| dx: the area between a curve and its slip axis (trapezoidal)."""
    order = np.argsort(x)
    x, y = np.asarray(x)[order], np.abs(np.asarray(y)[order])
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


def area_error_percent(sim: SlipSweep, test: SlipSweep, n: int = 401) -> float:
    """Study eq. (6.1): error% = (A_sim - A_test) / A_test x 100, both areas over the common
    slip range, each curve interpolated linearly on the same grid."""
    x = common_grid(sim.slip, test.slip, n)
    a_sim = enclosed_area(x, np.interp(x, sim.slip, sim.force_N))
    a_test = enclosed_area(x, np.interp(x, test.slip, test.force_N))
    return 100.0 * (a_sim - a_test) / a_test


def residuals(sim: SlipSweep, test: SlipSweep) -> tuple[np.ndarray, np.ndarray]:
    """(slip, F_sim - F_test) at the test's slip points inside the simulation's range
    (the residual plots of figs. 6.9(c, d) and 6.11(c, d))."""
    inside = (test.slip >= sim.slip.min()) & (test.slip <= sim.slip.max())
    x = test.slip[inside]
    return x, np.interp(x, sim.slip, sim.force_N) - test.force_N[inside]


def residual_stats(sim: SlipSweep, test: SlipSweep) -> tuple[float, float]:
    """Mean and standard deviation (ddof = 1) of the residuals, N (table 6.4)."""
    _, r = residuals(sim, test)
    return float(np.mean(r)), float(np.std(r, ddof=1))


def slope_at_zero(x: np.ndarray, y: np.ndarray, window: float) -> tuple[float, float]:
    """(dy/dx, y) at x = 0 of a least-squares polynomial over |x| <= ``window``: the slip
    stiffness at zero slip of a measured or simulated curve (section 6.4; table 6.4's windows
    SLIP_ANGLE_WINDOW_DEG and SLIP_RATIO_WINDOW).

    A cubic where at least five points lie in the window and they reach half the window on
    both sides of zero: it takes up the curvature of the Magic Formula's near-linear part, so
    the slope is unbiased to third order in the window (a straight-line fit over the same
    window is not). Else a straight line through the points in the window, which needs one on
    each side of zero (with three points -h, 0, h it is the central difference
    (y(h) - y(-h)) / 2 h): the slope of a sweep with few small slips. ValueError with fewer.
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    sel = np.abs(x) <= window
    xs, ys = x[sel], y[sel]
    if sel.sum() >= 5 and xs.min() <= -window / 2 and xs.max() >= window / 2:
        c = np.polyfit(xs, ys, 3)
        return float(c[2]), float(c[3])
    if not (np.any(xs < 0) and np.any(xs > 0)):
        raise ValueError(f"no points on both sides of zero within |slip| <= {window}")
    c = np.polyfit(xs, ys, 1)
    return float(c[0]), float(c[1])


def cornering_stiffness_N_per_deg(curve: SlipSweep, window_deg: float = SLIP_ANGLE_WINDOW_DEG) -> float:
    """C_alpha = -dFy/dalpha at SA = 0 [N/deg] (section 6.4: the slope of the curve at SA = 0;
    SAE J670 sign, so a positive magnitude for a physical tire)."""
    return -slope_at_zero(curve.slip, curve.force_N, window_deg)[0]


def longitudinal_stiffness_N(curve: SlipSweep, window: float = SLIP_RATIO_WINDOW) -> float:
    """C_x = dFx/d(slip ratio) at slip = 0 [N per unit slip] (of whichever slip ratio the curve
    uses: ``sr_loaded`` or ``sx_sae``)."""
    return slope_at_zero(curve.slip, curve.force_N, window)[0]


def aligning_stiffness_Nm_per_deg(curve: SlipSweep, window_deg: float = SLIP_ANGLE_WINDOW_DEG) -> float:
    """dMz/dalpha at SA = 0 [N m/deg] of a cornering curve's aligning moment (SAE J670 sign)."""
    return slope_at_zero(curve.slip, curve.mz_Nm, window_deg)[0]


def peak_magnitude(values: np.ndarray) -> float:
    """max |value| over a curve: its peak force [N] or aligning moment [N m]."""
    return float(np.max(np.abs(values)))


def peak_mu(curve: SlipSweep) -> float:
    """max |F| / Fz over the curve: the apparent friction coefficient (section 6.2.3)."""
    return peak_magnitude(curve.force_N) / curve.load_N


def rms(values: np.ndarray) -> float:
    """sqrt(mean(value^2)): the root mean square of residuals [N or N m]."""
    return float(np.sqrt(np.mean(np.asarray(values) ** 2)))


def pull_forces(curve: SlipSweep, window: float | None = None) -> dict[str, float]:
    """Asymmetry of a curve (section 6.6, SAE J670 tire pull forces).

    ``force_at_zero_slip_N``: F at slip = 0 (the pull force: for a direction-averaged cornering
    curve, ply steer plus conicity, which one rotation direction cannot separate);
    ``slip_at_zero_force``: where F crosses 0 (the crossing nearest zero slip, interpolated
    linearly between the two points around it);
    ``peak_asymmetry``: (max F - |min F|) / (max F + |min F|);
    ``area_asymmetry``: (A+ - A-) / (A+ + A-) over the symmetric slip range |slip| <= min(|ends|).
    """
    if window is None:
        window = SLIP_ANGLE_WINDOW_DEG if curve.test == "cornering" else SLIP_RATIO_WINDOW
    slope, f0 = slope_at_zero(curve.slip, curve.force_N, window)
    x, y = curve.slip, curve.force_N
    half = min(abs(x.min()), abs(x.max()))
    g = np.linspace(0.0, half, 201)
    a_pos = enclosed_area(g, np.interp(g, x, y))
    a_neg = enclosed_area(-g, np.interp(-g, x, y))
    fmax, fmin = float(np.max(y)), float(np.min(y))
    return {"force_at_zero_slip_N": f0, "slip_at_zero_force": _zero_crossing(x, y, -f0 / slope),
            "peak_asymmetry": (fmax - abs(fmin)) / (fmax + abs(fmin)),
            "area_asymmetry": (a_pos - a_neg) / (a_pos + a_neg)}


def _zero_crossing(x: np.ndarray, y: np.ndarray, guess: float) -> float:
    """The slip where y changes sign nearest to ``guess`` (linear between the two points)."""
    i = np.flatnonzero(np.sign(y[:-1]) * np.sign(y[1:]) <= 0)
    if i.size == 0:
        return guess
    x0 = x[i] - y[i] * (x[i + 1] - x[i]) / np.where(y[i + 1] != y[i], y[i + 1] - y[i], 1.0)
    return float(x0[np.argmin(np.abs(x0 - guess))])
