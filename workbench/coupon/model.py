"""Coupon models: the TOML in ``fe_models/coupons`` -> :class:`CouponModel` -> FE body.

A sandwich coupon (section 4.4.2.2) is tread rubber over the two carcass plies; the plies are
rebar layers (cords in the same rubber, eq. 4.29) at angles measured from the coupon axis x,
bottom ply first. Shapes: ``dogbone`` (uniaxial tension between clamped tabs; ASTM D412 die C
as the study's estimate) and ``rectangle`` (planar tension: a wide strip clamped along its long
edges). Quantities in the file carry units; everything here is SI.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..tomlfile import read_toml
from ..materials.card import MaterialCard, read_card
from ..records import Provenance, Record, sha256_file
from ..units import parse_quantity

SHAPES = ("dogbone", "rectangle")
RUBBER, LOWER, UPPER = "tread", "ply_lower", "ply_upper"


@dataclasses.dataclass(frozen=True)
class CouponModel(Record):
    name: str
    shape: str
    thickness_m: float
    ply_thickness_m: float
    ply_angles_deg: tuple[float, float]
    gauge_width_m: float
    grip_separation_m: float
    rubber: MaterialCard
    cord: MaterialCard
    max_displacement_m: float
    n_steps: int
    sensor_x_m: tuple[float, ...] = ()
    gauge_length_m: float = 0.0
    tab_width_m: float = 0.0
    fillet_radius_m: float = 0.0
    mesh: dict[str, int] = dataclasses.field(default_factory=dict)
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    @property
    def tread_thickness_m(self) -> float:
        return self.thickness_m - 2 * self.ply_thickness_m

    def with_changes(self, **changes) -> "CouponModel":
        """A copy with fields replaced (cord modulus: ``cord_modulus_Pa=...``)."""
        if "cord_modulus_Pa" in changes:
            E = changes.pop("cord_modulus_Pa")
            params = dict(self.cord.parameters, E=float(E))
            changes["cord"] = dataclasses.replace(self.cord, parameters=params)
        return dataclasses.replace(self, **changes)

    def refined(self, factor: float) -> "CouponModel":
        """The same coupon with every mesh count scaled by ``factor`` (at least 1 element)."""
        mesh = {k: max(1, int(round(v * factor))) for k, v in self.mesh.items()}
        return dataclasses.replace(self, mesh=mesh)


def _q(section: dict, key: str, dimension: str, path: Path, required: bool = True):
    if key not in section:
        if required:
            raise InputError(f"coupon model lacks '{key}'", path=path)
        return 0.0
    return parse_quantity(section[key], dimension)


def read_coupon(path: str | Path) -> CouponModel:
    """Parse a coupon TOML; every missing or mistyped key is a one-line InputError."""
    path = Path(path)
    data = read_toml(path, "coupon model not found")
    head, geo = data.get("coupon", {}), data.get("geometry", {})
    plies, test, mesh = data.get("plies", {}), data.get("test", {}), data.get("mesh", {})
    for key in ("name", "shape", "materials"):
        if key not in head:
            raise InputError(f"[coupon] lacks '{key}'", path=path)
    if head["shape"] not in SHAPES:
        raise InputError(f"[coupon] shape must be one of {', '.join(SHAPES)}", path=path)
    angles = plies.get("angles_deg")
    if not isinstance(angles, list) or len(angles) != 2:
        raise InputError("[plies] angles_deg must list the two ply angles (deg)", path=path)
    cards = {}
    for role in ("rubber", "cord"):
        if role not in head["materials"]:
            raise InputError(f"[coupon] materials lacks '{role}'", path=path)
        cards[role] = path.parent / head["materials"][role]
    try:
        rubber, cord = read_card(cards["rubber"]), read_card(cards["cord"])
        dogbone = head["shape"] == "dogbone"
        model = CouponModel(
            name=head["name"], shape=head["shape"],
            thickness_m=_q(geo, "thickness", "length", path),
            ply_thickness_m=_q(geo, "ply_thickness", "length", path),
            ply_angles_deg=(float(angles[0]), float(angles[1])),
            gauge_width_m=_q(geo, "gauge_width", "length", path),
            grip_separation_m=_q(geo, "grip_separation", "length", path),
            gauge_length_m=_q(geo, "gauge_length", "length", path, dogbone),
            tab_width_m=_q(geo, "tab_width", "length", path, dogbone),
            fillet_radius_m=_q(geo, "fillet_radius", "length", path, dogbone),
            rubber=rubber, cord=cord,
            max_displacement_m=_q(test, "max_displacement", "length", path),
            n_steps=int(test.get("n_steps", 8)),
            sensor_x_m=tuple(parse_quantity(s, "length") for s in test.get("sensor_x", [])),
            mesh={k: int(v) for k, v in mesh.items()},
            provenance=Provenance(inputs={str(p): sha256_file(p) for p in [path, *cards.values()]}))
    except InputError as exc:
        raise InputError(exc.message, path=exc.path or path) from None
    if not rubber.is_hyperelastic or cord.model != "rebar":
        raise InputError("materials: rubber must be a hyperelastic card, cord a rebar card",
                         path=path)
    if model.tread_thickness_m <= 0:
        raise InputError("thickness must exceed the two plies", path=path)
    return model


def build_mesh(model: CouponModel):
    """Layered hex mesh: plies at the bottom (z = 0), tread on top; x the pull axis."""
    from ..fe.mesh import DogboneShape, Layer, dogbone_axis_nodes, graded, layered_box, layered_plan

    m = model.mesh
    layers = [Layer(LOWER, model.ply_thickness_m, 1), Layer(UPPER, model.ply_thickness_m, 1),
              Layer(RUBBER, model.tread_thickness_m, m.get("n_tread", 3))]
    if model.shape == "rectangle":
        return layered_box(model.grip_separation_m, model.gauge_width_m, layers,
                           m.get("n_length", 8), m.get("n_width", 32))
    shape = DogboneShape(model.gauge_width_m, model.gauge_length_m, model.tab_width_m,
                         model.fillet_radius_m)
    x = dogbone_axis_nodes(shape, model.grip_separation_m / 2, m.get("n_gauge", 12),
                           m.get("n_fillet", 8), m.get("n_tab", 2))
    return layered_plan(x, graded(-1.0, 1.0, m.get("n_width", 8)), shape.half_width, layers)


def build_body(model: CouponModel):
    """The FE body: the same rubber in all three layers, a rebar ply in each ply layer."""
    from ..fe.model import Body, RebarPly

    mesh = build_mesh(model)
    plies = []
    for region, angle in zip((LOWER, UPPER), model.ply_angles_deg):
        a = np.radians(angle)
        plies.append(RebarPly(region, model.cord, model.ply_thickness_m,
                              np.array([np.cos(a), np.sin(a), 0.0])))
    return Body(mesh, {RUBBER: model.rubber, LOWER: model.rubber, UPPER: model.rubber},
                tuple(plies))
