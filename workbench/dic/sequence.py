"""Image sequences: every frame against the first (total) or against the previous (incremental).

Both track the same material points, the subset grid of the first image, so every frame's field
is a Lagrangian field on one grid (strain window, FE comparison and plots are per point).

- ``total``: frame k is correlated with frame 0; the starting shapes are the previous frames'
  results extrapolated linearly in time, so each frame only has to find its increment. Best
  accuracy (no accumulation of error); fails once frames decorrelate from the reference.
- ``incremental``: frame k is correlated with frame k-1, on subsets centred at the pixel
  nearest each point's current position. The increment at the point itself follows from the
  subset's affine shape, ``du = u + du/dx dxi + du/dy deta`` at the sub-pixel offset
  ``(dxi, deta)``, and positions add up: ``x_k = x_(k-1) + du``. Survives large strain (rubber:
  30-45 %) where the speckle of the first frame no longer matches; errors accumulate as a
  random walk over frames. A point that fails once stays failed.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from tqdm import tqdm

from ..errors import InputError
from ..io.dicexport import DICField
from ..records import Provenance
from .analysis import field_from_correlation
from .correlate import correlate_points
from .interpolation import BSplineImage
from .subsets import OK, Correlation, CorrelationSettings, correlation_record, make_grid

MODES = ("total", "incremental")


def track_sequence(images: list[np.ndarray], settings: CorrelationSettings = CorrelationSettings(),
                   mode: str = "total", strain_window: int = 15,
                   roi_px: tuple[int, int, int, int] | None = None, mask: np.ndarray | None = None,
                   scale_m_per_px: float | None = None,
                   provenance: Provenance | None = None, progress: bool = False) -> list[DICField]:
    """Fields of frames 1..n-1 relative to frame 0, on frame 0's subset grid.

    ``roi_px`` and ``mask`` are those of frame 0 (the material points); later frames need none.
    """
    if mode not in MODES:
        raise InputError(f"reference mode must be one of {', '.join(MODES)}, got '{mode}'")
    if len(images) < 2:
        raise InputError("a sequence needs at least two images")
    shape = np.shape(images[0])
    for k, im in enumerate(images[1:], start=1):
        if np.shape(im) != shape:
            raise InputError(f"frame {k} is {np.shape(im)[1]}x{np.shape(im)[0]}, frame 0 is "
                             f"{shape[1]}x{shape[0]}")
    grid = make_grid(shape, settings, roi_px, mask)
    yy, xx = np.meshgrid(grid.y_px, grid.x_px, indexing="ij")
    prov = provenance or Provenance()
    prov = dataclasses.replace(prov, parameters=dict(prov.parameters, **settings.to_dict(),
                                                     roi_px=grid.roi_px, reference=mode))
    step = _total_step if mode == "total" else _incremental_step
    state = _State(x=xx, y=yy, valid=np.asarray(grid.valid, bool), images=images,
                   reference=BSplineImage(images[0]))
    fields = []
    for k in tqdm(range(1, len(images)), desc=f"DIC {mode}", unit="frame", disable=not progress,
                  leave=False):
        corr = step(state, k, settings, prov)
        fields.append(field_from_correlation(corr, strain_window, scale_m_per_px,
                                             label=f"frame {k}"))
    return fields


@dataclasses.dataclass
class _State:
    """What one frame hands to the next."""

    x: np.ndarray                  # material points: reference positions (rows x cols)
    y: np.ndarray
    valid: np.ndarray
    images: list
    reference: BSplineImage
    history: list = dataclasses.field(default_factory=list)   # shapes p of earlier frames
    # incremental reference only:
    pos: np.ndarray | None = None      # current positions (rows x cols x 2), NaN once lost
    grad: np.ndarray | None = None     # total displacement gradient (rows x cols x 2 x 2)
    alive: np.ndarray | None = None    # points still tracked
    lost: np.ndarray | None = None     # status a lost point failed with
    spline: BSplineImage | None = None  # the previous frame, the reference of the next


def _guess(history: list[np.ndarray]) -> np.ndarray | None:
    """Linear extrapolation of the last two shapes (or the last one)."""
    if not history:
        return None
    if len(history) == 1:
        return history[-1]
    return 2 * history[-1] - history[-2]


def _total_step(state: _State, k: int, settings, prov) -> Correlation:
    p, corr, status, iters = correlate_points(
        state.images[0], state.images[k], state.x.astype(np.int64), state.y.astype(np.int64),
        state.valid, settings, initial=_guess(state.history), ref_spline=state.reference)
    state.history = (state.history + [np.where((status == OK)[..., None], p, np.nan)])[-2:]
    return correlation_record(state.x, state.y, p, corr, status, iters, settings, prov)


def _incremental_step(state: _State, k: int, settings, prov) -> Correlation:
    if state.pos is None:
        state.pos = np.stack([state.x, state.y], -1).astype(float)
        state.grad = np.zeros(state.x.shape + (2, 2))   # total displacement gradient
        state.alive = state.valid.copy()
        state.lost = np.zeros(state.x.shape, dtype=np.int64)   # status of a point's failure
        state.spline = state.reference
    alive = state.alive
    here = np.where(alive[..., None], state.pos, np.stack([state.x, state.y], -1))
    cx, cy = np.rint(here[..., 0]), np.rint(here[..., 1])
    offset_x, offset_y = here[..., 0] - cx, here[..., 1] - cy
    target = BSplineImage(state.images[k])
    p, corr, status, iters = correlate_points(
        state.images[k - 1], state.images[k], cx.astype(np.int64), cy.astype(np.int64), alive,
        settings, initial=state.history[-1] if state.history else None,
        ref_spline=state.spline, def_spline=target)
    ok = alive & (status == OK)
    du = p[..., 0] + p[..., 1] * offset_x + p[..., 2] * offset_y
    dv = p[..., 3] + p[..., 4] * offset_x + p[..., 5] * offset_y
    state.pos = np.where(ok[..., None], state.pos + np.stack([du, dv], -1), np.nan)
    f_inc = np.eye(2) + p[..., [1, 2, 4, 5]].reshape(p.shape[:-1] + (2, 2))
    state.grad = f_inc @ (np.eye(2) + state.grad) - np.eye(2)   # F = F_inc F_prev
    # a point lost in an earlier frame keeps the status it failed with
    status = np.where(alive | ~state.valid, status, state.lost)
    state.lost = np.where(alive & ~ok, status, state.lost)
    state.alive = ok
    state.history = [np.where(ok[..., None], p, np.nan)]
    state.spline = target
    g = state.grad
    total = np.stack([state.pos[..., 0] - state.x, g[..., 0, 0], g[..., 0, 1],
                      state.pos[..., 1] - state.y, g[..., 1, 0], g[..., 1, 1]], -1)
    return correlation_record(state.x, state.y, total, corr, status, iters, settings, prov)
