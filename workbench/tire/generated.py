"""The generated profile of a tire without a measured section: sample points from its dimensions
and thickness estimates, through a PHB carcass line (section 5.1).

:class:`SectionEstimates` holds the dimensions and thickness estimates of tire.toml (SI). The
carcass mid-line follows the PHB contour (:mod:`workbench.tire.phb`) from the crown down to
``blend_radius`` and blends into a radial run to the bead seat (:func:`carcass_line`); the wall
thickness along it is estimated from the crown, shoulder and sidewall thicknesses, the turn-up
and the bead filler (:func:`total_thickness`, or the slick crown's prescribed outer surface);
the inner and outer surfaces are the carcass line offset along its normal, the outer made
monotone below its widest point (:func:`lower_sidewall_envelope`), and
:func:`generate_profile_samples` cuts them into pieces of sample points, labelled synthetic.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.optimize import brentq

from ..errors import InputError
from ..records import Record
from .phb import PHBContour, phb_contour
from .samples import ProfileSamples, split_by_arc_length


@dataclasses.dataclass(frozen=True)
class SectionEstimates(Record):
    """Dimensions and thickness estimates that define a generated profile (all SI)."""

    overall_diameter_m: float
    section_width_m: float
    tread_width_m: float
    rim_diameter_m: float
    rim_width_m: float
    crown_angle_rad: float           # cords to the circumference at the crown (alpha_c)
    carcass_thickness_m: float       # both plies
    turnup_thickness_m: float        # both turn-up layers
    turnup_end_fraction: float       # of the section height above the rim seat
    crown_thickness_m: float         # tread + carcass at the crown
    shoulder_thickness_m: float      # tread + carcass at the tread edge (thicker than the crown)
    sidewall_thickness_m: float      # cover + carcass where there is no turn-up
    shoulder_length_m: float         # meridian length over which the tread thins to the sidewall
    bead_cover_m: float              # rubber outside the turn-up in the bead and root
    coil_width_m: float
    coil_height_m: float
    filler_apex_height_m: float      # bead filler apex above the coil top
    blend_radius_m: float            # below it the carcass line leaves PHB and runs to the bead
    crown_drop_m: float | None = None  # slick crown: the tread's outer surface drops this much
                                       # from the centre to the tread edge (None: generated law)

    @property
    def beta_c_rad(self) -> float:
        return np.pi / 2 - self.crown_angle_rad

    @property
    def section_height_m(self) -> float:
        return (self.overall_diameter_m - self.rim_diameter_m) / 2

    @property
    def turnup_end_radius_m(self) -> float:
        return self.rim_diameter_m / 2 + self.turnup_end_fraction * self.section_height_m

    @property
    def coil_top_radius_m(self) -> float:
        return self.rim_diameter_m / 2 + self.coil_height_m

    @property
    def apex_radius_m(self) -> float:
        return self.coil_top_radius_m + self.filler_apex_height_m


def _smoothstep(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def total_thickness(s_m, r_m, est: SectionEstimates, s_tread_edge_m: float) -> np.ndarray:
    """Estimated wall thickness along the carcass line (arc length s from the crown, radius r):
    crown to shoulder thickness (quadratic in s) over the tread, tapering to the sidewall over
    ``shoulder_length``, plus the turn-up below its end and the filler wedge below its apex."""
    crown, shoulder, side = est.crown_thickness_m, est.shoulder_thickness_m, est.sidewall_thickness_m
    s = np.asarray(s_m)
    tread = crown + (shoulder - crown) * np.clip(s / s_tread_edge_m, 0.0, 1.0) ** 2
    h = np.where(s <= s_tread_edge_m, tread,
                 shoulder + (side - shoulder) * _smoothstep((s - s_tread_edge_m) / est.shoulder_length_m))
    ramp = 3e-3   # turn-up and filler ends taper over 3 mm
    h = h + est.turnup_thickness_m * _smoothstep((est.turnup_end_radius_m - r_m) / ramp)
    filler_width = est.bead_cover_m + est.coil_width_m + est.carcass_thickness_m - side
    frac = np.clip((est.apex_radius_m - r_m) / est.filler_apex_height_m, 0.0, 1.0)
    return h + max(filler_width, 0.0) * frac


def carcass_line(est: SectionEstimates, n_points: int = 400) -> tuple[np.ndarray, PHBContour]:
    """Carcass mid-line (n, 2) from the crown to the bead seat, and the PHB contour it follows.

    PHB (beta_c from the crown angle) from the crown down to ``blend_radius``, r_w chosen so the
    outer surface has the section width; below, a cubic Hermite blend into a straight radial run
    (the coil height) down to the seat, with the outer surface at the rim
    flange (half the rim width): the generated profile is the mounted shape.
    """
    r_seat = est.rim_diameter_m / 2
    r_c = est.overall_diameter_m / 2 - est.crown_thickness_m + est.carcass_thickness_m / 2
    bead_h = est.carcass_thickness_m + est.coil_width_m + est.turnup_thickness_m + est.bead_cover_m
    z_bead = est.rim_width_m / 2 - bead_h + est.carcass_thickness_m / 2

    def build(r_w):
        phb = phb_contour(r_c, r_w, est.beta_c_rad, min(est.blend_radius_m, r_w * 0.999), n_points)
        p0 = np.array([phb.r_m[-1], phb.z_m[-1]])
        t0 = np.array([-np.sin(phb.theta_rad[-1]), np.cos(phb.theta_rad[-1])])
        straight = est.coil_height_m
        p1 = np.array([r_seat + straight, z_bead])
        t1 = np.array([-1.0, 0.0])
        chord = np.linalg.norm(p1 - p0)
        u = np.linspace(0, 1, n_points // 4)[1:, None]
        h00, h10, h01, h11 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2
        blend = h00 * p0 + h10 * chord * t0 + h01 * p1 + h11 * chord * t1
        seat = np.column_stack([np.linspace(p1[0], r_seat, n_points // 8)[1:], np.full(n_points // 8 - 1, z_bead)])
        return np.vstack([np.column_stack([phb.r_m, phb.z_m]), blend, seat]), phb

    def outer_half_width(r_w):
        line, _ = build(r_w)
        s, n, h = _offset_frame(line, est)
        return float(np.max(line[:, 1] + (h - est.carcass_thickness_m / 2) * n[:, 1]))

    target = est.section_width_m / 2
    grid = np.linspace(est.blend_radius_m * 1.001, r_c * 0.999, 16)
    vals = []
    for g in grid:
        try:
            vals.append(outer_half_width(g) - target)
        except InputError:
            vals.append(np.nan)
    vals = np.asarray(vals)
    for i in range(len(grid) - 1):
        if np.isfinite(vals[i] * vals[i + 1]) and vals[i] * vals[i + 1] <= 0:
            r_w = brentq(lambda g: outer_half_width(g) - target, grid[i], grid[i + 1], xtol=1e-9)
            return build(r_w)
    raise InputError(f"no PHB carcass line gives a section width of {est.section_width_m * 1e3:.1f} mm "
                     f"with the blend below {est.blend_radius_m * 1e3:.1f} mm")


def _offset_frame(line: np.ndarray, est: SectionEstimates):
    """Arc length, outward unit normal and total thickness along a carcass line."""
    d = np.gradient(line, axis=0)
    t = d / np.linalg.norm(d, axis=1)[:, None]
    n = np.column_stack([t[:, 1], -t[:, 0]])        # right of the direction crown -> bead: outward
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(line, axis=0), axis=1))])
    if est.crown_drop_m is not None:
        return s, n, _slick_thickness(s, line, n, est)
    # tread edge on the outer surface at half the tread width: first pass with the crown thickness
    z_out = line[:, 1] + (est.crown_thickness_m - est.carcass_thickness_m / 2) * n[:, 1]
    s_edge = float(np.interp(est.tread_width_m / 2, z_out[:np.argmax(z_out) + 1],
                             s[:np.argmax(z_out) + 1]))
    return s, n, total_thickness(s, line[:, 0], est, s_edge)


def _slick_thickness(s, line, n, est: SectionEstimates) -> np.ndarray:
    """Wall thickness of the slick crown: over the tread the outer surface is the prescribed
    r = R_0 - drop (z / z_e)^2 (R_0 half the overall diameter, z_e half the tread width), each
    carcass point's thickness h the root of g(h) = r(h) - R_0 + drop (z(h) / z_e)^2 along its
    normal (Newton); the tread edge where that surface reaches z_e, and beyond it the generated
    law's taper to the sidewall from the thickness found there (``shoulder`` is unused)."""
    r0, ze, drop = est.overall_diameter_m / 2, est.tread_width_m / 2, est.crown_drop_m
    off = est.carcass_thickness_m / 2
    tread = line[:, 1] < ze
    h = np.full(len(line), est.crown_thickness_m)
    for _ in range(30):
        p = line + (h - off)[:, None] * n
        g = p[:, 0] - r0 + drop * (p[:, 1] / ze) ** 2
        dg = n[:, 0] + 2 * drop * p[:, 1] * n[:, 1] / ze**2
        h = np.where(tread, h - g / np.where(tread, dg, 1.0), h)
    z_out = line[:, 1] + (h - off) * n[:, 1]
    reach = np.flatnonzero(tread & (z_out >= ze))
    if not reach.size or np.any(h[:reach[0] + 1] <= est.carcass_thickness_m):
        raise InputError(f"the slick crown (drop {drop * 1e3:.2f} mm at the tread edge) does not "
                         "lie outside the carcass line across the tread: check crown_drop and the "
                         "tread width")
    k = reach[0]
    s_edge = float(np.interp(ze, z_out[k - 1:k + 1], s[k - 1:k + 1]))
    shoulder = float(np.interp(s_edge, s[k - 1:k + 1], h[k - 1:k + 1]))
    rest = total_thickness(s, line[:, 0], dataclasses.replace(est, shoulder_thickness_m=shoulder),
                           s_edge)
    return np.where(s <= s_edge, h, rest)


