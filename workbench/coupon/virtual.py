"""Virtual tensile and planar tests of a coupon: clamped grips, displacement control.

The grip faces x = -g/2 and x = +g/2 (g: grip separation) are clamped: every node there has
u = 0, resp. u = (d, 0, 0), with the crosshead displacement d ramped to the model's maximum in
``n_steps`` equal steps. The load L is the x-reaction on the moving grip. With
``sensitivity``, at each converged step the sensitivity dL/dE to the cord modulus comes for one
back-substitution (on a fresh tangent at the converged state): the rebar residual is linear in
E, so  dx_f/dE = -K_ff^-1 r_cords,f / E  and
dL/dE = sum_grip (r_cords / E + K_cf dx_f/dE)  (the Jacobian of the inverse fit, eq. 4.30).

Surface strain: axial engineering strain sqrt(1 + 2 E_xx) - 1 of the top-surface cells (the
tread face, where DIC looks); sensor strain: that strain on the axis y = 0 at the model's
sensor points (table 4.3: x = -15, 0, +15 mm from the gauge centre). At the last step the
top-surface field is also kept for DIC (:meth:`CouponResult.surface_field`): at each top cell's
centre (reference x, y) its Green-Lagrange E_xx, E_yy, E_xy (cell average) and the in-plane
displacement of its top face (mean of the face's four nodes), the quantities a 2D DIC system
measures on that face.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
from tqdm import tqdm

from ..dic.compare import FESurfaceField
from ..fe.model import FEModel
from ..fe.solver import Dirichlet, LoadPath, NewtonOptions
from ..records import Provenance, Record
from .model import CouponModel, build_body

#: Newton tolerance of the virtual tests: force residual 1e-5 of the grip reaction, far below
#: any load cell's noise. After every fresh tangent the next iteration first tries the factored
#: one again (kept only if it halves the residual; a discarded try costs a residual and a
#: back-substitution, ~15 % of a fresh iteration): the angle-ply coupons' Newton wanders (cords
#: in compression at the free edges), and over TC0D / TC45D / TC90D / planar at 0.8-1.45 x the
#: default mesh this took 514 fresh tangents against 873 when it starts only within 100 rtol
#: (TC45D default mesh 36 against 247, TC0D at 20 k DOFs 33 against 44; worse in 3 of 11 cases).
NEWTON = NewtonOptions(rtol=1e-5, reuse_below=math.inf)


@dataclasses.dataclass(frozen=True)
class CouponResult(Record):
    coupon: str
    test: str                               # "uniaxial" (dog-bone) or "planar"
    cord_modulus_Pa: float
    displacement_m: np.ndarray              # crosshead, per converged step (0 first)
    force_N: np.ndarray
    dforce_dmodulus_N_per_Pa: np.ndarray    # per step; empty unless simulate(sensitivity=True)
    sensor_x_m: tuple[float, ...]
    sensor_strain: dict[str, np.ndarray]    # "x=-15mm" -> axial strain per step
    surface_x_m: np.ndarray                 # top-surface cell centres (reference)
    surface_y_m: np.ndarray
    surface_strain: np.ndarray              # axial strain there, at the last step
    n_dofs: int
    wall_s: float
    solver: dict
    engine: str = "kernel"                  # FEModel engine: "kernel" | "sfepy"
    # the top cells' E_xx, E_yy, E_xy (n, 3) and top-face u, v (n, 2) at the last step
    surface_green: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 3)))
    surface_displacement_m: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 2)))
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def surface_field(self):
        """The top-surface field at the last step as the DIC comparison's FESurfaceField
        (FE frame: x along the pull, origin at the gauge centre)."""
        E, U = np.asarray(self.surface_green), np.asarray(self.surface_displacement_m)
        return FESurfaceField(
            x_m=np.asarray(self.surface_x_m), y_m=np.asarray(self.surface_y_m),
            values={"exx": E[:, 0], "eyy": E[:, 1], "exy": E[:, 2], "u_m": U[:, 0], "v_m": U[:, 1]},
            label=f"{self.coupon} FE, {self.displacement_m[-1] * 1e3:.3g} mm, E_cord "
                  f"{self.cord_modulus_Pa / 1e6:.0f} MPa ({self.engine})",
            sensors_m=tuple((float(x), 0.0) for x in self.sensor_x_m), provenance=self.provenance)


def _sensor_name(x_m: float) -> str:
    return f"x={x_m * 1e3:+.0f}mm".replace("+0mm", "0mm")


def simulate(model: CouponModel, cord_modulus_Pa: float | None = None,
             progress: bool = False, vtu_path=None, sensitivity: bool = False,
             engine: str = "kernel") -> CouponResult:
    """Run the virtual test of ``model`` (cord modulus from its card unless given); write the
    final deformed state to ``vtu_path`` when given. ``sensitivity``: also dL/dE at each step
    (the inverse fit's Jacobian; one fresh tangent per step where Newton ended on a reused
    one), else ``dforce_dmodulus_N_per_Pa`` is empty. ``engine``: the FEModel engine, "kernel"
    (compiled, the default) or "sfepy" (SfePy's own terms, the reference: the same forces to
    round-off, several times slower)."""
    t0 = time.perf_counter()
    if cord_modulus_Pa is not None:
        model = model.with_changes(cord_modulus_Pa=cord_modulus_Pa)
    E = model.cord.parameters["E"]
    body = build_body(model)
    mesh = body.mesh
    fe = FEModel(body, engine=engine)
    fixed, moving = mesh.nodes("xmin"), mesh.nodes("xmax")
    bcs = [Dirichlet(fixed, c) for c in range(3)]
    bcs += [Dirichlet(moving, 0, model.max_displacement_m), Dirichlet(moving, 1),
            Dirichlet(moving, 2)]
    volume = float(model.thickness_m * model.gauge_width_m * model.grip_separation_m)
    path = LoadPath(fe, bcs, volume_m3=volume, n_u=fe.n_u, options=NEWTON)
    grip = fe.dof(moving, 0)
    top = _top_cells(mesh)
    axis = _axis_cells(mesh, top)
    disp, force, dforce = [0.0], [0.0], [0.0]
    sensors = {_sensor_name(x): [0.0] for x in model.sensor_x_m}
    steps = np.arange(1, model.n_steps + 1) / model.n_steps
    iterator = steps
    if progress:
        iterator = tqdm(steps, desc=f"{model.name} virtual test", unit="step", leave=False)
    for lam in iterator:
        path.advance(float(lam))
        r = path.residual_now()
        disp.append(lam * model.max_displacement_m)
        force.append(float(r[grip].sum()))
        if sensitivity:
            dforce.append(_force_sensitivity(path, fe, grip, E))
        green = fe.green_strain(path.x)
        strain = _axial_strain(green[:, 0, 0])
        ax_x, ax_e = axis[0], strain[axis[1]].mean(axis=1)
        for x_s in model.sensor_x_m:
            sensors[_sensor_name(x_s)].append(float(np.interp(x_s, ax_x, ax_e)))
    if vtu_path is not None:
        fe.write_vtu(path.x, vtu_path)
    centres = mesh.cell_centres_m()[top]
    top_faces = _top_faces(mesh, top)
    return CouponResult(
        coupon=model.name, test="uniaxial" if model.shape == "dogbone" else "planar",
        cord_modulus_Pa=float(E), displacement_m=np.asarray(disp), force_N=np.asarray(force),
        dforce_dmodulus_N_per_Pa=np.asarray(dforce if sensitivity else []),
        sensor_x_m=tuple(model.sensor_x_m),
        sensor_strain={k: np.asarray(v) for k, v in sensors.items()},
        surface_x_m=centres[:, 0], surface_y_m=centres[:, 1], surface_strain=strain[top],
        surface_green=green[top][:, [0, 1, 0], [0, 1, 1]],
        surface_displacement_m=fe.displacement_m(path.x)[top_faces][:, :, :2].mean(axis=1),
        n_dofs=fe.n_dofs, wall_s=time.perf_counter() - t0, solver=path.solve_log().summary(),
        engine=engine,
        provenance=model.provenance.merged(cord_modulus_Pa=float(E), mesh=mesh.digest(), engine=engine))


def _axial_strain(Exx: np.ndarray) -> np.ndarray:
    """Engineering strain along x from the Green strain: sqrt(1 + 2 E_xx) - 1."""
    return np.sqrt(1.0 + 2.0 * Exx) - 1.0


def _top_cells(mesh) -> np.ndarray:
    z = mesh.cell_centres_m()[:, 2]
    return np.flatnonzero(np.isclose(z, z.max()))


def _top_faces(mesh, top) -> np.ndarray:
    """(n, 4) nodes of each top cell's upper face (the four of its eight with the largest z)."""
    nodes = mesh.cells[top]
    z = mesh.nodes_m[nodes, 2]
    return np.take_along_axis(nodes, np.argsort(z, axis=1, kind="stable")[:, 4:], axis=1)


def _axis_cells(mesh, top):
    """Top cells next to y = 0, grouped per x column: (x of columns, (n_x, k) cell indices)."""
    c = mesh.cell_centres_m()[top]
    ay = np.abs(c[:, 1])
    near = top[np.isclose(ay, ay.min(), rtol=1e-6, atol=1e-12)]
    xs = mesh.cell_centres_m()[near, 0]
    order = np.argsort(xs, kind="stable")
    near, xs = near[order], xs[order]
    ux, inverse = np.unique(np.round(xs, 12), return_inverse=True)
    k = len(near) // len(ux)
    groups = np.array([near[inverse == i][:k] for i in range(len(ux))])
    return ux, groups


def _force_sensitivity(path, fe, grip, E) -> float:
    """dL/dE at the converged state (module docstring)."""
    path.refresh_tangent()
    dr = fe.residual_of_plies(path.x, path.residual_now()) / E
    dx = path.linear_response(dr)
    return float(dr[grip].sum() + (path.tangent_now()[grip] @ dx).sum())
