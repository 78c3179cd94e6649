"""The tire cross-section: profile, through-thickness bands, regions, rebar layers, materials.

A :class:`TireSection` is read from a model folder's ``tire.toml`` (``fe_models/hoosier_lc0``).
Its geometry is the fitted :class:`~workbench.tire.lagrange.Profile` of the half section (r from
the axle, z from the centre plane). A meridian parameter t in [0, 1] runs from the centre plane
(t = 0) to the bead base (t = 1): the point inner(t) at the fraction t of the inner profile's
arc length is joined by a straight "thickness line" to its nearest point outer(t) on the outer
profile without its last piece (the bead base, heel to toe; kept monotone along the meridian),
so the lines are nearly normal to the wall and the line at t = 1 is the bead base.

Along each thickness line, from the inner surface out, lie four bands (figure 4.7):
``carcass`` (both plies, thickness t_c), ``filler`` (bead filler / coil in the bead, thin rubber
elsewhere), ``turnup`` (both turn-up layers, thickness t_u, where they exist) and ``cover``
(tread or sidewall rubber). Fixed thicknesses: the carcass everywhere, the turn-up below its end;
the free bands share the rest equally, except the cover below the filler apex, which runs from
its share at the apex (continuous with the sidewall above) linearly in t to ``bead_cover`` at the
coil top and stays there round the coil. A cover fixed at ``bead_cover`` from the apex down would
jump there and leave the filler nothing wherever the bead cover exceeds the sidewall's cover.

Along the meridian, segments (section 4.3): ``tread`` (to the tread edge, where the outer
surface is at half the tread width), ``sidewall_top`` (to the turn-up end, at
``turnup_end_fraction`` of the section height above the bead base), ``sidewall_middle`` (to the
filler apex), ``sidewall_root`` (to the coil top) and ``bead``. Cell regions: the segment's name,
except the filler band of the root (``bead_filler``), of the bead (``bead_coil``) and the other
bands of the bead (``bead_filler``, the hard rubber round the coil).

Rebar layers: carcass plies 1 and 2 in the carcass band (+beta, -beta), their turn-ups in the
turn-up band from the turn-up end to the bead (the ply reverses its meridian direction round the
bead, so the turn-up of ply 1 has -beta). Cord angle by the bias law sin(beta)/r = sin(beta_c)/
r_c (section 5.1), r_c the crown radius of the carcass mid-surface. A cord direction is stored as
(d_r, d_z, d_theta) in the local cylindrical basis.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from ..errors import InputError
from ..records import Provenance, Record, sha256_file
from ..tomlfile import read_toml, table, value
from ..units import parse_quantity
from .generated import SectionEstimates, generate_profile_samples
from .lagrange import Profile, fit_profile
from .phb import cord_angle
from .photo import samples_from_photo
from .samples import read_profile_csv

BANDS = ("carcass", "filler", "turnup", "cover")
SEGMENTS = ("tread", "sidewall_top", "sidewall_middle", "sidewall_root", "bead")
REGIONS = ("tread", "sidewall_top", "sidewall_middle", "sidewall_root", "bead_filler", "bead_coil")


def region_of(segment: str, band: str) -> str:
    """Region name of the cells of ``band`` in ``segment`` (see the module docstring)."""
    if segment == "bead":
        return "bead_coil" if band == "filler" else "bead_filler"
    if segment == "sidewall_root":
        return "bead_filler" if band == "filler" else "sidewall_root"
    return segment


@dataclasses.dataclass(frozen=True)
class RebarLayer(Record):
    """A cord layer in the host cells of ``band`` over ``segments``.

    ``offset`` places its mid-surface at that fraction of the band's thickness; the layer's
    thickness is the host band's (both plies of a band share its cells). ``sign`` is the sign
    of beta in the meridian frame oriented crown -> bead.
    """

    name: str
    band: str
    segments: tuple[str, ...]
    sign: int
    offset: float
    card_path: str
    thickness_m: float


@dataclasses.dataclass(frozen=True)
class TireSection(Record):
    """Cross-section of the tire model: geometry, bands, segments, regions, rebar, materials."""

    name: str
    model_dir: str
    profile: Profile
    estimates: SectionEstimates
    segment_bounds_t: tuple[float, ...]           # 6 values: 0, tread edge, ..., coil top, 1
    region_cards: dict[str, str]                   # region -> card path (absolute)
    rebar: tuple[RebarLayer, ...]
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    # -- geometry of thickness lines
    def lines(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Inner and outer end points (n, 2) of the thickness lines at ``t``."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        inner = self.profile.inner
        outer = self.profile.outer
        a = inner.evaluate(inner.arc_length_parameter(t))
        tau = np.linspace(0.0, outer.n_pieces - 1.0, 400 * outer.n_pieces + 1)
        _, nearest = cKDTree(outer.evaluate(tau)).query(a)
        tau_b = np.maximum.accumulate(tau[nearest])
        tau_b[t <= 0.0] = 0.0
        tau_b[t >= 1.0] = tau[-1]
        return a, outer.evaluate(tau_b)

    def segment_of(self, t) -> np.ndarray:
        """Segment index of meridian positions ``t``."""
        return np.clip(np.searchsorted(self.segment_bounds_t, t, side="right") - 1, 0, len(SEGMENTS) - 1)

    def band_distances(self, t) -> np.ndarray:
        """Distances (n, 5) from the inner surface of the band boundaries along each line."""
        a, b = self.lines(t)
        h = np.linalg.norm(b - a, axis=1)
        seg = self.segment_of(np.atleast_1d(t))
        est = self.estimates
        fixed = np.full((len(h), 4), np.nan)
        fixed[:, 0] = est.carcass_thickness_m
        below_turnup = seg >= SEGMENTS.index("sidewall_middle")
        below_apex = seg >= SEGMENTS.index("sidewall_root")
        fixed[below_turnup, 2] = est.turnup_thickness_m
        t_apex, t_coil = self.segment_bounds_t[SEGMENTS.index("sidewall_root"):][:2]
        w = np.clip((np.atleast_1d(t) - t_apex) / (t_coil - t_apex), 0.0, 1.0)
        share = (h - fixed[:, 0] - np.nan_to_num(fixed[:, 2])) / 2
        fixed[below_apex, 3] = ((1 - w) * share + w * est.bead_cover_m)[below_apex]
        free = np.isnan(fixed)
        rest = h - np.nansum(fixed, axis=1)
        if np.any(rest <= 0.05 * h):
            k = int(np.argmin(rest / h))
            raise InputError(f"section too thin for the thickness estimates at t = {np.atleast_1d(t)[k]:.3f} "
                             f"(wall {h[k] * 1e3:.2f} mm, fixed bands {np.nansum(fixed[k]) * 1e3:.2f} mm)")
        widths = np.where(free, (rest / free.sum(axis=1))[:, None], fixed)
        return np.column_stack([np.zeros(len(h)), np.cumsum(widths, axis=1)])

    def point(self, t, distance_m) -> np.ndarray:
        """Points (n, 2) at ``distance_m`` from the inner surface along the lines at ``t``."""
        a, b = self.lines(t)
        u = (b - a) / np.linalg.norm(b - a, axis=1)[:, None]
        return a + np.asarray(distance_m)[:, None] * u

    # -- cords
    @property
    def crown_radius_m(self) -> float:
        """r_c of the cord angle law: the carcass mid-surface at the crown."""
        return float(self.profile.inner.control_points_m[0, 0] + self.estimates.carcass_thickness_m / 2)

    def cord_directions(self, r_m, meridian_tangent, sign: int) -> np.ndarray:
        """Unit cord directions (n, 3) as (d_r, d_z, d_theta): d = cos(beta) m + sign sin(beta) e_theta,
        sin(beta) = r sin(beta_c) / r_c (section 5.1)."""
        beta = cord_angle(r_m, self.crown_radius_m, self.estimates.beta_c_rad)
        m = np.asarray(meridian_tangent, dtype=float)
        m = m / np.linalg.norm(m, axis=1)[:, None]
        return np.column_stack([np.cos(beta) * m[:, 0], np.cos(beta) * m[:, 1], sign * np.sin(beta)])

    def rebar_midline(self, layer: RebarLayer, n: int = 100) -> np.ndarray:
        """Mid-surface curve (n, 2) of a rebar layer over its segments."""
        i0 = SEGMENTS.index(layer.segments[0])
        i1 = SEGMENTS.index(layer.segments[-1]) + 1
        t = np.linspace(self.segment_bounds_t[i0], self.segment_bounds_t[i1], n)
        d = self.band_distances(t)
        k = BANDS.index(layer.band)
        return self.point(t, d[:, k] + layer.offset * (d[:, k + 1] - d[:, k]))

    @property
    def section_height_m(self) -> float:
        return float(self.profile.outer.control_points_m[0, 0] - self.profile.inner.control_points_m[-1, 0])


def _find_t(f, target: float, t_lo: float, t_hi: float, from_end: bool) -> float:
    """t in [t_lo, t_hi] where the sampled function ``f(t)`` crosses ``target`` (first crossing
    from t_lo, or from t_hi with ``from_end``)."""
    t = np.linspace(t_lo, t_hi, 2001)
    v = f(t) - target
    idx = np.flatnonzero(np.sign(v[:-1]) != np.sign(v[1:]))
    if not idx.size:
        return float("nan")
    i = idx[-1] if from_end else idx[0]
    return float(t[i] + (t[i + 1] - t[i]) * v[i] / (v[i] - v[i + 1]))


def segment_bounds(profile: Profile, est: SectionEstimates) -> tuple[float, ...]:
    """Meridian positions of the tread edge, turn-up end, filler apex and coil top."""
    probe = TireSection(name="", model_dir="", profile=profile, estimates=est,
                        segment_bounds_t=(0, 0, 0, 0, 0, 1), region_cards={}, rebar=())
    r_base = float(profile.inner.control_points_m[-1, 0])
    height = probe.section_height_m
    t_edge = _find_t(lambda t: probe.lines(t)[1][:, 1], est.tread_width_m / 2, 0.0, 0.6, False)
    radii = [r_base + est.turnup_end_fraction * height,
             r_base + est.coil_height_m + est.filler_apex_height_m, r_base + est.coil_height_m]
    ts = [_find_t(lambda t: probe.lines(t)[0][:, 0], r, 0.3, 1.0, True) for r in radii]
    bounds = (0.0, t_edge, *ts, 1.0)
    names = ("tread edge", "turn-up end", "filler apex", "coil top")
    for name, a, b in zip(names, bounds[:-1], bounds[1:]):
        if not np.isfinite(b) or b <= a:
            raise InputError(f"section segments out of order at the {name} (t = {b}): check the "
                             "tread width, turn-up fraction and bead estimates against the profile")
    return bounds


def _quantity(table: dict, key: str, dimension: str, where: Path, default_unit: str | None = None) -> float:
    if key not in table:
        raise InputError(f"missing '{key}'", path=where)
    try:
        return parse_quantity(table[key], dimension, default_unit=default_unit)
    except InputError as exc:
        raise InputError(f"'{key}': {exc.message}", path=where) from None


#: SectionEstimates field -> (tire.toml table, key, dimension)
ESTIMATE_KEYS = {
    "overall_diameter_m": ("dimensions", "overall_diameter", "length"),
    "section_width_m": ("dimensions", "section_width", "length"),
    "tread_width_m": ("dimensions", "tread_width", "length"),
    "rim_diameter_m": ("dimensions", "rim_diameter", "length"),
    "rim_width_m": ("dimensions", "rim_width", "length"),
    "crown_angle_rad": ("carcass", "crown_angle", "angle"),
    "carcass_thickness_m": ("carcass", "thickness", "length"),
    "turnup_thickness_m": ("carcass", "turnup_thickness", "length"),
    "turnup_end_fraction": ("carcass", "turnup_end_fraction", "dimensionless"),
    "blend_radius_m": ("carcass", "blend_radius", "length"),
    "crown_thickness_m": ("thickness", "crown", "length"),
    "shoulder_thickness_m": ("thickness", "shoulder", "length"),
    "sidewall_thickness_m": ("thickness", "sidewall", "length"),
    "shoulder_length_m": ("thickness", "shoulder_taper", "length"),
    "bead_cover_m": ("thickness", "bead_cover", "length"),
    "coil_width_m": ("bead", "coil_width", "length"),
    "coil_height_m": ("bead", "coil_height", "length"),
    "filler_apex_height_m": ("bead", "filler_apex_height", "length"),
}


CROWNS = ("generated", "slick")


def crown_of(data: dict) -> str:
    """The crown shape of a parsed tire.toml: ``[profile] crown``, "generated" by default (the
    tread thickness runs from ``crown`` to ``shoulder``) or "slick" (the tread's outer surface
    drops ``thickness.crown_drop`` from the centre to the tread edge, quadratically in z)."""
    return str(data.get("profile", {}).get("crown", "generated"))


def read_estimates(data: dict, where: Path) -> SectionEstimates:
    """The [dimensions], [carcass], [thickness] and [bead] tables of tire.toml -> SI."""
    values = {}
    for field, (name, key, dimension) in ESTIMATE_KEYS.items():
        if name not in data:
            raise InputError(f"missing table [{name}]", path=where)
        values[field] = _quantity(data[name], key, dimension, where,
                                  "1" if dimension == "dimensionless" else None)
    crown = crown_of(data)
    if crown not in CROWNS:
        raise InputError(f"[profile] crown = '{crown}': expected one of {', '.join(CROWNS)}",
                         path=where)
    if crown == "slick":
        values["crown_drop_m"] = _quantity(data["thickness"], "crown_drop", "length", where)
        if values["crown_drop_m"] < 0:
            raise InputError("[thickness] crown_drop must not be negative", path=where)
    return SectionEstimates(**values)


def read_tire_toml(model_dir: str | Path) -> dict:
    return read_toml(Path(model_dir) / "tire.toml", "no tire.toml in the model folder")


def load_section(model_dir: str | Path) -> TireSection:
    """Read ``tire.toml`` of a model folder into a :class:`TireSection`."""
    return section_from_toml(read_tire_toml(model_dir), model_dir)


def section_from_toml(data: dict, model_dir: str | Path) -> TireSection:
    """The :class:`TireSection` of ``data``, the parsed ``tire.toml`` of ``model_dir`` (the
    model record reads the file once: ``workbench.tire.model.read_tire_model``)."""
    model_dir = Path(model_dir).resolve()
    where = model_dir / "tire.toml"
    est = read_estimates(data, where)
    prof = table(data, "profile", where)
    inputs = {str(where): sha256_file(where)}
    pieces = [value(prof, k, int, where, "profile", default=d, positive=True)
              for k, d in (("pieces_outer", 8), ("pieces_inner", 5))]
    if "csv" in prof:
        csv = model_dir / value(prof, "csv", str, where, "profile")
        samples = read_profile_csv(csv)
        inputs[str(csv)] = sha256_file(csv)
    elif "photo" in prof:
        photo = model_dir / value(prof, "photo", str, where, "profile")
        scale, centre = (value(prof, k, float, where, "profile") for k in ("mm_per_px", "centre_x_px"))
        samples = samples_from_photo(photo, scale, centre, est.overall_diameter_m / 2, *pieces)
        inputs[str(photo)] = sha256_file(photo)
    else:
        samples = generate_profile_samples(est, *pieces)
    profile = fit_profile(samples)
    if profile.max_residual_m > est.carcass_thickness_m:
        # a fit further off its samples than the carcass is thick misplaces the carcass itself
        raise InputError(f"the profile fit misses its samples ({samples.source}) by up to "
                         f"{profile.max_residual_m * 1e3:.2f} mm, more than the carcass thickness "
                         f"{est.carcass_thickness_m * 1e3:.2f} mm: add pieces in [profile] or "
                         "check the samples", path=where)
    bounds = segment_bounds(profile, est)
    regions = table(data, "regions", where)
    missing = [r for r in REGIONS if r not in regions]
    if missing:
        raise InputError(f"[regions] lacks a card for {', '.join(missing)}", path=where)
    cards = {r: str(model_dir / value(regions, r, str, where, "regions")) for r in REGIONS}
    for r, p in cards.items():
        if not Path(p).is_file():
            raise InputError(f"[regions] {r}: card '{regions[r]}' not found", path=where)
        inputs[p] = sha256_file(p)
    car = table(data, "carcass", where, required=True)
    cord = str(model_dir / value(car, "cord_card", str, where, "carcass"))
    if not Path(cord).is_file():
        raise InputError(f"[carcass] cord_card '{car['cord_card']}' not found", path=where)
    inputs[cord] = sha256_file(cord)
    carcass_segments = SEGMENTS
    turnup_segments = SEGMENTS[2:]
    rebar = (RebarLayer("ply1", "carcass", carcass_segments, +1, 0.25, cord, est.carcass_thickness_m),
             RebarLayer("ply2", "carcass", carcass_segments, -1, 0.75, cord, est.carcass_thickness_m),
             RebarLayer("turnup1", "turnup", turnup_segments, -1, 0.75, cord, est.turnup_thickness_m),
             RebarLayer("turnup2", "turnup", turnup_segments, +1, 0.25, cord, est.turnup_thickness_m))
    return TireSection(name=str(data.get("tire", {}).get("name", model_dir.name)),
                       model_dir=str(model_dir), profile=profile, estimates=est,
                       segment_bounds_t=bounds, region_cards=cards, rebar=rebar,
                       provenance=Provenance(inputs=inputs, synthetic=samples.synthetic,
                                             parameters={"profile": samples.source}))
