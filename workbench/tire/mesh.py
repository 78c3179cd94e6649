"""Meshes of the tire: the quadrilateral cross-section, the axisymmetric wedge, the revolved 3D.

*Section* (:class:`SectionMesh`): structured quadrilaterals on the thickness lines of a
:class:`~workbench.tire.section.TireSection` (columns along the meridian per segment, rows per
through-thickness band), the half section mirrored into the full one (nodes in (r, z), m; cells
counter-clockwise in the (r, z) plane). Every cell has a region, a band and a segment.

*Revolved* (:class:`RevolvedMesh`): the section swept about the axle. Axes are SAE J670 wheel
axes: X forward, Y along the axle (the section's z), Z down; a node at section point (r, z) and
angle theta sits at (r sin(theta), z, r cos(theta)), so theta = 0 is the contact centre below
the axle. Hexahedra in VTK / SfePy order with positive Jacobians. The 3D ring is refined round
the contact sector; the wedge is one element over a small angle.

Ring structure (for steady-state rolling, ROLLING.md): each node knows its ring (``node_ring`` =
its section node) and its angular position (``node_position``, angles ``theta_rad``);
``upstream_node`` is the neighbour the material comes from when the tire rolls forward (+X):
material in the contact patch moves to -X, i.e. to decreasing theta, so upstream is the next
position in +theta (-1 where a wedge has none).

Named node sets (section and 3D): ``centre_plane``, ``inner_surface`` (pressure),
``outer_surface``, ``tread_surface`` (contact candidates: outer nodes within half the tread
width), ``bead_base``, ``bead_tie`` (bead base and outer surface below the rim flange top: tied to
the rim); the wedge adds ``wedge_face_0`` and ``wedge_face_1`` (its two symmetry faces).
Face sets (``inner_surface``, ``outer_surface``, ``tread_surface``, ``bead_base``): edges (2D) or
quadrilaterals (3D) ordered so their right-hand normal points out of the body, with the cell
each belongs to.

Rebar (:class:`RebarHosts`): per layer the host cells, the cord direction per cell (2D:
(d_r, d_z, d_theta); 3D: Cartesian at the cell's mid angle), the layer thickness and its card.
The FE layer's ``RebarPly`` takes a region and per-cell directions: the tire model's builder
(``workbench.tire.model.build_tire``) splits each ply's host row into regions
``<region>/<ply>`` and builds the ``workbench.fe.body.Body`` from the model record's cards.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import meshio
import numpy as np

from ..errors import InputError
from ..fe.mesh import MeshSizes, write_mesh_vtu
from ..units import parse_quantity
from .section import BANDS, REGIONS, SEGMENTS, TireSection, read_tire_toml, region_of


@dataclasses.dataclass(frozen=True)
class MeshSpec:
    """Mesh density and revolution: the [mesh] table of tire.toml (angles in rad)."""

    columns: dict[str, int]
    rows: dict[str, int]
    contact_half_angle_rad: float
    contact_element_angle_rad: float
    coarse_element_angle_rad: float
    wedge_angle_rad: float
    rim_flange_height_m: float
    growth: float = 1.3


def read_mesh_spec(model_dir: str | Path) -> MeshSpec:
    """The [mesh] table of a model folder's ``tire.toml``."""
    return mesh_spec_from_toml(read_tire_toml(model_dir), Path(model_dir) / "tire.toml")


def mesh_spec_from_toml(data: dict, where: Path) -> MeshSpec:
    """The :class:`MeshSpec` of ``data``, the parsed ``tire.toml`` at ``where``."""
    m = data.get("mesh")
    if m is None:
        raise InputError("missing table [mesh]", path=where)
    columns = m.get("columns", {})
    rows = m.get("rows", {})
    for names, table, key in ((SEGMENTS, columns, "columns"), (BANDS, rows, "rows")):
        bad = [n for n in names if not isinstance(table.get(n), int) or table[n] < 1]
        if bad:
            raise InputError(f"[mesh] {key} needs a positive integer for {', '.join(bad)}", path=where)

    def angle(key):
        if key not in m:
            raise InputError(f"[mesh] lacks '{key}'", path=where)
        v = parse_quantity(m[key], "angle")
        if v <= 0:
            raise InputError(f"[mesh] '{key}' must be positive", path=where)
        return v
    flange = data.get("dimensions", {}).get("rim_flange_height")
    if flange is None:
        raise InputError("[dimensions] lacks 'rim_flange_height'", path=where)
    return MeshSpec(columns=dict(columns), rows=dict(rows),
                    contact_half_angle_rad=angle("contact_half_angle"),
                    contact_element_angle_rad=angle("contact_element_angle"),
                    coarse_element_angle_rad=angle("coarse_element_angle"),
                    wedge_angle_rad=angle("wedge_angle"),
                    rim_flange_height_m=parse_quantity(flange, "length"))


