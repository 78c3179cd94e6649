"""A solid body on SfePy: material cards mapped to terms, behind a typed adapter.

Users describe a :class:`Body` - a :class:`~workbench.fe.mesh.HexMesh`, a
:class:`~workbench.materials.card.MaterialCard` per region and any :class:`RebarPly` - and get an
:class:`FEModel` with the assembled residual and tangent as functions of the full state vector
(no equation strings leave this module). Mapping (total Lagrangian):

* hyperelastic card (Yeoh, neo-Hookean: ``W = sum C_i0 (I1bar - 3)^i``) -> one fused
  ``dw_tl_he_genyeoh`` term (all three coefficients in one kernel) in a mixed u-p formulation
  with an element-constant pressure p (Q1-P0): ``dw_tl_bulk_pressure`` (S_vol = -p J C^-1) and
  the constraint  int q (J - 1) + int q p / K = 0  (``dw_tl_volume``, ``dw_integrate``,
  ``dw_dot``), i.e. U(J) = K/2 (J - 1)^2 with K = bulk_to_shear * G0 (K/G >= 100);
* linear elastic card -> St. Venant-Kirchhoff ``dw_tl_he_svk`` (ours), displacement only;
* rebar ply -> ``dw_tl_rebar`` (ours) in the ply's host elements, k = E A_c / (s t) (eq. 4.29's
  rebar layer), cord direction per cell.

State layout: displacements first, node-major (dof 3 i + c of node i), then one pressure per
hyperelastic cell (in the order of :attr:`FEModel.pressure_cells`).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
import numpy as np

from ..errors import InputError, NotBuiltError
from ..materials.card import MaterialCard
from .mesh import HexMesh

INTEGRAL_ORDER = 2   # 2 x 2 x 2 Gauss points on trilinear hexahedra


@dataclasses.dataclass(frozen=True, eq=False)
class RebarPly:
    """Cords in the host cells of ``region``: a rebar card (E, area_m2, spacing_m), the ply
    thickness t and the unit reference cord direction, one (3,) for all cells or (n_cells, 3)
    in the order of ``mesh.region_cells(region)``."""

    region: str
    card: MaterialCard
    thickness_m: float
    directions: np.ndarray
    tension_only: bool = False

    def __post_init__(self):
        if self.card.model != "rebar":
            raise InputError(f"ply in region '{self.region}': card '{self.card.name}' is "
                             f"{self.card.model}, expected a rebar card")
        if self.thickness_m <= 0:
            raise InputError(f"ply in region '{self.region}': thickness must be positive")

    @property
    def stiffness_Pa(self) -> float:
        """k = E A_c / (s t): cord stiffness per unit host volume (eq. 4.29, rebar layer)."""
        p = self.card.parameters
        return p["E"] * p["area_m2"] / (p["spacing_m"] * self.thickness_m)


@dataclasses.dataclass(frozen=True, eq=False)
class Body:
    mesh: HexMesh
    materials: dict[str, MaterialCard]       # region name -> matrix material
    plies: tuple[RebarPly, ...] = ()

    def __post_init__(self):
        missing = [r for r in self.mesh.region_names if r not in self.materials]
        if missing:
            raise InputError(f"no material for region(s) {', '.join(missing)}")


def yeoh_coefficients(card: MaterialCard) -> list[float]:
    """(K1, K2, K3, m, p, q) of ``dw_tl_he_genyeoh`` for a card of the Yeoh family."""
    p = card.parameters
    if card.model == "yeoh":
        return [p["C10"], p["C20"], p["C30"], 1.0, 2.0, 3.0]
    if card.model == "neo_hookean":
        return [p["C10"], 0.0, 0.0, 1.0, 2.0, 3.0]
    raise NotBuiltError(f"material {card.name}: FE term for model '{card.model}' is not built "
                        "(Yeoh and neo-Hookean are)")


class FEModel:
    """The SfePy problem of a :class:`Body`: residual and tangent of the full state vector."""

    def __init__(self, body: Body, fused: bool = True):
        from .sfepy_env import sfepy

        sfepy()
        from sfepy.discrete import Equation, Equations, FieldVariable, Integral, Material, Problem
        from sfepy.discrete.fem import FEDomain, Field
        from sfepy.terms import Term

        self.body = body
        self.cord_scale = 1.0
        mesh = body.mesh
        domain = FEDomain("domain", mesh.to_sfepy())
        omega = domain.create_region("Omega", "all")
        regions = {name: domain.create_region(f"R{i}", f"cells of group {i + 1}")
                   for i, name in enumerate(mesh.region_names) if len(mesh.region_cells(name))}
        hyper = [n for n in regions if body.materials[n].is_hyperelastic]
        field_u = Field.from_args("displacement", np.float64, "vector", omega, approx_order=1)
        if not np.array_equal(field_u.vertex_remap, np.arange(mesh.n_nodes)):
            raise RuntimeError("SfePy displacement DOFs are not in node order")
        u = FieldVariable("u", "unknown", field_u)
        v = FieldVariable("v", "test", field_u, primary_var_name="u")
        variables = [u, v]
        integral = Integral("i", order=INTEGRAL_ORDER)
        balance, volume = [], []
        if hyper:
            cells = np.sort(np.concatenate([mesh.region_cells(n) for n in hyper]))
            rubber = domain.create_region(
                "Rubber", " +c ".join(f"r.{regions[n].name}" for n in hyper)) \
                if len(hyper) < len(regions) else omega
            field_p = Field.from_args("pressure", np.float64, "scalar", rubber, approx_order=0)
            p = FieldVariable("p", "unknown", field_p)
            q = FieldVariable("q", "test", field_p, primary_var_name="p")
            variables += [p, q]
            self.pressure_cells = cells
        else:
            self.pressure_cells = np.zeros(0, int)
        # one set of terms per distinct card (assembly cost is per term), on the union of
        # its regions; all plies in one rebar term with per-cell stiffness and direction
        groups: dict[str, list[str]] = {}
        for name in regions:
            groups.setdefault(body.materials[name].to_json(), []).append(name)

        def union(label, names):
            if len(names) == len(mesh.region_names):
                return omega
            if len(names) == 1:
                return regions[names[0]]
            return domain.create_region(label, " +c ".join(f"r.{regions[n].name}" for n in names))

        absorbed = set()
        for i, names in enumerate(groups.values()):
            card, reg = body.materials[names[0]], union(f"M{i}", names)
            if card.is_hyperelastic and fused:
                cells = np.sort(np.concatenate([mesh.region_cells(n) for n in names]))
                plies = [pl for pl in body.plies if pl.region in names]
                absorbed.update(pl.region for pl in plies)
                mat = self._cell_material(f"m{i}", mesh, cells, plies, {
                    "coef": np.array(yeoh_coefficients(card)[:3]),
                    "inv_bulk": np.array([1.0 / card.bulk_modulus_Pa])})
                balance.append(Term.new(
                    f"dw_tl_he_yeoh_up(m{i}.coef, m{i}.k, m{i}.a0, m{i}.flag, v, u, p)",
                    integral, reg, **{f"m{i}": mat}, v=v, u=u, p=p))
                volume += [Term.new("dw_tl_volume(q, u)", integral, reg, q=q, u=u),
                           Term.new("dw_integrate(q)", integral, reg, q=q) * -1.0,
                           Term.new(f"dw_dot(m{i}.inv_bulk, q, p)", integral, reg,
                                    **{f"m{i}": mat}, q=q, p=p)]
            elif card.is_hyperelastic:
                mat = Material(f"m{i}", par=np.array([yeoh_coefficients(card)]),
                               inv_bulk=1.0 / card.bulk_modulus_Pa)
                balance += [Term.new(f"dw_tl_he_genyeoh(m{i}.par, v, u)", integral, reg,
                                     **{f"m{i}": mat}, v=v, u=u),
                            Term.new("dw_tl_bulk_pressure(v, u, p)", integral, reg, v=v, u=u, p=p)]
                volume += [Term.new("dw_tl_volume(q, u)", integral, reg, q=q, u=u),
                           Term.new("dw_integrate(q)", integral, reg, q=q) * -1.0,
                           Term.new(f"dw_dot(m{i}.inv_bulk, q, p)", integral, reg,
                                    **{f"m{i}": mat}, q=q, p=p)]
            elif card.model == "linear_elastic":
                E, nu = card.parameters["E"], card.parameters["nu"]
                mat = Material(f"m{i}", lam=E * nu / ((1 + nu) * (1 - 2 * nu)),
                               mu=E / (2 * (1 + nu)))
                balance.append(Term.new(f"dw_tl_he_svk(m{i}.lam, m{i}.mu, v, u)", integral, reg,
                                        **{f"m{i}": mat}, v=v, u=u))
            else:
                raise InputError(f"region '{names[0]}': a {card.model} card cannot be a matrix "
                                 "material (give it as a ply)")
        rest = [pl for pl in body.plies if pl.region not in absorbed]
        if rest:
            balance.append(self._rebar_term(body, rest, regions, union, integral, v, u))
        eqs = [Equation("balance", sum(balance[1:], balance[0]))]
        if volume:
            eqs.append(Equation("volume", sum(volume[1:], volume[0])))
        self.problem = Problem("body", equations=Equations(eqs), active_only=True)
        self.problem.time_update(create_matrix=True)
        self.problem.update_materials(verbose=False)
        self.problem.equations.variables.init_state()
        self._ev = self.problem.get_evaluator()
        self.n_u = 3 * mesh.n_nodes
        self.n_dofs = self.n_u + len(self.pressure_cells)
        # SfePy orders its variables by set iteration (varies between runs): map to ours
        indx = self.problem.equations.variables.adi.indx
        parts = [np.arange(indx["u"].start, indx["u"].stop)]
        if "p" in indx:
            parts.append(np.arange(indx["p"].start, indx["p"].stop))
        perm = np.concatenate(parts)
        self._perm = None if np.array_equal(perm, np.arange(self.n_dofs)) else perm
        self.n_hyper_cells = len(self.pressure_cells)
        # the TL family data ask for the *saved* reference mapping and, finding none, rebuild
        # it at every evaluation (10 % of a Newton iteration): build it once and save it
        self.residual(np.zeros(self.n_dofs))
        for field in self.problem.fields.values():
            if hasattr(field, "mappings0"):
                field.save_mappings()

    def _cell_material(self, name, mesh, cells, plies, constants):
        """A Material with per-quadrature-point cord values (k, a0, tension flag) on ``cells``
        (sorted; zero stiffness where no ply) and the given constant arrays."""
        from sfepy.discrete import Function, Material

        pos = np.searchsorted(cells, np.arange(mesh.n_cells))
        k = np.zeros(len(cells))
        a0 = np.tile([1.0, 0.0, 0.0], (len(cells), 1))
        flag = np.zeros(len(cells))
        for ply in plies:
            host = pos[mesh.region_cells(ply.region)]
            if np.any(k[host] != 0):   # one cord direction per quadrature point: never overwrite
                raise NotBuiltError(f"two plies in the host cells of region '{ply.region}' (give "
                                    "each ply its own layer of elements)")
            d = np.broadcast_to(np.asarray(ply.directions, float), (len(host), 3))
            a0[host] = d / np.linalg.norm(d, axis=1, keepdims=True)
            k[host] = ply.stiffness_Pa
            flag[host] = float(ply.tension_only)

        def values(ts, coors, mode=None, **kw):
            if mode != "qp":
                return None
            n_qp = len(coors) // len(cells)
            out = {"k": self.cord_scale * np.repeat(k, n_qp)[:, None, None],
                   "a0": np.repeat(a0, n_qp, axis=0)[:, :, None],
                   "flag": np.repeat(flag, n_qp)[:, None, None]}
            out.update({key: np.broadcast_to(val, (len(coors), 1, val.size)).copy()
                        for key, val in constants.items()})
            return out

        return Material(name, function=Function(f"{name}_values", values))

    def _rebar_term(self, body, plies, regions, union, integral, v, u):
        """One ``dw_tl_rebar`` term over the host cells of ``plies``."""
        from sfepy.terms import Term

        mesh = body.mesh
        names = list(dict.fromkeys(p.region for p in plies))
        missing = [n for n in names if n not in regions]
        if missing:
            raise InputError(f"ply region(s) {', '.join(missing)} not in the mesh")
        if len(names) != len(plies):
            raise NotBuiltError("two plies in one region (give each ply its own layer)")
        cells = np.sort(np.concatenate([mesh.region_cells(n) for n in names]))
        mat = self._cell_material("plies", mesh, cells, plies, {})
        return Term.new("dw_tl_rebar(plies.k, plies.a0, plies.flag, v, u)", integral,
                        union("Plies", names), plies=mat, v=v, u=u)

    def dof(self, nodes: np.ndarray, component: int) -> np.ndarray:
        """Full-vector indices of displacement component ``component`` at ``nodes``."""
        return 3 * np.asarray(nodes, int) + component

    def residual(self, x: np.ndarray) -> np.ndarray:
        """Internal minus external nodal forces (N) and the volume constraint (m^3)."""
        r = np.asarray(self._ev.eval_residual(self._to_sfepy(x)))
        return r if self._perm is None else r[self._perm]

    def tangent(self, x: np.ndarray):
        """dr/dx (CSR); call :meth:`residual` at the same x first (its stresses are reused)."""
        K = self._ev.eval_tangent_matrix(self._to_sfepy(x)).tocsr()
        return K if self._perm is None else K[self._perm][:, self._perm]

    def residual_of_plies(self, x: np.ndarray, residual: np.ndarray | None = None) -> np.ndarray:
        """The cords' share of the residual (with minus without them): linear in every cord
        stiffness k, so dr/dE = (this) / E when all plies share one cord card. ``residual``:
        :meth:`residual` at x when the caller has it (saves one evaluation)."""
        r_with = self.residual(x) if residual is None else residual
        self._set_cord_scale(0.0)
        try:
            r_without = self.residual(x)
        finally:
            self._set_cord_scale(1.0)
        return r_with - r_without

    def _set_cord_scale(self, scale: float) -> None:
        self.cord_scale = scale
        self.problem.update_materials(mode="force", verbose=False)

    def _to_sfepy(self, x):
        x = np.array(x, float)
        if self._perm is None:
            return x
        out = np.empty_like(x)
        out[self._perm] = x
        return out

    def displacement_m(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x[: self.n_u]).reshape(-1, 3)

    def green_strain(self, x: np.ndarray) -> np.ndarray:
        """Cell-average Green-Lagrange strain (m, 3, 3)."""
        F = self.deformation_gradient(x)
        return 0.5 * (np.einsum("cki,ckj->cij", F, F) - np.eye(3))

    def deformation_gradient(self, x: np.ndarray) -> np.ndarray:
        """Cell-average deformation gradient (m, 3, 3) from the nodal displacements."""
        mesh = self.body.mesh
        X = mesh.nodes_m[mesh.cells]                  # (m, 8, 3)
        U = self.displacement_m(x)[mesh.cells]
        dN = _hex_centre_gradients()                  # (8, 3) in reference coordinates
        J = np.einsum("cai,aj->cij", X, dN)           # dX/dxi
        grad = np.einsum("cai,aj,cjk->cik", U, dN, np.linalg.inv(J))
        return np.eye(3) + grad

    def write_vtu(self, x: np.ndarray, path: str | Path) -> Path:
        E = self.green_strain(x)
        return self.body.mesh.write_vtu(path, point_data={"displacement_m": self.displacement_m(x)},
                                        cell_data={"green_strain": E.reshape(-1, 9)})


def _hex_centre_gradients() -> np.ndarray:
    """dN_a/dxi at the centre of the reference hexahedron [-1, 1]^3 (VTK node order)."""
    signs = np.array([[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
                      [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]], float)
    return signs / 8.0

