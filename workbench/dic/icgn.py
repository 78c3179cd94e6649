"""The IC-GN solver of subset-based DIC, for a batch of subsets at once.

A subset of reference pixels around a grid point is matched in the deformed image by a
first-order (affine) shape function with parameters ``p = (u, du/dx, du/dy, v, dv/dx, dv/dy)``:

    x' = x + u + du/dx xi + du/dy eta,    y' = y + v + dv/dx xi + dv/dy eta

minimising the zero-normalised sum of squared differences (Pan, Li & Tong 2013, "Fast, robust
and accurate digital image correlation calculation without redundant computations", Exp. Mech.
53, 1277-1289)

    C_ZNSSD = sum_i [ (f_i - f_m)/df - (g_i - g_m)/dg ]^2,   df = sqrt(sum (f_i - f_m)^2)

by inverse-compositional Gauss-Newton (IC-GN, ibid.): the steepest-descent images
``grad f . dW/dp`` and the Gauss-Newton Hessian are those of the reference subset, computed once,
and each iteration only interpolates the deformed image (bicubic B-spline,
:mod:`workbench.dic.interpolation`) and updates ``W(p) <- W(p) o W(dp)^-1``. The correlation
quality reported per point is ZNCC = 1 - C_ZNSSD / 2. All subsets of a batch iterate together
as numpy arrays (no loop over pixels or subsets), split over the machine's cores.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .interpolation import BSplineImage, worker_count
from .subsets import LOW_CORR, NOT_CONVERGED, OK, OUTSIDE, TEXTURELESS, CorrelationSettings

#: subsets per IC-GN work unit (bounds memory: 961-pixel subsets take ~25 kB each)
_CHUNK = 768


def _offsets(half: int) -> tuple[np.ndarray, np.ndarray]:
    eta, xi = np.mgrid[-half:half + 1, -half:half + 1]
    return xi.ravel().astype(np.float32), eta.ravel().astype(np.float32)


def _warp_matrices(p: np.ndarray) -> np.ndarray:
    """W(p) as (N, 3, 3) homogeneous matrices acting on (xi, eta, 1)."""
    w = np.zeros((len(p), 3, 3))
    w[:, 0, 0] = 1 + p[:, 1]
    w[:, 0, 1] = p[:, 2]
    w[:, 0, 2] = p[:, 0]
    w[:, 1, 0] = p[:, 4]
    w[:, 1, 1] = 1 + p[:, 5]
    w[:, 1, 2] = p[:, 3]
    w[:, 2, 2] = 1
    return w


def _inverse_warps(p: np.ndarray) -> np.ndarray:
    """W(p)^-1 in closed form: [A t; 0 1]^-1 = [A^-1, -A^-1 t; 0 1] with A 2x2."""
    a, b, c, d = 1 + p[:, 1], p[:, 2], p[:, 4], 1 + p[:, 5]
    det = a * d - b * c
    w = np.zeros((len(p), 3, 3))
    w[:, 0, 0], w[:, 0, 1], w[:, 1, 0], w[:, 1, 1] = d / det, -b / det, -c / det, a / det
    w[:, 0, 2] = -(w[:, 0, 0] * p[:, 0] + w[:, 0, 1] * p[:, 3])
    w[:, 1, 2] = -(w[:, 1, 0] * p[:, 0] + w[:, 1, 1] * p[:, 3])
    w[:, 2, 2] = 1
    return w


def _parameters(w: np.ndarray) -> np.ndarray:
    return np.stack([w[:, 0, 2], w[:, 0, 0] - 1, w[:, 0, 1], w[:, 1, 2], w[:, 1, 0],
                     w[:, 1, 1] - 1], axis=1)


def _assemble_hessian(sums: np.ndarray) -> np.ndarray:
    """(N, 6, 6) Gauss-Newton Hessians from the weighted gradient sums (N, 3, 6).

    ``sums[:, k, m]``: k over (gx^2, gx gy, gy^2), m over (1, xi, eta, xi^2, xi eta, eta^2).
    Parameter order (u, du/dx, du/dy, v, dv/dx, dv/dy); the block of gradient product k and
    the shape weights (a, b) in {1, xi, eta} is ``sums[:, k, weight(a * b)]``.
    """
    weight = np.array([[0, 1, 2], [1, 3, 4], [2, 4, 5]])      # (1, xi, eta) x (1, xi, eta)
    uu, uv, vv = (sums[:, k][:, weight] for k in range(3))    # each (N, 3, 3)
    return np.concatenate([np.concatenate([uu, uv], axis=2),
                           np.concatenate([uv, vv], axis=2)], axis=1)


def _icgn_chunk(ref: BSplineImage, target: BSplineImage, cx: np.ndarray, cy: np.ndarray,
                p0: np.ndarray, settings: CorrelationSettings):
    """IC-GN for subsets centred at integer pixels (cx, cy) from shapes p0; single-threaded.

    Returns (p, corr, status, iterations) per subset.
    """
    n_sub = len(cx)
    half = settings.half
    xi, eta = _offsets(half)
    height, width = ref.shape
    p_out = np.full((n_sub, 6), np.nan)
    corr = np.full(n_sub, np.nan)
    status = np.full(n_sub, NOT_CONVERGED, dtype=np.int64)
    iters = np.zeros(n_sub, dtype=np.int64)
    if n_sub == 0:
        return p_out, corr, status, iters

    # reference subsets, steepest-descent images and Hessians: computed once (the IC in IC-GN).
    # With J_i = [gx, gx xi, gx eta, gy, gy xi, gy eta] the Hessian sum_i J_i^T J_i holds the
    # sums of gx^2, gx gy, gy^2 weighted by 1, xi, eta, xi^2, xi eta, eta^2: one matrix product
    # with the (n, 6) table of those weights; likewise J^T r = (gx r, gy r) @ (1, xi, eta).
    idx = (cy * width + cx)[:, None] + (eta * width + xi).astype(np.int64)[None]
    gx, gy = ref.gradients()
    f = ref.image.ravel()[idx].astype(np.float32)
    fd = f - f.mean(axis=1, keepdims=True)
    df = np.sqrt(np.einsum("ij,ij->i", fd, fd, dtype=np.float64))
    sx = gx.ravel()[idx]
    sy = gy.ravel()[idx]
    lin = np.stack([np.ones_like(xi), xi, eta], axis=1)                        # (n, 3)
    quad = np.stack([np.ones_like(xi), xi, eta, xi * xi, xi * eta, eta * eta], axis=1)
    sums = np.stack([sx * sx, sx * sy, sy * sy], axis=1) @ quad                # (N, 3, 6)
    hess = _assemble_hessian(sums.astype(np.float64))
    textured = df / np.sqrt(xi.size) >= settings.min_contrast
    eig = np.linalg.eigvalsh(hess)             # SPD: a tiny smallest eigenvalue = 1-D texture
    textured &= eig[:, 0] > 1e-12 * eig[:, -1]
    status[~textured] = TEXTURELESS
    corr[~textured] = 0.0
    hinv = np.zeros_like(hess)
    hinv[textured] = np.linalg.inv(hess[textured])

    act = np.flatnonzero(textured)
    w = _warp_matrices(p0[act])
    sx_a, sy_a, fd_a, df_a, hinv_a = sx[act], sy[act], fd[act], df[act], hinv[act]
    cx_a, cy_a = cx[act].astype(np.float64), cy[act].astype(np.float64)
    scale = np.array([1.0, half, half, 1.0, half, half])
    corners = np.array([[-half, half, -half, half], [-half, -half, half, half]], dtype=float)
    lattice = np.stack([xi, eta, np.ones_like(xi)]).astype(np.float64)           # (3, n)
    for it in range(1, settings.max_iterations + 1):
        if act.size == 0:
            break
        # the warped subset stays inside the image iff its four corners do (affine warp)
        corner_x = w[:, 0, 2, None] + cx_a[:, None] + w[:, 0, :2] @ corners
        corner_y = w[:, 1, 2, None] + cy_a[:, None] + w[:, 1, :2] @ corners
        inside = ((corner_x.min(1) >= 0) & (corner_x.max(1) <= width - 1)
                  & (corner_y.min(1) >= 0) & (corner_y.max(1) <= height - 1))
        rows = w[:, :2, :].copy()
        rows[:, 0, 2] += cx_a
        rows[:, 1, 2] += cy_a
        xy = rows @ lattice                                                     # (N, 2, n)
        g = target.values(xy[:, 0], xy[:, 1])  # outside points: mirrored, and failed below
        gd = g - g.mean(axis=1, keepdims=True)
        dg = np.sqrt(np.einsum("ij,ij->i", gd, gd, dtype=np.float64))
        contrast = dg > 1e-6 * df_a
        ratio = np.where(contrast, df_a / np.where(contrast, dg, 1.0), 0.0)
        resid = fd_a - ratio[:, None].astype(np.float32) * gd
        b = np.concatenate([(sx_a * resid) @ lin, (sy_a * resid) @ lin], axis=1).astype(np.float64)
        dp = -np.einsum("nij,nj->ni", hinv_a, b)
        w = np.matmul(w, _inverse_warps(dp))
        converged = np.sqrt(((dp * scale) ** 2).sum(axis=1)) < settings.tolerance_px
        stop = converged | ~inside | ~contrast
        if it == settings.max_iterations:
            stop[:] = True
        if not stop.any():
            continue
        done = act[stop]
        r_stop = resid[stop]
        c_znssd = np.einsum("ij,ij->i", r_stop, r_stop, dtype=np.float64) / df_a[stop] ** 2
        p_out[done] = _parameters(w[stop])
        corr[done] = np.where(contrast[stop], 1.0 - 0.5 * c_znssd, 0.0)
        iters[done] = it
        status[done] = np.where(~inside[stop], OUTSIDE,
                                np.where(~contrast[stop], LOW_CORR,
                                         np.where(converged[stop], OK, NOT_CONVERGED)))
        keep = ~stop
        act, w, cx_a, cy_a = act[keep], w[keep], cx_a[keep], cy_a[keep]
        sx_a, sy_a, fd_a = sx_a[keep], sy_a[keep], fd_a[keep]
        df_a, hinv_a = df_a[keep], hinv_a[keep]
    status[(status == OK) & ~(corr >= settings.min_corr)] = LOW_CORR
    return p_out, corr, status, iters


def icgn(ref: BSplineImage, target: BSplineImage, cx: np.ndarray, cy: np.ndarray,
         p0: np.ndarray, settings: CorrelationSettings):
    """IC-GN for any number of subsets: chunks of :data:`_CHUNK` over the available cores.

    Subsets whose reference square leaves the image are failed as ``OUTSIDE`` untouched.
    """
    n_sub = len(cx)
    half = settings.half
    height, width = ref.shape
    p = np.full((n_sub, 6), np.nan)
    corr = np.full(n_sub, np.nan)
    status = np.full(n_sub, OUTSIDE, dtype=np.int64)
    iters = np.zeros(n_sub, dtype=np.int64)
    fits = (cx - half >= 0) & (cx + half < width) & (cy - half >= 0) & (cy + half < height)
    todo = np.flatnonzero(fits)
    workers = worker_count() if todo.size >= 64 else 1
    size = min(_CHUNK, -(-todo.size // workers)) or 1
    chunks = [todo[i:i + size] for i in range(0, todo.size, size)]

    def run(sel):
        return sel, _icgn_chunk(ref, target, cx[sel], cy[sel], p0[sel], settings)

    if min(workers, len(chunks)) > 1:
        ref.gradients()  # build the shared gradient images once, before the threads
        with ThreadPoolExecutor(workers) as pool:
            results = list(pool.map(run, chunks))
    else:
        results = [run(sel) for sel in chunks]
    for sel, (ps, cs, ss, its) in results:
        p[sel], corr[sel], status[sel], iters[sel] = ps, cs, ss, its
    return p, corr, status, iters