@dataclasses.dataclass(frozen=True, eq=False)
class RebarHosts:
    """Host cells of one rebar layer with its cord direction per cell."""

    name: str
    band: str
    cells: np.ndarray
    directions: np.ndarray       # (k, 3): 2D (d_r, d_z, d_theta); 3D Cartesian
    thickness_m: float
    card_path: str


class _Cells(MeshSizes):
    """Sizes and VTU cell data shared by the section and revolved meshes."""

    def _vtu_data(self) -> tuple[dict, dict]:
        """Cell data (region, cord direction of each rebar layer, zero off its hosts) and point
        data (a 0/1 flag per node set)."""
        cd = {"region": [self.cell_region.astype(np.int32)]}
        for h in self.rebar:
            d = np.zeros((self.n_cells, 3))
            d[h.cells] = h.directions
            cd[f"cord_{h.name}"] = [d]
        return cd, _flags(self.node_sets, self.n_nodes)


@dataclasses.dataclass(frozen=True, eq=False)
class SectionMesh(_Cells):
    """Quadrilateral cross-section mesh (see the module docstring)."""

    nodes_m: np.ndarray              # (n, 2): r, z
    cells: np.ndarray                # (m, 4), counter-clockwise in (r, z)
    cell_region: np.ndarray
    cell_band: np.ndarray
    cell_segment: np.ndarray
    node_sets: dict[str, np.ndarray]
    face_sets: dict[str, np.ndarray]     # (k, 2) node pairs, outward right-hand normal
    face_cells: dict[str, np.ndarray]    # (k,) the cell of each face
    rebar: tuple[RebarHosts, ...]
    region_names: tuple[str, ...] = REGIONS

    def corner_jacobians(self) -> np.ndarray:
        """det J of the bilinear map at each cell's four corners: (m, 4)."""
        x = self.nodes_m[self.cells]
        e_next = np.roll(x, -1, axis=1) - x
        e_prev = np.roll(x, 1, axis=1) - x
        return e_next[..., 0] * e_prev[..., 1] - e_next[..., 1] * e_prev[..., 0]

    def revolved_volumes_m3(self) -> np.ndarray:
        """Exact volume of each cell revolved a full turn: 2 pi integral of r dA (2 x 2 Gauss)."""
        g = np.array([-1.0, 1.0]) / np.sqrt(3.0)
        x = self.nodes_m[self.cells]
        vol = np.zeros(self.n_cells)
        for a in g:
            for b in g:
                n = 0.25 * np.array([(1 - a) * (1 - b), (1 + a) * (1 - b), (1 + a) * (1 + b), (1 - a) * (1 + b)])
                da = 0.25 * np.array([-(1 - b), (1 - b), (1 + b), -(1 + b)])
                db = 0.25 * np.array([-(1 - a), -(1 + a), (1 + a), (1 - a)])
                r = x[..., 0] @ n
                j = (x[..., 0] @ da) * (x[..., 1] @ db) - (x[..., 0] @ db) * (x[..., 1] @ da)
                vol += 2 * np.pi * r * j
        return vol

    def write_vtu(self, path: str | Path) -> Path:
        pts = np.column_stack([self.nodes_m, np.zeros(self.n_nodes)])
        cd, pd = self._vtu_data()
        cd["band"] = [self.cell_band.astype(np.int32)]
        return write_mesh_vtu(meshio.Mesh(pts, [("quad", self.cells)], cell_data=cd, point_data=pd), path)


