"""An FE model of a body: its residual and tangent from one of two engines, behind a typed adapter.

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

from pathlib import Path

import numpy as np

from ..errors import InputError
from ..materials.hyperelastic import POLYNOMIAL_ORDER
from .body import Body, ply_arrays, rubber_coefficients
from .kernel import CellMaterials, HexKernel
from .sfepy_body import SfepyBody


def _cell_materials(body: Body):
    """The kernel's per-cell parameter arrays of ``body``."""
    mesh = body.mesh
    m = mesh.n_cells
    k, a0, flag = ply_arrays(mesh, np.arange(m), body.plies)
    rubber = np.zeros(m, bool)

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
            self._engine = HexKernel(mesh.nodes_m, mesh.cells, _cell_materials(body))
        else:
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

