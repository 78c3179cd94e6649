"""Profile sample points from a photo of a cut half section (the bonus of section 4.2): the
outline of the photographed section (an OpenCV contour, a scale and the centre-plane column)
gives the same sample points as a measured CSV (:mod:`workbench.tire.samples`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from .samples import ProfileSamples, split_by_arc_length


def samples_from_photo(image_path: str | Path, mm_per_px: float, centre_x_px: float,
                       crown_radius_m: float, pieces_outer: int = 8, pieces_inner: int = 5,
                       points_per_piece: int = 25) -> ProfileSamples:
    """Profile sample points from a photo of a cut half section (the bonus of section 4.2).

    The photo shows the half section z >= 0, dark or light on a contrasting background, the
    crown up, the centre plane at column ``centre_x_px``, at a scale of ``mm_per_px`` (from a
    ruler in the picture). The largest contour of the Otsu-thresholded image is the section's
    boundary; r is set by the outer crown radius ``crown_radius_m`` (measured, e.g. half the
    overall diameter), r = crown_radius - (row - top row) * scale, z = (column - centre) * scale.
    The bead base is the run of boundary points within 1 px of the lowest row; its ends are the
    heel (largest z) and the toe (smallest z, the bead tip). The outer profile runs from the
    crown to the heel plus the base piece heel -> toe, the inner from the centre plane to the toe.
    """
    import cv2  # heavy (OpenCV): only when images are read or correlated

    img = cv2.imread(str(image_path), cv2.IMREAD_GRAYSCALE)
    if img is None:
        raise InputError("not an image OpenCV can read", path=image_path)
    _, mask = cv2.threshold(img, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    if mask[0, 0] > 0:                                   # make the section white on black
        mask = 255 - mask
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        raise InputError("no section outline found in the image", path=image_path)
    c = max(contours, key=cv2.contourArea)[:, 0, :].astype(float)       # (x, y) pixels
    if cv2.contourArea(c.astype(np.float32)) < 0.01 * mask.size:
        raise InputError("the largest outline covers under 1 % of the image: is the section there?",
                         path=image_path)
    scale = mm_per_px * 1e-3
    top = c[:, 1].min()
    pts = np.column_stack([crown_radius_m - (c[:, 1] - top) * scale, (c[:, 0] - centre_x_px) * scale])
    near_centre = np.abs(pts[:, 1]) < 1.5 * scale
    if near_centre.sum() < 2:
        raise InputError(f"the outline does not reach the centre plane at column {centre_x_px}",
                         path=image_path)
    # outer and inner crown points: the largest and smallest r on the centre plane
    i_outer = np.flatnonzero(near_centre)[np.argmax(pts[near_centre, 0])]
    i_inner = np.flatnonzero(near_centre)[np.argmin(pts[near_centre, 0])]
    base = pts[:, 0] < pts[:, 0].min() + 1.01 * scale
    i_heel = np.flatnonzero(base)[np.argmax(pts[base, 1])]
    i_toe = np.flatnonzero(base)[np.argmin(pts[base, 1])]
    n = len(pts)

    def walk(a, b, avoid):
        """Boundary points from index a to b, the way round that does not pass ``avoid``."""
        fwd = (np.arange(a, a + ((b - a) % n) + 1)) % n
        bwd = (a - np.arange(0, ((a - b) % n) + 1)) % n
        return pts[bwd] if avoid in fwd[1:-1] else pts[fwd]

    outer = walk(i_outer, i_heel, i_inner)
    inner = walk(i_inner, i_toe, i_outer)
    base_pts = walk(i_heel, i_toe, i_outer)
    outer[0, 1] = inner[0, 1] = 0.0
    return ProfileSamples(outer=split_by_arc_length(outer, pieces_outer - 1, points_per_piece)
                          + split_by_arc_length(base_pts, 1, points_per_piece),
                          inner=split_by_arc_length(inner, pieces_inner, points_per_piece),
                          source=f"photo {Path(image_path).name} at {mm_per_px} mm/px")