def _flags(node_sets, n):
    out = {}
    for k, v in node_sets.items():
        f = np.zeros(n, dtype=np.int8)
        f[v] = 1
        out[f"set_{k}"] = f
    return out


def _column_positions(section: TireSection, spec: MeshSpec) -> np.ndarray:
    b = section.segment_bounds_t
    parts = [np.linspace(b[i], b[i + 1], spec.columns[s] + 1)[:-1] for i, s in enumerate(SEGMENTS)]
    return np.concatenate(parts + [[1.0]])


def section_mesh(section: TireSection, spec: MeshSpec, half: bool = False) -> SectionMesh:
    """The structured quadrilateral mesh of the section (full, or the half z >= 0)."""
    t = _column_positions(section, spec)
    d_band = section.band_distances(t)
    frac = [np.arange(spec.rows[b]) / spec.rows[b] for b in BANDS]
    d_rows = np.column_stack([d_band[:, k:k + 1] + f * (d_band[:, k + 1] - d_band[:, k])[:, None]
                              for k, f in enumerate(frac)] + [d_band[:, -1:]])
    row_band = np.concatenate([np.full(spec.rows[b], k) for k, b in enumerate(BANDS)])
    nt, nr = len(t), d_rows.shape[1]
    a, b = section.lines(t)
    u = (b - a) / np.linalg.norm(b - a, axis=1)[:, None]
    grid = a[:, None, :] + d_rows[:, :, None] * u[:, None, :]          # (nt, nr, 2)
    nodes = grid.reshape(-1, 2)
    nodes[:nr, 1] = 0.0
    node = np.arange(nt * nr).reshape(nt, nr)
    k, j = np.meshgrid(np.arange(nt - 1), np.arange(nr - 1), indexing="ij")
    quads = np.stack([node[k, j], node[k, j + 1], node[k + 1, j + 1], node[k + 1, j]], axis=-1).reshape(-1, 4)
    t_mid = 0.5 * (t[:-1] + t[1:])
    seg = np.repeat(section.segment_of(t_mid), nr - 1)
    band = np.tile(row_band, nt - 1)
    region = np.array([REGIONS.index(region_of(SEGMENTS[s], BANDS[bb])) for s, bb in zip(seg, band)])
    # cord directions per host cell (meridian tangent = mean of the cell's two meridian edges)
    x = nodes[quads]
    tangent = 0.5 * ((x[:, 3] - x[:, 0]) + (x[:, 2] - x[:, 1]))
    centre = x.mean(axis=1)
    hosts = []
    for layer in section.rebar:
        seg_ids = [SEGMENTS.index(s) for s in layer.segments]
        cells = np.flatnonzero((band == BANDS.index(layer.band)) & np.isin(seg, seg_ids))
        dirs = section.cord_directions(centre[cells, 0], tangent[cells], layer.sign)
        hosts.append(RebarHosts(layer.name, layer.band, cells, dirs, layer.thickness_m, layer.card_path))
    sets = {"centre_plane": node[0], "inner_surface": node[:, 0], "outer_surface": node[:, -1],
            "bead_base": node[-1]}
    faces = {"inner_surface": np.column_stack([node[1:, 0], node[:-1, 0]]),
             "outer_surface": np.column_stack([node[:-1, -1], node[1:, -1]]),
             "bead_base": np.column_stack([node[-1, 1:], node[-1, :-1]])}
    cell_of = np.arange(len(quads)).reshape(nt - 1, nr - 1)
    fcells = {"inner_surface": cell_of[:, 0], "outer_surface": cell_of[:, -1], "bead_base": cell_of[-1]}
    mesh = SectionMesh(nodes, quads, region, band, seg, sets, faces, fcells, tuple(hosts))
    j = mesh.corner_jacobians().min(axis=1)
    if j.min() <= 0:
        k = int(np.argmin(j))
        raise InputError(f"section mesh folds at t = {t_mid[k // (nr - 1)]:.3f} (segment "
                         f"{SEGMENTS[seg[k]]}): the thickness lines cross; check the profile")
    mesh = _with_rim_and_tread(mesh, section, spec)
    return mesh if half else _mirror(mesh)


