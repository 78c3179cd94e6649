"""A solid body: material cards mapped to constitutive laws, behind a typed adapter.

Users describe a :class:`Body` - a :class:`~workbench.fe.mesh.HexMesh`, a
:class:`~workbench.materials.card.MaterialCard` per region and any :class:`RebarPly` - and get an
:class:`FEModel` with the assembled residual and tangent as functions of the full state vector
(no equation strings leave the FE layer). Mapping (total Lagrangian, trilinear hexahedra):

* hyperelastic card of the polynomial family (neo-Hookean, Mooney-Rivlin, Yeoh, generalised
  polynomial: ``W = sum C_ij (I1bar - 3)^i (I2bar - 3)^j``, eqs. 4.20, 4.23, 4.26) -> mixed u-p
  with an element-constant pressure p (Q1-P0): S_vol = -p J C^-1 and the constraint
  int q (J - 1) + int q p / K = 0, i.e. U(J) = K/2 (J - 1)^2 with K = bulk_to_shear * G0
  (K/G >= 100; displacement-only trilinear elements lock);
* linear elastic card -> St. Venant-Kirchhoff, displacement only;
* rebar ply -> cords in the ply's host cells, k = E A_c / (s t) (eq. 4.29's rebar layer), cord
  direction per cell, optionally tension-only.

Two engines compute the same thing: :mod:`workbench.fe.kernel` (ours, vectorised, the default)
and :mod:`workbench.fe.sfepy_body` (SfePy's terms, the reference).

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


def rubber_coefficients(card: MaterialCard) -> np.ndarray:
    """C_ij (Pa) of W = sum C_ij (I1bar - 3)^i (I2bar - 3)^j for a card of the polynomial family
    (neo-Hookean, Mooney-Rivlin, Yeoh, polynomial2: :data:`~workbench.materials.hyperelastic.
    POLYNOMIAL_TERMS`, the fit's own definition); any other hyperelastic card is refused."""
    from ..materials.hyperelastic import POLYNOMIAL_TERMS, polynomial_coefficients

    C = polynomial_coefficients(card.model, card.parameters)
    if C is None:
        raise InputError(f"material {card.name}: a {card.model} card is not usable by the FE "
                         f"(it takes {', '.join(POLYNOMIAL_TERMS)}; refit with one of them)")
    return C


def genyeoh_coefficients(card: MaterialCard) -> tuple[list[float], float]:
    """SfePy's terms for a polynomial card: (K1, K2, K3, m, p, q) of ``dw_tl_he_genyeoh`` (the
    I1bar powers) and kappa = 2 C01 of ``dw_tl_he_mooney_rivlin`` (S = kappa dI2bar/dC); cross
    and higher I2bar terms have no SfePy term."""
    C = rubber_coefficients(card)
    rest = C.copy()
    rest[1:4, 0] = rest[0, 1] = 0.0
    if np.any(rest):
        raise NotBuiltError(f"material {card.name}: the sfepy engine has no term for the "
                            f"{card.model} card's I1-I2 cross or higher I2 terms (use the kernel)")
    return [C[1, 0], C[2, 0], C[3, 0], 1.0, 2.0, 3.0], 2.0 * C[0, 1]


def ply_arrays(mesh: HexMesh, cells: np.ndarray, plies) -> tuple[np.ndarray, ...]:
    """Cord stiffness k (Pa), unit reference direction a0 and tension-only flag on ``cells``
    (sorted; k = 0 where no ply). One cord direction per cell: two plies in the same host
    cells are refused, never overwritten."""
    pos = np.searchsorted(cells, np.arange(mesh.n_cells))
    k = np.zeros(len(cells))
    a0 = np.tile([1.0, 0.0, 0.0], (len(cells), 1))
    flag = np.zeros(len(cells), bool)
    for ply in plies:
        host = pos[mesh.region_cells(ply.region)]
        if np.any(k[host] != 0):
            raise NotBuiltError(f"two plies in the host cells of region '{ply.region}' (give "
                                "each ply its own layer of elements)")
        d = np.broadcast_to(np.asarray(ply.directions, float), (len(host), 3))
        a0[host] = d / np.linalg.norm(d, axis=1, keepdims=True)
        k[host] = ply.stiffness_Pa
        flag[host] = ply.tension_only
    return k, a0, flag


def _cell_materials(body: Body):
    """The kernel's per-cell parameter arrays of ``body``."""
    from .kernel import CellMaterials

    mesh = body.mesh
    m = mesh.n_cells
    k, a0, flag = ply_arrays(mesh, np.arange(m), body.plies)
    rubber = np.zeros(m, bool)
    from ..materials.hyperelastic import POLYNOMIAL_ORDER

    poly = np.zeros((m, POLYNOMIAL_ORDER + 1, POLYNOMIAL_ORDER + 1))
    inv_bulk, lame = np.zeros(m), np.zeros((m, 2))
    for name in mesh.region_names:
        cells, card = mesh.region_cells(name), body.materials[name]
        if card.is_hyperelastic:
            rubber[cells] = True
            poly[cells] = rubber_coefficients(card)
            inv_bulk[cells] = 1.0 / card.bulk_modulus_Pa
        else:
            E, nu = card.parameters["E"], card.parameters["nu"]
            lame[cells] = E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
    return CellMaterials(rubber=rubber, polynomial_Pa=poly, inv_bulk_per_Pa=inv_bulk, lame_Pa=lame,
                         cord_k_Pa=k, cord_a0=a0, cord_tension_only=flag)


class FEModel:
    """A :class:`Body`'s residual and tangent as functions of the full state vector.

    ``engine="kernel"`` (default): :class:`~workbench.fe.kernel.HexKernel`, the whole body in
    one compiled pass (fast). ``engine="sfepy"``: SfePy's own terms (``dw_tl_he_genyeoh``,
    ``dw_tl_he_mooney_rivlin``,
    ``dw_tl_bulk_pressure``, ``dw_tl_volume``, ``dw_integrate``, ``dw_dot``) plus ours on SfePy
    (``dw_tl_he_svk``, ``dw_tl_rebar``): the checked reference, equal to round-off.
    """

    ENGINES = ("kernel", "sfepy")
    symmetric = True        # condensed tangent (every law hyperelastic; K_pu = -K_up^T)

    def __init__(self, body: Body, engine: str = "kernel"):
        if engine not in self.ENGINES:
            raise ValueError(f"engine must be one of {self.ENGINES}, got {engine!r}")
        self.body = body
        self.engine = engine
        mesh = body.mesh
        for name in mesh.region_names:
            card = body.materials[name]
            if not card.is_hyperelastic and card.model != "linear_elastic" \
                    and len(mesh.region_cells(name)):
                raise InputError(f"region '{name}': a {card.model} card cannot be a matrix "
                                 "material (give it as a ply)")
            if card.is_hyperelastic:
                rubber_coefficients(card)
        hyper = [n for n in mesh.region_names if body.materials[n].is_hyperelastic]
        self.pressure_cells = np.sort(np.concatenate(
            [mesh.region_cells(n) for n in hyper])) if hyper else np.zeros(0, int)
        self.n_u = 3 * mesh.n_nodes
        self.n_dofs = self.n_u + len(self.pressure_cells)
        if engine == "kernel":
            from .kernel import HexKernel

            self._engine = HexKernel(mesh.nodes_m, mesh.cells, _cell_materials(body))
        else:
            from .sfepy_body import SfepyBody

            self._engine = SfepyBody(body, self.pressure_cells)

    def dof(self, nodes: np.ndarray, component: int) -> np.ndarray:
        """Full-vector indices of displacement component ``component`` at ``nodes``."""
        return 3 * np.asarray(nodes, int) + component

    def residual(self, x: np.ndarray) -> np.ndarray:
        """Internal minus external nodal forces (N) and the volume constraint (m^3)."""
        return self._engine.residual(np.asarray(x, float))

    def tangent(self, x: np.ndarray):
        """dr/dx (CSR); call :meth:`residual` at the same x first (the SfePy engine reuses its
        stresses)."""
        return self._engine.tangent(np.asarray(x, float))

    def residual_of_plies(self, x: np.ndarray, residual: np.ndarray | None = None) -> np.ndarray:
        """The cords' share of the residual (with minus without them): linear in every cord
        stiffness k, so dr/dE = (this) / E when all plies share one cord card. ``residual``:
        :meth:`residual` at x when the caller has it (saves one evaluation)."""
        x = np.asarray(x, float)
        r_with = self.residual(x) if residual is None else residual
        return r_with - self._engine.residual(x, cord_scale=0.0)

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

