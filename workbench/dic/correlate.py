"""Subset-based 2D DIC: subset grid, ZNCC integer guess, IC-GN refinement, guided propagation.

Each subset of ``subset_px`` x ``subset_px`` reference pixels around a grid point is matched in
the deformed image by a first-order (affine) shape function with parameters
``p = (u, du/dx, du/dy, v, dv/dx, dv/dy)``:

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

Initial guesses: an integer-pixel ZNCC match (``cv2.matchTemplate``) at seed points, then
reliability-guided propagation (Pan 2009, Appl. Opt. 48, 1535) in fronts: every unsolved subset
next to solved ones starts from its best-correlated solved neighbour's shape, extrapolated to
its own centre, and the whole front is refined in one batch. Points whose subset is masked,
textureless, leaves the image, does not converge or correlates below ``min_corr`` are failed
(NaN displacement, status code and ZNCC kept).
"""

from __future__ import annotations

import dataclasses
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from scipy.spatial import cKDTree
from tqdm import tqdm

from ..errors import InputError
from ..records import Provenance, Record
from .interpolation import BSplineImage, worker_count

#: status codes of a grid point, index = code
STATUS = ("ok", "masked", "textureless", "outside image", "not converged", "low correlation",
          "not reached")
OK, MASKED, TEXTURELESS, OUTSIDE, NOT_CONVERGED, LOW_CORR, NOT_REACHED = range(len(STATUS))

#: subsets per IC-GN work unit (bounds memory: 961-pixel subsets take ~25 kB each)
_CHUNK = 768


@dataclasses.dataclass(frozen=True)
class CorrelationSettings(Record):
    """Options of the correlation; lengths in pixels (image space, before any scale)."""

    subset_px: int = 31
    step_px: int = 8
    max_iterations: int = 30
    tolerance_px: float = 1e-2     # last update |dp| (gradient terms x half subset) below: done
    min_corr: float = 0.9          # ZNCC below this: failed
    min_contrast: float = 2.0      # grey-level SD of a subset below this: textureless
    max_seeds: int = 8             # ZNCC seeds tried before giving up on a region

    def __post_init__(self):
        if self.subset_px < 7 or self.subset_px % 2 == 0:
            raise InputError("subset size must be an odd number of pixels >= 7, "
                             f"got {self.subset_px}")
        if self.step_px < 1:
            raise InputError(f"subset step must be >= 1 px, got {self.step_px}")
        if not 0.0 < self.min_corr < 1.0:
            raise InputError(f"minimum correlation must be between 0 and 1, got {self.min_corr}")

    @property
    def half(self) -> int:
        return self.subset_px // 2


@dataclasses.dataclass(frozen=True)
class SubsetGrid(Record):
    """Subset centres on a regular grid inside the region of interest.

    ``x_px`` (columns) and ``y_px`` (rows) are pixel positions in the reference image; ``valid``
    (rows x cols) is 1 where the whole subset lies inside the ROI and the mask.
    """

    x_px: np.ndarray
    y_px: np.ndarray
    valid: np.ndarray
    roi_px: tuple[int, int, int, int]

    @property
    def shape(self) -> tuple[int, int]:
        return (len(self.y_px), len(self.x_px))


def make_grid(image_shape: tuple[int, int], settings: CorrelationSettings,
              roi_px: tuple[int, int, int, int] | None = None,
              mask: np.ndarray | None = None) -> SubsetGrid:
    """The grid of subset centres for an image, a ROI ``(x0, y0, x1, y1)`` and a mask.

    The ROI is in pixels, ``x0 <= x < x1``, ``y0 <= y < y1``; it must lie inside the image and
    hold at least one subset. ``mask`` (same shape as the image) is true where the specimen is;
    a subset is valid only when all its pixels are.
    """
    height, width = image_shape
    x0, y0, x1, y1 = roi_px if roi_px is not None else (0, 0, width, height)
    if not (0 <= x0 < x1 <= width and 0 <= y0 < y1 <= height):
        raise InputError(f"ROI {x0},{y0},{x1},{y1} is not inside the {width}x{height} image")
    h = settings.half
    xs = np.arange(x0 + h, x1 - h, settings.step_px)
    ys = np.arange(y0 + h, y1 - h, settings.step_px)
    if xs.size == 0 or ys.size == 0:
        raise InputError(f"ROI {x0},{y0},{x1},{y1} is smaller than one {settings.subset_px} px "
                         "subset")
    valid = np.ones((ys.size, xs.size), dtype=bool)
    if mask is not None:
        mask = np.asarray(mask).astype(bool)
        if mask.shape != (height, width):
            raise InputError(f"mask is {mask.shape[1]}x{mask.shape[0]}, image is {width}x{height}")
        integral = np.zeros((height + 1, width + 1), dtype=np.int64)
        integral[1:, 1:] = mask.cumsum(0).cumsum(1)
        yy, xx = np.meshgrid(ys, xs, indexing="ij")
        inside = (integral[yy + h + 1, xx + h + 1] - integral[yy - h, xx + h + 1]
                  - integral[yy + h + 1, xx - h] + integral[yy - h, xx - h])
        valid &= inside == settings.subset_px ** 2
    return SubsetGrid(x_px=xs.astype(float), y_px=ys.astype(float), valid=valid,
                      roi_px=(int(x0), int(y0), int(x1), int(y1)))