def _with_rim_and_tread(mesh: SectionMesh, section: TireSection, spec: MeshSpec) -> SectionMesh:
    """Add ``tread_surface`` (nodes and faces) and ``bead_tie`` to a half-section mesh."""
    z = mesh.nodes_m[:, 1]
    r = mesh.nodes_m[:, 0]
    half_tread = section.estimates.tread_width_m / 2 * (1 + 1e-9)
    outer = mesh.node_sets["outer_surface"]
    tread = outer[np.abs(z[outer]) <= half_tread]
    f = mesh.face_sets["outer_surface"]
    on_tread = np.all(np.isin(f, tread), axis=1)
    r_base = r[mesh.node_sets["bead_base"]].min()
    tie = np.union1d(mesh.node_sets["bead_base"], outer[r[outer] <= r_base + spec.rim_flange_height_m])
    sets = dict(mesh.node_sets, tread_surface=tread, bead_tie=tie)
    faces = dict(mesh.face_sets, tread_surface=f[on_tread])
    fcells = dict(mesh.face_cells, tread_surface=mesh.face_cells["outer_surface"][on_tread])
    return dataclasses.replace(mesh, node_sets=sets, face_sets=faces, face_cells=fcells)


def _mirror(mesh: SectionMesh) -> SectionMesh:
    """Full section: the half plus its mirror image z -> -z, merged on the centre plane."""
    n = mesh.n_nodes
    shared = mesh.node_sets["centre_plane"]
    new = np.setdiff1d(np.arange(n), shared)
    image = np.empty(n, dtype=int)
    image[shared] = shared
    image[new] = n + np.arange(len(new))
    nodes = np.vstack([mesh.nodes_m, mesh.nodes_m[new] * [1.0, -1.0]])
    m = mesh.n_cells
    cells = np.vstack([mesh.cells, image[mesh.cells][:, ::-1]])       # reflection: reverse order
    both = lambda a: np.concatenate([a, a])                         # noqa: E731
    sets = {k: (v if k == "centre_plane" else np.union1d(v, image[v])) for k, v in mesh.node_sets.items()}
    faces = {k: np.vstack([v, image[v][:, ::-1]]) for k, v in mesh.face_sets.items()}
    fcells = {k: np.concatenate([v, v + m]) for k, v in mesh.face_cells.items()}
    # a ply is carried across the crown by the half-turn about the radial line: (d_r, -d_z, -d_theta)
    hosts = tuple(dataclasses.replace(h, cells=np.concatenate([h.cells, h.cells + m]),
                                      directions=np.vstack([h.directions, h.directions * [1.0, -1.0, -1.0]]))
                  for h in mesh.rebar)
    return SectionMesh(nodes, cells, both(mesh.cell_region), both(mesh.cell_band), both(mesh.cell_segment),
                       sets, faces, fcells, hosts)


# ------------------------------------------------------------------------------- revolved

def ring_angles(spec: MeshSpec) -> np.ndarray:
    """Node angles of a full ring (n distinct, the element after the last closes the ring):
    fine elements over the contact sector, geometric growth (ratio ``growth``) to coarse ones."""
    h, df, dc, q = (spec.contact_half_angle_rad, spec.contact_element_angle_rad,
                    spec.coarse_element_angle_rad, spec.growth)
    n_fine = max(int(np.ceil(2 * h / df)), 1)
    fine = np.linspace(-h, h, n_fine + 1)
    rest = 2 * np.pi - 2 * h
    grow = []
    step = 2 * h / n_fine
    while step * q < dc and 2 * (sum(grow) + step * q) < rest - dc:
        step *= q
        grow.append(step)
    middle = rest - 2 * sum(grow)
    n_mid = max(int(np.ceil(middle / dc)), 1)
    steps = grow + [middle / n_mid] * n_mid + grow[::-1]
    tail = h + np.cumsum(steps)[:-1]
    return np.concatenate([fine, tail])


