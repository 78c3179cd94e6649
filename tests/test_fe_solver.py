"""Linear-solver and kernel plumbing of the Newton driver: the symmetric (LDL^T of the upper
triangle) and non-symmetric pardiso paths solve the same condensed system, patterns are reused,
an inverted element is reported as such, and modified-Newton iterations are logged."""

import numpy as np
import pytest
import scipy.sparse as sp

from workbench.fe.kernel import InvertedElementError
from workbench.fe.mesh import Layer, layered_box
from workbench.fe.model import Body, FEModel
from workbench.fe.solver import CondensedSolver, Dirichlet, LoadPath, PardisoSolver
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
