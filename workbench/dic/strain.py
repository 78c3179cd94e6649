"""Strain from DIC displacements: local least-squares plane fits, strain measures, principals.

Displacement gradients at each grid point come from fitting planes ``u = a0 + a1 dx + a2 dy``
(and the same for v) to the valid points of a ``window`` x ``window`` neighbourhood of the
grid (pointwise least squares: Pan, Asundi, Xie & Gao 2009, Opt. Lasers Eng. 47, 865-874),
all points at once through window sums (no loop over points). With ``F = I + grad u``:

- Green-Lagrange   ``E = (F^T F - I) / 2``:
  ``Exx = ux + (ux^2 + vx^2)/2``, ``Eyy = vy + (uy^2 + vy^2)/2``,
  ``Exy = (uy + vx + ux uy + vx vy)/2``
- engineering (small strain) ``eps = (grad u + grad u^T) / 2``
- logarithmic (Hencky, Lagrangian) ``ln U = ln(C) / 2``, ``C = F^T F``

Shear components are tensor components (half the engineering shear angle).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy import ndimage

from ..errors import InputError

MEASURES = ("green-lagrange", "engineering", "log")


@dataclasses.dataclass(frozen=True)
class Gradients:
    """Displacement gradients on the grid (rows x cols), NaN where not computable."""

    dudx: np.ndarray
    dudy: np.ndarray
    dvdx: np.ndarray
    dvdy: np.ndarray


def check_window(window: int) -> None:
    """The plane-fit window: an odd number of grid points >= 3 (a centred square)."""
    if window < 3 or window % 2 == 0:
        raise InputError(f"strain window must be an odd number of grid points >= 3, got {window}")


def plane_fit_gradients(u: np.ndarray, v: np.ndarray, step_px: float, window: int,
                        min_fraction: float = 0.25) -> Gradients:
    """Gradients of u, v (grid arrays, NaN = missing) by least-squares planes over a window.

    ``window`` is the side of the square neighbourhood in grid points (odd); the grid spacing
    is ``step_px``. A point gets gradients only where it is valid itself and at least
    ``min_fraction`` of its window is (edges use the part of the window inside the grid).
    """
    check_window(window)
    u, v = np.asarray(u, float), np.asarray(v, float)
    valid = np.isfinite(u) & np.isfinite(v)
    w = valid.astype(float)
    h = window // 2
    ky, kx = np.mgrid[-h:h + 1, -h:h + 1].astype(float) * step_px

    def wsum(values, kernel):
        return ndimage.correlate(values, kernel, mode="constant", cval=0.0)

    ones = np.ones_like(kx)
    s0, sx, sy = wsum(w, ones), wsum(w, kx), wsum(w, ky)
    sxx, sxy, syy = wsum(w, kx * kx), wsum(w, kx * ky), wsum(w, ky * ky)
    normal = np.stack([np.stack([s0, sx, sy], -1), np.stack([sx, sxx, sxy], -1),
                       np.stack([sy, sxy, syy], -1)], -2)
    enough = valid & (s0 >= min_fraction * window * window)
    det = np.linalg.det(normal)
    enough &= det > 1e-9 * np.maximum(s0 * sxx * syy, 1e-300)
    out = []
    for f in (u, v):
        fw = np.where(valid, f, 0.0)
        rhs = np.stack([wsum(fw, ones), wsum(fw, kx), wsum(fw, ky)], -1)
        coef = np.full(f.shape + (3,), np.nan)
        coef[enough] = np.linalg.solve(normal[enough], rhs[enough][..., None])[..., 0]
        out.append(coef)
    return Gradients(dudx=out[0][..., 1], dudy=out[0][..., 2], dvdx=out[1][..., 1],
                     dvdy=out[1][..., 2])


def strain_tensor(g: Gradients, measure: str = "green-lagrange"
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(exx, eyy, exy) of a strain measure from displacement gradients."""
    ux, uy, vx, vy = g.dudx, g.dudy, g.dvdx, g.dvdy
    if measure == "green-lagrange":
        return (ux + 0.5 * (ux * ux + vx * vx), vy + 0.5 * (uy * uy + vy * vy),
                0.5 * (uy + vx + ux * uy + vx * vy))
    if measure == "engineering":
        return ux, vy, 0.5 * (uy + vx)
    if measure == "log":
        cxx = (1 + ux) ** 2 + vx ** 2
        cyy = uy ** 2 + (1 + vy) ** 2
        cxy = (1 + ux) * uy + vx * (1 + vy)
        l1, l2, n1x, n1y = _eigen_sym(cxx, cyy, cxy)
        a, b = 0.5 * np.log(l1), 0.5 * np.log(l2)
        # ln U = a n1 n1^T + b n2 n2^T with n2 = (-n1y, n1x)
        return (a * n1x ** 2 + b * n1y ** 2, a * n1y ** 2 + b * n1x ** 2, (a - b) * n1x * n1y)
    raise InputError(f"unknown strain measure '{measure}' (known: {', '.join(MEASURES)})")


def _eigen_sym(axx, ayy, axy):
    """Eigenvalues (l1 >= l2) and the unit eigenvector (n1x, n1y) of l1, for 2x2 symmetric."""
    mean = 0.5 * (axx + ayy)
    radius = np.sqrt((0.5 * (axx - ayy)) ** 2 + axy ** 2)
    theta = 0.5 * np.arctan2(2 * axy, axx - ayy)
    return mean + radius, mean - radius, np.cos(theta), np.sin(theta)


def principal(exx: np.ndarray, eyy: np.ndarray, exy: np.ndarray):
    """Principal strains and direction: (e1 >= e2, angle of e1 from x in rad)."""
    e1, e2, nx, ny = _eigen_sym(np.asarray(exx), np.asarray(eyy), np.asarray(exy))
    return e1, e2, np.arctan2(ny, nx)
