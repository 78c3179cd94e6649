"""Linear-solver and kernel plumbing of the Newton driver: the symmetric (LDL^T of the upper
triangle) and non-symmetric pardiso paths solve the same condensed system, patterns are reused,
an inverted element is reported as such, and modified-Newton iterations are logged."""

import numpy as np
import pytest
import scipy.sparse as sp

from workbench.fe.body import Body
from workbench.fe.kernel import InvertedElementError
from workbench.fe.linear import CondensedSolver, PardisoSolver
from workbench.fe.mesh import Layer, layered_box
from workbench.fe.model import FEModel
from workbench.fe.solver import Dirichlet, LoadPath
from workbench.materials.card import MaterialCard

YEOH = MaterialCard(name="tread", model="yeoh",
                    parameters=dict(C10=0.566e6, C20=-0.422e6, C30=0.229e6))


def _model():
    mesh = layered_box(0.01, 0.01, [Layer("rubber", 0.004, 2)], 3, 3)
    return mesh, FEModel(Body(mesh, {"rubber": YEOH}))


def test_symmetric_and_general_pardiso_agree_on_the_condensed_system():
    mesh, model = _model()
    x = np.zeros(model.n_dofs)
    x[: model.n_u] = np.random.default_rng(0).normal(size=model.n_u) * 1e-5
    model.residual(x)
    K = model.tangent(x)
    free = np.setdiff1d(np.arange(model.n_dofs), np.concatenate(
        [model.dof(mesh.nodes("xmin"), c) for c in range(3)]))
    Kf = K[free][:, free].tocsr()
    p = np.flatnonzero(free >= model.n_u)
    b = np.random.default_rng(1).normal(size=len(free)) * 1e-3
    b[p] = 0.0
    solutions = []
    for symmetric in (False, True):
        solver = CondensedSolver(p, len(free), symmetric)
        for _ in range(2):                       # the second factor reuses the analysis
            solver.factor(Kf)
        solutions.append(solver.solve(b))
        assert np.linalg.norm(Kf @ solutions[-1] - b) < 1e-8 * np.linalg.norm(b)
    assert np.allclose(solutions[0], solutions[1], rtol=1e-8, atol=1e-14)


def test_upper_triangle_gather_matches_scipy():
    rng = np.random.default_rng(2)
    A = sp.random(40, 40, density=0.2, random_state=3, format="csr")
    A = (A + A.T + 40 * sp.eye(40)).tocsr()
    A.sort_indices()
    solver = PardisoSolver(symmetric=True)
    U = solver._upper(A)
    assert abs(U - sp.triu(A)).max() == 0
    A2 = sp.csr_matrix((rng.normal(size=A.nnz), A.indices, A.indptr), shape=A.shape)
    assert abs(solver._upper(A2) - sp.triu(A2)).max() == 0     # same pattern, new values


def test_inverted_element_is_reported():
    mesh, model = _model()
    x = np.zeros(model.n_dofs)
    corner = np.argmin(np.linalg.norm(mesh.nodes_m - mesh.nodes_m.min(axis=0), axis=1))
    x[3 * corner + 2] = 0.01                   # the corner node pushed through its element
    with pytest.raises(InvertedElementError, match="det F <= 0"):
        model.residual(x)


def test_modified_newton_iterations_are_logged_and_converge():
    mesh, model = _model()
    bcs = [Dirichlet(mesh.nodes("xmin"), c) for c in range(3)]
    bcs.append(Dirichlet(mesh.nodes("xmax"), 0, 0.002))
    path = LoadPath(model, bcs, n_u=model.n_u, volume_m3=4e-7)
    path.advance(1.0)
    log = path.solve_log()
    reused = [i for i in log.iterations if not i.tangent]
    assert log.summary()["tangents"] == log.n_iterations - len(reused)
    assert reused, "near convergence the factored tangent is kept"
    assert log.iterations[-1].residual_rel <= 1e-6
    r = model.residual(path.x)
    assert np.linalg.norm(r[path.free]) <= 1e-6 * np.linalg.norm(r[path.fixed])


def test_growing_pattern_keeps_one_pattern_with_the_values_and_grows_only_when_needed():
    from workbench.fe.linear import GrowingPattern

    rng = np.random.default_rng(0)
    n = 40
    base = sp.random(n, n, density=0.2, format="csr", random_state=1) + sp.identity(n)
    grow = GrowingPattern()
    first = grow(base)
    arrays = (first.indptr, first.indices)
    for _ in range(5):          # subsets of the pattern (entries dropped as cancelling sums do)
        A = base.copy()
        A.data[rng.random(A.nnz) < 0.3] = 0.0
        A.eliminate_zeros()
        out = grow(A)
        # the same pattern, no copies of it
        assert np.shares_memory(out.indptr, arrays[0]) and np.shares_memory(out.indices, arrays[1])
        assert np.array_equal(out.toarray(), A.toarray())
    i, j = np.argwhere(base.toarray() == 0)[0]
    extra = sp.csr_matrix(([5.0], ([i], [j])), shape=(n, n))
    out = grow(base + extra)                       # an entry outside: the union grows once
    assert out.nnz == first.nnz + 1 and np.array_equal(out.toarray(), (base + extra).toarray())
    again = grow(base)
    assert np.shares_memory(again.indices, out.indices) and again[i, j] == 0 and again.nnz == out.nnz


