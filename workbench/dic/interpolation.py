"""Grey-level interpolation by bicubic B-splines: the sub-pixel image model of IC-GN.

The image is represented as ``I(x, y) = sum_kl c_kl beta3(x - l) beta3(y - k)`` with the cubic
B-spline ``beta3`` and coefficients ``c`` from the exact interpolating prefilter (Unser 1999,
"Splines: a perfect fit for signal and image processing", IEEE Signal Proc. Mag. 16(6),
22-38), so ``I`` passes through every pixel and is C2 between them. It is evaluated as four
bilinear lookups of the coefficients by ``cv2.remap`` (exact in OpenCV 5 with float maps, no
1/32 px grid: measured), 1.5 times faster than ``scipy.ndimage.map_coordinates`` here.

Why not OpenCV's own cubic: measured by ``benchmarks/dic_speed.py`` on the synthetic speckle of
:mod:`workbench.dic.speckle` (noise-free), the displacement bias of a rigid sub-pixel shift from
interpolation is at most 0.0009 px with this B-spline and up to 0.037 px with
``cv2.remap(..., INTER_CUBIC)`` (Keys kernel, a = -0.75, which does not reproduce even a linear
ramp), which would break a 0.01 px accuracy budget by itself.
"""

from __future__ import annotations

import os

import numpy as np
from scipy import ndimage


def worker_count() -> int:
    """Cores this process may use (the DIC batches split into this many threads)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - non-Linux
        return max(1, os.cpu_count() or 1)


class BSplineImage:
    """One image as bicubic B-spline coefficients, evaluated at arbitrary points.

    ``values(x, y)`` interpolates at pixel coordinates (x to the right, y down, pixel centres at
    integers). ``gradients()`` returns the exact derivatives of the interpolant at the pixel
    centres: ``dI/dx = c * ([1, 0, -1]/2 along x) * ([1, 4, 1]/6 along y)`` (and transposed),
    the derivative of ``beta3`` sampled at the knots.
    """

    def __init__(self, image: np.ndarray):
        self.image = np.asarray(image, dtype=np.float64)
        self.shape = self.image.shape
        self.coeffs = ndimage.spline_filter(self.image, order=3, mode="mirror").astype(np.float32)
        self._gradients: tuple[np.ndarray, np.ndarray] | None = None

    def values(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """I(x, y) at points of any shape (float32).

        ``cv2.remap`` takes 2-D maps under 32767 a side: a batch of subsets (subsets x pixels)
        goes as it is, anything else in rows of 1024 points.
        """
        shape = np.shape(x)
        mx = np.asarray(x, dtype=np.float32)
        my = np.asarray(y, dtype=np.float32)
        if mx.ndim == 2 and max(mx.shape) < 32767:
            return _bspline_by_bilinear(self.coeffs, mx, my)
        n = mx.size
        pad = -n % 1024
        rows = [np.pad(m.ravel(), (0, pad)).reshape(-1, 1024) for m in (mx, my)]
        return _bspline_by_bilinear(self.coeffs, *rows).ravel()[:n].reshape(shape)

    def gradients(self) -> tuple[np.ndarray, np.ndarray]:
        """(dI/dx, dI/dy) at every pixel centre, float32, exact for the B-spline interpolant."""
        if self._gradients is None:
            c = self.coeffs.astype(np.float64)
            deriv = np.array([-0.5, 0.0, 0.5])
            smooth = np.array([1.0, 4.0, 1.0]) / 6.0
            gx = ndimage.correlate1d(ndimage.correlate1d(c, deriv, axis=1, mode="mirror"),
                                     smooth, axis=0, mode="mirror")
            gy = ndimage.correlate1d(ndimage.correlate1d(c, deriv, axis=0, mode="mirror"),
                                     smooth, axis=1, mode="mirror")
            self._gradients = (gx.astype(np.float32), gy.astype(np.float32))
        return self._gradients


def _remap(samples: np.ndarray, mx: np.ndarray, my: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of an image at float32 maps: exact in OpenCV 5 (no 1/32 grid)."""
    import cv2  # heavy (OpenCV): only when images are read or correlated

    return cv2.remap(samples, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT_101)


def _bspline_by_bilinear(coeffs: np.ndarray, mx: np.ndarray, my: np.ndarray) -> np.ndarray:
    """The bicubic B-spline from four bilinear lookups (Sigg & Hadwiger 2005, GPU Gems 2, 20).

    Along each axis ``sum_k c_(i+k) w_k(t) = g0 lerp(c, h0) + g1 lerp(c, h1)`` with
    ``g0 = w_-1 + w_0``, ``h0 = i - 1 + w_0 / g0``, ``g1 = w_1 + w_2``, ``h1 = i + 1 + w_2 / g1``
    (the weights are positive, so the lerps stay between neighbouring knots); the 2-D spline is
    the tensor product, four bilinear lookups, each exact in ``cv2.remap``.
    """
    def split(v):
        # w_-1 = (1-t)^3/6, w_0 = 2/3 - t^2 + t^3/2, w_2 = t^3/6; the weights sum to one
        i = np.floor(v)
        t = v - i
        t2 = t * t
        s = 1 - t
        w0 = 2.0 / 3.0 - t2 + 0.5 * t2 * t
        g0 = s * s * s / 6 + w0
        g1 = 1 - g0
        return g0, g1, i - 1 + w0 / g0, i + 1 + t2 * t / (6 * g1)

    gx0, gx1, hx0, hx1 = split(mx)
    gy0, gy1, hy0, hy1 = split(my)
    return (gy0 * (gx0 * _remap(coeffs, hx0, hy0) + gx1 * _remap(coeffs, hx1, hy0))
            + gy1 * (gx0 * _remap(coeffs, hx0, hy1) + gx1 * _remap(coeffs, hx1, hy1)))