@dataclasses.dataclass(frozen=True)
class Correlation(Record):
    """Per grid point: displacement of the subset centre and its affine shape, ZNCC, status.

    Arrays are (rows, cols) in the grid's layout. ``x_px``, ``y_px`` are reference positions of
    the points; ``u_px``, ``v_px`` their displacements to the deformed image, ``dudx`` ...
    ``dvdy`` the shape function's gradient terms; NaN where ``status != 0`` (see
    :data:`STATUS`). ``corr`` is the ZNCC of the last iterate (NaN where never computed).
    """

    x_px: np.ndarray
    y_px: np.ndarray
    u_px: np.ndarray
    v_px: np.ndarray
    dudx: np.ndarray
    dudy: np.ndarray
    dvdx: np.ndarray
    dvdy: np.ndarray
    corr: np.ndarray
    status: np.ndarray
    iterations: np.ndarray
    settings: CorrelationSettings
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    @property
    def failed(self) -> np.ndarray:
        return np.asarray(self.status) != OK

    def shape_parameters(self) -> np.ndarray:
        """(rows, cols, 6) array of p = (u, du/dx, du/dy, v, dv/dx, dv/dy)."""
        return np.stack([self.u_px, self.dudx, self.dudy, self.v_px, self.dvdx, self.dvdy], -1)

    def status_counts(self) -> dict[str, int]:
        codes = np.asarray(self.status, dtype=int).ravel()
        return {name: int((codes == k).sum()) for k, name in enumerate(STATUS)
                if (codes == k).any()}


# --------------------------------------------------------------------------- IC-GN on a batch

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


# --------------------------------------------------------------------- integer guess and seeds

def integer_guess(reference: np.ndarray, deformed: np.ndarray, cx: int, cy: int, half: int,
                  search_px: int | None = None,
                  around: tuple[int, int] = (0, 0)) -> tuple[int, int, float]:
    """Integer displacement (du, dv) of the subset at (cx, cy) by the ZNCC peak, and the peak.

    ``cv2.matchTemplate`` with ``TM_CCOEFF_NORMED`` (the ZNCC) over the whole deformed image, or
    over +-``search_px`` around the displacement ``around``.
    """
    import cv2

    tmpl = np.ascontiguousarray(reference[cy - half:cy + half + 1, cx - half:cx + half + 1],
                                dtype=np.float32)
    height, width = deformed.shape
    if search_px is None:
        x0, y0, x1, y1 = 0, 0, width, height
    else:
        ex, ey = cx + around[0], cy + around[1]
        x0, y0 = max(ex - half - search_px, 0), max(ey - half - search_px, 0)
        x1, y1 = min(ex + half + search_px + 1, width), min(ey + half + search_px + 1, height)
    region = np.ascontiguousarray(deformed[y0:y1, x0:x1], dtype=np.float32)
    if region.shape[0] < tmpl.shape[0] or region.shape[1] < tmpl.shape[1]:
        return 0, 0, float("nan")
    score = cv2.matchTemplate(region, tmpl, cv2.TM_CCOEFF_NORMED)
    _, peak, _, (lx, ly) = cv2.minMaxLoc(score)
    return x0 + lx + half - cx, y0 + ly + half - cy, float(peak)


def _subset_sd(image: np.ndarray, cx: np.ndarray, cy: np.ndarray, half: int) -> np.ndarray:
    """Grey-level SD of each subset (integral images); subsets off the image are left to IC-GN."""
    import cv2

    height, width = image.shape
    inside = (cx - half >= 0) & (cx + half < width) & (cy - half >= 0) & (cy + half < height)
    sd = np.full(cx.shape, np.inf)
    n = (2 * half + 1) ** 2
    x0, x1 = cx[inside] - half, cx[inside] + half + 1
    y0, y1 = cy[inside] - half, cy[inside] + half + 1
    sums = [integral[y1, x1] - integral[y0, x1] - integral[y1, x0] + integral[y0, x0]
            for integral in cv2.integral2(np.asarray(image, dtype=np.float64), sdepth=cv2.CV_64F)]
    sd[inside] = np.sqrt(np.maximum(sums[1] / n - (sums[0] / n) ** 2, 0.0))
    return sd