def test_csr_positions_finds_each_entry_or_minus_one():
    from workbench.fe.kernel import csr_positions

    A = sp.csr_matrix(np.array([[1, 0, 2], [0, 0, 3], [4, 5, 0]], float))
    B = sp.csr_matrix(np.array([[0, 0, 7], [1, 0, 3], [4, 0, 0]], float))
    pos = csr_positions(A.indptr, A.indices, B.indptr, B.indices)
    # B's entries: (0,2) -> A's 2nd entry, (1,0) missing, (1,2) -> 3rd, (2,0) -> 4th
    assert pos.tolist() == [1, -1, 2, 3]


class _QuadraticLoad:
    """r(x) = k x + c x^3 - f(lambda) on one DOF: the load enters through the rate only."""

    n_dofs = 1

    def residual(self, x):
        return np.array([10.0 * x[0] + 4.0 * x[0] ** 3])

    def tangent(self, x):
        return sp.csr_matrix([[10.0 + 12.0 * x[0] ** 2]])


def test_rate_predictor_starts_newton_on_the_linearised_response():
    """With the rate dr/dlambda the first residual of a step is second order in the
    increment; without it, first order."""
    from workbench.fe.solver import Extra

    def start_residual(rate):
        load = Extra(lambda x, lam: (np.array([-2.0 * lam]), None), symmetric=True)
        path = LoadPath(_QuadraticLoad(), [], extra=load, rate=rate)
        path.advance(1.0)
        first = {}
        for dl in (0.1, 0.05):
            path_dl = LoadPath(_QuadraticLoad(), [], extra=load, rate=rate)
            path_dl.x, path_dl.load_factor = path.x.copy(), 1.0
            x0 = path_dl.x.copy()
            path_dl.advance(1.0 + dl)
            # the residual of the predicted state, recomputed
            K = 10.0 + 12.0 * x0[0] ** 2
            pred = x0[0] + (2.0 * dl / K if rate is not None else 0.0)
            first[dl] = abs(10 * pred + 4 * pred ** 3 - 2.0 * (1.0 + dl))
            assert abs(10 * path_dl.x[0] + 4 * path_dl.x[0] ** 3 - 2.0 * (1 + dl)) < 1e-5
        return first[0.1] / first[0.05]

    assert start_residual(lambda x, lam: np.array([-2.0])) == pytest.approx(4.0, rel=0.1)
    assert start_residual(None) == pytest.approx(2.0, rel=0.1)


def test_give_up_after_fails_a_step_that_stops_making_progress():
    from workbench.errors import SolverError
    from workbench.fe.solver import Extra, NewtonOptions

    class NoRoot:                      # r = x^2 + 1 has no root: Newton wanders
        n_dofs = 1

        def residual(self, x):
            return np.array([x[0] ** 2 + 1.0])

        def tangent(self, x):
            return sp.csr_matrix([[2.0 * x[0] if x[0] != 0 else 1.0]])

    for give_up, most in ((None, 12), (3, 3)):
        path = LoadPath(NoRoot(), [], extra=Extra(lambda x, lam: (np.zeros(1), None), True),
                        options=NewtonOptions(max_iterations=12, give_up_after=give_up,
                                              min_increment=1.0, line_search_steps=1))
        path.x[0] = 0.3
        with pytest.raises(SolverError):
            path.advance(1.0)
        fresh = [i for i in path.log if i.tangent]
        assert len(fresh) <= most + 1 and (give_up is None or len(fresh) < 12)


def test_a_dropped_pardiso_solver_releases_its_factors():
    """pypardiso keeps MKL's memory until told: a solver dropped without free() once leaked its
    factors (about 56 MB per solver of this 62.5 k-DOF Laplacian; a sensitivity study's Dask
    workers grew by 0.7 GB per FE run). Six solvers in turn must leave the process no larger
    than two do."""
    import gc

    import scipy.sparse as sp

    from workbench.fe.linear import PardisoSolver

    n = 250
    T = sp.diags([-1, 2.2, -1], [-1, 0, 1], shape=(n, n))
    A = (sp.kron(T, sp.eye(n)) + sp.kron(sp.eye(n), T)).tocsr()

    def rss_MB():
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * 4096 / 1e6

    sizes = []
    for _ in range(6):
        s = PardisoSolver()
        s.factor(A)
        assert np.allclose(A @ s.solve(np.ones(n * n)), 1.0)
        del s
        gc.collect()
        sizes.append(rss_MB())
    assert sizes[-1] - sizes[1] < 25.0, sizes
