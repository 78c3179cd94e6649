"""Grey-level interpolation by bicubic B-splines: the sub-pixel image model of IC-GN.

The image is represented as ``I(x, y) = sum_kl c_kl beta3(x - l) beta3(y - k)`` with the cubic
B-spline ``beta3`` and coefficients ``c`` from the exact interpolating prefilter (Unser 1999,
"Splines: a perfect fit for signal and image processing", IEEE Signal Proc. Mag. 16(6),
22-38), so ``I`` passes through every pixel and is C2 between them. Measured by ``benchmarks/dic_speed.py`` on the synthetic speckle
of :mod:`workbench.dic.speckle` (noise-free): the displacement bias of a rigid sub-pixel shift
from interpolation is at most 0.0009 px with this B-spline, and up to 0.037 px with
``cv2.remap(..., INTER_CUBIC)`` (Keys kernel, coordinates quantised to 1/32 px), which would
break a 0.01 px accuracy budget by itself. So grey levels go through ``scipy.ndimage`` on
prefiltered coefficients (its C loop releases the GIL, so big batches split over threads).
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np


def worker_count() -> int:
    """Cores this process may use (the DIC batches split into this many threads)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - non-Linux
        return max(1, os.cpu_count() or 1)


#: grey-level interpolations: the exact bicubic B-spline, or its samples every 1/4 pixel
#: joined bilinearly (``cv2.remap``, several times faster; see the module docstring)
INTERPOLATIONS = ("bspline", "bspline-x4")


class BSplineImage:
    """One image as bicubic B-spline coefficients, evaluated at arbitrary points.

    ``values(x, y)`` interpolates at pixel coordinates (x to the right, y down, pixel centres at
    integers). ``gradients()`` returns the exact derivatives of the interpolant at the pixel
    centres: ``dI/dx = c * ([1, 0, -1]/2 along x) * ([1, 4, 1]/6 along y)`` (and transposed),
    the derivative of ``beta3`` sampled at the knots.

    ``interpolation="bspline-x4"`` evaluates instead the bilinear interpolant of the exact
    B-spline sampled every quarter pixel (sampled separably, once per image: 16 samples per
    pixel, 64 MB per megapixel): it departs from the B-spline by at most ``h^2 |I''| / 8`` with
    ``h = 1/4`` px (0.18 grey level RMS on the test speckle with noise SD 1) and costs a
    fraction of the time, because ``cv2.remap`` does bilinear interpolation with float
    coordinates exactly (measured: no 1/32 px quantisation in OpenCV 5).
    """

    def __init__(self, image: np.ndarray, interpolation: str = "bspline"):
        from scipy import ndimage

        if interpolation not in INTERPOLATIONS:
            from ..errors import InputError

            raise InputError(f"unknown interpolation '{interpolation}' "
                             f"(known: {', '.join(INTERPOLATIONS)})")
        self.interpolation = interpolation
        self.image = np.asarray(image, dtype=np.float64)
        self.shape = self.image.shape
        self.coeffs = ndimage.spline_filter(self.image, order=3, mode="mirror").astype(np.float32)
        self._gradients: tuple[np.ndarray, np.ndarray] | None = None
        self._quarter = _upsample(self.coeffs, 4) if interpolation == "bspline-x4" else None

    def values(self, x: np.ndarray, y: np.ndarray, threads: int | None = None) -> np.ndarray:
        """I(x, y) at points of any shape (float32); big batches split over ``threads``."""
        if self._quarter is not None:
            return _remap_linear(self._quarter, 4, x, y)
        from scipy import ndimage

        shape = np.shape(x)
        xf = np.ascontiguousarray(x, dtype=np.float64).ravel()
        yf = np.ascontiguousarray(y, dtype=np.float64).ravel()
        out = np.empty(xf.size, dtype=np.float32)

        def run(sl: slice) -> None:
            ndimage.map_coordinates(self.coeffs, (yf[sl], xf[sl]), output=out[sl], order=3,
                                    mode="mirror", prefilter=False)

        workers = threads or worker_count()
        if workers == 1 or xf.size < 200_000:
            run(slice(None))
        else:
            bounds = np.linspace(0, xf.size, workers + 1).astype(int)
            with ThreadPoolExecutor(workers) as pool:
                list(pool.map(run, [slice(a, b) for a, b in zip(bounds[:-1], bounds[1:])]))
        return out.reshape(shape)

    def gradients(self) -> tuple[np.ndarray, np.ndarray]:
        """(dI/dx, dI/dy) at every pixel centre, float32, exact for the B-spline interpolant."""
        if self._gradients is None:
            from scipy import ndimage

            c = self.coeffs.astype(np.float64)
            deriv = np.array([-0.5, 0.0, 0.5])
            smooth = np.array([1.0, 4.0, 1.0]) / 6.0
            gx = ndimage.correlate1d(ndimage.correlate1d(c, deriv, axis=1, mode="mirror"),
                                     smooth, axis=0, mode="mirror")
            gy = ndimage.correlate1d(ndimage.correlate1d(c, deriv, axis=0, mode="mirror"),
                                     smooth, axis=1, mode="mirror")
            self._gradients = (gx.astype(np.float32), gy.astype(np.float32))
        return self._gradients


def _bspline_weights(t: float) -> np.ndarray:
    """The four cubic B-spline weights of the knots at offsets -1, 0, 1, 2 for position t."""
    return np.array([(1 - t) ** 3, 3 * t ** 3 - 6 * t ** 2 + 4, -3 * t ** 3 + 3 * t ** 2 + 3 * t + 1,
                     t ** 3]) / 6.0


def _upsample(coeffs: np.ndarray, factor: int) -> np.ndarray:
    """The B-spline of ``coeffs`` sampled at every 1/factor pixel (separable phase filters)."""
    out = coeffs
    for axis in (1, 0):
        n = out.shape[axis]
        padded = np.pad(out, [(1, 2) if a == axis else (0, 0) for a in range(out.ndim)],
                        mode="reflect")
        phases = []
        for phase in range(factor):
            w = _bspline_weights(phase / factor).astype(np.float32)
            phases.append(sum(w[j] * np.take(padded, np.arange(j, j + n), axis=axis)
                              for j in range(4)))
        stacked = np.stack(phases, axis=axis + 1)
        shape = list(out.shape)
        shape[axis] = n * factor
        out = stacked.reshape(shape)
    return np.ascontiguousarray(out, dtype=np.float32)


def _remap_linear(samples: np.ndarray, factor: int, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of fine samples at (x, y) pixel coordinates, by cv2.remap."""
    import cv2

    shape = np.shape(x)
    xf = np.multiply(x, factor, dtype=np.float32)
    yf = np.multiply(y, factor, dtype=np.float32)
    if xf.ndim == 2 and max(xf.shape) < 32767:   # a batch of subsets: remap it as it is
        return cv2.remap(samples, xf, yf, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
    xf, yf = xf.ravel(), yf.ravel()
    width = 1024
    rows = -(-xf.size // width)
    pad = rows * width - xf.size
    mx = np.pad(xf, (0, pad)).reshape(rows, width)
    my = np.pad(yf, (0, pad)).reshape(rows, width)
    out = cv2.remap(samples, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
    return out.ravel()[:xf.size].reshape(shape)
