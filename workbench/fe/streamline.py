"""The kinematics of a body rolling about its axle, seen from a frame that moves with the axle:
the streamline derivative d/dtheta along the circumferential node rings, and a ring body to
verify rolling on. Knows nothing of tires; the rolling terms that use it are
:mod:`workbench.fe.rolling`'s.

*Kinematics.* The reference body is axisymmetric about the axle through C with unit vector e_a;
theta is the right-handed angle about e_a, so that dX/dtheta = e_a x (X - C). Material points
move along the circumferential node rings at the spin omega = dtheta/dt (signed: omega < 0 when
the material moves to decreasing theta). The deformation u(X) is steady in the axle frame, and
the material velocity is

    v = omega (e_a x (X - C) + d_theta u),                                   (study 6.1.1)

with d_theta u = D u: one sparse operator D per mesh (:func:`streamline_operator`), first-order
upwind on the actual, non-uniform angle steps of each ring: for node i with upstream neighbour
j on its ring (upstream: where the material comes from, by the sign of omega),

    (D u)_i = (u_i - u_j) / (theta_i - theta_j).

For a field with k waves on a uniform ring of step h, D multiplies the exact derivative by
(1 - exp(-i s k h)) / (i s k h) (s = sign of omega): amplitude sin(kh/2) / (kh/2), phase lag
kh/2 - the numerical diffusion of the upwind difference (ROLLING.md: 40-60 nodes along the
contact length).

*Verification body* (:func:`revolved_ring`): a hexahedral annulus revolved about the Y axle, with
the tire's axes (a node at radius r, angle theta sits at (r sin theta, y, r cos theta): theta = 0
below the axle, the road plane Z = const below it).
"""

from __future__ import annotations

import dataclasses
from typing import Sequence

import numpy as np
import scipy.sparse as sp

from .mesh import HexMesh


def streamline_operator(ring: np.ndarray, theta_rad: np.ndarray, flow_sign: int):
    """D (CSR, n x n): first-order upwind d/dtheta along closed rings (module docstring).

    ``ring[i]``: the ring (streamline) of node i; ``theta_rad[i]``: its angle; ``flow_sign``:
    the sign of omega (material moving to increasing theta: +1). Nodes alone on their ring
    (on the axle) get an empty row. Two nodes of one ring at the same angle are refused."""
    ring = np.asarray(ring)
    theta = np.mod(np.asarray(theta_rad, float), 2 * np.pi)
    if flow_sign not in (-1, 1):
        raise ValueError(f"flow_sign must be +1 or -1, got {flow_sign}")
    n = len(ring)
    order = np.lexsort((theta, ring))                  # by ring, then by angle
    r_sorted, t_sorted = ring[order], theta[order]
    first = np.flatnonzero(np.r_[True, r_sorted[1:] != r_sorted[:-1]])
    size = np.diff(np.r_[first, n])
    start = np.repeat(first, size)
    k = np.arange(n) - start                             # position on the ring
    length = np.repeat(size, size)
    up = start + (k - flow_sign) % length               # upstream in the sorted order
    step = flow_sign * (t_sorted - t_sorted[up])         # theta_i - theta_j, taken positive ...
    step = np.mod(step, 2 * np.pi) * flow_sign           # ... round the ring, then signed
    alone = length == 1
    if np.any(~alone & (np.abs(step) < 1e-12)):
        raise ValueError("two nodes of one ring share an angle")
    rows, cols = order[~alone], order[up][~alone]
    w = 1.0 / step[~alone]
    return sp.csr_matrix((np.concatenate([w, -w]), (np.concatenate([rows, rows]),
                                                     np.concatenate([rows, cols]))), shape=(n, n))


def on_dofs(D, n_dofs: int):
    """The node operator D acting on every displacement component of a state vector whose
    first 3 n entries are the node-major displacements (dof 3 i + c): kron(D, I_3), padded."""
    n = D.shape[0]
    K = sp.kron(D, sp.identity(3), format="csr")
    return sp.block_diag([K, sp.csr_matrix((n_dofs - 3 * n, n_dofs - 3 * n))], format="csr") \
        if n_dofs > 3 * n else K


@dataclasses.dataclass(frozen=True, eq=False)
class RevolvedRing:
    """The annulus of :func:`revolved_ring`: its mesh (node sets ``inner``, ``outer``), each
    node's ring and angle (for :func:`streamline_operator`) and the outer quadrilaterals."""

    mesh: object                  # HexMesh
    ring: np.ndarray
    theta_rad: np.ndarray
    outer_faces: np.ndarray       # (k, 4)


def revolved_ring(inner_radius_m: float, outer_radius_m: float, width_m: float,
                  theta_rad: Sequence[float], n_radial: int, n_axial: int,
                  region: str = "ring") -> RevolvedRing:
    """A closed hexahedral annulus about the Y axle at the node angles ``theta_rad`` (module
    docstring), ``n_radial`` x ``n_axial`` elements in its rectangular section."""
    theta = np.asarray(theta_rad, float)
    r = np.linspace(inner_radius_m, outer_radius_m, n_radial + 1)
    y = np.linspace(-width_m / 2, width_m / 2, n_axial + 1)
    nr, ny, nt = len(r), len(y), len(theta)
    R, Yc = np.meshgrid(r, y, indexing="ij")                    # section nodes (nr, ny)
    ns = nr * ny
    sec_r, sec_y = R.ravel(), Yc.ravel()
    nodes = np.column_stack([np.outer(np.sin(theta), sec_r).ravel(), np.tile(sec_y, nt),
                             np.outer(np.cos(theta), sec_r).ravel()])
    sec = np.arange(ns).reshape(nr, ny)
    i, j = np.meshgrid(np.arange(nr - 1), np.arange(ny - 1), indexing="ij")
    quad = np.stack([sec[i, j], sec[i + 1, j], sec[i + 1, j + 1], sec[i, j + 1]], -1).reshape(-1, 4)
    pos = np.arange(nt)
    bottom = pos[:, None, None] * ns + quad[None]
    top = ((pos + 1) % nt)[:, None, None] * ns + quad[None]
    cells = np.concatenate([bottom, top], axis=2).reshape(-1, 8)
    X = nodes[cells]
    e1, e3, e4 = X[:, 1] - X[:, 0], X[:, 3] - X[:, 0], X[:, 4] - X[:, 0]
    if np.einsum("ci,ci->c", e1, np.cross(e3, e4)).mean() < 0:
        cells = np.concatenate([cells[:, 4:], cells[:, :4]], axis=1)
    ring = np.tile(np.arange(ns), nt)
    angle = np.repeat(theta, ns)
    every = pos[:, None] * ns
    sets = {"inner": (every + sec[0][None]).ravel(), "outer": (every + sec[-1][None]).ravel()}
    a, b = sec[-1, :-1], sec[-1, 1:]
    nxt = ((pos + 1) % nt)[:, None] * ns
    faces = np.stack([every + a, every + b, nxt + b, nxt + a], -1).reshape(-1, 4)
    mesh = HexMesh(nodes, cells, np.zeros(len(cells), int), (region,), sets)
    return RevolvedRing(mesh, ring, angle, faces)
