"""Synthetic speckle images with a known displacement field, free of interpolation bias.

The pattern is a sum of Gaussian dots on a jittered lattice (one candidate dot per cell of
``dot_spacing_px``, kept with probability ``fill``), mapped to grey levels through a smooth
saturation:

    S(X) = sum_i a_i exp(-|X - c_i|^2 / r_i^2),    I(X) = I_lo + (I_hi - I_lo) (1 - exp(-S))

with X in reference coordinates. A deformed image is that same analytic function evaluated at
the inverse-mapped coordinates of each pixel, ``I_def(x) = I(phi^-1(x))`` with
``phi(X) = X + u(X)`` (the brightness-constancy model that DIC inverts, e.g. Pan et al. 2009,
Meas. Sci. Technol. 20 062001, eq. 1): no image is resampled, so the only errors in the test
images are the ones put there on purpose: Gaussian noise of a chosen SD and 8-bit rounding.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.interpolate import LinearNDInterpolator, NearestNDInterpolator

from ..records import Record


@dataclasses.dataclass(frozen=True)
class AffineMotion(Record):
    """u(X) = t + G (X - X0): translation ``t``, displacement gradient ``G``, about ``X0``.

    ``G = [[du/dx, du/dy], [dv/dx, dv/dy]]``; a uniaxial stretch of 1 % along x is
    ``G = [[0.01, 0], [0, 0]]``, a simple shear ``G = [[0, gamma], [0, 0]]``. Its Green-Lagrange
    strain is ``E = (F^T F - I) / 2`` with ``F = I + G``, uniform over the image.
    """

    translation_px: tuple[float, float] = (0.0, 0.0)
    gradient: tuple[tuple[float, float], tuple[float, float]] = ((0.0, 0.0), (0.0, 0.0))
    centre_px: tuple[float, float] = (0.0, 0.0)

    def displacement(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        (a, b), (c, d) = self.gradient
        dx, dy = x - self.centre_px[0], y - self.centre_px[1]
        return (self.translation_px[0] + a * dx + b * dy, self.translation_px[1] + c * dx + d * dy)

    def inverse(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Reference position X of the material point now at x: X = X0 + F^-1 (x - X0 - t)."""
        (a, b), (c, d) = self.gradient
        f = np.array([[1 + a, b], [c, 1 + d]])
        fi = np.linalg.inv(f)
        rx = x - self.centre_px[0] - self.translation_px[0]
        ry = y - self.centre_px[1] - self.translation_px[1]
        return (self.centre_px[0] + fi[0, 0] * rx + fi[0, 1] * ry,
                self.centre_px[1] + fi[1, 0] * rx + fi[1, 1] * ry)

    def green_lagrange(self) -> tuple[float, float, float]:
        """(Exx, Eyy, Exy) of the motion."""
        (a, b), (c, d) = self.gradient
        return (a + 0.5 * (a * a + c * c), d + 0.5 * (b * b + d * d), 0.5 * (b + c + a * b + c * d))


