"""Virtual tests of the FE tire: inflation against PHB theory, static load-deflection (section 5).

*Model* (:func:`build_tire`): the section, wedge or 3D mesh of ``workbench.tire.mesh`` with
one rebar ply per element row (the carcass and turn-up bands get two rows, the inner row hosts
the ply at offset 0.25, the outer the one at 0.75, each with half the band's thickness: the FE
body takes one ply per host region); beads tied to the rigid rim (the ``bead_tie`` nodes, bead
base and flange contact of the 7 in rim the mounted profile is drawn on, held fixed); inflation
as follower pressure on the inner surface (``workbench.fe.pressure``); the wedge made
axisymmetric by eliminating its hoop DOFs (``workbench.fe.axisym``).

*Inflate* (:func:`inflate`, section 5.1): the pressure in load steps; the deformed carcass
mid-surface (r from the axle, z from the centre plane; the mid-line of the carcass band) is
compared with the PHB contour (eq. 5.2) through its crown radius r_c and its radius of maximum
width r_w (fitted by a parabola round the widest node), beta_c from tire.toml. The difference at
a mid-surface node is its distance to the PHB curve over the contour's half width z_w; the
largest over the tread and sidewall (segments tread, sidewall_top, sidewall_middle; PHB does not
hold at the bead, section 5.1) is ``phb_max_rel_diff`` (the study: 1.4 %).

*Deflect* (:func:`deflect`, section 5.2.2, table 5.2): 3D model; step 1 inflate; step 2 the rigid
plane (frictionless penalty contact on ``tread_surface``, ``workbench.fe.contact``) brought from
first touch into contact by displacement control; step 3 the load set to a preload of 3 lbf by
load control (the plane position an unknown); steps 4-5 loaded to 50 lbf and on to the maximum
load in 50 lbf steps, the study's output loads (``mode="load"``: the load is prescribed, the
plane position an unknown), or the plane advanced by displacement control (``mode="displacement"``:
the plane position prescribed, the load the reaction), each advance chosen by
:func:`land_on_load` so that the step ends within LANDING_TOLERANCE_N (0.25 lbf) of the same
output load. Both modes so trace one equilibrium curve through the same load points (frictionless,
hyperelastic, static: the path does not matter), and any spring-rate regression sees the same
points in both; the like-for-like comparison is :func:`deflect_spring_rate` of both loading paths
over one explicit load range. The wheel centre (rim) is fixed, so the deflection is the plane's
advance from first touch. Spring rate (:func:`deflect_spring_rate`): the regression over the
linear region of ``workbench.validation.spring_rate`` (figure 5.5); where its automatic test finds
no straight upper range, the regression over table 5.2's load-control range, 50 lbf to the
maximum (:func:`regression_range_N`, ``regression = "fixed"``). Also the contact pressure map
and footprint (figure 5.10; centre pressure: mean over contact nodes within a quarter of the
footprint's half length and half width of its centre) and the sidewall maximum-principal Green
strain (figure 5.8). Pressures run in parallel processes.

*Why the FE curve stiffens over 50-250 lbf* (measured 2026-12-13, 10 psi, load control; slopes
of the 50-100 / 100-150 / 150-200 / 200-250 lbf intervals in N/mm, deflection at 250 lbf):

| run | DOFs | slopes | d(250 lbf) |
|---|---|---|---|
| SWEEP_MESH (5 deg ring, 10 tread columns) | 40.6 k | 63.7, 77.3, 88.8, 98.6 | 16.54 mm |
| same, 25 lbf load steps | 40.6 k | the same deflections to 0.1 um | 16.54 mm |
| ring 2.5 deg over the contact sector | 63.2 k | 63.9, 76.2, 87.5, 95.7 | 16.77 mm |
| 20 tread columns | 57.3 k | 63.7, 77.3, 88.2, 99.5 | 16.56 mm |
| penalty 1e10 Pa/m (5x) | 40.6 k | 63.7, 77.5, 88.6, 98.8 | 16.50 mm |
| SWEEP_MESH on to 400 lbf | 40.6 k | 250-300 / -350 / -400: 97.2, 108.2, 101.3 | |
| flatter crown (shoulder 16 mm, not 7.5) | 40.6 k | 94.3, 111.8, 135.5, 146.2 | 11.40 mm |
| the same on to 400 lbf | 40.6 k | 250-300 / -350 / -400: 140.7, 154.3, 142.5 | |

Neither the footprint discretisation (ring or tread columns), the contact penalty and smoothing
(its 35-80 um penetration shifts the curve, not its slope) nor the load steps change the slopes
by more than 3 %: the stiffening is the model's, not a discretisation or contact artefact. The load
is carried by the air through the footprint (centre pressure 0.9 x the inflation pressure; the
inflation pressure x the footprint's nodal area is 1.02-1.04 x the load at 250 lbf), so the
curve's shape is the footprint's growth. The generated profile's tread is rounded (the inflated
tread surface drops 11.5 mm from the centre to the tread edge at 69 mm: a transverse radius of
about 207 mm, near the 230 mm rolling radius), so the footprint widens with the load (half width
38, 45, 52, 59, 67 mm at 50 ... 250 lbf, column by column) while it lengthens; the curve stiffens
as long as it widens and is straight (102 N/mm over 250-400 lbf) from 250 lbf on, where the
footprint spans the tread (half width 66-68 mm, the last tread node at 68.8 mm). With a flatter
crown (a thicker shoulder: the unloaded tread surface drops 4.4 mm at 68 mm instead of 11 mm; a
test of the mechanism, not a model: 4.1 kg) the footprint spans its tread (half width 73.5 mm)
from 200 lbf, and the curve is straight from there (the automatic test finds its linear region,
144 N/mm, R^2 0.9997, over 150-400 lbf). The transition region of figure 5.5 so lasts as long as
the footprint widens over the rounded crown: here over the study's whole 50-250 lbf range, so
the automatic linear-region test finds no straight range (``regression = "fixed"``; to 400 lbf it
still finds none in the six-point ranges). A slick's nearly flat tread would reach its full width
at a small load and end its transition early. Not a bug: the crown shape is the generated
profile's estimate (the study gives the section only as a figure); a measured cross-section
(``[profile]`` csv or photo in tire.toml) is the input to change, not the code.

A case that does not converge raises :class:`~workbench.errors.SolverError` naming the step,
the load and the residual; result files are written only after every case converged.
"""