def _seed_order(valid: np.ndarray, pending: np.ndarray, limit: int) -> list[tuple[int, int]]:
    """Up to ``limit`` pending valid points, nearest the centre of the pending region first."""
    rows, cols = np.nonzero(valid & pending)
    if rows.size == 0:
        return []
    d = (rows - rows.mean()) ** 2 + (cols - cols.mean()) ** 2
    order = np.argsort(d, kind="stable")[:limit]
    return [(int(rows[i]), int(cols[i])) for i in order]


# ------------------------------------------------------------------------ the whole correlation

def correlate_points(reference: np.ndarray, deformed: np.ndarray, cx: np.ndarray, cy: np.ndarray,
                     valid: np.ndarray, settings: CorrelationSettings,
                     initial: np.ndarray | None = None,
                     seeds: list[tuple[int, int]] | None = None,
                     ref_spline: BSplineImage | None = None,
                     def_spline: BSplineImage | None = None, progress: bool = False):
    """Correlate subsets centred at integer pixels ``cx``, ``cy`` (rows x cols, grid topology).

    ``initial`` (rows x cols x 6, NaN where unknown) gives starting shapes (a previous frame);
    points starting from it that fail, and all others, are reached by propagation from seeds:
    ``seeds`` (grid indices) or, by default, valid points from the centre outwards, each with a
    ZNCC integer guess. Returns (p, corr, status, iterations) as grid arrays.
    """
    rows, cols = valid.shape
    ref_spline = ref_spline or BSplineImage(reference)
    def_spline = def_spline or BSplineImage(deformed)
    n = rows * cols
    p = np.full((n, 6), np.nan)
    corr = np.full(n, np.nan)
    status = np.full(n, NOT_REACHED, dtype=np.int64)
    iters = np.zeros(n, dtype=np.int64)
    status[~valid.ravel()] = MASKED
    cxf, cyf = cx.ravel().astype(np.int64), cy.ravel().astype(np.int64)
    flat = valid.ravel() & (_subset_sd(reference, cxf, cyf, settings.half) < settings.min_contrast)
    status[flat], corr[flat] = TEXTURELESS, 0.0
    pending = valid.ravel() & ~flat
    bar = tqdm(total=int(pending.sum()), desc="DIC subsets", unit="subset", disable=not progress,
               leave=False)

    def solve(sel: np.ndarray, p0: np.ndarray, final: bool) -> None:
        ps, cs, ss, its = icgn(ref_spline, def_spline, cxf[sel], cyf[sel], p0, settings)
        ok = ss == OK
        commit = sel if final else sel[ok]
        keep = slice(None) if final else ok
        p[commit], corr[commit] = ps[keep], cs[keep]
        status[commit], iters[commit] = ss[keep], its[keep]
        if not final:  # a failed start from a previous frame leaves the point to propagation
            corr[sel[~ok]] = cs[~ok]
        pending[commit] = False
        bar.update(len(commit))

    if initial is not None:
        start = np.flatnonzero(pending & np.isfinite(initial.reshape(n, 6)).all(axis=1))
        if start.size:
            solve(start, initial.reshape(n, 6)[start], final=False)

    seed_list = list(seeds) if seeds else []
    tried = 0
    while pending.any() and tried < settings.max_seeds:
        if not (status == OK).any() or not _frontier(status, pending, rows, cols).any():
            candidates = seed_list + _seed_order(valid, pending.reshape(rows, cols),
                                                 settings.max_seeds)
            seed_list = []
            seeded = False
            for r, c in candidates:
                k = r * cols + c
                if not pending[k] or tried >= settings.max_seeds:
                    continue
                tried += 1
                solved = np.flatnonzero(status == OK)
                if solved.size:  # a region cut off by failures: search near its neighbours' motion
                    near = solved[np.argmin(np.hypot(cxf[solved] - cxf[k], cyf[solved] - cyf[k]))]
                    search, around = settings.subset_px, (int(round(p[near, 0])),
                                                          int(round(p[near, 3])))
                else:
                    search, around = None, (0, 0)
                du, dv, _ = integer_guess(reference, deformed, int(cxf[k]), int(cyf[k]),
                                          settings.half, search, around)
                solve(np.array([k]), np.array([[du, 0, 0, dv, 0, 0]], dtype=float), final=True)
                if status[k] == OK:
                    seeded = True
                    break
            if not seeded:
                break
        _propagate(p, corr, status, pending, cxf, cyf, rows, cols, solve)
    rest = np.flatnonzero(pending)
    solved = np.flatnonzero(status == OK)
    if rest.size and solved.size:
        # cut off from every seed (e.g. beyond points that left the image): one try from the
        # nearest solved point, so each gets its own reason for failing, or a result

        _, near = cKDTree(np.column_stack([cxf[solved], cyf[solved]])).query(
            np.column_stack([cxf[rest], cyf[rest]]))
        solve(rest, _extrapolate(p[solved[near]], cxf[rest] - cxf[solved[near]],
                                 cyf[rest] - cyf[solved[near]]), final=True)
    bar.close()
    shape = (rows, cols)
    return (p.reshape(rows, cols, 6), corr.reshape(shape), status.reshape(shape),
            iters.reshape(shape))


