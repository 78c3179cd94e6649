"""Sparse linear algebra of the Newton driver: MKL pardiso with its symbolic analysis reused per
sparsity pattern, one growing pattern per path, block gathers, and the static condensation of
the element pressures (:class:`CondensedSolver`). Used by :class:`workbench.fe.solver.LoadPath`."""

from __future__ import annotations

import glob
import os
import sys
import weakref

import numpy as np
import scipy.sparse as sp

from .kernel import csr_positions


def _same_pattern(cached, A) -> bool:
    """Whether CSR ``A`` has the sparsity pattern ``cached = (indptr, indices, ...)`` (the same
    arrays, as from a kernel's fixed pattern, or equal ones)."""
    if cached is None:
        return False
    indptr, indices = cached[0], cached[1]
    return ((A.indptr is indptr or np.array_equal(A.indptr, indptr))
            and (A.indices is indices or np.array_equal(A.indices, indices)))


class PardisoSolver:
    """MKL pardiso on CSR matrices: analysis once per sparsity pattern, then factor + solve.
    ``symmetric``: real symmetric indefinite (LDL^T of the upper triangle, about half the time
    and memory of the LU of real non-symmetric matrices)."""

    def __init__(self, symmetric: bool = False):
        # pypardiso searches the whole environment for MKL on every construction, one of them
        # at its import (1 s each): look where pip puts it first, then tell the next ones
        if "PYPARDISO_MKL_RT" not in os.environ:
            found = sorted(glob.glob(f"{sys.prefix}/lib/libmkl_rt.so*"), key=len)
            if found:
                os.environ["PYPARDISO_MKL_RT"] = found[0]
        import pypardiso  # heavy (MKL): loaded only when a system is solved

        self.symmetric = symmetric
        self._ps = pypardiso.PyPardisoSolver(mtype=-2 if symmetric else 11)
        os.environ.setdefault("PYPARDISO_MKL_RT", self._ps.libmkl._name)
        # pypardiso never releases MKL's memory by itself: every solver dropped without this
        # kept its factors (a sensitivity study's worker grew by 0.7 GB per FE run)
        weakref.finalize(self, self._ps.free_memory, True)
        self._pattern = None
        self._upper_of = None
        # a condensed matrix's pattern varies as its sum drops cancelling entries
        self._stable = GrowingPattern()

    def factor(self, A) -> None:
        A = self._stable(A)
        if self.symmetric:
            A = self._upper(A)
        b = np.zeros((A.shape[0], 1))
        if not _same_pattern(self._pattern, A):
            self._ps.set_phase(11)
            self._ps._check_A(A)
            self._ps._call_pardiso(A, b)
            self._pattern = (A.indptr, A.indices)
        self._ps.set_phase(22)
        self._ps._call_pardiso(A, b)
        self._A = A

    def _upper(self, A):
        """The upper triangle (col >= row) of a sorted CSR matrix, its pattern found once."""
        if not _same_pattern(self._upper_of, A):
            rows = np.repeat(np.arange(A.shape[0]), np.diff(A.indptr))
            keep = np.flatnonzero(A.indices >= rows)
            counts = np.bincount(rows[keep], minlength=A.shape[0])
            indptr = np.concatenate([[0], np.cumsum(counts)]).astype(A.indptr.dtype)
            self._upper_of = (A.indptr, A.indices, keep, A.indices[keep], indptr)
        _, _, keep, indices, indptr = self._upper_of
        U = sp.csr_matrix((A.data[keep], indices, indptr), shape=A.shape)
        U.has_sorted_indices = True
        return U

    def solve(self, b: np.ndarray) -> np.ndarray:
        self._ps.set_phase(33)
        return self._ps._call_pardiso(self._A, np.asfortranarray(b.reshape(-1, 1)))[:, 0]

    def free(self) -> None:
        self._ps.free_memory(everything=True)
        self._pattern = None
        self._stable = GrowingPattern()