from __future__ import annotations

import dataclasses
import os
import sys
import time
from pathlib import Path

import numpy as np

from ..errors import InputError, NotBuiltError, SolverError
from ..records import Provenance, Record

LBF_N = 4.4482216152605
PSI_PA = 6894.757293168
PRELOAD_N = 3.0 * LBF_N                   # table 5.2, step 3
FIRST_LOAD_N = 50.0 * LBF_N               # table 5.2, step 4
LOAD_STEP_N = 50.0 * LBF_N                # output interval to the maximum load (the study's:
                                          # 50, 100, 150, 200, 250 lbf, section 5.2.2)
CONTACT_PENALTY_PA_PER_M = 2.0e9          # 35 um penetration at 10 psi
CONTACT_SMOOTHING_M = 1.0e-4            # quadratic onset up to 14.5 psi: fewer Newton flips
INITIAL_CONTACT_M = 0.5e-3                # step 2: plane advance past first touch
LANDING_TOLERANCE_N = 0.005 * LOAD_STEP_N  # displacement control ends its steps within 1.1 N
                                          # (0.25 lbf) of the output loads
LANDING_AIM = 0.75                        # first try per step: this fraction of the load gap
LANDING_MAX_SOLVES = 8                    # solves per output load before giving up
# the ring of the spring-rate sweep: 5 deg elements over +/-25 deg round the contact centre
# (the footprint at 250 lbf, 10 psi reaches about +/-20 deg), 30 deg elsewhere (27 positions)
SWEEP_MESH = {"contact_half_angle_rad": np.radians(25.0), "contact_element_angle_rad": np.radians(5.0),
              "coarse_element_angle_rad": np.radians(30.0)}
PHB_SEGMENTS = ("tread", "sidewall_top", "sidewall_middle")
SIDEWALL_REGIONS = ("sidewall_top", "sidewall_middle", "sidewall_root")


# ----------------------------------------------------------------------------------- model

@dataclasses.dataclass(frozen=True, eq=False)
class TireFE:
    """The FE tire of one model folder: section, mesh spec, revolved mesh and FE model."""

    model_dir: str
    kind: str
    section: object              # TireSection
    spec: object                 # MeshSpec
    mesh: object                 # RevolvedMesh
    model: object                # FEModel

    @property
    def rim_nodes(self) -> np.ndarray:
        return self.mesh.node_sets["bead_tie"]


def _ply_spec(spec, overrides: dict | None):
    """The mesh spec with two rows in the ply bands (one ply per row) and any overrides."""
    rows = dict(spec.rows, carcass=max(2, spec.rows["carcass"]), turnup=max(2, spec.rows["turnup"]))
    return dataclasses.replace(spec, rows=rows, **(overrides or {}))


def _fe_mesh(mesh, section, spec):
    """HexMesh with regions ``<region>/<ply>`` for the host row of each ply; materials; plies."""
    from ..fe.mesh import HexMesh
    from ..fe.model import RebarPly
    from ..materials.card import read_card
    from .section import BANDS, REGIONS

    sm = mesh.section
    n_rows = len(sm.node_sets["centre_plane"]) - 1
    first_row = np.cumsum([0] + [spec.rows[b] for b in BANDS])
    half = sm.n_cells // 2
    row_in_band = (np.arange(sm.n_cells) % half) % n_rows - first_row[sm.cell_band]
    labels = np.array([REGIONS[r] for r in mesh.cell_region], dtype=object)
    plies = []
    for layer, hosts in zip(section.rebar, mesh.rebar):
        n = spec.rows[layer.band]
        row = min(int(layer.offset * n), n - 1)
        sel = row_in_band[mesh.cell_section[hosts.cells]] == row
        cells, dirs = hosts.cells[sel], hosts.directions[sel]
        if (labels[cells] != np.array([REGIONS[r] for r in mesh.cell_region[cells]])).any():
            raise NotBuiltError(f"two plies in one element row of band '{layer.band}'")
        for r in np.unique(mesh.cell_region[cells]):
            mine = mesh.cell_region[cells] == r
            labels[cells[mine]] = f"{REGIONS[r]}/{layer.name}"
            plies.append((f"{REGIONS[r]}/{layer.name}", layer, dirs[mine]))
    names, region = np.unique(labels.astype(str), return_inverse=True)
    names = tuple(str(n) for n in names)
    fe_mesh = HexMesh(mesh.nodes_m, mesh.cells, region, names, dict(mesh.node_sets))
    materials = {n: section.card(n.split("/")[0]) for n in names}
    rebar = tuple(RebarPly(label, read_card(layer.card_path), layer.thickness_m / spec.rows[layer.band], d)
                  for label, layer, d in plies)
    return fe_mesh, materials, rebar


