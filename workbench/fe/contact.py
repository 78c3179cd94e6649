"""Frictionless penalty contact of nodes against a rigid plane (node-to-plane).

The plane passes through ``P0 + d n`` with unit normal n pointing into the body; d is the
plane's advance along n (the road moving up against the tire). Node i (reference X_i, tributary
area A_i) has the gap and penetration

    g_i = (X_i + u_i - P0 - d n) . n,      h_i = -g_i,

and carries the normal force f_i = eps_N A_i phi(h_i) n, where eps_N (Pa/m) is the penalty and
phi the ramp smoothed near zero gap over a width delta (C^1, DESIGN.md / ROLLING.md: "smooth it
near 0"):

    phi(h) = 0 (h <= 0),  h^2 / (2 delta) (0 < h < delta),  h - delta / 2 (h >= delta).

The contact pressure at a node is eps_N phi(h_i). Residual (internal minus external) and tangent:

    r_i = -eps_N A_i phi(h_i) n,    dr_i/du_i = eps_N A_i phi'(h_i) n n^T.

Control of the plane (:class:`PlaneSystem`):

* displacement control: d is a prescribed DOF (a :class:`~workbench.fe.solver.Dirichlet` on the
  pseudo-node ``plane_node``);
* load control: d is an unknown with the equation  r_d = sum_i eps_N A_i phi(h_i) - W(lambda) = 0
  (total contact force equals the wheel load), bordered onto the body's system:
  dr_d/du_i = -eps_N A_i phi' n^T, dr_d/dd = sum_i eps_N A_i phi', dr_i/dd = -eps_N A_i phi' n
  (symmetric). It needs at least one node in contact (a preload), as in the study's table 5.2.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp

from .solver import Extra


def smoothed_ramp(h: np.ndarray, delta_m: float) -> tuple[np.ndarray, np.ndarray]:
    """phi(h) and phi'(h) of the module docstring."""
    h = np.asarray(h, float)
    phi = np.where(h >= delta_m, h - delta_m / 2, np.where(h > 0, h**2 / (2 * delta_m), 0.0))
    dphi = np.where(h >= delta_m, 1.0, np.where(h > 0, h / delta_m, 0.0))
    return phi, dphi


def tributary_areas_m2(nodes_m: np.ndarray, faces: np.ndarray, n_nodes: int) -> np.ndarray:
    """Nodal areas of a quadrilateral face set (a quarter of each face's area to each corner)."""
    x = nodes_m[faces]
    area = 0.5 * np.linalg.norm(np.cross(x[:, 2] - x[:, 0], x[:, 3] - x[:, 1]), axis=1)
    out = np.zeros(n_nodes)
    np.add.at(out, faces.ravel(), np.repeat(area / 4, 4))
    return out


@dataclasses.dataclass(frozen=True, eq=False)
class PlaneContact:
    """Penalty contact of ``nodes`` (with areas ``areas_m2``) against the plane (module docstring)."""

    nodes_m: np.ndarray              # reference coordinates of all nodes (n, 3)
    nodes: np.ndarray                # contact candidates
    areas_m2: np.ndarray             # tributary area of each candidate
    point_m: np.ndarray              # P0
    normal: np.ndarray               # n, into the body
    penalty_Pa_per_m: float
    smoothing_m: float

    def penetration_m(self, u: np.ndarray, d_m: float) -> np.ndarray:
        """h_i = -(X_i + u_i - P0 - d n) . n at the candidates; u is (n_nodes, 3)."""
        n = np.asarray(self.normal, float)
        x = self.nodes_m[self.nodes] + u[self.nodes]
        return -((x - self.point_m) @ n - d_m)

    def pressures_Pa(self, u: np.ndarray, d_m: float) -> np.ndarray:
        """Contact pressure eps_N phi(h_i) at the candidates."""
        return self.penalty_Pa_per_m * smoothed_ramp(self.penetration_m(u, d_m), self.smoothing_m)[0]

    def force_N(self, u: np.ndarray, d_m: float) -> float:
        """Total normal contact force (the wheel load it carries)."""
        return float(np.sum(self.areas_m2 * self.pressures_Pa(u, d_m)))

    def _parts(self, u, d_m):
        phi, dphi = smoothed_ramp(self.penetration_m(u, d_m), self.smoothing_m)
        k = self.penalty_Pa_per_m * self.areas_m2
        return k * phi, k * dphi

    def residual(self, u: np.ndarray, d_m: float, n_dofs: int) -> np.ndarray:
        """r (n_dofs,): -eps_N A_i phi(h_i) n on the displacement DOFs of the candidates."""
        f, _ = self._parts(u, d_m)
        r = np.zeros(n_dofs)
        dofs = 3 * self.nodes[:, None] + np.arange(3)
        r[dofs.ravel()] = (-f[:, None] * np.asarray(self.normal)[None]).ravel()
        return r

    def tangent(self, u: np.ndarray, d_m: float, n_dofs: int):
        """dr/du (CSR n_dofs x n_dofs): eps_N A_i phi'(h_i) n n^T per candidate."""
        _, kd = self._parts(u, d_m)
        nn = np.outer(self.normal, self.normal)
        act = np.flatnonzero(kd > 0)
        dofs = 3 * self.nodes[act][:, None] + np.arange(3)
        rows = np.repeat(dofs, 3, axis=1).ravel()
        cols = np.tile(dofs, (1, 3)).ravel()
        vals = (kd[act][:, None, None] * nn[None]).ravel()
        return sp.csr_matrix((vals, (rows, cols)), shape=(n_dofs, n_dofs))

    def border(self, u: np.ndarray, d_m: float):
        """(candidate dofs (k*3,), dr_u/dd values (k*3,), dr_d/dd): the coupling to d."""
        _, kd = self._parts(u, d_m)
        dofs = (3 * self.nodes[:, None] + np.arange(3)).ravel()
        col = (-kd[:, None] * np.asarray(self.normal)[None]).ravel()
        return dofs, col, float(kd.sum())


