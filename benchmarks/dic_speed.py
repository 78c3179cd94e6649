"""DIC speed and interpolation bias (synthetic speckle, labelled synthetic).

1. Subsets per second: a 1024 x 1024 (1 megapixel) 8-bit pair, noise SD 1 grey level, 31 px
   subsets, step 8 (15,625 subsets), a translation plus a small affine strain; the whole
   correlation (B-spline prefilter, ZNCC seed, guided propagation, IC-GN). Best of three wall-clock
   runs, with the CPU time and the machine's load average printed beside it (this 2-core machine
   is shared: a loaded machine gives a lower figure).
2. Interpolation bias behind the choice of bicubic B-splines: the displacement error a rigid
   sub-pixel shift gets from interpolating a noise-free speckle image, estimated as the
   Gauss-Newton step of the interpolation residual, ``sum(e gx) / sum(gx^2)``, for the
   B-spline (four exact bilinear cv2.remap lookups of the prefiltered coefficients) and for
   cv2.remap INTER_CUBIC.

Run: .venv/bin/python benchmarks/dic_speed.py
"""

from __future__ import annotations

import os
import time

import numpy as np

from workbench.dic.correlate import correlate
from workbench.dic.interpolation import BSplineImage, worker_count
from workbench.dic.speckle import AffineMotion, SpecklePattern
from workbench.dic.subsets import OK, CorrelationSettings, make_grid


def speed(repeats: int = 3) -> None:
    size = 1024
    pattern = SpecklePattern(size, size, seed=1)
    reference = pattern.render(noise_sd=1.0, noise_seed=1)
    motion = AffineMotion(translation_px=(3.3, -2.2), gradient=((0.01, 0.002), (0.0, -0.004)),
                          centre_px=(size / 2, size / 2))
    deformed = pattern.render(motion, noise_sd=1.0, noise_seed=2)
    settings = CorrelationSettings(subset_px=31, step_px=8)
    grid = make_grid(reference.shape, settings)
    subsets = int(grid.valid.sum())
    walls, cpus = [], []
    for _ in range(repeats):
        load = os.getloadavg()[0]
        wall, cpu = time.perf_counter(), time.process_time()
        result = correlate(reference, deformed, grid, settings)
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
        print(f"  run: {walls[-1]:.2f} s wall, {cpus[-1]:.2f} s CPU, load average {load:.2f}")
    ok = result.status == OK
    u_true, v_true = motion.displacement(result.x_px, result.y_px)
    best = int(np.argmin(walls))
    print(f"DIC speed (synthetic 1024x1024 pair, 31 px subsets, step 8, {worker_count()} cores): "
          f"{subsets} subsets, {ok.sum()} correlated, mean IC-GN iterations "
          f"{result.iterations[ok].mean():.2f}")
    print(f"  subsets per second: {subsets / walls[best]:.0f} (best of {repeats}; "
          f"median {subsets / np.median(walls):.0f}); CPU {1e6 * cpus[best] / subsets:.0f} us "
          f"per subset")
    print(f"  displacement error: u {np.abs(result.u_px - u_true)[ok].max():.4f} px max, "
          f"v {np.abs(result.v_px - v_true)[ok].max():.4f} px max")


def interpolation_bias() -> None:
    import cv2

    pattern = SpecklePattern(256, 256, seed=3)
    y, x = np.mgrid[0:256, 0:256].astype(np.float64)
    image = pattern.intensity(x, y)                  # noise-free, not quantised
    spline = BSplineImage(image)
    inner = (slice(32, 224), slice(32, 224))
    print("interpolation bias of a rigid x-shift (px), noise-free speckle:")
    print("  shift   B-spline   cv2.remap INTER_CUBIC")
    for shift in (0.1, 0.25, 0.4, 0.5, 0.6, 0.75, 0.9):
        truth = pattern.intensity(x + shift, y)
        gx = np.gradient(truth, axis=1)
        rows = []
        for sampled in (spline.values(x + shift, y),
                        cv2.remap(image.astype(np.float32), (x + shift).astype(np.float32),
                                  y.astype(np.float32), cv2.INTER_CUBIC)):
            e = (sampled - truth)[inner]
            rows.append(float((e * gx[inner]).sum() / (gx[inner] ** 2).sum()))
        print(f"  {shift:5.2f}  {rows[0]:+.5f}   {rows[1]:+.5f}")


if __name__ == "__main__":
    speed()
    interpolation_bias()