def tire_mesh(model_dir: str | Path, kind: str = "wedge", mesh_overrides: dict | None = None):
    """(section, mesh spec, RevolvedMesh) of :func:`build_tire`, without the FE model."""
    from .mesh import read_mesh_spec, revolve, ring_angles, section_mesh, wedge_mesh
    from .section import load_section

    if kind not in ("wedge", "3d"):
        raise InputError(f"kind must be 'wedge' or '3d', got '{kind}'")
    section = load_section(model_dir)
    spec = _ply_spec(read_mesh_spec(model_dir), mesh_overrides)
    smesh = section_mesh(section, spec)
    mesh = wedge_mesh(smesh, spec) if kind == "wedge" else revolve(smesh, ring_angles(spec), closed=True)
    return section, spec, mesh


def build_tire(model_dir: str | Path, kind: str = "wedge", mesh_overrides: dict | None = None) -> TireFE:
    """The FE tire of ``model_dir``: ``kind`` "wedge" (axisymmetric) or "3d" (revolved ring);
    ``mesh_overrides`` replace [mesh] angles (e.g. a coarser ring for sweeps)."""
    from ..fe.model import Body, FEModel

    section, spec, mesh = tire_mesh(model_dir, kind, mesh_overrides)
    fe_mesh, materials, plies = _fe_mesh(mesh, section, spec)
    model = FEModel(Body(fe_mesh, materials, plies))
    return TireFE(str(model_dir), kind, section, spec, mesh, model)


def _rim_bcs(fe: TireFE):
    from ..fe.solver import Dirichlet

    return [Dirichlet(fe.rim_nodes, c) for c in range(3)]


def _ties(fe: TireFE):
    from ..fe.axisym import wedge_ties

    if fe.kind != "wedge":
        return ()
    fixed = (3 * fe.rim_nodes[:, None] + np.arange(3)).ravel()
    return wedge_ties(fe.mesh.nodes_m, fe.mesh.node_sets["wedge_face_0"],
                      fe.mesh.node_sets["wedge_face_1"], fixed)


def _pressure_load(fe: TireFE, n_dofs: int):
    from ..fe.pressure import FollowerPressure

    return FollowerPressure(fe.mesh.nodes_m, fe.mesh.face_sets["inner_surface"], n_dofs)


def _inflated_path(fe: TireFE, pressure_Pa: float, steps: int, options=None):
    """Newton path of step 1 (inflation in ``steps`` equal load steps), converged."""
    from ..fe.solver import LoadPath, NewtonOptions

    if pressure_Pa <= 0:
        raise InputError(f"inflation pressure must be positive, got {pressure_Pa} Pa")
    path = LoadPath(fe.model, _rim_bcs(fe), extra=_pressure_load(fe, fe.model.n_dofs).extra(pressure_Pa),
                    n_u=fe.model.n_u, ties=_ties(fe), volume_m3=float(fe.mesh.volumes_m3().sum()),
                    options=options or NewtonOptions())
    for lam in np.linspace(1 / steps, 1, steps):
        _advance(path, lam, "inflate", lambda lam: f"pressure {lam * pressure_Pa:.5g} Pa")
    return path


def _advance(path, lam, step_name, describe):
    try:
        path.advance(lam)
    except SolverError as exc:
        raise SolverError(f"{step_name}: no convergence at {describe(lam)}: {exc}") from None


# -------------------------------------------------------------------------------- inflation

@dataclasses.dataclass(frozen=True)
class InflationResult(Record):
    """Inflated carcass mid-surface (half section, crown to bead) and its PHB comparison."""

    pressure_Pa: float
    mesh_kind: str                   # "wedge" | "3d"
    r_m: np.ndarray
    z_m: np.ndarray
    r0_m: np.ndarray                 # the mid-surface before inflation
    z0_m: np.ndarray
    compared: np.ndarray             # bool: the node is on the tread or sidewall (PHB region)
    phb_r_m: np.ndarray
    phb_z_m: np.ndarray
    r_c_m: float
    r_w_m: float
    phb_max_rel_diff: float
    n_dofs: int
    newton_iterations: int
    time_s: float
    files: tuple[str, ...] = ()
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def summary(self) -> dict:
        """The JSON of ``workbench tire inflate``."""
        return {"pressure_Pa": float(self.pressure_Pa),
                "midsurface": {"r_m": [float(v) for v in self.r_m], "z_m": [float(v) for v in self.z_m]},
                "phb_max_rel_diff": float(self.phb_max_rel_diff)}


def _section_grid(section_mesh):
    """(n_columns, n_row_nodes) node indices of the half section (centre plane -> bead)."""
    nr = len(section_mesh.node_sets["centre_plane"])
    nt = (section_mesh.n_nodes + nr) // (2 * nr)
    grid = np.arange(nt * nr).reshape(nt, nr)
    if np.abs(section_mesh.nodes_m[grid[0], 1]).max() > 1e-12:
        raise RuntimeError("section mesh layout: the first column is not the centre plane")
    return grid


