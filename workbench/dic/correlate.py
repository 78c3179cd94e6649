"""Subset-based 2D DIC, the correlation of an image pair: initial guesses at seeds and
reliability-guided propagation, each batch refined by the IC-GN solver (:mod:`.icgn`).

Each subset of ``subset_px`` x ``subset_px`` reference pixels around a grid point
(:mod:`.subsets`) is matched in the deformed image by a first-order (affine) shape function
(:mod:`.icgn`). Initial guesses: an integer-pixel ZNCC match (``cv2.matchTemplate``) at seed
points, then reliability-guided propagation (Pan 2009, Appl. Opt. 48, 1535) in fronts: every
unsolved subset next to solved ones starts from its best-correlated solved neighbour's shape,
extrapolated to its own centre, and the whole front is refined in one batch. Points whose
subset is masked, textureless, leaves the image, does not converge or correlates below
``min_corr`` are failed (NaN displacement, status code and ZNCC kept).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree
from tqdm import tqdm

from ..errors import InputError
from ..records import Provenance
from .icgn import icgn
from .interpolation import BSplineImage
from .subsets import (MASKED, NOT_REACHED, OK, TEXTURELESS, Correlation, CorrelationSettings, SubsetGrid,
                      correlation_record)

# --------------------------------------------------------------------- integer guess and seeds

def integer_guess(reference: np.ndarray, deformed: np.ndarray, cx: int, cy: int, half: int,
                  search_px: int | None = None,
                  around: tuple[int, int] = (0, 0)) -> tuple[int, int, float]:
    """Integer displacement (du, dv) of the subset at (cx, cy) by the ZNCC peak, and the peak.

    ``cv2.matchTemplate`` with ``TM_CCOEFF_NORMED`` (the ZNCC) over the whole deformed image, or
    over +-``search_px`` around the displacement ``around``.
    """
    import cv2  # heavy (OpenCV): only when images are read or correlated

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
    import cv2  # heavy (OpenCV): only when images are read or correlated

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
