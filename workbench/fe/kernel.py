"""The workbench's own hexahedral kernel: total-Lagrangian residual and tangent of a whole body
in one compiled pass over its cells, assembled into a CSR pattern built once.

Why not SfePy's terms: on the 20 k-DOF coupon SfePy's tangent took 0.59 s per Newton iteration
(0.31 s in its generic element-matrix kernel, 0.13 s in its assembly), fifteen times its
residual, and the tangent is evaluated every iteration. Here the whole body is one compiled
loop over cells (numba, both cores; every rubber, St. Venant-Kirchhoff and cord cell
together) and assembly is a scatter into a CSR pattern built once. (A numpy-batched version of
the same algebra was measured at 1.5 s: the 4th-order temporaries are memory-bound.) SfePy's
own terms stay as the checked reference (:class:`~workbench.fe.model.FEModel` with
``engine="sfepy"``); the two agree to round-off (tests/test_fe_tangent.py).

Trilinear hexahedra (VTK node order), 2 x 2 x 2 Gauss points, reference gradients dN_a/dX and
weights w = det(dX/dxi) stored once. At each point F = I + sum_a u_a (x) dN_a/dX, C = F^T F,
J = det F, E = (C - I) / 2 and the second Piola-Kirchhoff stress is the sum of

* rubber (the polynomial family of :mod:`workbench.materials.hyperelastic`: neo-Hookean eq.
  4.20, Mooney-Rivlin eq. 4.23, Yeoh eq. 4.26, the generalised polynomial;
  W = sum C_ij (I1bar - 3)^i (I2bar - 3)^j, in the mixed u-p form with one pressure per cell,
  Q1-P0):  S = 2 (W1 G1 + W2 G2) - p J C^-1  with  G1 = dI1bar/dC = J^-2/3 (I - I1/3 C^-1),
  G2 = dI2bar/dC = J^-4/3 (I1 I - C) - (2/3) I2bar C^-1;
* St. Venant-Kirchhoff (linear elastic regions): S = lambda tr(E) I + 2 mu E;
* rebar cords (eq. 4.29's rebar layer, :mod:`workbench.fe.terms`): S = k E_aa a0 (x) a0,

with W1, W2 (W11, W12, W22) the first (second) derivatives of W in I1bar, I2bar. Material
tangent D = dS/dE = 4 d2W/dC2 at fixed p (4th order, A (x)_s B the symmetrised
(A_IK B_JL + A_IL B_JK) / 2):

    D_rubber = 4 [W11 G1 (x) G1 + W12 (G1 (x) G2 + G2 (x) G1) + W22 G2 (x) G2]
               + 4 W1 [-(1/3) J^-2/3 (I (x) C^-1 + C^-1 (x) I)
                       + (I1bar / 9) C^-1 (x) C^-1 + (I1bar / 3) C^-1 (x)_s C^-1]
               + 4 W2 [J^-4/3 (I (x) I - I (x)_s I) - (2/3) (G2 (x) C^-1 + C^-1 (x) G2)
                       - (4/9) I2bar C^-1 (x) C^-1 + (2/3) I2bar C^-1 (x)_s C^-1]
               - p J (C^-1 (x) C^-1 - 2 C^-1 (x)_s C^-1)
    D_svk = lambda I (x) I + 2 mu I (x)_s I,     D_cord = k omega omega^T (Voigt)

Weak form per cell, r_a = int F S grad0 N_a, r_p = int (J - 1 + p / K) (the constraint of
``dw_tl_volume``, ``dw_integrate``, ``dw_dot``: U(J) = K/2 (J - 1)^2), and the tangent blocks

    K_aibk = int grad0 N_a,J (F_iI D_IJKL F_kK + delta_ik S_JL) grad0 N_b,L   (symmetric in
             (a i) <-> (b k): only b >= a is summed)
    K_ap = -int J F^-T grad0 N_a,   K_pb = +int J F^-T grad0 N_b,   K_pp = V_e / K.

State layout as :class:`~workbench.fe.model.FEModel`: displacements node-major, then one
pressure per rubber cell in ``rubber_cells`` order.
"""