def midsurface(fe: TireFE, x: np.ndarray, position: int = 0):
    """Carcass mid-surface (r, z) of the half section at ring ``position``, and the PHB mask."""
    from .section import SEGMENTS

    sm = fe.mesh.section
    grid = _section_grid(sm)
    rows = fe.spec.rows["carcass"]
    u = np.asarray(x[: fe.model.n_u]).reshape(-1, 3)
    nodes = fe.mesh.node(grid[:, [0, rows]], position)
    X = (fe.mesh.nodes_m + u)[nodes].mean(axis=1)
    r, z = np.hypot(X[:, 0], X[:, 2]), X[:, 1]
    n_rows = grid.shape[1] - 1
    seg = sm.cell_segment[np.arange(grid.shape[0] - 1) * n_rows]
    allowed = np.isin(seg, [SEGMENTS.index(s) for s in PHB_SEGMENTS])
    compared = np.concatenate([[True], allowed])            # node k ends cell k - 1
    last = np.flatnonzero(~compared)
    if last.size:
        compared[last[0]:] = False
    return r, z, compared


def phb_difference(r_m, z_m, compared, beta_c_rad: float):
    """Largest distance of the compared mid-surface nodes to the PHB contour through their
    crown radius and radius of maximum width, over the contour's half width; and the contour."""
    from .profile import phb_contour

    r, z = np.asarray(r_m)[compared], np.asarray(z_m)[compared]
    i = int(np.argmax(z))
    lo, hi = max(i - 2, 0), min(i + 3, len(r))
    if hi - lo < 3 or i in (0, len(r) - 1):
        raise InputError("mid-surface has no interior point of maximum width to fix r_w")
    a, b, _ = np.polyfit(r[lo:hi], z[lo:hi], 2)
    r_w = -b / (2 * a)
    r_c = float(r[0])
    r_end = min(float(r.min()) - 2e-3, r_w * 0.999)
    c = phb_contour(r_c, r_w, beta_c_rad, r_end, n_points=4000)
    P = np.column_stack([c.r_m, c.z_m])
    A, B = P[:-1], P[1:]
    Q = np.column_stack([r, z])[:, None, :]
    t = np.clip(np.einsum("ksi,si->ks", Q - A, B - A) / np.einsum("si,si->s", B - A, B - A), 0, 1)
    dist = np.linalg.norm(Q - (A + t[..., None] * (B - A)), axis=2).min(axis=1)
    return float(dist.max() / c.max_half_width_m), r_c, float(r_w), c


def inflate(model_dir: str | Path, pressure_Pa: float, kind: str = "wedge", steps: int = 4,
            out_dir: str | Path | None = None, mesh_overrides: dict | None = None,
            options=None) -> InflationResult:
    """Inflate the wedge (or the 3D tire) and compare the carcass mid-surface with PHB;
    ``options``: the Newton driver's NewtonOptions."""
    t0 = time.perf_counter()
    fe = build_tire(model_dir, kind, mesh_overrides)
    path = _inflated_path(fe, pressure_Pa, steps, options)
    position = 0 if kind == "wedge" else int(np.argmin(np.abs(fe.mesh.theta_rad - np.pi)))
    r, z, compared = midsurface(fe, path.x, position)
    r0, z0, _ = midsurface(fe, np.zeros(fe.model.n_dofs), position)
    diff, r_c, r_w, contour = phb_difference(r, z, compared, fe.section.estimates.beta_c_rad)
    result = InflationResult(
        pressure_Pa=float(pressure_Pa), mesh_kind=kind, r_m=r, z_m=z, r0_m=r0, z0_m=z0, compared=compared,
        phb_r_m=contour.r_m, phb_z_m=contour.z_m, r_c_m=r_c, r_w_m=r_w, phb_max_rel_diff=diff,
        n_dofs=fe.model.n_dofs, newton_iterations=path.solve_log().n_iterations,
        time_s=time.perf_counter() - t0,
        provenance=fe.section.provenance.merged(Provenance(parameters={
            "pressure_Pa": float(pressure_Pa), "kind": kind, "steps": steps,
            "mesh_overrides": {k: float(v) for k, v in (mesh_overrides or {}).items()}})))
    if out_dir is not None:
        out = Path(out_dir)
        stem = f"inflate_{kind}_{pressure_Pa / PSI_PA:.3g}psi"
        files = (str(fe.model.write_vtu(path.x, out / f"{stem}.vtu")),
                 str(plot_inflation(result, out / f"{stem}.png")))
        result = dataclasses.replace(result, files=files)
    return result


def plot_inflation(result: InflationResult, path: str | Path) -> Path:
    """Figure 5.2(b): the inflated mid-surface against the PHB contour."""
    fig, plt = _figure()
    ax = fig.add_subplot(111)
    ax.plot(result.z0_m * 1e3, result.r0_m * 1e3, ":", color="grey", label="mid-surface, uninflated")
    ax.plot(result.z_m * 1e3, result.r_m * 1e3, "o-", ms=3, label=f"FE {result.mesh_kind}, inflated")
    ax.plot(result.phb_z_m * 1e3, result.phb_r_m * 1e3, "--", label="PHB (eq. 5.2)")
    ax.set_xlabel("z from the centre plane (mm)")
    ax.set_ylabel("r from the axle (mm)")
    ax.set_aspect("equal")
    ax.set_title(f"{result.pressure_Pa / PSI_PA:.3g} psi: max difference on tread and sidewall "
                 f"{result.phb_max_rel_diff:.2%}")
    ax.legend(fontsize=8)
    return _save(fig, plt, path)


def _figure():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.figure(figsize=(6, 5)), plt