class PlaneSystem:
    """A body's system (``residual``, ``tangent``, ``n_dofs``, ``n_u``) with the plane's advance d
    as one more unknown at index ``n_u`` (after the displacements, before any pressure DOFs):
    ``plane_node`` is the pseudo-node whose component 0 is d (for Dirichlet and reactions).

    The residual's d-row is the total contact force; :meth:`load_extra` subtracts the target
    load W(lambda) (load control), or fix d by a Dirichlet (displacement control), when the
    d-row's value is the contact force as a reaction.
    """

    def __init__(self, system, contact: PlaneContact):
        self.system = system
        self.contact = contact
        self.symmetric = bool(getattr(system, "symmetric", False))   # the bordering is
        self.n_u = system.n_u
        self.n_dofs = system.n_dofs + 1
        self.plane_dof = self.n_u
        self.plane_node = self.n_u // 3
        old = np.arange(system.n_dofs)
        self._new_index = np.where(old < self.n_u, old, old + 1)

    def body_state(self, x: np.ndarray) -> np.ndarray:
        return np.delete(np.asarray(x), self.plane_dof)

    def state_of(self, x_body: np.ndarray, d_m: float = 0.0) -> np.ndarray:
        return np.insert(np.asarray(x_body, float), self.plane_dof, d_m)

    def _split(self, x):
        xb = self.body_state(x)
        return xb, xb[: self.n_u].reshape(-1, 3), float(x[self.plane_dof])

    def residual(self, x: np.ndarray) -> np.ndarray:
        xb, u, d = self._split(x)
        r = np.zeros(self.n_dofs)
        r[self._new_index] = self.system.residual(xb)
        r[: self.n_u] += self.contact.residual(u, d, self.n_u)
        r[self.plane_dof] = self.contact.force_N(u, d)
        return r

    def tangent(self, x: np.ndarray):
        """The body's tangent with an empty row and column opened at ``plane_dof`` (an index
        shift on its CSR arrays: no re-sort of the body's entries), plus the contact stiffness
        and the bordering."""
        xb, u, d = self._split(x)
        K = self.system.tangent(xb).tocsr()
        K.sort_indices()
        n_u = self.n_u
        body = sp.csr_matrix((K.data, np.where(K.indices < n_u, K.indices, K.indices + 1),
                              np.insert(K.indptr, n_u + 1, K.indptr[n_u])),
                             shape=(self.n_dofs, self.n_dofs))
        body.has_sorted_indices = True
        dofs, col, kdd = self.contact.border(u, d)
        p = np.full(len(dofs), self.plane_dof)
        border = sp.csr_matrix((np.concatenate([col, col, [kdd]]),
                                (np.concatenate([dofs, p, [self.plane_dof]]),
                                 np.concatenate([p, dofs, [self.plane_dof]]))),
                               shape=(self.n_dofs, self.n_dofs))
        return body + self.contact.tangent(u, d, self.n_dofs) + border

    def load_extra(self, load_N, then=None):
        """Extra for load control: r_d -= W(lambda) (``load_N`` callable of the load factor)."""
        def fn(x, lam):
            r = np.zeros(self.n_dofs)
            r[self.plane_dof] = -load_N(lam)
            K = None
            if then is not None:
                r2, K = then.fn(x, lam)
                r = r + r2
            return r, K
        return Extra(fn, symmetric=then is None or then.symmetric)
