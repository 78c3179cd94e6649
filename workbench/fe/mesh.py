"""Structured hexahedral meshes of layered bodies, with named regions and boundaries.

A :class:`HexMesh` is a plain record: node coordinates in m, trilinear hexahedra (VTK / SfePy
node order: bottom face counter-clockwise, then the top face), a region id per cell with the
region names, and named node sets (boundaries, sensor lines). It knows nothing of SfePy except
:meth:`HexMesh.to_sfepy`, and writes itself to VTU through meshio.

Builders:

* :func:`layered_box` - a tensor-product grid whose z-layers are named regions (tread rubber
  over two plies, a laminate patch, the planar-tension sample);
* :func:`layered_plan` - the same with the plan (x, y) mapped to a half-width profile w(x), e.g.
  :func:`dogbone_half_width` (ASTM D412 die C as the study's estimate).

Layers are given from the bottom (z = 0) up as :class:`Layer` (name, thickness_m, n_elements).
Node sets: ``xmin``, ``xmax``, ``ymin``, ``ymax``, ``zmin``, ``zmax`` (faces) and
``interface:<lower>/<upper>`` (the node plane between two layers).
"""

from __future__ import annotations

import dataclasses
import hashlib
from pathlib import Path
from typing import Callable, Sequence

import meshio
import numpy as np

from ..errors import InputError
from .sfepy_env import sfepy_mesh_class


@dataclasses.dataclass(frozen=True)
class Layer:
    name: str
    thickness_m: float
    n_elements: int


class MeshSizes:
    """``n_nodes`` and ``n_cells`` of a mesh record with ``nodes_m`` and ``cells`` (this
    module's and the tire's meshes)."""

    @property
    def n_nodes(self) -> int:
        return len(self.nodes_m)

    @property
    def n_cells(self) -> int:
        return len(self.cells)


