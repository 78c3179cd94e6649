"""The vocabulary of subset-based DIC that the IC-GN solver (:mod:`.icgn`) and the correlation
driver (:mod:`.correlate`) share: the options (:class:`CorrelationSettings`), the grid of subset
centres (:class:`SubsetGrid`, :func:`make_grid`), the status code of a grid point
(:data:`STATUS`) and the per-point result (:class:`Correlation`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import InputError
from ..records import Provenance, Record

#: status codes of a grid point, index = code
STATUS = ("ok", "masked", "textureless", "outside image", "not converged", "low correlation",
          "not reached")
OK, MASKED, TEXTURELESS, OUTSIDE, NOT_CONVERGED, LOW_CORR, NOT_REACHED = range(len(STATUS))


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


def correlation_record(x_px, y_px, p, corr, status, iters, settings,
                       provenance=None) -> Correlation:
    """Pack grid arrays into a :class:`Correlation`, NaN-ing the shapes of failed points."""
    p = np.where((status == OK)[..., None], p, np.nan)
    return Correlation(x_px=np.asarray(x_px, float), y_px=np.asarray(y_px, float), u_px=p[..., 0],
                       v_px=p[..., 3], dudx=p[..., 1], dudy=p[..., 2], dvdx=p[..., 4],
                       dvdy=p[..., 5], corr=corr, status=status, iterations=iters,
                       settings=settings, provenance=provenance or Provenance())