class GrowingPattern:
    """Every tangent of a path on one sparsity pattern: the union of the patterns seen so far.

    A tangent's pattern changes from iteration to iteration where terms act on a varying set of
    nodes (the penalty contact's active nodes, the friction of the nodes in contact) and where
    scipy's sum drops entries that cancel to zero; every new pattern costs pardiso's symbolic
    analysis and a new :class:`Submatrix` gather, about as much as the factorisation itself
    (measured on the rolling tire: all 80 factorisations of a free-rolling solve re-analysed).
    Each matrix is written into the union, with explicit zeros where it has no entry; the
    union grows only when a matrix has an entry outside it, so after the first iterations of
    a path the pattern (and its analysis) is fixed. The returned matrices share the union's
    ``indptr``/``indices`` arrays, so pattern checks downstream are an identity test."""

    def __init__(self):
        self._arrays = None        # (indptr, indices) of the union
        self._last = None          # (indptr, indices, positions) of the last matrix's pattern

    def __call__(self, A):
        A = A.tocsr()
        if not A.has_sorted_indices:
            A = A.sorted_indices()
        A.sum_duplicates()
        if self._last is None or not _same_pattern(self._last, A):
            pos = None if self._arrays is None else csr_positions(*self._arrays, A.indptr, A.indices)
            if pos is None or np.any(pos < 0):
                union = sp.csr_matrix((np.ones(A.nnz), A.indices, A.indptr), shape=A.shape)
                if self._arrays is not None:
                    union = union + sp.csr_matrix((np.ones(len(self._arrays[1])), self._arrays[1],
                                                   self._arrays[0]), shape=A.shape)
                union.sort_indices()
                self._arrays = (union.indptr, union.indices)
                pos = csr_positions(*self._arrays, A.indptr, A.indices)
            self._last = (A.indptr, A.indices, pos)
        data = np.zeros(len(self._arrays[1]))
        data[self._last[2]] = A.data
        out = sp.csr_matrix((data, self._arrays[1], self._arrays[0]), shape=A.shape, copy=False)
        out.has_sorted_indices = True
        return out


class Submatrix:
    """``A[rows][:, cols]`` of CSR matrices: for each new sparsity pattern the block's pattern
    and the positions of its entries in ``A.data`` are found once (by indexing a matrix of
    entry numbers), then every block of that pattern is a gather of ``A.data``."""

    def __init__(self, rows: np.ndarray, cols: np.ndarray):
        self.rows, self.cols = np.asarray(rows, int), np.asarray(cols, int)
        self._pattern = None

    def __call__(self, A):
        A = A.tocsr()
        if not A.has_sorted_indices:
            A = A.sorted_indices()
        p = self._pattern
        if not _same_pattern(p, A):
            numbers = sp.csr_matrix((np.arange(1.0, A.nnz + 1), A.indices, A.indptr),
                                    shape=A.shape)
            block = numbers[self.rows][:, self.cols].tocsr()
            block.sort_indices()
            self._pattern = (A.indptr, A.indices, block.data.astype(np.int64) - 1,
                             block.indices, block.indptr, block.shape)
            p = self._pattern
        return sp.csr_matrix((A.data[p[2]], p[3], p[4]), shape=p[5])


class CondensedSolver:
    """Static condensation of element-constant pressures, then :class:`PardisoSolver`.

    With Q1-P0 the pressure block K_pp is diagonal (one pressure per element), so

        S = K_uu - K_up K_pp^-1 K_pu,   S x_u = b_u - K_up K_pp^-1 b_p,
        x_p = K_pp^-1 (b_p - K_pu x_u)

    solves the mixed system exactly on the displacement DOFs alone: a smaller system (20 k ->
    16 k DOFs on the coupons) without the saddle point, factored twice as fast. ``p`` indexes
    the pressure rows; a non-diagonal K_pp is solved whole. ``symmetric``: the system's S is
    symmetric (K_uu symmetric and K_pu = -K_up^T, as in FEModel), so S is factored as such; the
    uncondensed mixed matrix is not symmetric and always gets the non-symmetric solver.
    """

    def __init__(self, p: np.ndarray, n: int, symmetric: bool = False):
        self._u = np.setdiff1d(np.arange(n), p)
        self._p = np.asarray(p, int)
        self._blocks = {"uu": Submatrix(self._u, self._u), "up": Submatrix(self._u, self._p),
                        "pu": Submatrix(self._p, self._u), "pp": Submatrix(self._p, self._p)}
        self._condensed_solver = PardisoSolver(symmetric)
        self._whole_solver = self._condensed_solver if symmetric and not len(p) else None

    def factor(self, A) -> None:
        Kpp = self._blocks["pp"](A)
        self._condensed = len(self._p) > 0 and Kpp.nnz == len(self._p) \
            and np.array_equal(Kpp.indices, np.arange(len(self._p)))
        if not self._condensed:
            if self._whole_solver is None:
                self._whole_solver = PardisoSolver()
            self.linear = self._whole_solver
            self.linear.factor(A)
            return
        self.linear = self._condensed_solver
        self._B, self._C = self._blocks["up"](A), self._blocks["pu"](A)
        self._d = Kpp.diagonal()
        self.linear.factor(self._blocks["uu"](A) - self._B @ sp.diags(1.0 / self._d) @ self._C)

    def solve(self, b: np.ndarray) -> np.ndarray:
        if not self._condensed:
            return self.linear.solve(b)
        bu, bp = b[self._u], b[self._p]
        xu = self.linear.solve(bu - self._B @ (bp / self._d))
        x = np.empty_like(b)
        x[self._u] = xu
        x[self._p] = (bp - self._C @ xu) / self._d
        return x

    def free(self) -> None:
        self._condensed_solver.free()
        if self._whole_solver not in (None, self._condensed_solver):
            self._whole_solver.free()