def _save(fig, plt, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp.png")
    fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)
    tmp.replace(path)
    return path


# ------------------------------------------------------------------------ load-deflection

@dataclasses.dataclass(frozen=True)
class LoadDeflectionCase(Record):
    """One inflation pressure: the loading path, its spring rate and the contact / strain state
    at the maximum load."""

    pressure_Pa: float
    control: str                          # "load" | "displacement"
    load_N: np.ndarray
    deflection_m: np.ndarray
    spring_rate_N_per_m: float
    r2: float
    linear_range_N: tuple[float, float]
    regression: str                       # "auto" (linear region found) | "fixed" (50 lbf to max)
    centre_pressure_Pa: np.ndarray        # contact centre pressure at each load
    footprint_area_m2: np.ndarray         # at each load
    contact_x_m: np.ndarray               # contact candidates at the maximum load: position,
    contact_y_m: np.ndarray
    contact_pressure_Pa: np.ndarray       # pressure (figure 5.10)
    sidewall_max_principal_strain: float  # largest over the sidewall at the maximum load
    sidewall_strain_by_angle: np.ndarray  # (ring position, largest Green max-principal strain)
    ring_theta_rad: np.ndarray
    n_dofs: int
    iterations_per_step: tuple[int, ...]
    time_s: float

    def loading_test(self):
        """The loading path as a LoadDeflectionTest (for ``deflect_spring_rate``)."""
        return _loading_test(self.pressure_Pa, self.control, self.load_N, self.deflection_m)


@dataclasses.dataclass(frozen=True)
class LoadDeflectionResult(Record):
    """The virtual static load-deflection test at several pressures (section 5.2.2)."""

    cases: tuple[LoadDeflectionCase, ...]
    mass_kg: float
    files: tuple[str, ...] = ()
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def summary(self) -> dict:
        """The JSON of ``workbench tire deflect``."""
        return {"cases": [{"pressure_Pa": float(c.pressure_Pa),
                           "load_N": [float(v) for v in c.load_N],
                           "deflection_m": [float(v) for v in c.deflection_m],
                           "spring_rate_N_per_m": float(c.spring_rate_N_per_m),
                           "r2": float(c.r2)} for c in self.cases],
                "mass_kg": float(self.mass_kg)}


def _contact(fe: TireFE, x_inflated: np.ndarray):
    """Penalty contact of the tread surface with the road plane Z = Z_touch (SAE: Z down),
    Z_touch the lowest inflated tread node: d = 0 is first touch."""
    from ..fe.contact import PlaneContact, tributary_areas_m2

    nodes = fe.mesh.node_sets["tread_surface"]
    areas = tributary_areas_m2(fe.mesh.nodes_m, fe.mesh.face_sets["tread_surface"], fe.mesh.n_nodes)[nodes]
    z = fe.mesh.nodes_m[nodes, 2] + np.asarray(x_inflated[: fe.model.n_u]).reshape(-1, 3)[nodes, 2]
    return PlaneContact(fe.mesh.nodes_m, nodes, areas, np.array([0.0, 0.0, z.max()]),
                        np.array([0.0, 0.0, -1.0]), CONTACT_PENALTY_PA_PER_M, CONTACT_SMOOTHING_M)


class _Probe:
    """Reads the load, deflection and contact state of a PlaneSystem state vector."""

    def __init__(self, fe: TireFE, system):
        self.fe, self.system = fe, system

    def u(self, x):
        return self.system.body_state(x)[: self.fe.model.n_u].reshape(-1, 3)

    def load_deflection(self, x):
        d = float(x[self.system.plane_dof])
        return self.system.contact.force_N(self.u(x), d), d

    def contact_state(self, x):
        c = self.system.contact
        u, d = self.u(x), float(x[self.system.plane_dof])
        p = c.pressures_Pa(u, d)
        pos = c.nodes_m[c.nodes] + u[c.nodes]
        on = p > 0
        if not on.any():
            return p, pos, float("nan"), 0.0
        xc, yc = pos[on, 0], pos[on, 1]
        a, b = np.abs(xc).max(), np.abs(yc).max()
        centre = on & (np.abs(pos[:, 0]) <= a / 4) & (np.abs(pos[:, 1]) <= b / 4)
        return p, pos, float(p[centre].mean()) if centre.any() else float("nan"), float(c.areas_m2[on].sum())


def _sidewall_strain(fe: TireFE, x_body: np.ndarray):
    """Max-principal Green strain per cell; the largest over the sidewall per ring position."""
    E = fe.model.green_strain(x_body)
    e1 = np.linalg.eigvalsh(E)[:, -1]
    from .section import REGIONS

    side = np.isin(fe.mesh.cell_region, [REGIONS.index(r) for r in SIDEWALL_REGIONS])
    by_pos = np.full(int(fe.mesh.cell_position.max()) + 1, np.nan)
    np.fmax.at(by_pos, fe.mesh.cell_position[side], e1[side])
    return e1, by_pos


def _iterations_per_step(path) -> list[int]:
    """Newton iterations of the converged attempt of each load step of a LoadPath."""
    counts = {}
    for it in path.log:
        counts[it.step] = it.iteration
    return list(counts.values())


