"""Follower pressure: the tangent against finite differences, and the load it applies.

A closed box of faces under pressure carries no net force (the pressure integrates to zero over a
closed surface, in any deformed configuration); the residual of one flat face is p times its
area, shared equally by its four nodes.
"""

import numpy as np

from workbench.fe.pressure import FollowerPressure


def _cube_faces():
    """Unit cube: 8 nodes, 6 faces with outward right-hand normals."""
    nodes = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                      [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
    faces = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [2, 3, 7, 6], [1, 2, 6, 5],
                      [0, 4, 7, 3]])
    return nodes, faces


def test_tangent_matches_finite_differences():
    rng = np.random.default_rng(5)
    nodes, faces = _cube_faces()
    fp = FollowerPressure(nodes, faces, n_dofs=24)
    x = 0.2 * rng.standard_normal(24)
    K = fp.tangent(x, 7.0e4).toarray()
    h = 1e-7
    K_fd = np.column_stack([(fp.residual(x + h * e, 7.0e4) - fp.residual(x - h * e, 7.0e4)) / (2 * h)
                            for e in np.eye(24)])
    assert np.abs(K - K_fd).max() < 1e-6 * np.abs(K).max()
    # on a closed surface the load is conservative (p dV): the tangent is symmetric; on an open
    # surface (the inner surface of a tire ends at the beads) it is not
    assert np.abs(K - K.T).max() < 1e-9 * np.abs(K).max()
    open_part = FollowerPressure(nodes, faces[:3], n_dofs=24)
    K_open = open_part.tangent(x, 7.0e4).toarray()
    assert np.abs(K_open - K_open.T).max() > 1e-2 * np.abs(K_open).max()


def test_closed_surface_has_no_net_force_and_flat_face_gets_p_area():
    rng = np.random.default_rng(6)
    nodes, faces = _cube_faces()
    fp = FollowerPressure(nodes, faces, n_dofs=24)
    x = 0.2 * rng.standard_normal(24)
    r = fp.residual(x, 1.0e5).reshape(-1, 3)
    assert np.abs(r.sum(axis=0)).max() < 1e-9
    top = FollowerPressure(nodes, faces[1:2], n_dofs=24)
    r_top = top.residual(np.zeros(24), 1.0e5).reshape(-1, 3)
    np.testing.assert_allclose(r_top[[4, 5, 6, 7], 2], 0.25e5, rtol=1e-12)
    np.testing.assert_allclose(top.area_vectors_m2(np.zeros(24)), [[0, 0, 1.0]], atol=1e-14)


def test_pressure_closed_by_fixed_nodes_has_a_symmetric_free_stiffness_and_says_so():
    """A bumpy 4 x 4-face patch: its assembled tangent is not symmetric, but its block on the
    interior nodes is once the 16 boundary nodes are held (a closure through fixed nodes only
    makes it a closed surface, whose load p V is conservative); extra() says which."""
    rng = np.random.default_rng(3)
    g = np.arange(5.0)
    X, Y = np.meshgrid(g, g, indexing="ij")
    nodes = np.column_stack([X.ravel(), Y.ravel(), 0.2 * rng.standard_normal(25)])
    idx = np.arange(25).reshape(5, 5)
    faces = np.array([[idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]]
                      for i in range(4) for j in range(4)])
    patch = FollowerPressure(nodes, faces, n_dofs=75)
    rim = patch.boundary_nodes()
    assert sorted(rim) == sorted(set(idx[[0, -1]].ravel()) | set(idx[:, [0, -1]].ravel()))
    assert patch.extra(1e5, fixed_nodes=rim).symmetric
    assert not patch.extra(1e5, fixed_nodes=rim[1:]).symmetric and not patch.extra(1e5).symmetric
    x = 0.05 * rng.standard_normal(75)
    K = patch.tangent(x, 1e5).toarray()
    free = (3 * idx[1:-1, 1:-1].ravel()[:, None] + np.arange(3)).ravel()
    Kff = K[np.ix_(free, free)]
    assert np.abs(K - K.T).max() > 1e-2 * np.abs(K).max()
    assert np.abs(Kff - Kff.T).max() < 1e-12 * np.abs(K).max()
    closed = FollowerPressure(*_cube_faces(), n_dofs=24)
    assert closed.boundary_nodes().size == 0 and closed.extra(1e5, fixed_nodes=[]).symmetric