from __future__ import annotations

import dataclasses

import numba
import numpy as np
import scipy.sparse as sp
from numba import njit, prange

# the pressure sweeps fork worker processes after the parent has run the kernel: GNU OpenMP
# (numba's default layer here) is not fork-safe, its work queue (or TBB) is
numba.config.THREADING_LAYER = "forksafe"

_SIGNS = np.array([[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
                   [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]], float)


class InvertedElementError(ValueError):
    """det F <= 0 at a Gauss point: the Newton driver cuts the step back."""


def hex_gauss_gradients():
    """dN_a/dxi (g, 8, 3) of the trilinear hexahedron at its 2 x 2 x 2 Gauss points (weights 1)."""
    g = np.array([-1.0, 1.0]) / np.sqrt(3.0)
    pts = np.array(np.meshgrid(g, g, g, indexing="ij")).reshape(3, -1).T       # (8, 3)
    s = _SIGNS[None]                                                          # (1, 8, 3)
    f = 1.0 + s * pts[:, None, :]                                             # (g, 8, 3)
    out = np.empty((len(pts), 8, 3))
    for d in range(3):
        others = [e for e in range(3) if e != d]
        out[:, :, d] = 0.125 * s[..., d] * f[..., others[0]] * f[..., others[1]]
    return out


@dataclasses.dataclass(frozen=True)
class CellMaterials:
    """Per-cell parameters in the kernel's arrays (SI). Rubber cells carry the coefficients C_ij
    of W = sum C_ij (I1bar - 3)^i (I2bar - 3)^j (neo-Hookean, Mooney-Rivlin, Yeoh, generalised
    polynomial) and 1/K and a pressure DOF; the others St. Venant-Kirchhoff lambda, mu. Every cell may host
    cords: stiffness k (0: none), unit reference direction a0, tension-only flag."""

    rubber: np.ndarray            # (m,) bool
    polynomial_Pa: np.ndarray     # (m, n, n) C_ij (rubber cells)
    inv_bulk_per_Pa: np.ndarray   # (m,) 1 / K (rubber cells)
    lame_Pa: np.ndarray           # (m, 2) lambda, mu (other cells)
    cord_k_Pa: np.ndarray         # (m,)
    cord_a0: np.ndarray           # (m, 3)
    cord_tension_only: np.ndarray  # (m,) bool


# ---------------------------------------------------------------- laws at one Gauss point
# Each adds its S (3, 3) and, when D is given with tangent=True, its D (3, 3, 3, 3).

@njit(cache=True)
def polynomial_up_point(C, Ci, J, p, Cij, S, D, tangent):
    """Mixed u-p polynomial rubber: S = 2 (W1 G1 + W2 G2) - p J C^-1 and D (module docstring)."""
    J23 = J ** (-2.0 / 3.0)
    J43 = J23 * J23
    I1 = C[0, 0] + C[1, 1] + C[2, 2]
    CC2 = 0.0
    for I in range(3):
        for K in range(3):
            CC2 += C[I, K] * C[I, K]
    I1bar = J23 * I1
    I2bar = J43 * 0.5 * (I1 * I1 - CC2)
    x1, x2 = I1bar - 3.0, I2bar - 3.0
    n = Cij.shape[0]
    W1 = W2 = W11 = W12 = W22 = 0.0
    for i in range(n):
        for j in range(n):
            c = Cij[i, j]
            if c == 0.0:
                continue
            if i >= 1:
                W1 += i * c * x1 ** (i - 1) * x2 ** j
                if i >= 2:
                    W11 += i * (i - 1) * c * x1 ** (i - 2) * x2 ** j
                if j >= 1:
                    W12 += i * j * c * x1 ** (i - 1) * x2 ** (j - 1)
            if j >= 1:
                W2 += j * c * x1 ** i * x2 ** (j - 1)
                if j >= 2:
                    W22 += j * (j - 1) * c * x1 ** i * x2 ** (j - 2)
    second = W2 != 0.0 or W12 != 0.0 or W22 != 0.0      # I2bar terms (Yeoh and neo-Hookean: none)
    G1 = np.empty((3, 3))
    G2 = np.zeros((3, 3))
    for I in range(3):
        for K in range(3):
            dIK = 1.0 if I == K else 0.0
            G1[I, K] = J23 * dIK - I1bar / 3.0 * Ci[I, K]
            if second:
                G2[I, K] = J43 * (I1 * dIK - C[I, K]) - 2.0 / 3.0 * I2bar * Ci[I, K]
            S[I, K] += 2.0 * (W1 * G1[I, K] + W2 * G2[I, K]) - p * J * Ci[I, K]
    if not tangent:
        return
    for I in range(3):
        for K in range(3):
            dIK = 1.0 if I == K else 0.0
            for L in range(3):
                for M in range(3):
                    dLM = 1.0 if L == M else 0.0
                    CC = Ci[I, K] * Ci[L, M]
                    CsC = 0.5 * (Ci[I, L] * Ci[K, M] + Ci[I, M] * Ci[K, L])
                    d = (4.0 * W11 * G1[I, K] * G1[L, M]
                         + 4.0 * W1 * (-J23 / 3.0 * (dIK * Ci[L, M] + Ci[I, K] * dLM)
                                       + I1bar / 9.0 * CC + I1bar / 3.0 * CsC)
                         - p * J * (CC - 2.0 * CsC))
                    if second:
                        IsI = 0.5 * ((1.0 if I == L else 0.0) * (1.0 if K == M else 0.0)
                                     + (1.0 if I == M else 0.0) * (1.0 if K == L else 0.0))
                        d += (4.0 * W12 * (G1[I, K] * G2[L, M] + G2[I, K] * G1[L, M])
                              + 4.0 * W22 * G2[I, K] * G2[L, M]
                              + 4.0 * W2 * (J43 * (dIK * dLM - IsI)
                                            - 2.0 / 3.0 * (G2[I, K] * Ci[L, M] + Ci[I, K] * G2[L, M])
                                            - 4.0 / 9.0 * I2bar * CC + 2.0 / 3.0 * I2bar * CsC))
                    D[I, K, L, M] += d


@njit(cache=True)
def svk_point(C, lam, mu, S, D, tangent):
    """St. Venant-Kirchhoff: S = lambda tr(E) I + 2 mu E, D = lambda I (x) I + 2 mu I (x)_s I."""
    trE = 0.5 * (C[0, 0] + C[1, 1] + C[2, 2] - 3.0)
    for I in range(3):
        for K in range(3):
            dIK = 1.0 if I == K else 0.0
            S[I, K] += lam * trE * dIK + mu * (C[I, K] - dIK)
            if tangent:
                for L in range(3):
                    for M in range(3):
                        D[I, K, L, M] += (lam * dIK * (1.0 if L == M else 0.0)
                                          + mu * ((1.0 if I == L else 0.0) * (1.0 if K == M else 0.0)
                                                  + (1.0 if I == M else 0.0) * (1.0 if K == L else 0.0)))


@njit(cache=True)
def cord_point(C, a, k, tension_only, S, D, tangent):
    """Rebar cords: S = k E_aa a0 (x) a0, D = k a0 (x) a0 (x) a0 (x) a0 (none in compression when
    tension-only; eq. 4.29's rebar layer, workbench.fe.terms)."""
    Eaa = 0.0
    for I in range(3):
        for K in range(3):
            Eaa += 0.5 * a[I] * (C[I, K] - (1.0 if I == K else 0.0)) * a[K]
    if tension_only and Eaa <= 0.0:
        return
    for I in range(3):
        for K in range(3):
            S[I, K] += k * Eaa * a[I] * a[K]
            if tangent:
                for L in range(3):
                    for M in range(3):
                        D[I, K, L, M] += k * a[I] * a[K] * a[L] * a[M]


# ------------------------------------------------------------------------- the cell loop

@njit(parallel=True, cache=True)
def _cells(x, dofs, pdof, grad, weight, rubber, poly, inv_bulk, lame, cord_k, cord_a0,
           tension_only, tangent, r_e, rp_e, K_e, Kup_e, status):
    """Element residuals r_e (m, 24), pressure residuals rp_e (m,) and, with ``tangent``, K_uu
    (m, 24, 24) and K_up (m, 24); status[c] = 1 where det F <= 0."""
    m = dofs.shape[0]
    for c in prange(m):
        u = np.empty((8, 3))
        for a in range(8):
            for i in range(3):
                u[a, i] = x[dofs[c, 3 * a + i]]
        p = x[pdof[c]] if rubber[c] else 0.0
        F = np.empty((3, 3))
        C = np.empty((3, 3))
        Ci = np.empty((3, 3))
        S = np.empty((3, 3))
        D = np.empty((3, 3, 3, 3))
        T = np.empty((3, 3, 3, 3))
        A = np.empty((3, 3, 3, 3))
        B = np.empty((8, 3, 3, 3))
        for i in range(24):
            r_e[c, i] = 0.0
            if tangent:
                Kup_e[c, i] = 0.0
                for j in range(24):
                    K_e[c, i, j] = 0.0
        vol_err = 0.0
        for g in range(8):
            w = weight[c, g]
            for i in range(3):
                for J in range(3):
                    s = 1.0 if i == J else 0.0
                    for a in range(8):
                        s += u[a, i] * grad[c, g, a, J]
                    F[i, J] = s
            det = (F[0, 0] * (F[1, 1] * F[2, 2] - F[1, 2] * F[2, 1])
                   - F[0, 1] * (F[1, 0] * F[2, 2] - F[1, 2] * F[2, 0])
                   + F[0, 2] * (F[1, 0] * F[2, 1] - F[1, 1] * F[2, 0]))
            if not det > 0.0:
                status[c] = 1
                break
            for I in range(3):
                for K in range(3):
                    C[I, K] = F[0, I] * F[0, K] + F[1, I] * F[1, K] + F[2, I] * F[2, K]
                    S[I, K] = 0.0
            if tangent:
                D[:] = 0.0
            if rubber[c]:
                detC = det * det
                Ci[0, 0] = (C[1, 1] * C[2, 2] - C[1, 2] * C[2, 1]) / detC
                Ci[0, 1] = (C[0, 2] * C[2, 1] - C[0, 1] * C[2, 2]) / detC
                Ci[0, 2] = (C[0, 1] * C[1, 2] - C[0, 2] * C[1, 1]) / detC
                Ci[1, 1] = (C[0, 0] * C[2, 2] - C[0, 2] * C[2, 0]) / detC
                Ci[1, 2] = (C[0, 2] * C[1, 0] - C[0, 0] * C[1, 2]) / detC
                Ci[2, 2] = (C[0, 0] * C[1, 1] - C[0, 1] * C[1, 0]) / detC
                Ci[1, 0], Ci[2, 0], Ci[2, 1] = Ci[0, 1], Ci[0, 2], Ci[1, 2]
                polynomial_up_point(C, Ci, det, p, poly[c], S, D, tangent)
                vol_err += w * (det - 1.0)
            else:
                svk_point(C, lame[c, 0], lame[c, 1], S, D, tangent)
            if cord_k[c] != 0.0:
                cord_point(C, cord_a0[c], cord_k[c], tension_only[c], S, D, tangent)
            # r_a,i = w (F S)_iJ grad_aJ
            for i in range(3):
                for J in range(3):
                    P = w * (F[i, 0] * S[0, J] + F[i, 1] * S[1, J] + F[i, 2] * S[2, J])
                    for a in range(8):
                        r_e[c, 3 * a + i] += P * grad[c, g, a, J]
            if not tangent:
                continue
            if rubber[c]:
                # K_ap = -w J (F C^-1)_iJ grad_aJ
                for i in range(3):
                    for J in range(3):
                        FiT = F[i, 0] * Ci[0, J] + F[i, 1] * Ci[1, J] + F[i, 2] * Ci[2, J]
                        for a in range(8):
                            Kup_e[c, 3 * a + i] -= w * det * FiT * grad[c, g, a, J]
            # A_iJkL = F_iI D_IJKL F_kK + delta_ik S_JL
            for i in range(3):
                for J in range(3):
                    for K in range(3):
                        for L in range(3):
                            T[i, J, K, L] = (F[i, 0] * D[0, J, K, L] + F[i, 1] * D[1, J, K, L]
                                             + F[i, 2] * D[2, J, K, L])
            for i in range(3):
                for J in range(3):
                    for k in range(3):
                        for L in range(3):
                            A[i, J, k, L] = (T[i, J, 0, L] * F[k, 0] + T[i, J, 1, L] * F[k, 1]
                                             + T[i, J, 2, L] * F[k, 2]
                                             + (S[J, L] if i == k else 0.0))
            # K_aibk = w grad_aJ A_iJkL grad_bL: every law here is hyperelastic, A has major
            # symmetry, so only b >= a is summed and the block mirrored after the loop
            for a in range(8):
                for i in range(3):
                    for k in range(3):
                        for L in range(3):
                            B[a, i, k, L] = w * (grad[c, g, a, 0] * A[i, 0, k, L]
                                                 + grad[c, g, a, 1] * A[i, 1, k, L]
                                                 + grad[c, g, a, 2] * A[i, 2, k, L])
            for a in range(8):
                for i in range(3):
                    for b in range(a, 8):
                        for k in range(3):
                            K_e[c, 3 * a + i, 3 * b + k] += (B[a, i, k, 0] * grad[c, g, b, 0]
                                                             + B[a, i, k, 1] * grad[c, g, b, 1]
                                                             + B[a, i, k, 2] * grad[c, g, b, 2])
        rp_e[c] = vol_err
        if tangent:
            for a in range(8):
                for b in range(a + 1, 8):
                    for i in range(3):
                        for k in range(3):
                            K_e[c, 3 * b + k, 3 * a + i] = K_e[c, 3 * a + i, 3 * b + k]


@njit(cache=True)
def _scatter(values, positions, out):
    """out[positions[i]] += values[i] (serial: element entries share global entries)."""
    for i in range(values.shape[0]):
        out[positions[i]] += values[i]


class HexKernel:
    """Residual and tangent of a hexahedral body (module docstring)."""

    def __init__(self, nodes_m: np.ndarray, cells: np.ndarray, materials: CellMaterials):
        self.cells = np.asarray(cells, np.int64)
        self.mat = materials
        self.n_u = 3 * len(nodes_m)
        self.rubber_cells = np.flatnonzero(materials.rubber)
        self.n_dofs = self.n_u + len(self.rubber_cells)
        X = np.asarray(nodes_m, float)[self.cells]                     # (m, 8, 3)
        dxi = hex_gauss_gradients()                                    # (g, 8, 3)
        J0 = np.einsum("mai,gaj->mgij", X, dxi)                        # dX/dxi
        self.weight = np.linalg.det(J0)                                # (m, g)
        if np.any(self.weight <= 0):
            raise ValueError("inverted or degenerate hexahedron in the reference mesh")
        self.grad = np.ascontiguousarray(
            np.einsum("gaj,mgji->mgai", dxi, np.linalg.inv(J0)))     # dN_a/dX (m, g, 8, 3)
        self.volume = self.weight.sum(axis=1)
        self.pressure_dof = np.zeros(len(self.cells), np.int64)
        self.pressure_dof[self.rubber_cells] = self.n_u + np.arange(len(self.rubber_cells))
        self.dofs = (3 * self.cells[:, :, None] + np.arange(3)).reshape(len(self.cells), 24)
        self._kpp = (self.volume * materials.inv_bulk_per_Pa)[self.rubber_cells]
        self._pattern()

    def _pattern(self):
        """The CSR pattern of the tangent and the position in its data array of every element
        entry: the K_uu blocks of all cells, then K_up, K_pu, K_pp of the rubber cells."""
        n = self.n_dofs
        d, r = self.dofs, self.rubber_cells
        pd = self.pressure_dof[r]
        rows = [np.repeat(d, 24, axis=1).ravel(), d[r].ravel(), np.repeat(pd, 24), pd]
        cols = [np.tile(d, 24).ravel(), np.repeat(pd, 24), d[r].ravel(), pd]
        key = np.concatenate(rows) * n + np.concatenate(cols)
        unique, positions = np.unique(key, return_inverse=True)
        self._positions = positions.astype(np.int64)
        self._indices = (unique % n).astype(np.int32)
        self._indptr = np.searchsorted(unique // n, np.arange(n + 1)).astype(np.int32)

    def _evaluate(self, x, cord_scale, tangent):
        m, mat = len(self.cells), self.mat
        r_e, rp_e, status = np.empty((m, 24)), np.empty(m), np.zeros(m, np.int8)
        K_e = np.empty((m, 24, 24) if tangent else (1, 1, 1))
        Kup_e = np.empty((m, 24) if tangent else (1, 1))
        _cells(np.ascontiguousarray(x, float), self.dofs, self.pressure_dof, self.grad,
               self.weight, mat.rubber, mat.polynomial_Pa, mat.inv_bulk_per_Pa, mat.lame_Pa,
               mat.cord_k_Pa * cord_scale, mat.cord_a0, mat.cord_tension_only, tangent,
               r_e, rp_e, K_e, Kup_e, status)
        if status.any():
            bad = np.flatnonzero(status)
            raise InvertedElementError(f"inverted element(s) {bad[:5].tolist()} (det F <= 0)")
        return r_e, rp_e, K_e, Kup_e

    def residual(self, x: np.ndarray, cord_scale: float = 1.0) -> np.ndarray:
        """Internal nodal forces (N) and the volume constraint (m^3) at the full state x."""
        r_e, rp_e, _, _ = self._evaluate(x, cord_scale, tangent=False)
        r = np.bincount(self.dofs.ravel(), r_e.ravel(), self.n_dofs)
        rub = self.rubber_cells
        r[self.pressure_dof[rub]] += rp_e[rub] + x[self.pressure_dof[rub]] * self._kpp
        return r

    def tangent(self, x: np.ndarray, cord_scale: float = 1.0):
        """dr/dx (CSR, sorted indices, one pattern for every state)."""
        _, _, K_e, Kup_e = self._evaluate(x, cord_scale, tangent=True)
        up = Kup_e[self.rubber_cells].ravel()
        data = np.zeros(len(self._indices))
        n_uu = K_e.size
        _scatter(K_e.reshape(-1), self._positions[:n_uu], data)
        _scatter(np.concatenate([up, -up, self._kpp]), self._positions[n_uu:], data)
        K = sp.csr_matrix((data, self._indices, self._indptr), shape=(self.n_dofs,) * 2)
        K.has_sorted_indices = True
        return K


@njit(cache=True)
def csr_positions(indptr, indices, sub_indptr, sub_indices):
    """Position in the CSR pattern (indptr, indices) of every entry of the pattern (sub_indptr,
    sub_indices), both with sorted column indices per row; -1 where an entry is not in the
    pattern. One merge per row: O(nnz)."""
    out = np.empty(len(sub_indices), np.int64)
    for i in range(len(sub_indptr) - 1):
        k = indptr[i]
        end = indptr[i + 1]
        for m in range(sub_indptr[i], sub_indptr[i + 1]):
            c = sub_indices[m]
            while k < end and indices[k] < c:
                k += 1
            out[m] = k if k < end and indices[k] == c else -1
    return out