def lower_sidewall_envelope(outer: np.ndarray) -> np.ndarray:
    """The outer surface (n, 2) from its widest point to the heel made monotone: z and r
    non-increasing towards the heel.

    The filler wedge makes the wall about 10 mm thick where the carcass line bends into the bead
    seat with a radius of a few mm, on the concave side of the bend: the offset folds there
    (a swallowtail, with points inside the rim line z = rim width / 2 and a notch above the
    heel). The solid's surface is where the lower sidewall's run meets the flange line: each z
    is raised to the largest z still ahead (z_i = max_j>=i z_j) and the points that step back up
    in r are dropped."""
    i0 = int(np.argmax(outer[:, 1]))
    tail = outer[i0:].copy()
    tail[:, 1] = np.maximum.accumulate(tail[::-1, 1])[::-1]
    keep = np.concatenate([[True], np.diff(np.minimum.accumulate(tail[:, 0])) < 0])
    return np.vstack([outer[:i0], tail[keep]])


def generate_profile_samples(est: SectionEstimates, pieces_outer: int = 6, pieces_inner: int = 3,
                             points_per_piece: int = 25) -> ProfileSamples:
    """Outer and inner sample points through the PHB carcass line and the thickness estimates.

    Inner surface = carcass line - t_c / 2 along the outward normal; outer = carcass line +
    (h - t_c / 2), h the estimated total thickness; the outer chain ends with the bead base (a
    straight piece from the heel to the toe, the shared bead tip). Labelled synthetic.
    """
    line, _ = carcass_line(est)
    s, n, h = _offset_frame(line, est)
    inner = line - est.carcass_thickness_m / 2 * n
    outer = lower_sidewall_envelope(line + (h - est.carcass_thickness_m / 2)[:, None] * n)
    inner[0, 1] = outer[0, 1] = 0.0

    base = np.linspace(outer[-1], inner[-1], points_per_piece)
    return ProfileSamples(outer=split_by_arc_length(outer, pieces_outer - 1, points_per_piece) + (base,),
                          inner=split_by_arc_length(inner, pieces_inner, points_per_piece),
                          synthetic=True, source="generated from dimensions and thickness estimates")