def write_mesh_vtu(mesh: meshio.Mesh, path: str | Path) -> Path:
    """Write ``mesh`` to the VTU file ``path`` through a temporary name, so no half-written
    file ever stands under the result's name."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp.vtu")
    mesh.write(tmp)
    tmp.replace(path)
    return path


@dataclasses.dataclass(frozen=True, eq=False)
class HexMesh(MeshSizes):
    """Nodes (n, 3) in m, hexahedra (m, 8), region id per cell, named node sets."""

    nodes_m: np.ndarray
    cells: np.ndarray
    cell_region: np.ndarray
    region_names: tuple[str, ...]
    node_sets: dict[str, np.ndarray]

    def region_cells(self, name: str) -> np.ndarray:
        if name not in self.region_names:
            raise InputError(f"mesh has no region '{name}' (have: {', '.join(self.region_names)})")
        return np.flatnonzero(self.cell_region == self.region_names.index(name))

    def nodes(self, name: str) -> np.ndarray:
        if name not in self.node_sets:
            raise InputError(f"mesh has no node set '{name}' (have: {', '.join(self.node_sets)})")
        return self.node_sets[name]

    def cell_centres_m(self) -> np.ndarray:
        return self.nodes_m[self.cells].mean(axis=1)

    def digest(self) -> str:
        """SHA-256 of the geometry and topology: a cache key for results on this mesh."""
        h = hashlib.sha256()
        for a in (self.nodes_m, self.cells, self.cell_region):
            h.update(np.ascontiguousarray(a).tobytes())
        h.update(repr(self.region_names).encode())
        for k in sorted(self.node_sets):
            h.update(k.encode())
            h.update(np.ascontiguousarray(self.node_sets[k]).tobytes())
        return h.hexdigest()

    def to_sfepy(self, name: str = "body"):
        """An SfePy ``Mesh`` (cell groups = region id + 1)."""
        Mesh = sfepy_mesh_class()
        return Mesh.from_data(name, self.nodes_m, None, [self.cells.astype(np.int32)],
                              [self.cell_region.astype(np.int32) + 1], ["3_8"])

    def write_vtu(self, path: str | Path, point_data: dict | None = None,
                  cell_data: dict | None = None) -> Path:
        """Write the mesh (and fields: point arrays (n, ...) / cell arrays (m, ...)) to VTU."""
        cd = {"region": [self.cell_region.astype(np.int32)]}
        cd.update({k: [np.asarray(v)] for k, v in (cell_data or {}).items()})
        return write_mesh_vtu(meshio.Mesh(self.nodes_m, [("hexahedron", self.cells)],
                                          point_data={k: np.asarray(v) for k, v in (point_data or {}).items()},
                                          cell_data=cd), path)


def graded(a: float, b: float, n: int) -> np.ndarray:
    """``n`` equal elements on [a, b] (n + 1 node coordinates)."""
    if n < 1:
        raise InputError(f"need at least one element on [{a}, {b}], got {n}")
    return np.linspace(a, b, n + 1)


def _layer_z(layers: Sequence[Layer]) -> tuple[np.ndarray, np.ndarray]:
    """Node z coordinates and the layer index of each element layer."""
    z = [0.0]
    owner = []
    for i, lay in enumerate(layers):
        if lay.thickness_m <= 0 or lay.n_elements < 1:
            raise InputError(f"layer '{lay.name}' needs a positive thickness and >= 1 element")
        z.extend(z[-1] + lay.thickness_m * np.arange(1, lay.n_elements + 1) / lay.n_elements)
        owner.extend([i] * lay.n_elements)
    return np.asarray(z), np.asarray(owner)


def layered_plan(x_m: np.ndarray, eta: np.ndarray, half_width: Callable[[np.ndarray], np.ndarray],
                 layers: Sequence[Layer]) -> HexMesh:
    """Layered hex mesh over the plan y = eta * w(x), with eta in [-1, 1] and z through layers.

    ``x_m`` and ``eta`` are the node coordinates along the axis and across the (normalised)
    width; the regions are the layers' names (a name used by several layers is one region).
    """
    x_m, eta = np.asarray(x_m, float), np.asarray(eta, float)
    z, owner = _layer_z(layers)
    nx, ny, nz = len(x_m), len(eta), len(z)
    X, E, Z = np.meshgrid(x_m, eta, z, indexing="ij")
    Y = E * half_width(X)
    nodes = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    idx = np.arange(nx * ny * nz).reshape(nx, ny, nz)
    i, j, k = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), np.arange(nz - 1), indexing="ij")
    i, j, k = i.ravel(), j.ravel(), k.ravel()
    cells = np.column_stack([idx[i, j, k], idx[i + 1, j, k], idx[i + 1, j + 1, k], idx[i, j + 1, k],
                             idx[i, j, k + 1], idx[i + 1, j, k + 1], idx[i + 1, j + 1, k + 1],
                             idx[i, j + 1, k + 1]])
    names = tuple(dict.fromkeys(lay.name for lay in layers))
    cell_region = np.asarray([names.index(layers[o].name) for o in owner])[k]
    sets = {"xmin": idx[0].ravel(), "xmax": idx[-1].ravel(), "ymin": idx[:, 0].ravel(),
            "ymax": idx[:, -1].ravel(), "zmin": idx[:, :, 0].ravel(), "zmax": idx[:, :, -1].ravel()}
    k_node = 0
    for lower, upper in zip(layers[:-1], layers[1:]):
        k_node += lower.n_elements
        if lower.name != upper.name:
            sets[f"interface:{lower.name}/{upper.name}"] = idx[:, :, k_node].ravel()
    return HexMesh(nodes_m=nodes, cells=cells, cell_region=cell_region, region_names=names,
                   node_sets={k: np.sort(v) for k, v in sets.items()})


def layered_box(length_m: float, width_m: float, layers: Sequence[Layer], nx: int, ny: int,
                centred: bool = True) -> HexMesh:
    """Rectangular layered plate: x in [-L/2, L/2] (or [0, L]), y in [-W/2, W/2]."""
    x0 = -length_m / 2 if centred else 0.0
    return layered_plan(graded(x0, x0 + length_m, nx), graded(-1.0, 1.0, ny),
                        lambda x: np.full_like(x, width_m / 2), layers)


@dataclasses.dataclass(frozen=True)
class DogboneShape:
    """Plan of a dog-bone coupon: narrow gauge, circular fillets, wide tabs.

    Defaults are the ASTM D412 die C dimensions (the study's estimate, hoosier_lc0.md): gauge
    6 mm wide and 33 mm long, tabs 25 mm wide, fillet radius 25 mm (a tangent arc from the
    gauge edge out to the tab width).
    """

    gauge_width_m: float = 6.0e-3
    gauge_length_m: float = 33.0e-3
    tab_width_m: float = 25.0e-3
    fillet_radius_m: float = 25.0e-3

    @property
    def fillet_length_m(self) -> float:
        """Axial length of one fillet: R^2 - (R - (W_tab - W_gauge)/2)^2 = s^2."""
        R = self.fillet_radius_m
        rise = (self.tab_width_m - self.gauge_width_m) / 2
        if rise >= R:
            raise InputError("fillet radius must exceed half the width step of the dog-bone")
        return float(np.sqrt(R**2 - (R - rise) ** 2))

    def half_width(self, x_m):
        """w(x): gauge half-width, then the arc y = w_g + R - sqrt(R^2 - s^2), then the tab."""
        s = np.clip(np.abs(x_m) - self.gauge_length_m / 2, 0.0, self.fillet_length_m)
        R = self.fillet_radius_m
        return self.gauge_width_m / 2 + R - np.sqrt(R**2 - s**2)


def dogbone_axis_nodes(shape: DogboneShape, half_length_m: float, n_gauge: int,
                       n_fillet: int, n_tab: int) -> np.ndarray:
    """Axial node coordinates on [-half_length, half_length]: gauge, fillet, tab segments."""
    a = shape.gauge_length_m / 2
    b = a + shape.fillet_length_m
    if half_length_m <= b:
        raise InputError(f"dog-bone half length {half_length_m} m ends inside the fillet ({b} m)")
    right = np.concatenate([graded(0.0, a, n_gauge)[:-1], graded(a, b, n_fillet)[:-1],
                            graded(b, half_length_m, n_tab)])
    return np.concatenate([-right[:0:-1], right])