def _load_levels(max_load_N: float) -> np.ndarray:
    """Output loads after the preload: 50 lbf, then every 50 lbf, and the maximum (table 5.2)."""
    if max_load_N <= FIRST_LOAD_N:
        raise InputError(f"maximum load must exceed 50 lbf ({FIRST_LOAD_N:.1f} N), got {max_load_N:.1f} N")
    levels = np.arange(FIRST_LOAD_N, max_load_N - 1e-9, LOAD_STEP_N)
    return np.append(levels, max_load_N)


def regression_range_N(max_load_N: float) -> tuple[float, float]:
    """Table 5.2's load-control range, 50 lbf to the maximum, with 1 % margins (the output
    loads meet their targets to the Newton tolerance, or to LANDING_TOLERANCE_N)."""
    return 0.99 * FIRST_LOAD_N, 1.01 * max_load_N


def _loading_test(pressure_Pa: float, control: str, load_N, deflection_m):
    """The loading path as a LoadDeflectionTest (virtual, static) for the spring-rate regression."""
    from ..io.loaddeflection import LoadDeflectionTest

    return LoadDeflectionTest(session="virtual", pressure_Pa=float(pressure_Pa), control=control,
                              condition="static", speed_m_per_s=float("nan"),
                              deflection_m=np.asarray(deflection_m), load_N=np.asarray(load_N),
                              peak_index=len(load_N) - 1)


def deflect_spring_rate(test, max_load_N: float, load_range_N: tuple[float, float] | None = None):
    """SpringRate of a virtual loading path: over ``load_range_N`` if given (the like-for-like
    comparison of two paths); else the linear region of figure 5.5, and where the automatic
    test finds no straight upper range, :func:`regression_range_N` (``method = "fixed"``)."""
    from ..validation.spring_rate import spring_rate

    if load_range_N is not None:
        return spring_rate(test, load_range_N=load_range_N)
    try:
        return spring_rate(test)
    except InputError:
        return spring_rate(test, load_range_N=regression_range_N(max_load_N))


def _plane_stiffness_N_per_m(path, plane_dof: int) -> float:
    """dW/dd at the converged state of ``path`` from its last tangent K. Plane prescribed
    (displacement control): K_dd + K_df dx_f with K_ff dx_f = -K_fd (the reaction's change per
    unit advance). Plane free (load control, r_d = W_contact - W): 1 / dd with K dx = e_d (the
    advance per unit load)."""
    K = path.tangent_now().tocsr()
    if np.isin(plane_dof, path.fixed):
        dx = path.linear_response(K[:, [plane_dof]].toarray().ravel())
        return float(K[plane_dof, plane_dof] + (K[plane_dof] @ dx).item())
    unit = np.zeros(K.shape[0])
    unit[plane_dof] = -1.0
    return 1.0 / float(path.linear_response(unit)[plane_dof])


class _PlaneDriver:
    """The displacement-controlled plane of :func:`land_on_load`: a LoadPath whose load factor
    is the plane advance d (m); ``stiffness_N_per_m`` is used until the path has a tangent."""

    def __init__(self, path, probe, stiffness_N_per_m: float, step_name: str):
        self.path, self.probe, self.step_name = path, probe, step_name
        self._first_stiffness = stiffness_N_per_m

    @property
    def d_m(self) -> float:
        return float(self.path.load_factor)

    @property
    def load_N(self) -> float:
        return self.probe.load_deflection(self.path.x)[0]

    def stiffness_N_per_m(self) -> float:
        if self.path.tangent_now() is None:
            return self._first_stiffness
        return _plane_stiffness_N_per_m(self.path, self.probe.system.plane_dof)

    def advance(self, d_m: float) -> None:
        _advance(self.path, d_m, self.step_name, lambda lam: f"plane advance {lam * 1e3:.4g} mm")

    def save(self):
        return self.path.x.copy(), self.path.load_factor

    def restore(self, saved) -> None:
        self.path.x, self.path.load_factor = saved[0].copy(), saved[1]


def land_on_load(plane, target_N: float, tolerance_N: float = LANDING_TOLERANCE_N,
                 aim: float = LANDING_AIM, max_solves: int = LANDING_MAX_SOLVES) -> int:
    """Advance the displacement-controlled ``plane`` (d_m, load_N, stiffness_N_per_m(),
    advance(d), save(), restore()) from a converged state below ``target_N`` until its load is
    within ``tolerance_N`` of it; returns the number of solves.

    From the last converged state below the target (d_lo, W_lo), with its tangent stiffness k:
    d = d_lo + aim (W - W_lo) / k on the first solve (a stiffening curve overshoots a full
    tangent step by a share of the gap that grows with it), the full tangent step on the
    remaining, small gap (Newton on W(d)). A state past the target is not kept: the plane
    returns to (d_lo, W_lo) and advances by the secant to the overshoot (regula falsi; the
    restored state has no tangent of its own), or by the tangent step where that stays short of
    the overshoot. Every solve starts from a converged state and moves the plane forward."""
    lo = plane.save(), plane.d_m, plane.load_N
    over, restored = None, False
    for solve in range(1, max_solves + 1):
        _, d_lo, W_lo = lo
        gap = target_N - W_lo
        d = None
        if not restored:
            k = plane.stiffness_N_per_m()
            if k <= 0:
                raise SolverError(f"no positive plane stiffness at {W_lo:.1f} N ({k:.3g} N/m)")
            d = d_lo + (aim if solve == 1 else 1.0) * gap / k
        if over is not None and (d is None or d >= over[0]):
            d = d_lo + gap * (over[0] - d_lo) / (over[1] - W_lo)
        plane.advance(d)
        W = plane.load_N
        if abs(W - target_N) <= tolerance_N:
            return solve
        restored = W > target_N
        if restored:
            over = d, W
            plane.restore(lo[0])
        else:
            lo = plane.save(), d, W
    raise SolverError(f"displacement control: the load did not land within {tolerance_N:.2g} N of "
                      f"{target_N:.1f} N in {max_solves} solves (last {W:.2f} N)")


