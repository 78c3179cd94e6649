"""Inflation of the FE tire against netting (PHB) theory (section 5.1).

The pressure in load steps (step 1 of every virtual test: ``workbench.tire.model.inflated_path``);
the deformed carcass mid-surface (r from the axle, z from the centre plane; the mid-line of the
carcass band) is compared with the PHB contour (eq. 5.2) through its crown radius r_c and its
radius of maximum width r_w (fitted by a parabola round the widest node), beta_c from tire.toml.
The difference at a mid-surface node is its distance to the PHB curve over the contour's half
width z_w; the largest over the tread and sidewall (segments tread, sidewall_top,
sidewall_middle; PHB does not hold at the bead, section 5.1) is ``phb_max_rel_diff`` (the study:
1.4 %). A case that does not converge raises :class:`~workbench.errors.SolverError` naming the
load and the residual, and writes nothing.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..records import Provenance, Record, to_plain
from ..units import from_si
from .model import TireFE, TireModel, build_tire, inflated_path, loose_steps
from .phb import phb_contour
from .section import SEGMENTS

PHB_SEGMENTS = ("tread", "sidewall_top", "sidewall_middle")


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
    engine: str = "kernel"           # the FE engine that solved it (FEModel's)
    cards: dict = dataclasses.field(default_factory=dict)    # TireModel.card_summary()
    loose_steps: tuple[dict, ...] = ()   # steps accepted above the Newton tolerance (model.loose_steps)
    files: tuple[str, ...] = ()      # VTU (the figure: workbench.report.tire.plot_inflation)
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def summary(self) -> dict:
        """The JSON of ``workbench tire inflate``."""
        return {"pressure_Pa": float(self.pressure_Pa),
                "midsurface": {"r_m": [float(v) for v in self.r_m], "z_m": [float(v) for v in self.z_m]},
                "phb_max_rel_diff": float(self.phb_max_rel_diff), "engine": self.engine,
                "cards": self.cards, "loose_steps": list(self.loose_steps)}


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


def inflate(tire: TireModel, pressure_Pa: float, kind: str = "wedge", steps: int = 4,
            out_dir: str | Path | None = None, mesh_overrides: dict | None = None,
            options=None, engine: str = "kernel") -> InflationResult:
    """Inflate the wedge (or the 3D tire) of the record ``tire`` and compare the carcass
    mid-surface with PHB; ``options``: the Newton driver's NewtonOptions; ``engine``: the FE
    engine (FEModel's). With ``out_dir``, the deformed mesh as VTU."""
    t0 = time.perf_counter()
    fe = build_tire(tire, kind, mesh_overrides, engine=engine)
    path = inflated_path(fe, pressure_Pa, steps, options)
    position = 0 if kind == "wedge" else int(np.argmin(np.abs(fe.mesh.theta_rad - np.pi)))
    r, z, compared = midsurface(fe, path.x, position)
    r0, z0, _ = midsurface(fe, np.zeros(fe.model.n_dofs), position)
    diff, r_c, r_w, contour = phb_difference(r, z, compared, tire.estimates.beta_c_rad)
    result = InflationResult(
        pressure_Pa=float(pressure_Pa), mesh_kind=kind, r_m=r, z_m=z, r0_m=r0, z0_m=z0, compared=compared,
        phb_r_m=contour.r_m, phb_z_m=contour.z_m, r_c_m=r_c, r_w_m=r_w, phb_max_rel_diff=diff,
        n_dofs=fe.model.n_dofs, newton_iterations=path.solve_log().n_iterations,
        loose_steps=tuple(loose_steps(path, "inflate")),
        time_s=time.perf_counter() - t0, engine=fe.engine, cards=tire.card_summary(),
        provenance=tire.provenance.merged(Provenance(parameters={
            "pressure_Pa": float(pressure_Pa), "kind": kind, "steps": steps, "engine": fe.engine,
            "mesh_overrides": to_plain(dict(mesh_overrides or {}))})))
    if out_dir is not None:
        vtu = fe.model.write_vtu(path.x, Path(out_dir) / f"{inflation_stem(result)}.vtu")
        result = dataclasses.replace(result, files=(str(vtu),))
    return result


def inflation_stem(result: InflationResult) -> str:
    """File stem of an inflation's output files: ``inflate_<kind>_<p>psi``."""
    return f"inflate_{result.mesh_kind}_{from_si(result.pressure_Pa, 'psi'):.3g}psi"