@dataclasses.dataclass(frozen=True, eq=False)
class RevolvedMesh(_Cells):
    """Hexahedral mesh revolved from a :class:`SectionMesh` (see the module docstring)."""

    section: SectionMesh
    theta_rad: np.ndarray            # node angles of the positions
    closed: bool                     # full ring (the last element joins the first position)
    nodes_m: np.ndarray              # (n, 3) X forward, Y axle, Z down
    cells: np.ndarray                # (m, 8)
    cell_region: np.ndarray
    cell_section: np.ndarray         # section cell of each hex
    cell_position: np.ndarray        # angular element index of each hex
    node_ring: np.ndarray            # section node of each node
    node_position: np.ndarray        # angular position of each node
    upstream_node: np.ndarray        # forward rolling; -1 where none
    node_sets: dict[str, np.ndarray]
    face_sets: dict[str, np.ndarray]     # (k, 4) outward quadrilaterals
    face_cells: dict[str, np.ndarray]
    rebar: tuple[RebarHosts, ...]
    region_names: tuple[str, ...] = REGIONS

    def node(self, section_node, position) -> np.ndarray:
        return np.asarray(position) * self.section.n_nodes + np.asarray(section_node)

    def upstream(self, flow_sign: int = -1) -> np.ndarray:
        """Upstream neighbour of each node when material moves in the ``flow_sign`` theta sense."""
        n_pos = len(self.theta_rad)
        p = self.node_position - flow_sign
        if self.closed:
            p = p % n_pos
        ok = (p >= 0) & (p < n_pos)
        return np.where(ok, self.node(self.node_ring, np.clip(p, 0, n_pos - 1)), -1)

    def corner_jacobians(self) -> np.ndarray:
        """det J of the trilinear map at the 8 corners of each hexahedron: (m, 8)."""
        x = self.nodes_m[self.cells]
        # corner c: edges to its three neighbours along xi, eta, zeta (VTK order)
        nb = np.array([[1, 3, 4], [2, 0, 5], [3, 1, 6], [0, 2, 7], [7, 5, 0], [4, 6, 1], [5, 7, 2], [6, 4, 3]])
        e = x[:, nb, :] - x[:, :, None, :]
        return np.einsum("mci,mci->mc", e[:, :, 0], np.cross(e[:, :, 1], e[:, :, 2]))

    def volumes_m3(self) -> np.ndarray:
        """Hexahedron volumes (2 x 2 x 2 Gauss on the trilinear map)."""
        g = np.array([-1.0, 1.0]) / np.sqrt(3.0)
        sgn = np.array([[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
                        [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]], dtype=float)
        x = self.nodes_m[self.cells]
        vol = np.zeros(self.n_cells)
        for a in g:
            for b in g:
                for c in g:
                    p = np.array([a, b, c])
                    dn = np.empty((8, 3))
                    for k in range(3):
                        o = [i for i in range(3) if i != k]
                        dn[:, k] = sgn[:, k] * (1 + sgn[:, o[0]] * p[o[0]]) * (1 + sgn[:, o[1]] * p[o[1]]) / 8
                    vol += np.linalg.det(np.einsum("mni,nk->mik", x, dn))
        return vol

    def write_vtu(self, path: str | Path) -> Path:
        cd, pd = self._vtu_data()
        pd["ring"] = self.node_ring.astype(np.int32)
        pd["upstream"] = self.upstream_node.astype(np.int32)
        return write_mesh_vtu(meshio.Mesh(self.nodes_m, [("hexahedron", self.cells)], cell_data=cd,
                                          point_data=pd), path)


def revolve(section: SectionMesh, theta_rad: np.ndarray, closed: bool) -> RevolvedMesh:
    """Sweep ``section`` through the node angles ``theta_rad`` (a closed ring or an open sector)."""
    theta = np.asarray(theta_rad, dtype=float)
    n_pos, ns = len(theta), section.n_nodes
    r, z = section.nodes_m[:, 0], section.nodes_m[:, 1]
    nodes = np.column_stack([np.outer(np.sin(theta), r).ravel(), np.tile(z, n_pos),
                             np.outer(np.cos(theta), r).ravel()])
    n_el = n_pos if closed else n_pos - 1
    pos = np.arange(n_el)
    nxt = (pos + 1) % n_pos
    q = section.cells
    bottom = pos[:, None, None] * ns + q[None]
    top = nxt[:, None, None] * ns + q[None]
    cells = np.concatenate([bottom, top], axis=2).reshape(-1, 8)
    m2 = section.n_cells
    cell_section = np.tile(np.arange(m2), n_el)
    cell_position = np.repeat(pos, m2)
    node_ring = np.tile(np.arange(ns), n_pos)
    node_position = np.repeat(np.arange(n_pos), ns)
    every = np.arange(n_pos)[:, None] * ns
    sets = {k: (every + v[None]).ravel() for k, v in section.node_sets.items()}
    if not closed:
        sets["wedge_face_0"] = np.arange(ns)
        sets["wedge_face_1"] = (n_pos - 1) * ns + np.arange(ns)
    faces, fcells = {}, {}
    for k, e in section.face_sets.items():
        a, b = e[:, 0], e[:, 1]
        quad = np.stack([pos[:, None] * ns + a, pos[:, None] * ns + b, nxt[:, None] * ns + b,
                         nxt[:, None] * ns + a], axis=-1).reshape(-1, 4)
        faces[k] = quad
        fcells[k] = (pos[:, None] * m2 + section.face_cells[k][None]).ravel()
    mid = theta[pos] + 0.5 * (np.diff(np.concatenate([theta, [theta[0] + 2 * np.pi]]))[pos])
    hosts = []
    for h in section.rebar:
        ang = np.repeat(mid, len(h.cells))
        d = np.tile(h.directions, (n_el, 1))
        # (d_r, d_z, d_theta) -> X, Y, Z with e_r = (sin, 0, cos), e_theta = (cos, 0, -sin)
        xyz = np.column_stack([d[:, 0] * np.sin(ang) + d[:, 2] * np.cos(ang), d[:, 1],
                               d[:, 0] * np.cos(ang) - d[:, 2] * np.sin(ang)])
        hosts.append(dataclasses.replace(h, cells=(pos[:, None] * m2 + h.cells[None]).ravel(),
                                         directions=xyz))
    mesh = RevolvedMesh(section, theta, closed, nodes, cells, section.cell_region[cell_section],
                        cell_section, cell_position, node_ring, node_position,
                        np.full(len(nodes), -1), sets, faces, fcells, tuple(hosts))
    if np.median(mesh.corner_jacobians()) < 0:            # orientation of the sweep
        cells = np.concatenate([cells[:, 4:], cells[:, :4]], axis=1)
        mesh = dataclasses.replace(mesh, cells=cells)
    faces = {k: _outward(mesh, v, mesh.face_cells[k]) for k, v in faces.items()}
    return dataclasses.replace(mesh, face_sets=faces, upstream_node=mesh.upstream(-1))


def _outward(mesh: RevolvedMesh, quads: np.ndarray, cells: np.ndarray) -> np.ndarray:
    x = mesh.nodes_m[quads]
    normal = np.cross(x[:, 2] - x[:, 0], x[:, 3] - x[:, 1])
    out = x.mean(axis=1) - mesh.nodes_m[mesh.cells[cells]].mean(axis=1)
    flip = np.einsum("ki,ki->k", normal, out) < 0
    quads = quads.copy()
    quads[flip] = quads[flip][:, ::-1]
    return quads


def tire_mesh_3d(section: SectionMesh, spec: MeshSpec) -> RevolvedMesh:
    """The full 3D tire: a closed ring refined round the contact sector."""
    return revolve(section, ring_angles(spec), closed=True)


def wedge_mesh(section: SectionMesh, spec: MeshSpec) -> RevolvedMesh:
    """The axisymmetric wedge: one element over ``wedge_angle`` centred on theta = 0."""
    w = spec.wedge_angle_rad
    return revolve(section, np.array([-w / 2, w / 2]), closed=False)


def quality(mesh) -> dict:
    """Mesh size and the smallest corner Jacobian (relative to the cell's mean)."""
    j = mesh.corner_jacobians()
    rel = j.min(axis=1) / np.abs(j).mean(axis=1)
    return {"nodes": int(mesh.n_nodes), "cells": int(mesh.n_cells),
            "min_corner_jacobian": float(j.min()), "min_relative_jacobian": float(rel.min()),
            "positive": bool(j.min() > 0)}
