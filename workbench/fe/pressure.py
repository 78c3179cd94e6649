"""Follower pressure on a set of bilinear quadrilateral faces: residual and tangent.

A pressure p acts on the deformed faces against their outward normal (inflation: the faces of
the inner surface, oriented out of the body, i.e. into the cavity). With x(xi, eta) the deformed
face, the nodal forces of the traction t = -p n are (total Lagrangian, the current area
element n da = x_xi x x_eta dxi deta)

    f_a = -p int N_a (x_xi x x_eta) dxi deta,

so the residual (internal minus external) gains r_a = +p int N_a (x_xi x x_eta), and its
tangent (non-symmetric: the load follows the surface) is

    K_ab = dr_a / dx_b = p int N_a (N_b,eta [x_xi]x - N_b,xi [x_eta]x),   [a]x d = a x d,

2 x 2 Gauss points per face (exact for the bilinear geometry's area vector). The element
tangents are not symmetric, but their sum is on the free DOFs when every node of the surface's
boundary (the edges of one face only) is held: the load then has the potential p V, V the
volume between the surface and its fixed closure, and K_ff is its Hessian
(:meth:`FollowerPressure.conservative_with`; the tire's inner surface closed by the rim:
1.6e-12 apart on entries of 2.8e3), so the symmetric LDL^T solver may be used. The same as
SfePy's ``dw_tl_surface_traction`` with a pressure, written on plain arrays so it can be added
to any system through :class:`workbench.fe.solver.Extra`.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp

from .solver import Extra

_GAUSS = np.array([-1.0, 1.0]) / np.sqrt(3.0)
_CORNERS = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])


def _shape_functions():
    """N (g, 4), dN/dxi (g, 4), dN/deta (g, 4) at the 2 x 2 Gauss points (weights 1)."""
    xi, eta = np.meshgrid(_GAUSS, _GAUSS, indexing="ij")
    xi, eta = xi.ravel()[:, None], eta.ravel()[:, None]
    cx, cy = _CORNERS[:, 0][None], _CORNERS[:, 1][None]
    N = 0.25 * (1 + cx * xi) * (1 + cy * eta)
    dxi = 0.25 * cx * (1 + cy * eta)
    deta = 0.25 * cy * (1 + cx * xi)
    return N, dxi, deta


def _skew(a: np.ndarray) -> np.ndarray:
    """[a]x for a (..., 3): (..., 3, 3) with [a]x d = a x d."""
    z = np.zeros(a.shape[:-1])
    return np.stack([np.stack([z, -a[..., 2], a[..., 1]], -1),
                     np.stack([a[..., 2], z, -a[..., 0]], -1),
                     np.stack([-a[..., 1], a[..., 0], z], -1)], -2)


@dataclasses.dataclass(frozen=True, eq=False)
class FollowerPressure:
    """Pressure on ``faces`` (k, 4) node indices, each ordered so its right-hand normal points
    out of the body; ``nodes_m`` the reference coordinates, ``n_dofs`` the full state length
    (displacements first, dof 3 i + c of node i)."""

    nodes_m: np.ndarray
    faces: np.ndarray
    n_dofs: int

    def _geometry(self, x: np.ndarray):
        u = np.asarray(x[: 3 * len(self.nodes_m)]).reshape(-1, 3)
        xf = (self.nodes_m + u)[self.faces]                      # (k, 4, 3)
        N, dxi, deta = _shape_functions()
        x_xi = np.einsum("ga,kai->kgi", dxi, xf)
        x_eta = np.einsum("ga,kai->kgi", deta, xf)
        return N, dxi, deta, x_xi, x_eta

    def area_vectors_m2(self, x: np.ndarray) -> np.ndarray:
        """int (x_xi x x_eta) per face (k, 3): the deformed outward area vectors."""
        _, _, _, x_xi, x_eta = self._geometry(x)
        return np.cross(x_xi, x_eta).sum(axis=1)

    def residual(self, x: np.ndarray, pressure_Pa: float) -> np.ndarray:
        """r (n_dofs,): r_a = p int N_a (x_xi x x_eta)."""
        N, _, _, x_xi, x_eta = self._geometry(x)
        f = pressure_Pa * np.einsum("ga,kgi->kai", N, np.cross(x_xi, x_eta))
        r = np.zeros(self.n_dofs)
        dofs = 3 * self.faces[:, :, None] + np.arange(3)
        np.add.at(r, dofs.ravel(), f.ravel())
        return r

    def tangent(self, x: np.ndarray, pressure_Pa: float):
        """K = dr/dx (CSR, n_dofs x n_dofs, non-symmetric)."""
        N, dxi, deta, x_xi, x_eta = self._geometry(x)
        s_xi, s_eta = _skew(x_xi), _skew(x_eta)                 # (k, g, 3, 3)
        blocks = pressure_Pa * (np.einsum("ga,gb,kgij->kabij", N, deta, s_xi)
                                - np.einsum("ga,gb,kgij->kabij", N, dxi, s_eta))
        dofs = 3 * self.faces[:, :, None] + np.arange(3)        # (k, 4, 3)
        rows = np.broadcast_to(dofs[:, :, None, :, None], blocks.shape)
        cols = np.broadcast_to(dofs[:, None, :, None, :], blocks.shape)
        return sp.csr_matrix((blocks.ravel(), (rows.ravel(), cols.ravel())),
                             shape=(self.n_dofs, self.n_dofs))

    def boundary_nodes(self) -> np.ndarray:
        """The nodes on the surface's boundary: of the edges that belong to one face only."""
        edges = np.sort(np.stack([self.faces, np.roll(self.faces, -1, axis=1)], -1).reshape(-1, 2), axis=1)
        unique, count = np.unique(edges, axis=0, return_counts=True)
        return np.unique(unique[count == 1])

    def conservative_with(self, fixed_nodes) -> bool:
        """Whether the load is conservative once ``fixed_nodes`` are held in all directions
        (module docstring): every boundary node of the surface among them."""
        return bool(np.all(np.isin(self.boundary_nodes(), np.asarray(fixed_nodes))))

    def extra(self, pressure_Pa, then=None, fixed_nodes=None):
        """An :class:`~workbench.fe.solver.Extra` applying ``pressure_Pa(load_factor)`` (a
        callable, or a number ramped as load_factor * p), plus the optional ``then`` Extra.
        ``fixed_nodes``: the nodes the path holds in all directions; if they close the surface
        (:meth:`conservative_with`) the Extra says its stiffness is symmetric on the free DOFs."""
        p_of = pressure_Pa if callable(pressure_Pa) else (lambda lam: lam * pressure_Pa)

        def fn(x, lam):
            p = p_of(lam)
            r, K = self.residual(x, p), self.tangent(x, p)
            if then is not None:
                r2, K2 = then.fn(x, lam)
                r = r + r2
                K = K if K2 is None else K + K2
            return r, K
        symmetric = fixed_nodes is not None and self.conservative_with(fixed_nodes) \
            and (then is None or then.symmetric)
        return Extra(fn, symmetric=symmetric)
