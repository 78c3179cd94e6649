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
from ..fe.body import Body, RebarPly
from ..fe.mesh import DogboneShape, Layer, dogbone_axis_nodes, graded, layered_box, layered_plan
from ..materials.card import MaterialCard, read_card
from ..records import Provenance, Record, sha256_file
from ..tomlfile import read_toml, table, value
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


def _q(section: dict, key: str, dimension: str, path: Path, where: str, required: bool = True):
    """A positive quantity with a unit (``"4.7 mm"``) of ``[where] key``; 0 when optional and
    absent."""
    if key not in section:
        if required:
            raise InputError(f"[{where}] lacks '{key}'", path=path)
        return 0.0
    return _quantity(section[key], dimension, path, f"[{where}] {key}")


def _quantity(raw, dimension: str, path: Path, label: str, positive: bool = True) -> float:
    if not isinstance(raw, str):
        raise InputError(f"{label} must be a quantity with a unit such as '4.7 mm', found {raw!r}",
                         path=path)
    try:
        q = parse_quantity(raw, dimension)
    except InputError as exc:
        raise InputError(f"{label}: {exc.message}", path=path) from None
    if positive and not q > 0:
        raise InputError(f"{label} must be positive, found '{raw}'", path=path)
    return q


def read_coupon(path: str | Path) -> CouponModel:
    """Parse a coupon TOML; every missing, mistyped or impossible key is a one-line InputError
    naming the file and the key."""
    path = Path(path)
    data = read_toml(path, "coupon model not found")
    head = table(data, "coupon", path, required=True)
    geo, plies, test, mesh = (table(data, k, path) for k in ("geometry", "plies", "test", "mesh"))
    name, shape = value(head, "name", str, path, "coupon"), value(head, "shape", str, path, "coupon")
    if shape not in SHAPES:
        raise InputError(f"[coupon] shape must be one of {', '.join(SHAPES)}, found '{shape}'",
                         path=path)
    materials = value(head, "materials", dict, path, "coupon")
    angles = plies.get("angles_deg")
    if (not isinstance(angles, list) or len(angles) != 2
            or not all(isinstance(a, (int, float)) and not isinstance(a, bool) and np.isfinite(a)
                       for a in angles)):
        raise InputError(f"[plies] angles_deg must list the two ply angles in deg, found {angles!r}",
                         path=path)
    cards = {role: path.parent / value(materials, role, str, path, "coupon.materials")
             for role in ("rubber", "cord")}
    n_steps = value(test, "n_steps", int, path, "test", default=8, positive=True)
    mesh_counts = {k: value(mesh, k, int, path, "mesh", positive=True) for k in mesh}
    sensors = value(test, "sensor_x", list, path, "test", default=[])
    sensor_x = tuple(_quantity(s, "length", path, f"[test] sensor_x[{i}]", positive=False)
                     for i, s in enumerate(sensors))
    dogbone = shape == "dogbone"
    rubber, cord = read_card(cards["rubber"]), read_card(cards["cord"])
    model = CouponModel(
        name=name, shape=shape,
        thickness_m=_q(geo, "thickness", "length", path, "geometry"),
        ply_thickness_m=_q(geo, "ply_thickness", "length", path, "geometry"),
        ply_angles_deg=(float(angles[0]), float(angles[1])),
        gauge_width_m=_q(geo, "gauge_width", "length", path, "geometry"),
        grip_separation_m=_q(geo, "grip_separation", "length", path, "geometry"),
        gauge_length_m=_q(geo, "gauge_length", "length", path, "geometry", dogbone),
        tab_width_m=_q(geo, "tab_width", "length", path, "geometry", dogbone),
        fillet_radius_m=_q(geo, "fillet_radius", "length", path, "geometry", dogbone),
        rubber=rubber, cord=cord,
        max_displacement_m=_q(test, "max_displacement", "length", path, "test"),
        n_steps=n_steps, sensor_x_m=sensor_x, mesh=mesh_counts,
        provenance=Provenance(inputs={str(p): sha256_file(p) for p in [path, *cards.values()]}))
    if not rubber.is_hyperelastic or cord.model != "rebar":
        raise InputError("materials: rubber must be a hyperelastic card, cord a rebar card",
                         path=path)
    if model.tread_thickness_m <= 0:
        raise InputError("thickness must exceed the two plies", path=path)
    return model


def build_mesh(model: CouponModel):
    """Layered hex mesh: plies at the bottom (z = 0), tread on top; x the pull axis."""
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
    mesh = build_mesh(model)
    plies = []
    for region, angle in zip((LOWER, UPPER), model.ply_angles_deg):
        a = np.radians(angle)
        plies.append(RebarPly(region, model.cord, model.ply_thickness_m,
                              np.array([np.cos(a), np.sin(a), 0.0])))
    return Body(mesh, {RUBBER: model.rubber, LOWER: model.rubber, UPPER: model.rubber},
                tuple(plies))