def _frontier(status, pending, rows, cols) -> np.ndarray:
    ok = (status == OK).reshape(rows, cols)
    near = np.zeros((rows + 2, cols + 2), dtype=bool)
    for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
        near[1 + dr:rows + 1 + dr, 1 + dc:cols + 1 + dc] |= ok
    return near[1:-1, 1:-1].ravel() & pending


def _propagate(p, corr, status, pending, cxf, cyf, rows, cols, solve) -> None:
    """Fronts of reliability-guided propagation until no pending point touches a solved one."""
    index = np.arange(rows * cols).reshape(rows, cols)
    while True:
        front = _frontier(status, pending, rows, cols)
        if not front.any():
            return
        sel = np.flatnonzero(front)
        best = np.full(sel.size, -np.inf)
        source = np.full(sel.size, -1)
        r, c = np.divmod(sel, cols)
        for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
            rr, cc = r + dr, c + dc
            inside = (rr >= 0) & (rr < rows) & (cc >= 0) & (cc < cols)
            nb = np.where(inside, index[np.clip(rr, 0, rows - 1), np.clip(cc, 0, cols - 1)], 0)
            score = np.where(inside & (status[nb] == OK), corr[nb], -np.inf)
            better = score > best
            best[better], source[better] = score[better], nb[better]
        solve(sel, _extrapolate(p[source], cxf[sel] - cxf[source], cyf[sel] - cyf[source]),
              final=True)


def _extrapolate(q: np.ndarray, dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
    """Shapes q carried to points (dx, dy) away: u += du/dx dx + du/dy dy, same for v."""
    p0 = q.copy()
    p0[:, 0] += q[:, 1] * dx + q[:, 2] * dy
    p0[:, 3] += q[:, 4] * dx + q[:, 5] * dy
    return p0


def correlate(reference: np.ndarray, deformed: np.ndarray, grid: SubsetGrid,
              settings: CorrelationSettings, seeds_px: list[tuple[float, float]] | None = None,
              provenance: Provenance | None = None, progress: bool = False) -> Correlation:
    """Correlate a reference/deformed pair on a subset grid -> :class:`Correlation`.

    ``seeds_px``: optional seed positions (x, y) in the reference image; the nearest grid point
    of each is a seed. Images must have the same shape.
    """
    reference, deformed = np.asarray(reference), np.asarray(deformed)
    if reference.shape != deformed.shape:
        raise InputError("images differ in size: reference "
                         f"{reference.shape[1]}x{reference.shape[0]}, deformed "
                         f"{deformed.shape[1]}x{deformed.shape[0]}")
    yy, xx = np.meshgrid(grid.y_px, grid.x_px, indexing="ij")
    seeds = None
    if seeds_px:
        seeds = [(int(np.abs(grid.y_px - y).argmin()), int(np.abs(grid.x_px - x).argmin()))
                 for x, y in seeds_px]
    p, corr, status, iters = correlate_points(reference, deformed, xx.astype(np.int64),
                                              yy.astype(np.int64), np.asarray(grid.valid, bool),
                                              settings, seeds=seeds, progress=progress)
    return correlation_record(xx, yy, p, corr, status, iters, settings, provenance)


def correlation_record(x_px, y_px, p, corr, status, iters, settings,
                       provenance=None) -> Correlation:
    """Pack grid arrays into a :class:`Correlation`, NaN-ing the shapes of failed points."""
    p = np.where((status == OK)[..., None], p, np.nan)
    return Correlation(x_px=np.asarray(x_px, float), y_px=np.asarray(y_px, float), u_px=p[..., 0],
                       v_px=p[..., 3], dudx=p[..., 1], dudy=p[..., 2], dvdx=p[..., 4],
                       dvdy=p[..., 5], corr=corr, status=status, iterations=iters,
                       settings=settings, provenance=provenance or Provenance())