@dataclasses.dataclass(frozen=True)
class ShearWave(Record):
    """A heterogeneous shear field: u(X, Y) = A sin(2 pi Y / L), v = 0.

    ``du/dy = A k cos(k Y)`` with ``k = 2 pi / L``; Green-Lagrange ``Exx = 0``,
    ``Eyy = (du/dy)^2 / 2``, ``Exy = (du/dy) / 2``: shear strain varying across the image.
    """

    amplitude_px: float
    wavelength_px: float

    def displacement(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        k = 2 * math.pi / self.wavelength_px
        return self.amplitude_px * np.sin(k * y), np.zeros_like(y)

    def inverse(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Exact: v = 0 keeps Y = y, then X = x - u(Y)."""
        return x - self.displacement(x, y)[0], y


@dataclasses.dataclass(frozen=True, eq=False)
class FieldMotion:
    """A displacement field known at scattered reference points (an FE surface, in px):
    u(X) by linear interpolation on their Delaunay triangulation, the nearest point's value
    outside it. ``inverse`` solves X + u(X) = x by fixed-point iteration X <- x - u(X), which
    contracts while |grad u| < 1 (strains of tens of percent); it stops at ``tol_px``."""

    x_px: np.ndarray
    y_px: np.ndarray
    u_px: np.ndarray
    v_px: np.ndarray
    tol_px: float = 1e-6
    max_iterations: int = 100

    def __post_init__(self):
        points = np.column_stack([self.x_px, self.y_px])
        values = np.column_stack([self.u_px, self.v_px])
        object.__setattr__(self, "_linear", LinearNDInterpolator(points, values))
        object.__setattr__(self, "_nearest", NearestNDInterpolator(points, values))

    def displacement(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q = np.column_stack([np.ravel(x), np.ravel(y)])
        uv = self._linear(q)
        outside = np.isnan(uv[:, 0])
        if outside.any():
            uv[outside] = self._nearest(q[outside])
        return uv[:, 0].reshape(np.shape(x)), uv[:, 1].reshape(np.shape(x))

    def inverse(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        X, Y = np.array(x, float), np.array(y, float)
        for _ in range(self.max_iterations):
            u, v = self.displacement(X, Y)
            Xn, Yn = x - u, y - v
            step = max(np.abs(Xn - X).max(), np.abs(Yn - Y).max())
            X, Y = Xn, Yn
            if step < self.tol_px:
                return X, Y
        raise ValueError(f"FieldMotion.inverse: no convergence in {self.max_iterations} "
                         f"iterations (last step {step:.3g} px)")


@dataclasses.dataclass(frozen=True)
class SpecklePattern(Record):
    """The dots of one pattern, drawn once and shared by every frame rendered from it."""

    width_px: int
    height_px: int
    seed: int = 0
    dot_spacing_px: float = 5.0
    dot_radius_px: tuple[float, float] = (1.6, 2.6)
    fill: float = 0.85
    grey_levels: tuple[float, float] = (25.0, 225.0)

    def _lattice(self):
        """Cell origin, counts and per-cell dot arrays (centre, radius, amplitude, present)."""
        s = self.dot_spacing_px
        margin = 0.5 * max(self.width_px, self.height_px) + 4 * self.dot_radius_px[1]
        x0 = y0 = -margin
        nx = int(math.ceil((self.width_px + 2 * margin) / s))
        ny = int(math.ceil((self.height_px + 2 * margin) / s))
        rng = np.random.default_rng(self.seed)
        jx, jy = rng.random((ny, nx)), rng.random((ny, nx))
        cx = x0 + (np.arange(nx)[None, :] + jx) * s
        cy = y0 + (np.arange(ny)[:, None] + jy) * s
        radius = rng.uniform(*self.dot_radius_px, size=(ny, nx))
        amplitude = rng.uniform(0.7, 1.3, size=(ny, nx)) * (rng.random((ny, nx)) < self.fill)
        return x0, y0, cx, cy, radius, amplitude

    def intensity(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """I(X) at reference coordinates (any shape), exact; vectorised over points.

        Each point sums the dots of the cells within 3.5 radii: a loop over the few
        neighbouring-cell offsets, each a whole-array operation.
        """
        x0, y0, cx, cy, radius, amplitude = self._lattice()
        s = self.dot_spacing_px
        ny, nx = cx.shape
        ix = np.floor((x - x0) / s).astype(np.int64)
        iy = np.floor((y - y0) / s).astype(np.int64)
        if ix.min() < 0 or iy.min() < 0 or ix.max() >= nx or iy.max() >= ny:
            raise ValueError("deformation maps the image outside the speckle pattern's domain")
        reach = int(math.ceil(3.5 * self.dot_radius_px[1] / s))
        total = np.zeros(np.shape(x))
        for di in range(-reach, reach + 1):
            for dj in range(-reach, reach + 1):
                jy = np.clip(iy + di, 0, ny - 1)
                jx = np.clip(ix + dj, 0, nx - 1)
                d2 = (x - cx[jy, jx]) ** 2 + (y - cy[jy, jx]) ** 2
                total += amplitude[jy, jx] * np.exp(-d2 / radius[jy, jx] ** 2)
        lo, hi = self.grey_levels
        return lo + (hi - lo) * (1.0 - np.exp(-total))

    def render(self, motion: AffineMotion | ShearWave | FieldMotion | None = None,
               noise_sd: float = 0.0,
               noise_seed: int = 0) -> np.ndarray:
        """The 8-bit image of the pattern displaced by ``motion`` (None: the reference).

        Pixel x is given ``I(phi^-1(x))``, then Gaussian noise of SD ``noise_sd`` grey levels
        (seeded by ``noise_seed``), rounded and clipped to 0..255.
        """
        y, x = np.mgrid[0:self.height_px, 0:self.width_px].astype(np.float64)
        if motion is not None:
            x, y = motion.inverse(x, y)
        image = self.intensity(x, y)
        if noise_sd > 0:
            image = image + np.random.default_rng(noise_seed).normal(0.0, noise_sd, image.shape)
        return np.clip(np.rint(image), 0, 255).astype(np.uint8)