def deflect_case(model_dir: str | Path, pressure_Pa: float, max_load_N: float, mode: str = "load",
                 mesh_overrides: dict | None = None, inflation_steps: int = 3, fields: bool = False,
                 progress: bool = True):
    """One pressure of :func:`deflect` (module docstring); with ``fields`` also the arrays for
    the VTU (mesh, displacement, strain) as a second return value. Progress on stderr."""
    from tqdm import tqdm

    from ..fe.contact import PlaneSystem
    from ..fe.solver import Dirichlet, LoadPath

    if mode not in ("load", "displacement"):
        raise InputError(f"mode must be 'load' or 'displacement', got '{mode}'")
    t0 = time.perf_counter()
    psi = f"{pressure_Pa / PSI_PA:.3g} psi"
    bar = tqdm(desc=f"deflect {psi}", unit=" load", disable=not progress, file=sys.stderr)
    fe = build_tire(model_dir, "3d", mesh_overrides)
    inflated = _inflated_path(fe, pressure_Pa, inflation_steps)
    bar.set_postfix_str("inflated")
    iterations = _iterations_per_step(inflated)
    system = PlaneSystem(fe.model, _contact(fe, inflated.x))
    probe = _Probe(fe, system)
    pressure = _pressure_load(fe, system.n_dofs).extra(lambda lam: pressure_Pa)
    volume = float(fe.mesh.volumes_m3().sum())
    rim = _rim_bcs(fe)

    def new_path(bcs, extra):
        return LoadPath(system, bcs, extra=extra, n_u=system.n_u + 1, volume_m3=volume)


    # step 2: initial contact by displacement control
    contact = new_path(rim + [Dirichlet([system.plane_node], 0, INITIAL_CONTACT_M)], pressure)
    contact.x = system.state_of(inflated.x, 0.0)
    _advance(contact, 1.0, f"{psi}, step 2 (initial contact)",
             lambda lam: f"plane advance {lam * INITIAL_CONTACT_M * 1e3:.3g} mm")
    iterations += _iterations_per_step(contact)
    loads, defl = [0.0], [0.0]
    states = [probe.contact_state(contact.x)]
    x = contact.x

    def record(x):
        W, d = probe.load_deflection(x)
        loads.append(W)
        defl.append(d)
        states.append(probe.contact_state(x))
        bar.update()
        bar.set_postfix_str(f"{W:.0f} N, {d * 1e3:.2f} mm")

    # step 3: preload by load control
    W0 = probe.load_deflection(x)[0]
    pre = new_path(rim, system.load_extra(lambda lam: W0 + lam * (PRELOAD_N - W0), pressure))
    pre.x = x.copy()
    _advance(pre, 1.0, f"{psi}, step 3 (preload)", lambda lam: f"load {W0 + lam * (PRELOAD_N - W0):.4g} N")
    iterations += _iterations_per_step(pre)
    x = pre.x
    record(x)
    levels = _load_levels(max_load_N)
    if mode == "load":        # steps 4-5 by load control
        path = new_path(rim, system.load_extra(lambda lam: PRELOAD_N + lam * (max_load_N - PRELOAD_N), pressure))
        path.x = x.copy()
        for W in levels:
            lam = (W - PRELOAD_N) / (max_load_N - PRELOAD_N)
            _advance(path, lam, f"{psi}, steps 4-5 (load control)",
                     lambda lam: f"load {PRELOAD_N + lam * (max_load_N - PRELOAD_N):.4g} N")
            record(path.x)
        x = path.x
    else:                     # steps 4-5 by displacement control, each step ending at an output load
        # the Dirichlet value is lambda * 1 m: the load factor is the plane advance d (m)
        path = new_path(rim + [Dirichlet([system.plane_node], 0, 1.0)], pressure)
        path.x, path.load_factor = x.copy(), float(x[system.plane_dof])
        plane = _PlaneDriver(path, probe, _plane_stiffness_N_per_m(pre, system.plane_dof),
                             f"{psi}, steps 4-5 (displacement control)")
        for W in levels:
            land_on_load(plane, W)
            record(path.x)
        x = path.x
    iterations += _iterations_per_step(path)
    bar.close()
    loads, defl = np.asarray(loads), np.asarray(defl)
    rate = deflect_spring_rate(_loading_test(pressure_Pa, mode, loads, defl), max_load_N)
    p, pos, _, _ = states[-1]
    x_body = system.body_state(x)
    e1, by_pos = _sidewall_strain(fe, x_body)
    case = LoadDeflectionCase(
        pressure_Pa=float(pressure_Pa), control=mode, load_N=loads, deflection_m=defl,
        spring_rate_N_per_m=rate.rate_N_per_m, r2=rate.r2, linear_range_N=rate.load_range_N,
        regression=rate.method,
        centre_pressure_Pa=np.array([s[2] for s in states]),
        footprint_area_m2=np.array([s[3] for s in states]),
        contact_x_m=pos[:, 0], contact_y_m=pos[:, 1], contact_pressure_Pa=p,
        sidewall_max_principal_strain=float(np.nanmax(by_pos)), sidewall_strain_by_angle=by_pos,
        ring_theta_rad=fe.mesh.theta_rad, n_dofs=system.n_dofs,
        iterations_per_step=tuple(iterations), time_s=time.perf_counter() - t0)
    if not fields:
        return case
    c = system.contact
    u = probe.u(x)
    pressure_field, gap_field = np.zeros(fe.mesh.n_nodes), np.full(fe.mesh.n_nodes, np.nan)
    pressure_field[c.nodes] = p
    gap_field[c.nodes] = -c.penetration_m(u, float(x[system.plane_dof]))
    return case, {"point_data": {"displacement_m": u, "contact_pressure_Pa": pressure_field,
                                 "contact_opening_m": gap_field},
                  "cell_data": {"max_principal_green_strain": e1}}


def _worker_init():
    """One thread per worker process: the pressures already run in parallel."""
    for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS", "NUMBA_NUM_THREADS"):
        os.environ[var] = "1"
    if "numba" in sys.modules:          # imported before the fork: its pool is already sized
        sys.modules["numba"].set_num_threads(1)


def deflect(model_dir: str | Path, pressures_Pa, max_load_N: float, mode: str = "load",
            mesh_overrides: dict | None = None, workers: int = 2,
            out_dir: str | Path | None = None) -> LoadDeflectionResult:
    """Virtual load-deflection test at each pressure (in parallel processes); spring rates."""
    from concurrent.futures import ProcessPoolExecutor

    from .mass import tire_mass
    from .mesh import read_mesh_spec, section_mesh
    from .section import load_section

    pressures = [float(p) for p in np.atleast_1d(pressures_Pa)]
    if not pressures:
        raise InputError("no inflation pressure given")
    args = [(model_dir, p, max_load_N, mode, mesh_overrides, 3, out_dir is not None) for p in pressures]
    if workers > 1 and len(pressures) > 1:
        with ProcessPoolExecutor(max_workers=min(workers, len(pressures)), initializer=_worker_init) as ex:
            outcomes = list(ex.map(deflect_case, *zip(*args)))
    else:
        outcomes = [deflect_case(*a) for a in args]
    cases = tuple(o[0] if isinstance(o, tuple) else o for o in outcomes)
    section = load_section(model_dir)
    mass = tire_mass(section, section_mesh(section, read_mesh_spec(model_dir))).mass_kg
    result = LoadDeflectionResult(
        cases=cases, mass_kg=mass,
        provenance=section.provenance.merged(Provenance(parameters={
            "pressures_Pa": pressures, "max_load_N": float(max_load_N), "mode": mode,
            "penalty_Pa_per_m": CONTACT_PENALTY_PA_PER_M,
            "mesh_overrides": {k: float(v) for k, v in (mesh_overrides or {}).items()}})))
    if out_dir is None:
        return result
    from ..fe.mesh import HexMesh
    from .section import REGIONS

    out = Path(out_dir)
    _, _, mesh = tire_mesh(model_dir, "3d", mesh_overrides)
    hexes = HexMesh(mesh.nodes_m, mesh.cells, mesh.cell_region, REGIONS, {})
    files = []
    for case, (_, f) in zip(cases, outcomes):
        stem = f"deflect_{case.pressure_Pa / PSI_PA:.3g}psi"
        files.append(str(hexes.write_vtu(out / f"{stem}.vtu", point_data=f["point_data"],
                                         cell_data=f["cell_data"])))
        files.append(str(plot_contact(case, out / f"{stem}_contact.png")))
    files.append(str(plot_load_deflection(result, out / "load_deflection.png")))
    return dataclasses.replace(result, files=tuple(files))


def plot_load_deflection(result: LoadDeflectionResult, path: str | Path) -> Path:
    """Figure 5.7 (model side): load against deflection per pressure, with the spring rate."""
    fig, plt = _figure()
    ax = fig.add_subplot(111)
    for c in result.cases:
        ax.plot(c.deflection_m * 1e3, c.load_N, "o-", ms=3,
                label=f"{c.pressure_Pa / PSI_PA:.3g} psi: {c.spring_rate_N_per_m / 1e3:.1f} N/mm "
                      f"({c.spring_rate_N_per_m * 0.0254 / LBF_N:.0f} lbf/in), R^2 {c.r2:.4f}")
    ax.set_xlabel("deflection (mm)")
    ax.set_ylabel("load (N)")
    ax.legend(fontsize=7)
    return _save(fig, plt, path)


def plot_contact(case: LoadDeflectionCase, path: str | Path) -> Path:
    """Figure 5.10(a): contact pressure at the tread nodes at the maximum load."""
    fig, plt = _figure()
    ax = fig.add_subplot(111)
    on = case.contact_pressure_Pa > 0
    sc = ax.scatter(case.contact_x_m[on] * 1e3, case.contact_y_m[on] * 1e3,
                    c=case.contact_pressure_Pa[on] / PSI_PA, s=12, cmap="viridis")
    fig.colorbar(sc, ax=ax, label="contact pressure (psi)")
    ax.set_xlabel("X forward (mm)")
    ax.set_ylabel("Y along the axle (mm)")
    ax.set_aspect("equal")
    ax.set_title(f"{case.pressure_Pa / PSI_PA:.3g} psi, {case.load_N[-1] / LBF_N:.0f} lbf: centre "
                 f"{case.centre_pressure_Pa[-1] / PSI_PA:.2f} psi")
    return _save(fig, plt, path)
